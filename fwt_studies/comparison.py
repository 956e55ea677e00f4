"""Comparison of platforms under turbulent wind and irregular waves (paper Fig. 10, Table 3).

For every platform, sea state (wind speed with its Hs and Tp) and seed, a nonlinear
simulation with IEC turbulence (rotor-effective) and a JONSWAP sea; the rotor-speed
variance σ²(φ̇) and the tower-base damage-equivalent load (rainflow, m = 4, 1 Hz) are
averaged over all runs of a platform, as the paper does.  Every platform sees the same
wind and waves for a given seed.
"""
from __future__ import annotations

import os
import tempfile
from dataclasses import dataclass

import numpy as np

from .fatigue import damage_equivalent_load
from fwt_sim.schema import ConfigError, Field, load_validated, resolve_named
from fwt_sim.variant import validate_variant


def _sea_states(value, source, key, base_dir):
    from fwt_sim.schema import validate
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{source}: key '{key}': expected a list of {{wind, Hs, Tp}}")
    spec = {'wind': Field('float', 11.5, 25.0, 'm/s'), 'Hs': Field('float', 0.0, 20.0, 'm'),
            'Tp': Field('float', 2.0, 30.0, 's')}
    return [validate(v, spec, source, f'{key}[{i}].', base_dir) for i, v in enumerate(value)]


def _gains(value, source, key, base_dir):
    from fwt_sim.schema import validate
    if value in (None, {}):
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected {{spar: {{kp, Ti}}}}")
    spec = {'kp': Field('float', 1e-5, 1.0, 's'), 'Ti': Field('float', 0.1, 1000.0, 's')}
    return {k: validate(v, spec, source, f'{key}.{k}.', base_dir) for k, v in value.items()}


def _str_list(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(isinstance(v, str) for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of platform names")
    return value


def _int_list(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of seeds (integers >= 0)")
    return value


COMPARISON_SPEC = {
    'spars': _str_list,
    'turbulence_class': Field('choice', choices=('A+', 'A', 'B', 'C')),
    'sea_states': _sea_states,
    'duration': Field('float', 60.0, 1e5, 's'),
    'transient': Field('float', 0.0, 1e4, 's'),
    'seeds': _int_list,
    'wohler_exponent': Field('float', 1.0, 20.0, '-'),
    'gains': _gains,
    'variant': validate_variant,
}


def load_comparison(path_or_name: str = 'fig10') -> dict:
    path = resolve_named(path_or_name, 'studies', 'comparison')
    cfg = load_validated(path, COMPARISON_SPEC)
    if cfg['transient'] >= cfg['duration']:
        raise ConfigError(f"{path}: key 'transient': {cfg['transient']:g} s must be below the "
                          f"duration {cfg['duration']:g} s")
    cfg['source'] = path
    return cfg


@dataclass(frozen=True)
class RunStats:
    spar: str
    wind: float
    seed: int
    rotor_speed_var: float      # (rad/s)²
    tower_base_del: float       # N m
    mean_power: float           # W
    pitch_std: float            # rad


def run_case(spar: str, sea: dict, seed: int, cfg: dict) -> RunStats:
    from fwt_sim.scenario import load_scenario
    from fwt_sim.simulate import run
    gains = cfg['gains'].get(spar)
    text = (f'name: {spar}_{sea["wind"]:g}_{seed}\nplatform: {spar}\n'
            f'wind: {{type: turbulent, mean: {sea["wind"]!r}, class: {cfg["turbulence_class"]}, '
            f'seed: {seed}, duration: {cfg["duration"] + 60.0!r}, dt: 0.05}}\n'
            f'duration: {cfg["duration"]!r}\n'
            f'variant: {{model: {cfg["variant"]["model"]}, added_mass: {cfg["variant"]["added_mass"]}}}\n')
    if sea['Hs'] > 0:
        text += (f'waves: {{type: jonswap, Hs: {sea["Hs"]!r}, Tp: {sea["Tp"]!r}, seed: {seed}, '
                 'depth: 320.0}\n')
    if gains:
        text += f'controller: {{gains: {{kp: {gains["kp"]!r}, Ti: {gains["Ti"]!r}}}}}\n'
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, 'case.yaml')
        with open(path, 'w') as fh:
            fh.write(text)
        r = run(load_scenario(path))
    if r.stopped_early:
        raise RuntimeError(f'{spar} at {sea["wind"]:g} m/s, seed {seed}: {r.stopped_early}')
    keep = r['time'] >= cfg['transient']
    span = float(r['time'][keep][-1] - r['time'][keep][0])
    return RunStats(spar, sea['wind'], seed, float(np.var(r['rotor_speed'][keep])),
                    damage_equivalent_load(r['tower_base_moment'][keep], span,
                                           cfg['wohler_exponent']),
                    float(np.mean(r['gen_power'][keep])), float(np.std(r['pitch'][keep])))


def compare(cfg: dict, progress=None) -> list[RunStats]:
    """All runs of a comparison, in parallel over the local cores."""
    from concurrent.futures import ProcessPoolExecutor
    cases = [(s, sea, seed) for s in cfg['spars'] for sea in cfg['sea_states'] for seed in cfg['seeds']]
    out = []
    workers = min(len(cases), os.cpu_count() or 1)
    with ProcessPoolExecutor(max_workers=workers) as ex:
        futs = [ex.submit(run_case, s, sea, seed, cfg) for s, sea, seed in cases]
        for i, f in enumerate(futs):
            out.append(f.result())
            if progress:
                progress(i + 1, len(cases))
    return out


def summarize(rows: list[RunStats]) -> dict:
    """Mean σ²(φ̇) and mean DEL per platform (the paper's Fig. 10 quantities)."""
    by = {}
    for r in rows:
        by.setdefault(r.spar, []).append(r)
    return {s: dict(rotor_speed_var=float(np.mean([r.rotor_speed_var for r in rs])),
                    tower_base_del=float(np.mean([r.tower_base_del for r in rs])),
                    mean_power=float(np.mean([r.mean_power for r in rs])), runs=len(rs))
            for s, rs in by.items()}


def plot_comparison(summary: dict, path: str) -> str:
    from .plots import _plt, save_figure
    plt = _plt()
    names = list(summary)
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 4))
    a1.bar(names, [summary[n]['rotor_speed_var'] for n in names], color='tab:blue')
    a1.set_ylabel(r'$\sigma^2(\dot\varphi)$ [(rad/s)$^2$]')
    a2.bar(names, [summary[n]['tower_base_del'] / 1e8 for n in names], color='tab:red')
    a2.set_ylabel(r'tower-base DEL [$10^8$ N m]')
    for a in (a1, a2):
        a.grid(True, axis='y', alpha=0.3)
    fig.suptitle('Spars under turbulent wind and irregular waves (paper Fig. 10; fwt 4-DOF model)')
    return save_figure(fig, path, 110)
