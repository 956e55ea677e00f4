"""The extreme operating gust with the controller file's and the optimal gains (paper Fig. 9).

IEC 61400-1 EOG at the sweep file's ``gust`` settings (16 m/s, class IA in the shipped
config/studies/optimize.yaml), the same plant, controller and integration settings as the gain sweep
(fwt_studies.sweep_config, sweep_task), run once per spar and gain pair.  Each run gives the rotor-speed overshoot
max φ̇/Ω_rated − 1 (the paper: about 15 %), how well the rotor speed is tracked (RMS error from rated
after the gust starts) and how quickly the platform settles (σ of x_t,isys after the gust is over).
"""
from __future__ import annotations

import math

import numpy as np

from .sweep_config import rated_rotor_speed, settings_signature
from .sweep_task import simulate

__all__ = ['run_gust', 'gust_metrics', 'plot_gust']


def run_gust(cfg: dict, spar: str, kp: float, Ti: float, duration: float | None = None):
    """(Result, overshoot) of the EOG run of ``spar`` with gains (kp, Ti); overshoot is
    max φ̇ / Ω_rated − 1 over the whole run."""
    g = cfg['gust']
    s = settings_signature(cfg)
    wind = {'type': 'eog', 'mean': g['mean'], 'class': g['class'],
            'turbine_class': g['turbine_class'], 'start_time': g['start_time']}
    res = simulate(spar, kp, Ti, wind, s, duration or g['duration'])
    over = float(np.max(res['rotor_speed'])) / rated_rotor_speed(cfg) - 1.0
    return res, over


def gust_metrics(res, cfg: dict) -> dict:
    """Figures of merit of one EOG run (SI): overshoot [-], max rotor speed [rad/s], RMS rotor-speed
    error from rated after the gust starts [rad/s], max and range of x_t,isys [m], and σ(x_t,isys)
    after the gust is over (start + 10.5 s, the IEC EOG period) [m], the platform's settling."""
    from fwt_env.gust import EOG_PERIOD
    t = res['time']
    w = res['rotor_speed']
    xt = res['tower_top_abs']
    rated = rated_rotor_speed(cfg)
    start = cfg['gust']['start_time']
    on = t >= start
    after = t >= start + EOG_PERIOD
    return {'overshoot': float(np.max(w)) / rated - 1.0, 'max_rotor_speed': float(np.max(w)),
            'rms_speed_error': float(np.sqrt(np.mean((w[on] - rated) ** 2))) if on.any() else math.nan,
            'max_tower_top_abs': float(np.max(xt)), 'range_tower_top_abs': float(np.max(xt) - np.min(xt)),
            'sigma_tower_top_abs_after': float(np.std(xt[after])) if after.any() else math.nan,
            'stopped': res.stopped_early or ''}


def plot_gust(runs: list, path: str, cfg: dict) -> str:
    """Fig. 9: rotor speed (rpm) and absolute tower-top displacement per spar; dashed: the
    controller file's (OC3) gains, solid: the spar's optimal gains.  runs: [(spar, label, Result,
    overshoot, is_reference)]."""
    from .plots import _plt, save_figure
    plt = _plt()
    spars = list(dict.fromkeys(r[0] for r in runs))
    fig, axes = plt.subplots(2, len(spars), figsize=(4.6 * len(spars), 6.5), squeeze=False,
                             sharex=True)
    rated = rated_rotor_speed(cfg) * 30 / math.pi
    for j, spar in enumerate(spars):
        for sp, label, res, over, is_ref in runs:
            if sp != spar:
                continue
            style = 'k--' if is_ref else 'b-'
            t = res['time']
            axes[0, j].plot(t, res['rotor_speed'] * 30 / math.pi, style, lw=1.2,
                            label=f'{label} (overshoot {100 * over:.1f} %)')
            axes[1, j].plot(t, res['tower_top_abs'], style, lw=1.2, label=label)
        axes[0, j].axhline(rated, color='0.6', lw=0.8)
        axes[0, j].set_title(spar)
        axes[0, j].set_ylabel('rotor speed φ̇ [rpm]')
        axes[1, j].set_ylabel(r'$x_{t,isys}$ [m]')
        axes[1, j].set_xlabel('time [s]')
        axes[0, j].legend(fontsize=7)
        for i in (0, 1):
            axes[i, j].grid(True, alpha=0.3)
    g = cfg['gust']
    fig.suptitle(f"Extreme operating gust at {g['mean']:g} m/s, class {g['turbine_class']}{g['class']}, "
                 f"from t = {g['start_time']:g} s (Fig. 9)")
    return save_figure(fig, path, 110)
