"""Hydrostatics of spar hulls and their hull mass model (paper eq. 1-2; the design space of Fig. 1 is in
fwt_studies.design_space).

Hydrostatic pitch stiffness about MSL (eq. 1):

    C55 = ρ g I_wp + ρ g V z_CB − g Σ_i m_i z_i

The paper writes eq. 1 with the gravity forces F_g,i and the depth of the centre of
buoyancy; with z measured upward from MSL (z_CB < 0) the buoyancy term ρgVz_CB
destabilises and the gravity of the ballast (z_i < 0) stabilises.  Because the
spars float freely (buoyancy = weight), the restoring is a pure couple and C55
is the same about any point, in particular about the system CM (C55,CM in eq. 2).

Pitch eigenperiod (eq. 2):  T_55 = 2π √((I22 + I22a) / C55,CM), with I22 the
system pitch inertia about its CM and I22a the added inertia of the submerged
hull with C_M = 1 (strip theory), about the same point.

Hull mass model (the paper sizes wall thickness and ballast density so that the
equivalent diameter roughly matches OC3; it does not publish them): a straight
steel cylinder of radius R from the keel (z = −draft) to the tower base (z = top_z),
wall and both end caps of thickness t and density ρ_s, and solid ballast of
density ρ_b filling the inside from the keel cap upward as far as needed to
float.  The defaults (config/design_space.yaml: t = 0.06 m, ρ_s = 7850 kg/m³,
ρ_b = 2500 kg/m³) reproduce the Table 1 drafts at C55 = 1.4e9 N m/rad to 0.4 %.
"""
from __future__ import annotations

import math
from dataclasses import dataclass


from fwt_config.schema import ConfigError, Field, load_validated, resolve_named

HULL_MODEL_SPEC = {
    'wall_thickness': Field('float', 0.001, 1.0, 'm'),
    'steel_density': Field('float', 1000.0, 20000.0, 'kg/m^3'),
    'ballast_density': Field('float', 500.0, 20000.0, 'kg/m^3'),
}

DESIGN_SPACE_SPEC = {
    'turbine': Field('str', default='nrel5mw'),
    'hull_mass_model': HULL_MODEL_SPEC,
    'target_C55': Field('float', 1e7, 1e12, 'N m/rad', lo_open=True),
    'radius': {
        'min': Field('float', 0.5, 50.0, 'm'),
        'max': Field('float', 0.5, 50.0, 'm'),
        'count': Field('int', 2, 10000),
    },
    'top_z': Field('float', 0.0, 100.0, 'm'),
    'added_mass_coefficient': Field('float', 0.0, 5.0, '-'),
}


@dataclass(frozen=True)
class MassPart:
    """A rigid mass on the vertical axis: mass kg, CM height z above MSL m, own pitch (= roll) inertia
    and yaw (polar) inertia about its CM, kg m²."""

    name: str
    mass: float
    z: float
    inertia: float
    yaw_inertia: float = 0.0


def combine(parts) -> tuple[float, float, float]:
    """(total mass, CM height, pitch inertia about that CM) of several parts."""
    m = sum(p.mass for p in parts)
    z = sum(p.mass * p.z for p in parts) / m
    i = sum(p.inertia + p.mass * (p.z - z) ** 2 for p in parts)
    return m, z, i


def hull_parts(radius: float, draft: float, top_z: float, model: dict, payload_mass: float,
               water_density: float) -> tuple[list[MassPart], float]:
    """Steel shell, end caps and ballast of a freely floating straight spar.

    payload_mass: mass carried above the hull (tower + RNA), kg.  The ballast is what
    is left for buoyancy to equal weight.  Returns (parts, ballast height in m).
    Raises ValueError if the hull cannot float with that payload or the ballast does
    not fit inside the hull.
    """
    R, t, rs, rb = radius, model['wall_thickness'], model['steel_density'], model['ballast_density']
    if 2 * t >= R:
        raise ValueError(f'wall thickness {t:g} m is not below the radius {R:g} m')
    length = draft + top_z
    r_in = R - t
    shell = MassPart('shell', rs * math.pi * (R**2 - r_in**2) * length, (top_z - draft) / 2,
                     0.0)
    shell = MassPart('shell', shell.mass, shell.z,
                     shell.mass * ((R**2 + r_in**2) / 4 + length**2 / 12), shell.mass * (R**2 + r_in**2) / 2)
    cap_m = rs * math.pi * R**2 * t
    caps = [MassPart('keel cap', cap_m, -draft + t / 2, cap_m * R**2 / 4, cap_m * R**2 / 2),
            MassPart('top cap', cap_m, top_z - t / 2, cap_m * R**2 / 4, cap_m * R**2 / 2)]
    displaced = water_density * math.pi * R**2 * draft
    ballast_m = displaced - shell.mass - 2 * cap_m - payload_mass
    if ballast_m <= 0:
        raise ValueError(f'the hull (R = {R:g} m, draft {draft:g} m) is too light to carry '
                         f'{payload_mass:.4g} kg without negative ballast')
    h = ballast_m / (rb * math.pi * r_in**2)
    if h > length - 2 * t:
        raise ValueError(f'ballast of {ballast_m:.4g} kg does not fit inside the hull '
                         f'(needs {h:.1f} m of {length - 2 * t:.1f} m)')
    ballast = MassPart('ballast', ballast_m, -draft + t + h / 2,
                       ballast_m * (r_in**2 / 4 + h**2 / 12), ballast_m * r_in**2 / 2)
    return [shell, *caps, ballast], h


def restoring_c55(volume: float, cb_z: float, waterplane_inertia: float, parts,
                  gravity: float, water_density: float) -> float:
    """Hydrostatic pitch stiffness about MSL, eq. 1, N m/rad."""
    return (water_density * gravity * (waterplane_inertia + volume * cb_z)
            - gravity * sum(p.mass * p.z for p in parts))


def cylinder_added_inertia(radius: float, draft: float, about_z: float, cm: float,
                           water_density: float) -> float:
    """Strip-theory added pitch inertia ∫ ρ π R² C_M (z − z₀)² dz of a submerged cylinder, kg m²."""
    a = water_density * math.pi * radius**2 * cm
    return a * ((0.0 - about_z) ** 3 - (-draft - about_z) ** 3) / 3.0


def turbine_parts(turbine) -> list[MassPart]:
    """Tower and RNA as upright mass parts."""
    tw, rna = turbine.tower, turbine.rna
    top = turbine.tower_cfg['top_z']
    return [MassPart('tower', tw.mass, tw.base_z + tw.cm_from_base, tw.inertia_cm),
            MassPart('RNA', rna['mass'], top + rna['cm_z'], rna['pitch_inertia'])]


def load_design_space(path_or_name: str = 'design_space') -> dict:
    """Validated design-space settings (config/design_space.yaml)."""
    path = path_or_name if path_or_name.endswith(('.yaml', '.yml')) else \
        resolve_named(path_or_name, '', 'design space')
    cfg = load_validated(path, DESIGN_SPACE_SPEC)
    if cfg['radius']['max'] < cfg['radius']['min']:
        raise ConfigError(f"{path}: key 'radius.max': {cfg['radius']['max']:g} is below "
                          f"radius.min = {cfg['radius']['min']:g} m")
    cfg['source'] = path
    return cfg
