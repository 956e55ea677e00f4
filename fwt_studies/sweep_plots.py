"""Fig. 8: the sweep's cost over the gain grid and along the linear stability boundaries."""
from __future__ import annotations

import math

import numpy as np

from .optimum import candidate_sets, optimal_gains, summarize
from .sweep_config import reference_gains
from .sweep_grid import boundary_curve, build_grid


_COLORS = {'paper': 'tab:orange', 'discon': 'tab:blue'}


def plot_cost_surface(rows: list[dict], path: str, cfg: dict, grids: dict | None = None) -> str:
    """Fig. 8.  Top: per spar the seed-averaged J over the (Ti, kp) grid with the linear stability
    boundaries ('discon' solid, 'paper' dashed), the grid optimum (star) and the OC3 gains (square).
    Middle and bottom: J along the boundary curves over Ti and over kp, as the paper plots it, with
    the optimum of each curve marked by a vertical line."""
    from .plots import _plt, save_figure
    plt = _plt()
    grids = grids or {s: build_grid(cfg, s) for s in cfg['spars']}
    summ = summarize(rows)
    spars = [s for s in cfg['spars'] if s in summ]
    sets = candidate_sets(grids, cfg)
    opt = optimal_gains(rows, spars, among=sets['all'])
    ncol = max(1, len(spars))
    fig, axes = plt.subplots(3, ncol, figsize=(4.8 * ncol, 11.5), squeeze=False)
    for j, spar in enumerate(spars):
        byp = {(p['kp'], p['Ti']): p for p in summ[spar]}
        _grid_panel(fig, axes[0, j], cfg, spar, grids[spar], byp, opt.get(spar), reference_gains(cfg))
        _boundary_panels(axes[1, j], axes[2, j], rows, spar, grids[spar], byp, sets)
    fig.suptitle(f"Cost J = σ²({cfg['cost']['k_phi']:g}·φ̇) + σ²({cfg['cost']['k_xt']:g}·x_t), "
                 f"turbulent {cfg['wind']['mean']:g} m/s class {cfg['wind']['class']}, "
                 f"{cfg['duration']:g} s runs (Fig. 8)")
    return save_figure(fig, path, 110)


def _grid_panel(fig, ax, cfg: dict, spar: str, g, byp: dict, o: dict | None, ref: tuple) -> None:
    """J over the (Ti, kp) grid (kp in 1e-3 s), the linear boundaries, the optimum o and the reference gains."""
    Z = np.full((len(g.Ti), len(g.kp)), np.nan)
    for i, Ti in enumerate(g.Ti):
        for k, kp in enumerate(g.kp):
            p = byp.get((kp, Ti))
            if p is not None and math.isfinite(p['J']):
                Z[i, k] = p['J']
    finite = Z[np.isfinite(Z)]
    if len(g.kp) > 1 and len(g.Ti) > 1 and finite.size >= 4:
        hi = float(np.percentile(finite, 90))
        cs = ax.contourf(np.array(g.Ti), np.array(g.kp) * 1e3, np.clip(Z, None, hi).T, levels=20,
                         cmap='viridis')
        fig.colorbar(cs, ax=ax, label='J, seed mean (clipped at 90th pct.)')
    TT, KK = np.meshgrid(g.Ti, np.array(g.kp) * 1e3)
    ax.plot(TT.ravel(), KK.ravel(), 'k.', ms=2)
    Tf = np.linspace(min(g.Ti), max(g.Ti), 25)
    for sched, style in (('discon', '-'), ('paper', '--')):
        try:
            b = boundary_curve(cfg, spar, Tf, sched)
        except Exception:           # pragma: no cover - plot without it
            continue
        ax.plot([t for t, _ in b], [k * 1e3 for _, k in b], style, color='w', lw=2.2)
        ax.plot([t for t, _ in b], [k * 1e3 for _, k in b], style, color=_COLORS[sched], lw=1.2,
                label=f'linear boundary ({sched})')
    if o is not None:
        ax.plot(o['Ti'], o['kp'] * 1e3, 'r*', ms=14, mec='w',
                label=f"optimum kp={o['kp']:.4g} s, Ti={o['Ti']:.3g} s")
    ax.plot(ref[1], ref[0] * 1e3, 's', color='m', ms=7, mec='w', label='OC3 gains')
    ax.set_xlabel('Ti [s]')
    ax.set_ylabel(r'kp [$10^{-3}$ s]')
    ax.set_title(f'{spar}: J over the grid')
    ax.legend(fontsize=7, loc='lower right')


def _boundary_panels(ax_Ti, ax_kp, rows: list[dict], spar: str, g, byp: dict, sets: dict) -> None:
    """J along each schedule's boundary points over Ti and over kp, each curve's optimum a vertical line."""
    for sched, pts in g.boundary_points.items():
        line = sorted((p[1], p[0], byp[p]['J']) for p in pts if p in byp)
        if not line:
            continue
        c = _COLORS[sched]
        ax_Ti.plot([t for t, _, _ in line], [v for _, _, v in line], '.-', color=c, label=f'on the {sched} boundary')
        ax_kp.plot([k * 1e3 for _, k, _ in line], [v for _, _, v in line], '.-', color=c,
                   label=f'on the {sched} boundary')
        ob = optimal_gains(rows, [spar], among=sets.get(f'boundary-{sched}'))
        if spar in ob:
            ax_Ti.axvline(ob[spar]['Ti'], color=c, lw=0.8)
            ax_kp.axvline(ob[spar]['kp'] * 1e3, color=c, lw=0.8)
    ax_Ti.set_xlabel('Ti [s]')
    ax_kp.set_xlabel(r'kp [$10^{-3}$ s]')
    ax_Ti.set_title(f'{spar}: J along the stability boundary')
    for ax in (ax_Ti, ax_kp):
        ax.set_ylabel('cost function J [-]')
        ax.grid(True, alpha=0.3)
        if ax.get_legend_handles_labels()[0]:
            ax.legend(fontsize=7)
