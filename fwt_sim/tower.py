"""The tower as an equivalent rigid body on a spring-damper hinge.

The flexible tower of the OC3-Hywind system (10 m to 87.6 m above MSL,
model_data.md §2.2) is replaced, as in the Stuttgart reduced models (model_data
§4), by a rigid tower hinged at its base whose tip displacement x_t is resisted
by an equivalent spring and damper:

* stiffness: the static tip stiffness of the clamped cantilever,
  k_t = 1 / ∫₀ᴸ (L − s)² / EI(s) ds   (unit tip load, Euler-Bernoulli);
* mass: the tower's own distributed mass rotating rigidly about the hinge, plus
  the RNA at the top.  For the uniform-taper OC3 tower this gives a tip-equivalent
  mass I_base/L² close to the first-mode modal mass of a cantilever;
* damping: c_t = 2 ζ √(k_t m_eq), with m_eq the x_t-x_t entry of the mass matrix on
  a fixed base and ζ = 1 %.

The section properties are those of the RAFT OC3 tower: outer diameter and wall
thickness vary linearly from base to top; EI = E π/64 (D⁴ − (D − 2t)⁴) and
m' = ρ π (D − t) t.  With E = 210 GPa these reproduce the BModes EI at base and
top (603.9e9 and 89.5e9 N m²) to 0.5 %.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwt_config.schema import Field

TOWER_SPEC = {
    'base_z': Field('float', -50.0, 200.0, 'm', 'tower base above MSL'),
    'top_z': Field('float', 1.0, 400.0, 'm', 'tower top above MSL'),
    'base_diameter': Field('float', 0.1, 30.0, 'm', lo_open=True),
    'top_diameter': Field('float', 0.1, 30.0, 'm', lo_open=True),
    'base_thickness': Field('float', 0.001, 1.0, 'm'),
    'top_thickness': Field('float', 0.001, 1.0, 'm'),
    'density': Field('float', 100.0, 30000.0, 'kg/m^3'),
    'youngs_modulus': Field('float', 1e8, 1e13, 'Pa'),
    'damping_ratio': Field('float', 0.0, 0.5, '-'),
}


@dataclass(frozen=True)
class TowerProperties:
    """Integrated properties of the tower (SI).

    base_z: hinge height above MSL, m; length: m; mass: kg;
    cm_from_base: CM distance from the base along the tower axis, m;
    inertia_cm: pitch inertia about its own CM, kg m²;
    tip_stiffness: static tip stiffness, N/m; damping_ratio: -.
    """

    base_z: float
    length: float
    mass: float
    cm_from_base: float
    inertia_cm: float
    tip_stiffness: float
    damping_ratio: float
    polar_inertia: float = 0.0   # about the tower axis, kg m²


def tower_properties(cfg: dict, n: int = 2001) -> TowerProperties:
    """Integrate the section properties of a validated ``tower`` block (Simpson's rule)."""
    from .quadrature import simpson   # numpy only: scipy.integrate takes 0.3-0.5 s to import
    L = cfg['top_z'] - cfg['base_z']
    s = np.linspace(0.0, L, n)
    f = s / L
    D = cfg['base_diameter'] + f * (cfg['top_diameter'] - cfg['base_diameter'])
    t = cfg['base_thickness'] + f * (cfg['top_thickness'] - cfg['base_thickness'])
    EI = cfg['youngs_modulus'] * math.pi / 64.0 * (D**4 - (D - 2 * t)**4)
    mu = cfg['density'] * math.pi * (D - t) * t
    mass = simpson(mu, x=s)
    cm = simpson(mu * s, x=s) / mass
    # Thin rings: the cross-section's own pitch inertia is ½ m' r² per unit length.
    i_base = simpson(mu * (s**2 + (D - t)**2 / 8.0), x=s)
    flex = simpson((L - s)**2 / EI, x=s)
    # Thin rings: polar inertia m' r² per unit length, r the mean radius.
    i_polar = simpson(mu * (D - t)**2 / 4.0, x=s)
    return TowerProperties(base_z=cfg['base_z'], length=L, mass=mass, cm_from_base=cm,
                           inertia_cm=i_base - mass * cm**2, tip_stiffness=1.0 / flex,
                           damping_ratio=cfg['damping_ratio'], polar_inertia=i_polar)
