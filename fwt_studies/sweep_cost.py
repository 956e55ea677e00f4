"""The cost of one sweep run (paper eq. 15) and the statistics recorded beside it.

    J = σ²(k_φ·φ̇) + σ²(k_xt·x_t)        (eq. 15, k_φ = 10, k_xt = 1)

with φ̇ the rotor speed (rad/s) and x_t the tower-top displacement in platform coordinates (m), both
after an initial transient is discarded; besides J each row records σ(φ̇), σ(x_t), σ of the tower-base
moment, the rotor-speed overshoot max φ̇/Ω_rated − 1 and the mean electrical power.  Sums are exactly
rounded, so every machine and process gives the same bits.
"""
from __future__ import annotations

import math

import numpy as np


def _mean(x) -> float:
    """Exactly rounded mean (math.fsum): independent of memory alignment and SIMD summation order,
    so that every machine and process gives the same bits (numpy's pairwise sums do not)."""
    x = np.asarray(x, dtype=float)
    return math.fsum(x.tolist()) / x.size if x.size else math.nan


def _var(x) -> float:
    """Population variance, two-pass with exactly rounded sums (see _mean)."""
    x = np.asarray(x, dtype=float)
    if not x.size:
        return math.nan
    d = x - _mean(x)
    return math.fsum((d * d).tolist()) / x.size


def cost(rotor_speed, tower_top, k_phi: float = 10.0, k_xt: float = 1.0) -> float:
    """J = σ²(k_φ·φ̇) + σ²(k_xt·x_t), eq. 15 (population variance; φ̇ rad/s, x_t m)."""
    return (_var(k_phi * np.asarray(rotor_speed, dtype=float))
            + _var(k_xt * np.asarray(tower_top, dtype=float)))


def run_stats(result, transient: float, rated: float, k_phi: float = 10.0, k_xt: float = 1.0) -> dict:
    """J and the extras of one Result, over the samples with time >= transient.

    A run that stopped early (the plant left its physical range) gets J = inf and status
    'stopped: ...'; its other statistics cover what was computed.
    """
    t = result['time']
    sel = t >= transient - 1e-9
    if not np.any(sel):
        sel = np.ones_like(t, dtype=bool)
    w = result['rotor_speed'][sel]
    xt = result['tower_top'][sel]
    J = cost(w, xt, k_phi, k_xt)
    status = 'ok'
    if result.stopped_early:
        J = math.inf
        status = 'stopped: ' + ' '.join(str(result.stopped_early).replace(',', ';').split())
    wmax = float(np.max(w)) if w.size else math.nan
    return {'J': J, 'sigma_rotor_speed': math.sqrt(_var(w)), 'sigma_tower_top': math.sqrt(_var(xt)),
            'sigma_tower_base_moment': math.sqrt(_var(result['tower_base_moment'][sel])),
            'overshoot': wmax / rated - 1.0, 'mean_power': _mean(result['gen_power'][sel]),
            'max_rotor_speed': wmax, 'status': status}
