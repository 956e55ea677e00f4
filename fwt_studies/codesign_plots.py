"""Plots of the co-design study (fwt_studies.codesign): the objective pairs with the front, the evaluated designs
and the paper's spars on the same axes; the design variables along the front."""
from __future__ import annotations

import math
import os

import numpy as np

from .plots import _plt, save_figure

#: (objective key, scale, axis label)
_AXES = (('rotor_speed_var', 1e3, r'$\sigma^2(\dot\varphi)$ [$10^{-3}$ (rad/s)$^2$]'),
         ('tower_base_del', 1e-8, r'tower-base DEL $(\sum n_i S_i^4)^{1/4}$ [$10^8$ N m]'),
         ('hull_mass', 1e-6, 'hull mass, steel + ballast [$10^6$ kg]'))
_SPAR_MARKERS = ('*', 'P', 'X', 'D', 's')


def _xy(entries, key, scale):
    return np.array([e['objectives'][key] * scale for e in entries])


def _err(entries, key, scale):
    return np.array([(e['std_error'].get(key) or 0.0) * scale if math.isfinite(e['std_error'].get(key) or math.nan)
                     else 0.0 for e in entries])


def plot_objectives(res: dict, path: str) -> str:
    """Three panels, one per objective pair: infeasible designs (x), feasible ones (grey), the front (coloured by
    the radius) with its seed standard errors, the best compromise (ringed) and the paper spars (large markers with
    their standard errors)."""
    plt = _plt()
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6))
    designs, front, paper = res['designs'], res['front'], res['paper_spars']
    feas = [e for e in designs if e['feasible'] and not e['on_front']]
    infe = [e for e in designs if not e['feasible'] and all(math.isfinite(v) for v in e['objectives'].values())]
    radius = np.array([f['design']['radius'] for f in front])
    pairs = ((0, 1), (0, 2), (1, 2))
    sc = None
    for ax, (i, j) in zip(axes, pairs):
        (ki, si, li), (kj, sj, lj) = _AXES[i], _AXES[j]
        if infe:
            ax.scatter(_xy(infe, ki, si), _xy(infe, kj, sj), marker='x', s=12, color='0.75', label='infeasible')
        if feas:
            ax.scatter(_xy(feas, ki, si), _xy(feas, kj, sj), s=10, color='0.55', label='feasible, dominated')
        if front:
            ax.errorbar(_xy(front, ki, si), _xy(front, kj, sj), xerr=_err(front, ki, si), yerr=_err(front, kj, sj),
                        fmt='none', ecolor='0.6', lw=0.6, zorder=2)
            sc = ax.scatter(_xy(front, ki, si), _xy(front, kj, sj), c=radius, cmap='viridis', s=26, zorder=3,
                            label='front')
            b = front[res['best_compromise']]
            ax.scatter([b['objectives'][ki] * si], [b['objectives'][kj] * sj], s=140, facecolors='none',
                       edgecolors='crimson', lw=1.6, zorder=4, label='best compromise')
        for n, p in enumerate(paper):
            ax.errorbar([p['objectives'][ki] * si], [p['objectives'][kj] * sj], xerr=_err([p], ki, si),
                        yerr=_err([p], kj, sj), fmt=_SPAR_MARKERS[n % len(_SPAR_MARKERS)], ms=11, color=f'C{n + 1}',
                        mec='k', zorder=5, label=f'{p["spar"]} (own gains)')
        ax.set_xlabel(li)
        ax.set_ylabel(lj)
        ax.grid(True, alpha=0.3)
    if sc is not None:
        fig.colorbar(sc, ax=axes[-1], label='hull radius R [m]')
    axes[0].legend(fontsize=7, loc='best')
    fig.suptitle(f'Co-design front ({res["settings"]["optimizer"]["algorithm"]}, {res["provenance"]["variant"]["model"]}, '
                 f'{len(res["front"])} non-dominated of {res["evaluations"]["feasible"]} feasible designs; bars: '
                 f'standard error over seeds)')
    return save_figure(fig, path, 110)


def plot_variables(res: dict, path: str) -> str:
    """The design variables (and the draft) of the front designs against their hull mass, the paper spars marked."""
    plt = _plt()
    free = res['settings']['free_variables']
    keys = [('radius', 1.0, 'R [m]'), ('draft', 1.0, 'draft [m]')] + [
        (k, f, lab) for k, f, lab in (('C55', 1e-9, 'C55 [GN m/rad]'), ('kp', 1.0, r'$k_p$ [s]'),
                                      ('Ti', 1.0, r'$T_i$ [s]'), ('k_nv', 1.0, r'$k_{nv}$ [rad/(m/s)]'))
        if k in free or k in ('kp', 'Ti')]
    fig, axes = plt.subplots(1, len(keys), figsize=(3.3 * len(keys), 3.6))
    front, paper = res['front'], res['paper_spars']
    m = np.array([f['objectives']['hull_mass'] * 1e-6 for f in front])

    def val(e, k):
        return e['figures']['draft'] if k == 'draft' else e['design'][k]
    for ax, (k, f, lab) in zip(axes, keys):
        ax.plot(m, [val(e, k) * f for e in front], 'o', ms=4, label='front')
        for n, p in enumerate(paper):
            if k == 'C55':
                continue
            ax.plot([p['objectives']['hull_mass'] * 1e-6], [val(p, k) * f], _SPAR_MARKERS[n % len(_SPAR_MARKERS)],
                    ms=10, color=f'C{n + 1}', mec='k', label=p['spar'])
        ax.set_xlabel('hull mass [$10^6$ kg]')
        ax.set_ylabel(lab)
        ax.grid(True, alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle('Design variables along the co-design front')
    return save_figure(fig, path, 110)


def plot_front(res: dict, out_dir: str) -> list[str]:
    """Both plots into out_dir: codesign_objectives.png, codesign_variables.png."""
    return [plot_objectives(res, os.path.join(out_dir, 'codesign_objectives.png')),
            plot_variables(res, os.path.join(out_dir, 'codesign_variables.png'))]
