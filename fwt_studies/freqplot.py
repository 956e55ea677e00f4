"""Plots of the linear analysis: Bode (Fig. 4), pole-zero map (Fig. 6), combi pole (Fig. 7), boundary."""
from __future__ import annotations


import numpy as np

from .plots import _plt, save_figure


def _save(fig, path):
    return save_figure(fig, path, 110)


def bode_wind_to_tower_top(systems, path, omega=None):
    """|G(s)| and phase from wind speed to absolute tower-top displacement for several spars."""
    import control
    plt = _plt()
    omega = omega if omega is not None else np.logspace(-3, 1.5, 1500)
    fig, (a1, a2) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    for label, sys in systems:
        mag, phase, w = control.frequency_response(sys, omega).magnitude, \
            control.frequency_response(sys, omega).phase, omega
        a1.semilogx(w, 20 * np.log10(np.abs(np.squeeze(mag))), label=label)
        a2.semilogx(w, np.degrees(np.unwrap(np.squeeze(phase))), label=label)
    a1.set_ylabel(r'$|G_{v \to x_{t,isys}}|$ [dB re 1 m/(m/s)]')
    a2.set_ylabel('phase [deg]')
    a2.set_xlabel('frequency [rad/s]')
    a1.legend(fontsize=8)
    for a in (a1, a2):
        a.grid(True, which='both', alpha=0.3)
    a1.set_title('Open loop, wind to absolute tower-top displacement (paper Fig. 4)')
    return _save(fig, path)


def pole_zero_map(poles_by_kp, zeros, path, title):
    """Closed-loop poles for a range of k_p (colour) and open-loop zeros (circles)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 6))
    kps = sorted(poles_by_kp)
    cmap = plt.get_cmap('viridis')
    for i, kp in enumerate(kps):
        p = np.asarray(poles_by_kp[kp])
        ax.plot(p.real, p.imag, 'x', color=cmap(i / max(1, len(kps) - 1)), ms=5)
    z = np.asarray(zeros)
    z = z[np.abs(z) < 10]
    ax.plot(z.real, z.imag, 'o', mfc='none', color='k', label='open-loop zeros')
    ax.axvline(0, color='k', lw=0.8)
    sm = plt.cm.ScalarMappable(cmap=cmap, norm=plt.Normalize(kps[0], kps[-1]))
    fig.colorbar(sm, ax=ax, label='$k_p$ [s]')
    ax.set_xlim(-0.12, 0.03)
    ax.set_ylim(-3.3, 3.3)
    ax.set_xlabel(r'Re($\lambda$) [1/s]')
    ax.set_ylabel(r'Im($\lambda$) [rad/s]')
    ax.set_title(title)
    ax.legend(fontsize=8, loc='lower left')
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def combi_poles(curves, path, title):
    """Combi-mode pole paths over k_p, one curve per T_i (Fig. 7)."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    for Ti, poles in curves:
        p = np.asarray(poles)
        ax.plot(p.real, p.imag, '.-', ms=3, lw=0.8, label=f'$T_i$ = {Ti:g} s')
    ax.axvline(0, color='k', lw=0.8)
    ax.set_xlabel(r'Re($\lambda_{combi}$) [1/s]')
    ax.set_ylabel(r'Im($\lambda_{combi}$) [rad/s]')
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(True, alpha=0.3)
    return _save(fig, path)


def boundary_plot(boundaries, path, oc3=None):
    """Stability boundary k_p(T_i) of each platform; stable below the line."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    for name, rows in boundaries:
        Ti = [r[0] for r in rows]
        kp = [r[1] for r in rows]
        line, = ax.plot(Ti, np.array(kp) * 1e3, '-', label=name)
        ax.fill_between(Ti, 0, np.array(kp) * 1e3, color=line.get_color(), alpha=0.07)
    if oc3:
        ax.plot([oc3[1]], [oc3[0] * 1e3], 'k*', ms=10, label='OC3 gains')
    ax.set_xlabel('$T_i$ [s]')
    ax.set_ylabel('$k_p$ [$10^{-3}$ s]')
    ax.set_title('Stability boundary of the combi mode at 16 m/s (stable below each line)')
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    return _save(fig, path)
