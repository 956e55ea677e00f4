"""Damage-equivalent loads (DEL) by rainflow counting (ASTM E1049, the `rainflow` package).

DEL = (Σ_i n_i S_i^m / N_eq)^(1/m), with S_i the load ranges (full cycles n_i = 1, half
cycles 0.5), m the Wöhler exponent (4 for the steel tower, as usual for welded steel in
wind-turbine load analyses) and N_eq the number of equivalent cycles; with the
default 1 Hz equivalent frequency N_eq = duration in seconds.
"""
from __future__ import annotations

import numpy as np


def damage_equivalent_load(signal, duration: float, m: float = 4.0,
                           equivalent_frequency: float = 1.0) -> float:
    """DEL of a load time series (same unit as ``signal``), N_eq = f_eq · duration."""
    import rainflow
    x = np.asarray(signal, dtype=float)
    if x.size < 3 or duration <= 0:
        raise ValueError('need at least 3 samples and a positive duration')
    n_eq = equivalent_frequency * duration
    total = 0.0
    for rng, _mean, count, _i0, _i1 in rainflow.extract_cycles(x):
        total += count * rng**m
    return float((total / n_eq) ** (1.0 / m))
