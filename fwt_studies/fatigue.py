"""Damage-equivalent loads (DEL) by rainflow counting (ASTM E1049, the `rainflow` package).

With S_i the load ranges of the counted cycles (full cycles n_i = 1, half cycles n_i = 0.5) and m the
Wöhler exponent (4 for the welded steel tower, as usual in wind-turbine load analyses):

* the **normalized** DEL, the constant-range load that does the same damage in N_eq cycles,
  DEL = (Σ_i n_i S_i^m / N_eq)^(1/m), with N_eq = f_eq · T (f_eq = 1 Hz by default, T the analysed
  duration in s): the usual "1 Hz DEL";
* the **unnormalized** sum (Σ_i n_i S_i^m)^(1/m), the same with N_eq = 1, which grows with the length
  of the record as T^(1/m).  The tower-base axis of the paper's Fig. 10 (about 3e8 N m) matches this
  form for 1-h records (docs/model.md §5), not the 1 Hz DEL.
"""
from __future__ import annotations

import numpy as np

#: shortest record (s) after the transient that the studies compute statistics on: 200 samples at 20 Hz,
#: several cycles of the tower and rotor modes (a 1-sample "record" gave no variance and no cycles)
MIN_RECORD = 10.0


def check_record(path: str, overrides, transient: float, duration: float) -> None:
    """A study's transient must leave at least MIN_RECORD of the run for statistics; the ConfigError names
    the command-line options (--transient, --duration) where they set the values, else the study file's keys."""
    if transient <= duration - MIN_RECORD:
        return
    from fwt_config.schema import ConfigError
    over = overrides or {}
    t_src = '--transient' if 'transient' in over else f"{path}: key 'transient'"
    d_opt = '--duration' if 'duration' in over else f"{path}: key 'duration'"
    if duration <= MIN_RECORD:      # no transient at all would do (the range [0, duration - 10 s] is empty or 0)
        raise ConfigError(f'{d_opt}: the {duration:g} s run is too short for statistics with a {transient:g} s '
                          f'transient ({t_src}); the duration must exceed the transient by at least '
                          f'{MIN_RECORD:g} s: expected a duration of at least {transient + MIN_RECORD:g} s')
    raise ConfigError(f'{t_src}: {transient:g} s leaves less than {MIN_RECORD:g} s of the {duration:g} s run '
                      f'({d_opt}) for statistics; the transient must end at least {MIN_RECORD:g} s before the end '
                      f'of the run: expected at most {duration - MIN_RECORD:g} s (the {duration:g} s duration minus '
                      f'{MIN_RECORD:g} s)')


def damage_sum(signal, m: float = 4.0) -> float:
    """Σ_i n_i S_i^m of a load time series (unit of ``signal`` to the power m)."""
    import rainflow
    x = np.asarray(signal, dtype=float)
    if x.size < 3:
        raise ValueError('need at least 3 samples')
    total = 0.0
    for rng, _mean, count, _i0, _i1 in rainflow.extract_cycles(x):
        total += count * rng**m
    return float(total)


def damage_equivalent_load(signal, duration: float, m: float = 4.0,
                           equivalent_frequency: float = 1.0) -> float:
    """Normalized DEL (same unit as ``signal``): (Σ n_i S_i^m / N_eq)^(1/m), N_eq = f_eq · duration."""
    if duration <= 0 or equivalent_frequency <= 0:
        raise ValueError('need a positive duration and equivalent frequency')
    return float((damage_sum(signal, m) / (equivalent_frequency * duration)) ** (1.0 / m))


def unnormalized_del(signal, m: float = 4.0) -> float:
    """(Σ n_i S_i^m)^(1/m), same unit as ``signal`` (N_eq = 1)."""
    return float(damage_sum(signal, m) ** (1.0 / m))


def both_dels(signal, duration: float, m: float = 4.0, equivalent_frequency: float = 1.0) -> dict:
    """{'del': normalized DEL, 'del_unnormalized': (Σ n_i S_i^m)^(1/m), 'n_eq': N_eq, 'm': m}."""
    s = damage_sum(signal, m)
    n_eq = equivalent_frequency * duration
    if n_eq <= 0:
        raise ValueError('need a positive duration and equivalent frequency')
    return {'del': float((s / n_eq) ** (1.0 / m)), 'del_unnormalized': float(s ** (1.0 / m)),
            'n_eq': float(n_eq), 'm': float(m)}
