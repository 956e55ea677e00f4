"""PNG plots (matplotlib, Agg backend): design space (Fig. 1) and time series."""
from __future__ import annotations

import math
import os

import numpy as np


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def _printable_texts(fig) -> None:
    """Titles and legends with a name that is not UTF-8 (a bag path given as raw bytes, which Python carries as
    surrogate escapes) show its bytes as \\xff: the font renderer takes no surrogates."""
    from matplotlib.text import Text
    for t in fig.findobj(Text):
        s = t.get_text()
        try:
            s.encode('utf-8')
        except UnicodeEncodeError:
            try:
                t.set_text(s.encode('utf-8', 'surrogateescape').decode('utf-8', 'backslashreplace'))
            except UnicodeEncodeError:
                t.set_text(s.encode('utf-8', 'backslashreplace').decode('ascii'))
        except AttributeError:          # pragma: no cover - not a string
            pass


def save_figure(fig, path: str, dpi: int = 110) -> str:
    """Write ``fig`` as PNG to ``path`` (temp file + rename, fwt_config.files), close it, return the path."""
    import matplotlib.pyplot as plt
    from fwt_config.files import atomic_output
    path = os.path.abspath(path)
    try:
        _printable_texts(fig)
        fig.tight_layout()
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=dpi, format='png')
    finally:
        plt.close(fig)
    return path


def plot_design_space(designs, path: str, marks=(), c55: float | None = None) -> str:
    """Fig. 1: draft, system mass, pitch inertia and eigenperiod over the spar radius."""
    plt = _plt()
    R = np.array([d.radius for d in designs])
    fig, axes = plt.subplots(2, 2, figsize=(9, 6.5), sharex=True)
    series = [
        (axes[0, 0], [d.draft for d in designs], 'draft $l_{spar}$ [m]'),
        (axes[0, 1], [d.system_mass / 1e6 for d in designs], 'system mass $m_{FWT}$ [1000 t]'),
        (axes[1, 0], [(d.I22 + d.I22a) / 1e10 for d in designs],
         r'$I_{22}+I_{22a}$ about system CM [$10^{10}$ kg m$^2$]'),
        (axes[1, 1], [d.T55 for d in designs], 'pitch eigenperiod $T_{eig,55}$ [s]'),
    ]
    for ax, y, label in series:
        ax.plot(R, y, 'k-')
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
    for name, r, draft, mass in marks:
        axes[0, 0].plot(r, draft, 'o', label=name)
        axes[0, 1].plot(r, mass / 1e6, 'o')
    if marks:
        axes[0, 0].legend(title='Table 1', fontsize=8)
    for ax in axes[1]:
        ax.set_xlabel('spar radius $R_{spar}$ [m]')
    title = 'Spar design space'
    if c55:
        title += f' at $C_{{55}}$ = {c55:.3g} N m/rad (paper Fig. 1)'
    fig.suptitle(title)
    return save_figure(fig, path, 110)


def plot_time_series(series: dict, path: str, title: str = '') -> str:
    """Main channels over time; ``series`` maps channel name -> array (needs 'time')."""
    plt = _plt()
    t = series['time']
    panels = [
        ('wind', 1.0, 'wind [m/s]'),
        ('rotor_speed', 30 / math.pi, 'rotor speed [rpm]'),
        ('blade_pitch', 180 / math.pi, 'blade pitch [deg]'),
        ('gen_power', 1e-6, 'power [MW]'),
        ('pitch', 180 / math.pi, 'platform pitch [deg]'),
        ('tower_top', 1.0, 'tower top $x_t$ [m]'),
        ('surge', 1.0, 'surge [m]'),
        ('tower_base_moment', 1e-6, 'tower-base moment [MN m]'),
    ]
    panels = [p for p in panels if p[0] in series]
    fig, axes = plt.subplots(len(panels), 1, figsize=(9, 1.6 * len(panels) + 0.8), sharex=True)
    for ax, (name, f, label) in zip(np.atleast_1d(axes), panels):
        ax.plot(t, series[name] * f, lw=0.8)
        ax.set_ylabel(label, fontsize=8)
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel('time [s]')
    if title:
        fig.suptitle(title)
    return save_figure(fig, path, 100)


def plot_boundaries(bounds: dict, path: str, title: str = '', reference=None) -> str:
    """Linear stability boundaries k_p(T_i): ``bounds`` = {platform: {schedule: [[Ti, kp], ...]}};
    solid: the DISCON schedule (what the simulation runs), dashed: eq. 14 (the paper's); stable below."""
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7, 5))
    colors = ['tab:blue', 'tab:orange', 'tab:green', 'tab:red', 'tab:purple']
    for i, (name, by) in enumerate(bounds.items()):
        for sched, style in (('discon', '-'), ('paper', '--')):
            pts = [(t, k) for t, k in by.get(sched, []) if k == k]
            if pts:
                ax.plot([t for t, _ in pts], [k * 1e3 for _, k in pts], style, color=colors[i % 5],
                        label=f'{name}, {"DISCON schedule" if sched == "discon" else "eq. 14"}')
    if reference:
        ax.plot([reference[1]], [reference[0] * 1e3], 'k*', ms=10, label='OC3 gains')
    ax.set_xlabel('$T_i$ [s]')
    ax.set_ylabel('$k_p$ on the boundary [$10^{-3}$ s]')
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=7)
    if title:
        ax.set_title(title)
    return save_figure(fig, path, 110)
