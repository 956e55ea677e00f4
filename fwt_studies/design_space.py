"""The design space of spar hulls of equal hydrostatic stiffness (paper eq. 1-2, Fig. 1, Table 1).

For a radius R the draft follows from C55 = target (eq. 1) by root finding, with the hull
mass model of config/design_space.yaml (fwt_sim.hydrostatics); the pitch eigenperiod is eq. 2
with the strip-theory added inertia (C_M = 1) about the system CM.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwt_sim.hydrostatics import (combine, cylinder_added_inertia, hull_parts, restoring_c55,
                                  turbine_parts)
from fwt_config.schema import ConfigError


@dataclass(frozen=True)
class SparDesign:
    """One point of the design space (SI): see :func:`design_spar`."""

    radius: float
    draft: float
    system_mass: float
    system_cm_z: float
    C55: float
    I22: float
    I22a: float
    T55: float
    ballast_height: float
    platform_mass: float


def spar_design_at(radius: float, draft: float, turbine, model: dict, top_z: float,
                   cm_coeff: float) -> SparDesign:
    """Mass, stiffness, inertia and eigenperiod of a straight spar of given radius and draft."""
    env = turbine.env
    above = turbine_parts(turbine)
    payload = sum(p.mass for p in above)
    hull, h = hull_parts(radius, draft, top_z, model, payload, env['water_density'])
    parts = hull + above
    m, zg, i22 = combine(parts)
    vol = math.pi * radius**2 * draft
    c55 = restoring_c55(vol, -draft / 2, math.pi * radius**4 / 4, parts, env['gravity'],
                        env['water_density'])
    i22a = cylinder_added_inertia(radius, draft, zg, cm_coeff, env['water_density'])
    t55 = 2 * math.pi * math.sqrt((i22 + i22a) / c55) if c55 > 0 else math.inf
    mp = sum(p.mass for p in hull)
    return SparDesign(radius, draft, m, zg, c55, i22, i22a, t55, h, mp)


def design_spar(radius: float, target_c55: float, turbine, model: dict, top_z: float = 10.0,
                cm_coeff: float = 1.0) -> SparDesign:
    """The draft of a straight spar of radius ``radius`` whose C55 equals ``target_c55``."""
    from scipy.optimize import brentq

    def resid(draft):
        try:
            return spar_design_at(radius, draft, turbine, model, top_z, cm_coeff).C55 - target_c55
        except ValueError:
            return math.nan

    drafts = np.linspace(5.0, turbine.env['water_depth'] - 1.0, 400)
    vals = np.array([resid(d) for d in drafts])
    ok = np.isfinite(vals)
    for i in range(len(drafts) - 1):
        if ok[i] and ok[i + 1] and vals[i] * vals[i + 1] <= 0:
            d = brentq(resid, drafts[i], drafts[i + 1], xtol=1e-9)
            return spar_design_at(radius, d, turbine, model, top_z, cm_coeff)
    raise ConfigError(f'no draft between 5 m and the water depth {turbine.env["water_depth"]:g} m '
                      f'gives C55 = {target_c55:.4g} N m/rad for R = {radius:g} m with this hull '
                      'mass model')


def design_space(cfg: dict, turbine, target_c55: float | None = None,
                 radii=None) -> list[SparDesign]:
    """Fig. 1: spars of equal C55 over a range of radii."""
    c55 = cfg['target_C55'] if target_c55 is None else target_c55
    if radii is None:
        r = cfg['radius']
        radii = np.linspace(r['min'], r['max'], r['count'])
    return [design_spar(float(R), c55, turbine, cfg['hull_mass_model'], cfg['top_z'],
                        cfg['added_mass_coefficient']) for R in radii]
