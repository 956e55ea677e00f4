"""The gain grid of the sweep: per spar the (kp, Ti) rectangle around the linear stability region, the
gains ON the linear boundary of either schedule (the paper's own candidates), and the list of runs.

The grid covers the linear stability region (:func:`fwt_studies.linear.stability_boundary` at the mean
wind) plus a margin beyond its boundary; kp and Ti are rounded to 4 significant digits.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from fwt_config.schema import ConfigError

from .sweep_config import controller_path, reference_gains, settings_signature
from .sweep_task import cached_model


def _round_sig(x: float, digits: int = 4) -> float:
    if x == 0 or not math.isfinite(x):
        return float(x)
    return float(f'{x:.{digits - 1}e}')


@dataclass
class Grid:
    """The gain grid of one spar and the linear stability boundary it was built on."""

    spar: str
    kp: list
    Ti: list
    boundary: list = field(default_factory=list)   # [(Ti, kp_crit)] at the Ti axis, config schedule
    kp_boundary_max: float = math.nan
    #: {schedule: [(kp, Ti)]}: gains ON the linear boundary (combi pole on the imaginary axis), the
    #: paper's own candidate set ("we decided ... to take all gains which yield poles on the
    #: imaginary axis as possible options"), kp rounded to 4 digits
    boundary_points: dict = field(default_factory=dict)

    @property
    def pairs(self) -> list:
        """The rectangular grid's (kp, Ti) pairs."""
        return [(kp, Ti) for Ti in self.Ti for kp in self.kp]


def boundary_curve(cfg: dict, spar: str, Ti_values, schedule: str | None = None):
    """[(Ti, kp_crit)] of the linearized closed loop of ``spar`` at the sweep's mean wind."""
    from fwt_controller.baseline import BaselineController, load_controller_params
    from .linear import linearize, stability_boundary
    params = load_controller_params(controller_path(cfg), {'dt': cfg['dt']})
    ctl = BaselineController(params)
    lin = linearize(cached_model(cfg['turbine'], spar, cfg['variant']['added_mass'], cfg['variant']['model']), ctl,
                    cfg['wind']['mean'])
    return stability_boundary(lin, list(Ti_values), params.gain_corner_pitch,
                              schedule=schedule or cfg['grid']['schedule'])


def build_grid(cfg: dict, spar: str) -> Grid:
    """Gain grid of one spar: Ti axis from the config; kp axis from kp_min_fraction to
    kp_max_fraction times the largest boundary kp over the Ti axis (values rounded to 4 digits)."""
    g = cfg['grid']
    if g['Ti_spacing'] == 'log':
        Ti = np.geomspace(g['Ti_min'], g['Ti_max'], g['n_Ti'])
    else:
        Ti = np.linspace(g['Ti_min'], g['Ti_max'], g['n_Ti'])
    Ti = [_round_sig(x) for x in Ti]
    bnd = boundary_curve(cfg, spar, Ti)
    kps = [k for _, k in bnd if math.isfinite(k)]
    if not kps:
        raise ConfigError(f"{cfg['_source']}: the linear closed loop of {spar} has no stability "
                          f"boundary below kp = 0.2 s over Ti = {Ti[0]:g} .. {Ti[-1]:g} s; "
                          f"choose another grid.Ti range")
    kmax = max(kps)
    kp = np.linspace(g['kp_min_fraction'] * kmax, g['kp_max_fraction'] * kmax, g['n_kp'])
    kp = sorted({_round_sig(x) for x in kp})
    pts = {}
    for sched in g['boundary_points']:
        b = bnd if sched == g['schedule'] else boundary_curve(cfg, spar, Ti, sched)
        pts[sched] = [(_round_sig(k), t) for t, k in b if math.isfinite(k)]
    return Grid(spar, kp, Ti, bnd, kmax, pts)


def make_tasks(cfg: dict, grids: dict | None = None) -> list[dict]:
    """Every (spar, kp, Ti, seed) of the sweep, reference gains included if configured."""
    grids = grids or {s: build_grid(cfg, s) for s in cfg['spars']}
    ref = reference_gains(cfg) if cfg['grid']['include_reference'] else None
    sig = settings_signature(cfg)
    tasks = []
    seeds = range(cfg['first_seed'], cfg['first_seed'] + cfg['seeds'])
    for seed in seeds:                       # seed-major: every seed of a point is not last
        for spar in cfg['spars']:
            g = grids[spar]
            pairs = g.pairs
            for sched in g.boundary_points:
                pairs += [p for p in g.boundary_points[sched] if p not in pairs]
            if ref is not None and ref not in pairs:
                pairs.append(ref)
            for kp, Ti in pairs:
                tasks.append({'spar': spar, 'kp': kp, 'Ti': Ti, 'seed': seed, 'settings': sig})
    return tasks
