"""Floating platforms: hull geometry, mass properties, added mass, Morison strips, mooring, damping.

A platform file (config/platforms/*.yaml) describes a vertical axisymmetric hull by
either a straight cylinder (``radius``, ``draft``, ``top_z``) or a list of conical
``sections`` [z_bottom, z_top, d_bottom, d_top] (m, z up from MSL), and its mass
properties either explicitly (``mass_model: {mass, cm_z, pitch_inertia, yaw_inertia}``) or by the
hull mass model of config/design_space.yaml (``mass_model: hull``, ballast sized so that
buoyancy equals weight).

Added mass (body axes about MSL, axisymmetric hull: A22 = A11, A44 = A55, A24 = −A15) is either
given (``added_mass: {A11, A15, A55, about[, A33]}``, ``about`` = msl, platform_cm or a height in
m) or computed by strip theory with the added-mass coefficient C_M (``added_mass:
strip_theory``): A11 = ∫ρπr²C_M dz, A15 = ∫ρπr²C_M z dz, A55 = ∫ρπr²C_M z² dz over the
submerged hull, about MSL.  Given values are moved to the MSL reference point with the
rigid-body transformation A15' = A15 + d·A11, A55' = A55 + 2d·A15 + d²·A11 (d = z_about).
Heave added mass A33: given, or the circular-disc value (8/3) ρ a³ of the keel (DNV-RP-C205
Table A-2, a the keel radius) or, with ``hydrodynamics.end_added_mass_coefficient`` C_a,end, RAFT's
end added mass ρ C_a,end Σ (π/12)|d_lower³ − d_upper³| over the horizontal faces below MSL (the keel
gives (2/3)πa³, a hemisphere; raft/raft_member.py); yaw added inertia A66 = 0 (axisymmetric hull in
potential flow).

Axial (end) drag (``hydrodynamics.end_drag_coefficient`` C_d,end, RAFT's CdEnd; HydroDyn's AxCd = 2 C_d,end):
½ ρ C_d,end A_end |w_r| w_r along the hull axis, A_end = Σ|ΔA| the horizontal faces below MSL (the
keel; tapers and steps), w_r the axial relative velocity (fwt_sim/model.py; docs/model.md §8).

Mooring (``mooring``): a vertical pretension F_v and a linear 6 × 6 stiffness K about a point P on
the platform axis (``reference_z``: a height in m or ``system_cm``), entries ``K11`` ... ``K66`` by
name (i ≤ j, symmetric, missing ones zero; order surge, sway, heave, roll, pitch, yaw; N/m, N/rad,
N m/rad).  Or ``mooring: {model: catenary, lines: [...]}``: quasi-static catenary lines (fwt_sim/mooring.py;
an additional linear ``stiffness`` about ``reference_z`` may stay beside them, no pretension).  Linear hydrodynamic damping (``hydrodynamics.linear_damping``): a 6 × 6 matrix B about
its own ``reference_z``, in platform axes, entries ``B11`` ... ``B66`` the same way.  Both must be positive
semi-definite (a stiffness that is not pushes the platform away in some motion, a damping that is not feeds
energy in): see :data:`PSD_TOL`.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .hydrostatics import MassPart, hull_parts, load_design_space, turbine_parts
from fwt_config.schema import ConfigError, Field, check_value, load_validated, resolve_named


def _hull_spec(value, source, key, base_dir):
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected a mapping with radius/draft/top_z "
                          'or sections')
    if 'sections' in value:
        extra = set(value) - {'sections'}
        if extra:
            raise ConfigError(f"{source}: key '{key}.{sorted(extra)[0]}': unknown key beside "
                              "'sections'")
        secs = value['sections']
        if not isinstance(secs, list) or not secs:
            raise ConfigError(f"{source}: key '{key}.sections': expected a list of "
                              '[z_bottom, z_top, d_bottom, d_top] in m')
        out = []
        for i, s in enumerate(secs):
            s = check_value(source, f'{key}.sections[{i}]', s,
                            Field('list_float', -5000.0, 5000.0, 'm', length=4))
            if s[1] <= s[0] or s[2] <= 0 or s[3] <= 0:
                raise ConfigError(f"{source}: key '{key}.sections[{i}]': need z_top > z_bottom and "
                                  'positive diameters')
            if out and abs(out[-1][1] - s[0]) > 1e-9:
                raise ConfigError(f"{source}: key '{key}.sections[{i}]': must start where the "
                                  f'previous section ends (z = {out[-1][1]:g} m)')
            out.append(tuple(s))
        return {'sections': out}
    from fwt_config.schema import validate
    v = validate(value, {'radius': Field('float', 0.1, 100.0, 'm'),
                         'draft': Field('float', 1.0, 3000.0, 'm'),
                         'top_z': Field('float', 0.0, 200.0, 'm')}, source, key + '.', base_dir)
    R = v['radius']
    return {'sections': [(-v['draft'], v['top_z'], 2 * R, 2 * R)], 'radius': R}


def _mass_spec(value, source, key, base_dir):
    if value == 'hull':
        return 'hull'
    if isinstance(value, dict):
        from fwt_config.schema import validate
        return validate(value, {'mass': Field('float', 1.0, 1e10, 'kg'),
                                'cm_z': Field('float', -3000.0, 200.0, 'm'),
                                'pitch_inertia': Field('float', 0.0, 1e14, 'kg m^2'),
                                'yaw_inertia': Field('float', 0.0, 1e14, 'kg m^2')},
                        source, key + '.', base_dir)
    raise ConfigError(f"{source}: key '{key}': expected 'hull' or a mapping "
                      '{mass, cm_z, pitch_inertia, yaw_inertia}')


def _added_mass_spec(value, source, key, base_dir):
    if value == 'strip_theory':
        return 'strip_theory'
    if isinstance(value, dict):
        from fwt_config.schema import validate
        v = validate(value, {'A11': Field('float', 0.0, 1e10, 'kg'),
                             'A15': Field('float', -1e13, 1e13, 'kg m'),
                             'A55': Field('float', 0.0, 1e15, 'kg m^2'),
                             'A33': Field('float', 0.0, 1e10, 'kg', default=None),
                             'about': Field('any')}, source, key + '.', base_dir)
        if v['about'] not in ('msl', 'platform_cm'):
            v['about'] = check_value(source, key + '.about', v['about'],
                                     Field('float', -3000.0, 200.0, 'm'))
        return v
    raise ConfigError(f"{source}: key '{key}': expected 'strip_theory' or a mapping "
                      '{A11, A15, A55, about}')


def _attach_spec(value, source, key, base_dir):
    if value == 'system_cm':
        return value
    return check_value(source, key, value, Field('float', -3000.0, 200.0, 'm'))


DOF6 = ('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw')
_UNITS6 = ('m', 'm', 'm', 'rad', 'rad', 'rad')


def _matrix6_spec(letter: str, what: str, force_units: tuple, hi: float, required_ref: bool = True):
    """Spec callable of a symmetric 6 × 6 matrix given by its named entries (K11 ... K66, i <= j)."""
    names = [f'{letter}{i + 1}{j + 1}' for i in range(6) for j in range(i, 6)]

    def spec(value, source, key, base_dir):
        if value is None:
            return np.zeros((6, 6))
        if not isinstance(value, dict):
            raise ConfigError(f"{source}: key '{key}': expected a mapping of {what} entries "
                              f"{letter}11 ... {letter}66 (i <= j; surge, sway, heave, roll, pitch, yaw)")
        out = np.zeros((6, 6))
        for name, v in value.items():
            if name not in names:
                raise ConfigError(f"{source}: key '{key}.{name}': unknown entry; expected {letter}ij with "
                                  f'1 <= i <= j <= 6 (1 surge, 2 sway, 3 heave, 4 roll, 5 pitch, 6 yaw)')
            i, j = int(name[1]) - 1, int(name[2]) - 1
            unit = f'{force_units[i]}/{_UNITS6[j]}' if i == j else f'{force_units[i]}/{_UNITS6[j]}'
            lo = 0.0 if i == j else -hi
            out[i, j] = out[j, i] = check_value(source, f'{key}.{name}', v, Field('float', lo, hi, unit))
        _check_semidefinite(out, letter, what, source, key)
        return out
    return spec


#: PSD_TOL: a 6 x 6 matrix scaled to a unit diagonal (D^-1/2 K D^-1/2: unit-free, its eigenvalues' signs are
#: those of K by Sylvester's law of inertia) may have eigenvalues down to -PSD_TOL * max|lambda|: entries
#: written to 5 significant digits perturb the scaled entries by <= 5e-6 each, its eigenvalues by
#: <= 6 * 5e-6 = 3e-5 (Weyl), so a singular matrix (a single line's rank-one stiffness) written to 5 digits
#: passes, a coupling only a few per mille too large for the diagonal does not.
PSD_TOL = 1e-4


def _check_semidefinite(K, letter, what, source, key):
    """ConfigError unless the symmetric matrix K is positive semi-definite: a mooring stiffness that is not
    stores no potential energy for some motion (it pushes the platform away), a damping that is not feeds
    energy in (docs/model.md §6); the error names the entry or the eigenvalue and its motion."""
    dg = np.diag(K)
    for i in range(6):
        if dg[i] == 0.0 and np.any(K[i] != 0.0):
            j = int(np.flatnonzero(K[i])[0])
            a, b = sorted((i, j))
            raise ConfigError(f"{source}: key '{key}.{letter}{a + 1}{b + 1}': {K[i, j]:g} couples {DOF6[i]} with "
                              f"{DOF6[j]} while {letter}{i + 1}{i + 1} = 0: the {what} matrix is not positive "
                              f"semi-definite (expected {letter}{i + 1}{i + 1} > 0 or {letter}{a + 1}{b + 1} = 0)")
    d = np.where(dg > 0.0, 1.0 / np.sqrt(np.where(dg > 0.0, dg, 1.0)), 0.0)
    lam, vec = np.linalg.eigh(K * np.outer(d, d))
    scale = max(float(np.max(np.abs(lam))), 1e-300)
    if lam[0] < -PSD_TOL * scale:
        v = np.abs(vec[:, 0])
        motion = ' and '.join(DOF6[i] for i in sorted(np.argsort(-v)[:2]))
        raise ConfigError(f"{source}: key '{key}': the {what} matrix is not positive semi-definite: eigenvalue "
                          f"{lam[0]:.4g} (matrix scaled to a unit diagonal; largest |eigenvalue| {scale:.4g}), "
                          f"a motion of mostly {motion}; expected every eigenvalue >= -{PSD_TOL:g} x "
                          f"{scale:.4g} (the off-diagonal couplings too large for the diagonal entries)")


def _linear_damping_spec(value, source, key, base_dir):
    if value is None:
        return {'reference_z': 0.0, 'matrix': np.zeros((6, 6))}
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected a mapping {{reference_z, B11, ..., B66}}")
    rest = {k: v for k, v in value.items() if k != 'reference_z'}
    if 'reference_z' not in value:
        raise ConfigError(f"{source}: key '{key}.reference_z': missing; expected a number in "
                          '[-3000, 200] m (the point on the platform axis the matrix is about)')
    ref = check_value(source, key + '.reference_z', value['reference_z'], Field('float', -3000.0, 200.0, 'm'))
    mat = _matrix6_spec('B', 'linear damping', ('N', 'N', 'N', 'N m', 'N m', 'N m'), 1e12)(
        rest, source, key, base_dir)
    return {'reference_z': ref, 'matrix': mat}


PLATFORM_SPEC = {
    'name': Field('str'),
    'description': Field('str', default=''),
    'hull': _hull_spec,
    'mass_model': _mass_spec,
    'added_mass': _added_mass_spec,
    'hydrodynamics': {
        'drag_coefficient': Field('float', 0.0, 5.0, '-'),
        'added_mass_coefficient': Field('float', 0.0, 5.0, '-'),
        'end_drag_coefficient': Field('float', 0.0, 5.0, '-', default=0.0),
        'end_added_mass_coefficient': Field('float', 0.0, 5.0, '-', default=None),
        'strips': Field('int', 2, 2000),
        'linear_damping': _linear_damping_spec,
    },
    'mooring': None,        # _mooring_spec, below (it needs the linear model's spec defined first)
}

_LINEAR_MOORING_SPEC = {
    'model': Field('choice', choices=('linear', 'catenary'), default='linear'),
    'reference_z': _attach_spec,
    'stiffness': _matrix6_spec('K', 'stiffness', ('N', 'N', 'N', 'N m', 'N m', 'N m'), 1e13),
    'vertical_pretension': Field('float', 0.0, 1e9, 'N'),
}


def _mooring_spec(value, source, key, base_dir):
    """``mooring``: model linear (reference_z, stiffness, vertical_pretension) or catenary (lines;
    fwt_sim/mooring.py)."""
    from fwt_config.schema import validate
    from .mooring import check_lines
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected a mapping (model: linear|catenary, ...)")
    model = check_value(source, key + '.model', value.get('model', 'linear'),
                        Field('choice', choices=('linear', 'catenary')))
    if model == 'catenary':
        extra = sorted(set(value) - {'model', 'lines', 'reference_z', 'stiffness'})
        if extra:
            raise ConfigError(f"{source}: key '{key}.{extra[0]}': not used by mooring.model catenary (accepted: "
                              "model, lines, and an additional linear reference_z, stiffness such as HydroDyn's "
                              "AddCLin); the lines' weight replaces the vertical pretension")
        lin = validate({'vertical_pretension': 0.0, **{k: v for k, v in value.items() if k in ('reference_z', 'stiffness')}},
                       _LINEAR_MOORING_SPEC, source, key + '.', base_dir) if 'stiffness' in value else \
            {'reference_z': 0.0, 'stiffness': np.zeros((6, 6))}
        return {'model': model, 'lines': check_lines(value.get('lines'), source, key + '.lines'),
                'reference_z': lin['reference_z'], 'stiffness': lin['stiffness'], 'vertical_pretension': 0.0}
    out = validate(value, _LINEAR_MOORING_SPEC, source, key + '.', base_dir)
    out['lines'] = ()
    return out


# The linear model's Field tree, for whoever walks the specs (the bad-input fuzzer mutates every key of it).
_mooring_spec.fields = _LINEAR_MOORING_SPEC
PLATFORM_SPEC['mooring'] = _mooring_spec


@dataclass(frozen=True)
class Platform:
    """A validated platform (SI; z up from MSL along the platform axis)."""

    name: str
    source: str
    description: str
    sections: tuple
    mass: float                 # platform alone incl. ballast, kg
    cm_z: float                 # m
    pitch_inertia: float        # about its own CM, kg m²
    volume: float               # displaced volume, m³
    cb_z: float                 # centre of buoyancy, m
    waterplane_inertia: float   # m⁴
    added_mass: tuple           # (A11 kg, A15 kg m, A55 kg m²) about MSL
    added_mass_origin: str      # where the values came from, for messages and reports
    added_mass_model: str       # 'strip_theory', a published set of config/added_mass/ ('table1'), or 'file'

    drag_coefficient: float
    added_mass_coefficient: float
    strip_z: np.ndarray = field(repr=False)   # Morison strip centres, m
    strip_d: np.ndarray = field(repr=False)   # strip diameters, m
    strip_dz: np.ndarray = field(repr=False)  # strip lengths, m
    yaw_inertia: float = 0.0                  # platform about its axis, kg m²
    waterplane_area: float = 0.0              # m²
    heave_added_mass: float = 0.0             # A33, kg
    heave_added_mass_origin: str = ''
    mooring_reference: object = 'system_cm'   # P: a height on the axis (m) or 'system_cm'
    mooring_matrix: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)), repr=False)
    mooring_pretension: float = 0.0           # N, downward at P
    mooring_model: str = 'linear'             # 'linear' (K, F_v) or 'catenary' (mooring_lines; fwt_sim.mooring)
    mooring_lines: tuple = ()                 # validated catenary lines (fwt_sim.mooring.check_lines)
    linear_damping: np.ndarray = field(default_factory=lambda: np.zeros((6, 6)), repr=False)
    linear_damping_z: float = 0.0             # m, reference point of linear_damping
    pressure_z: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)     # m
    pressure_area: np.ndarray = field(default_factory=lambda: np.zeros(0), repr=False)  # m², signed
    end_drag_coefficient: float = 0.0         # C_d,end of the axial (end) drag, -
    end_area: float = 0.0                     # A_end = Σ|ΔA| of the horizontal faces below MSL, m²
    parts: tuple = ()

    @property
    def mooring_stiffness(self) -> float:
        """Surge stiffness K11 about the mooring reference point, N/m."""
        return float(self.mooring_matrix[0, 0])

    @property
    def draft(self) -> float:
        return -self.sections[0][0]

    @property
    def top_z(self) -> float:
        return self.sections[-1][1]


def _diameter_at(sections, z):
    for zb, zt, db, dt in sections:
        if zb - 1e-12 <= z <= zt + 1e-12:
            return db + (z - zb) / (zt - zb) * (dt - db)
    raise ValueError(z)


def submerged_geometry(sections, n: int = 4000):
    """(volume m³, centre of buoyancy m, waterplane inertia m⁴) of the hull below MSL."""
    zb = sections[0][0]
    z = np.linspace(zb, 0.0, n + 1)
    d = np.array([_diameter_at(sections, zz) for zz in z])
    a = math.pi * d**2 / 4
    from .quadrature import simpson   # numpy only: scipy.integrate takes 0.3-0.5 s to import
    vol = simpson(a, x=z)
    cb = simpson(a * z, x=z) / vol
    d0 = _diameter_at(sections, 0.0)
    return vol, cb, math.pi * d0**4 / 64


def pressure_points(sections, n_taper: int = 4):
    """Horizontal faces of the submerged hull for the vertical Froude-Krylov force: (z m, signed area m²).

    The keel faces down (+area: the pressure pushes up along the axis); every change of the
    cross-section A(z) below MSL adds A_above − A_below (a taper that narrows upward faces up and
    gets a negative area), a conical section split into ``n_taper`` equal parts at their midpoints.
    """
    zs, areas = [], []
    zb, _, db, _ = sections[0]
    zs.append(zb)
    areas.append(math.pi * db**2 / 4)
    prev_top_d = sections[0][2]
    for z0, z1, d0, d1 in sections:
        if z0 >= 0.0:
            break
        if abs(d0 - prev_top_d) > 1e-12 and z0 > zb:
            zs.append(z0)
            areas.append(math.pi * (d0**2 - prev_top_d**2) / 4)
        zt = min(z1, 0.0)
        dt = d0 + (zt - z0) / (z1 - z0) * (d1 - d0)
        if abs(dt - d0) > 1e-12:
            edges = np.linspace(z0, zt, n_taper + 1)
            dd = d0 + (edges - z0) / (z1 - z0) * (d1 - d0)
            for i in range(n_taper):
                zs.append(0.5 * (edges[i] + edges[i + 1]))
                areas.append(math.pi * (dd[i + 1]**2 - dd[i]**2) / 4)
        prev_top_d = d1
    return np.array(zs), np.array(areas)


def end_volume(sections) -> float:
    """RAFT's reference volume of the end added mass, Σ (π/12)|d_lower³ − d_upper³| over the horizontal
    faces below MSL (m³): (2/3)πa³ for the keel of radius a, the same per step or taper (a taper as
    one face from its lower to its upper diameter, cut at MSL)."""
    zb, _, db, _ = sections[0]
    vol = math.pi / 12.0 * db**3
    prev_top_d = db
    for z0, z1, d0, d1 in sections:
        if z0 >= 0.0:
            break
        if z0 > zb:
            vol += math.pi / 12.0 * abs(prev_top_d**3 - d0**3)
        dt = d0 + (min(z1, 0.0) - z0) / (z1 - z0) * (d1 - d0)
        vol += math.pi / 12.0 * abs(dt**3 - d0**3)
        prev_top_d = d1
    return vol


def end_heave_damping(platform, water_density: float, velocity_amplitude: float) -> float:
    """Linear heave damping (N s/m) equivalent to the axial end drag ½ρC_d,end A_end |w|w at a harmonic
    axial velocity of amplitude U_a (m/s): b = (8/3π) ½ρC_d,end A_end U_a (Borgman, as the strips)."""
    return 8.0 / (3.0 * math.pi) * 0.5 * water_density * platform.end_drag_coefficient * platform.end_area \
        * velocity_amplitude


def morison_strips(sections, n: int):
    """Strip centres, diameters and lengths over the submerged hull (equal lengths)."""
    zb = sections[0][0]
    edges = np.linspace(zb, 0.0, n + 1)
    zc = 0.5 * (edges[:-1] + edges[1:])
    d = np.array([_diameter_at(sections, z) for z in zc])
    return zc, d, np.diff(edges)


def strip_added_mass(zc, d, dz, rho, cm):
    """Strip-theory added mass about MSL: (A11, A15, A55)."""
    a = rho * math.pi * d**2 / 4 * cm * dz
    # Exact for each strip as a uniform segment: ∫z² over the strip = zc² dz + dz³/12.
    return float(a.sum()), float((a * zc).sum()), float((a * (zc**2 + dz**2 / 12)).sum())


def equivalent_linear_damping(platform, water_density: float, velocity_amplitude: float) -> np.ndarray:
    """Linear damping matrix (6 × 6, platform axes about MSL) equivalent to the strips' quadratic drag.

    For a harmonic relative velocity of amplitude U_a, ½ρC_D D dz |u|u dissipates per cycle what a
    linear damper b = (8/3π) ½ρC_D D dz U_a does (Borgman's equivalent linearization); summed over
    the strips with the strip velocity v + z ω normal to the axis: B11 = B22 = Σ b, B15 = Σ b z,
    B24 = −Σ b z, B44 = B55 = Σ b z².  velocity_amplitude: U_a in m/s.
    """
    b = 8.0 / (3.0 * math.pi) * 0.5 * water_density * platform.drag_coefficient * platform.strip_d \
        * platform.strip_dz * velocity_amplitude
    z = platform.strip_z
    B = np.zeros((6, 6))
    B[0, 0] = B[1, 1] = float(b.sum())
    B[0, 4] = B[4, 0] = float((b * z).sum())
    B[1, 3] = B[3, 1] = -float((b * z).sum())
    B[3, 3] = B[4, 4] = float((b * (z**2 + platform.strip_dz**2 / 12)).sum())
    return B


def _added_mass_set(name: str) -> tuple[dict, str]:
    """A published added-mass set of config/added_mass/ (validated like a platform's own values)."""
    from fwt_config.schema import config_path, load_yaml
    path = config_path('added_mass', name + '.yaml')
    raw = load_yaml(path)
    if not isinstance(raw, dict):
        raise ConfigError(f'{path}: expected a mapping with A11, A15, A55, about')
    raw = {k: v for k, v in raw.items() if k not in ('name', 'description')}
    return _added_mass_spec(raw, path, '<top level>', '.'), path


def load_platform(name_or_path: str, turbine, added_mass: str | None = None) -> Platform:
    """Load and validate a platform (shipped name such as 'spar1' or a YAML path).

    added_mass: the variant (fwt_sim.variant): None or 'platform' keeps the file's choice,
    'strip_theory' uses strip theory with the file's C_M, a published set's name (e.g. 'table1')
    uses that set of config/added_mass/.
    """
    path = resolve_named(name_or_path, 'platforms', 'platform')
    cfg = load_validated(path, PLATFORM_SPEC)
    env = turbine.env
    secs = cfg['hull']['sections']
    draft = -secs[0][0]
    if secs[0][0] >= 0 or secs[-1][1] <= 0:
        raise ConfigError(f"{path}: key 'hull': the hull must pierce the water surface "
                          '(keel below and top above MSL)')
    if draft >= env['water_depth']:
        raise ConfigError(f"{path}: key 'hull.draft': {draft:g} m reaches the sea bed; expected a "
                          f"draft in [1, {env['water_depth']:g}) m (water depth of {turbine.source})")
    if abs(secs[-1][1] - turbine.tower_cfg['base_z']) > 1e-6:
        raise ConfigError(f"{path}: key 'hull.top_z': {secs[-1][1]:g} m must equal the tower base "
                          f"height tower.base_z = {turbine.tower_cfg['base_z']:g} m of {turbine.source}")
    vol, cb, iwp = submerged_geometry(secs)
    d0 = _diameter_at(secs, 0.0)
    awp = math.pi * d0**2 / 4
    rho = env['water_density']
    hyd = cfg['hydrodynamics']
    mm = cfg['mass_model']
    if mm == 'hull':
        if len(secs) != 1 or secs[0][2] != secs[0][3]:
            raise ConfigError(f"{path}: key 'mass_model': 'hull' needs a straight cylinder hull "
                              '(radius/draft/top_z)')
        ds = load_design_space()
        payload = sum(p.mass for p in turbine_parts(turbine))
        try:
            parts, _ = hull_parts(secs[0][2] / 2, draft, secs[0][1], ds['hull_mass_model'],
                                  payload, rho)
        except ValueError as exc:
            raise ConfigError(f"{path}: key 'hull': {exc} (hull mass model of {ds['source']})") \
                from None
        from .hydrostatics import combine
        m, zc, ip = combine(parts)
        iz = sum(pt.yaw_inertia for pt in parts)
    else:
        m, zc, ip, iz = mm['mass'], mm['cm_z'], mm['pitch_inertia'], mm['yaw_inertia']
        parts = [MassPart('platform', m, zc, ip, iz)]
    zs, ds_, dzs = morison_strips(secs, hyd['strips'])
    am, am_model, am_source = cfg['added_mass'], 'file', path
    if added_mass not in (None, 'platform'):
        if added_mass == 'strip_theory':
            am = 'strip_theory'
        else:
            am, am_source = _added_mass_set(added_mass)
            am_model = added_mass
    a_keel = secs[0][2] / 2
    a33 = 8.0 / 3.0 * rho * a_keel**3
    a33_origin = f'circular disc (8/3) rho a^3 of the keel, a = {a_keel:g} m (DNV-RP-C205 Table A-2)'
    ca_end = hyd['end_added_mass_coefficient']
    if ca_end is not None:
        a33 = ca_end * rho * end_volume(secs)
        a33_origin = (f"end added mass rho C_a,end (2/3) pi a^3 (RAFT), C_a,end = {ca_end:g} "
                      f"(hydrodynamics.end_added_mass_coefficient of {path})")
    if am == 'strip_theory':
        added = strip_added_mass(zs, ds_, dzs, rho, hyd['added_mass_coefficient'])
        origin = f"strip theory, C_M = {hyd['added_mass_coefficient']:g}"
        am_model = 'strip_theory'
    else:
        about = {'msl': 0.0, 'platform_cm': zc}.get(am['about'], am['about'])
        a11, a15, a55 = am['A11'], am['A15'], am['A55']
        added = (a11, a15 + about * a11, a55 + 2 * about * a15 + about**2 * a11)
        origin = f"given in {am_source} about z = {about:.3f} m"
        if am.get('A33') is not None:
            if ca_end is not None:
                raise ConfigError(f"{path}: key 'hydrodynamics.end_added_mass_coefficient': the heave added "
                                  f"mass A33 is given in {am_source} (added_mass.A33); give one of the two")
            a33, a33_origin = am['A33'], f'given in {am_source}'
    moor = cfg['mooring']
    lin = hyd['linear_damping']
    pzs, pas = pressure_points(secs)
    return Platform(name=cfg['name'], source=path, description=cfg['description'],
                    sections=tuple(secs), mass=m, cm_z=zc, pitch_inertia=ip, volume=vol,
                    cb_z=cb, waterplane_inertia=iwp, added_mass=added, added_mass_origin=origin,
                    added_mass_model=am_model,
                    drag_coefficient=hyd['drag_coefficient'],
                    added_mass_coefficient=hyd['added_mass_coefficient'],
                    strip_z=zs, strip_d=ds_, strip_dz=dzs,
                    yaw_inertia=iz, waterplane_area=awp, heave_added_mass=a33,
                    heave_added_mass_origin=a33_origin,
                    mooring_reference=moor['reference_z'], mooring_matrix=moor['stiffness'],
                    mooring_pretension=moor['vertical_pretension'],
                    mooring_model=moor['model'], mooring_lines=moor['lines'],
                    linear_damping=lin['matrix'], linear_damping_z=lin['reference_z'],
                    pressure_z=pzs, pressure_area=pas,
                    end_drag_coefficient=hyd['end_drag_coefficient'],
                    end_area=float(np.sum(np.abs(pas))), parts=tuple(parts))
