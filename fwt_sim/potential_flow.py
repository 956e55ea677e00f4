"""Infinite-frequency added mass of an axisymmetric hull by a linear potential-flow panel method (Capytaine).

The hull is fwt's: conical ``sections`` [z_bottom, z_top, d_bottom, d_top] (m, z up from MSL) on the platform
axis (fwt_sim/platform.py), a body of revolution.  Its wetted surface below MSL (side, keel disc, the rings of
steps, a top disc if the hull is fully submerged) is meshed from its meridian profile as a
:class:`capytaine.RotationSymmetricMesh` (one wedge of panels turned ``n_theta`` times about z; the solver then
computes one column of blocks of the influence matrices and solves a block-circulant system), and Capytaine's
boundary-element solver (Nemoh's Green functions) solves the radiation problems of surge, heave and pitch at
omega = inf.  There the linearized free-surface condition -omega^2 phi + g dphi/dz = 0 becomes phi = 0 on z = 0
(the Green function is the Rankine source minus its image above the free surface, plus the sea-bottom images in
finite depth): the limit WAMIT's PER = 0 rows hold and HydroDyn's A_inf.  No irregular frequency exists there
(the interior Dirichlet problem with phi = 0 on the waterplane has only the trivial solution), so no lid is
needed.

Values (body axes about the point of the platform axis at MSL, the reference point of fwt's ``added_mass: {...,
about: msl}``; rotations about +x, +y, +z): A11 (kg), A15 (kg m: the surge force per unit pitch acceleration,
negative for a hull below MSL, as WAMIT's and strip theory's ∫ρπr²C_M z dz), A33 (kg), A55 (kg m^2).  For a body
of revolution A22 = A11, A44 = A55, A24 = -A15, A66 = 0 (fwt_sim/platform.py).

Mesh: ``n_theta`` panels around, and the profile cut into pieces no longer than the panels' width at the
largest radius, 2 pi r_max / n_theta (about square panels there; the mesh of a hull scaled by s is the mesh of
the hull scaled by s).  The "direct" (potential) boundary-integral formulation is used: on OC3-Hywind's hull it
converges from the first meshes (A11 within 0.22 % of the finest mesh at n_theta = 8), while the source
("indirect") formulation's A11 converges as 1/n_theta (+6.7 % at 16, +2.1 % at 64): docs/openfast.md, "Added
mass by the panel method".

Capytaine is imported inside :func:`added_mass` (it and its xarray take about 2 s to import; ``fwt simulate``
never needs them: test/test_startup.py).
"""
from __future__ import annotations

import logging
import math
from dataclasses import dataclass

import numpy as np

from fwt_config.schema import ConfigError

#: panels around the axis of the default mesh: the coarsest whose A11, A15, A55 and A33 of OC3-Hywind's hull are
#: within 0.13 % of the finest mesh computed, 48 around (12 around: A55 0.26 %, A33 0.7 %; docs/openfast.md, the
#: convergence table)
N_THETA = 16


@dataclass(frozen=True)
class PanelAddedMass:
    """Infinite-frequency added mass about MSL (kg, kg m, kg, kg m^2) and how it was computed."""
    A11: float
    A15: float
    A33: float
    A55: float
    panels: int                 # panels of the whole wetted surface
    n_theta: int                # panels around the axis
    water_depth: float          # m (inf: deep water)
    version: str                # Capytaine's version

    def describe(self) -> str:
        depth = 'deep water' if math.isinf(self.water_depth) else f'water depth {self.water_depth:g} m'
        return (f'panel method (Capytaine {self.version}, {self.panels} panels, {self.n_theta} around, '
                f'omega = inf, {depth})')


def capytaine_version() -> str | None:
    """Capytaine's version, or None when it cannot be imported (the importer then falls back to strip theory)."""
    try:
        import capytaine
    except ImportError:
        return None
    return capytaine.__version__


def _check_sections(sections, water_depth: float, source: str, names) -> list:
    names = list(names) if names is not None else [f'section {i}' for i in range(len(sections))]
    if len(sections) == 0:
        raise ConfigError(f'{source}: no hull sections to mesh')
    out = []
    for i, s in enumerate(sections):
        try:
            zb, zt, db, dt = (float(v) for v in s)
        except (TypeError, ValueError):
            raise ConfigError(f'{source}: {names[i]}: expected [z_bottom, z_top, d_bottom, d_top] in m, got '
                              f'{s!r}') from None
        if (not all(math.isfinite(v) for v in (zb, zt, db, dt)) or not zt > zb or db < 0 or dt < 0
                or db == dt == 0):
            raise ConfigError(f'{source}: {names[i]}: [{zb:g}, {zt:g}, {db:g}, {dt:g}] cannot be meshed as a '
                              'body of revolution (accepted: z_top > z_bottom, diameters >= 0, not both 0)')
        if out and abs(out[-1][1] - zb) > 1e-9:
            raise ConfigError(f'{source}: {names[i]}: starts at z = {zb:g} m, the section below ends at '
                              f'{out[-1][1]:g} m (the panel method needs one closed hull)')
        out.append((zb, zt, db, dt))
    if out[0][0] >= 0.0:
        raise ConfigError(f'{source}: the hull has no part below MSL (keel at z = {out[0][0]:g} m)')
    if out[0][0] <= -water_depth:
        raise ConfigError(f'{source}: {names[0]}: keel at z = {out[0][0]:g} m is not above the sea bed '
                          f'(water depth {water_depth:g} m)')
    return out


def _submerged(sections) -> list:
    """The sections cut at MSL (z <= 0), diameters interpolated linearly at the cut."""
    out = []
    for zb, zt, db, dt in sections:
        if zb >= 0.0:
            break
        if zt > 0.0:
            dt, zt = db + (dt - db) * (0.0 - zb) / (zt - zb), 0.0
        out.append((zb, zt, db, dt))
    return out


def profile_points(sections, n_theta: int = N_THETA) -> np.ndarray:
    """The meridian profile (r, 0, z) of the wetted surface below MSL, from the axis at the keel up to the
    waterline (or the axis at the top of a submerged hull), cut into pieces of at most 2 pi r_max / n_theta."""
    subs = _submerged(sections)
    r_max = max(max(db, dt) for _, _, db, dt in subs) / 2
    h = 2 * math.pi * r_max / n_theta
    pts = [(0.0, subs[0][0])]

    def line_to(r, z):
        r0, z0 = pts[-1]
        n = max(1, math.ceil(math.hypot(r - r0, z - z0) / h - 1e-9))
        pts.extend((r0 + (r - r0) * k / n, z0 + (z - z0) * k / n) for k in range(1, n + 1))

    for zb, zt, db, dt in subs:
        if abs(db / 2 - pts[-1][0]) > 1e-12:       # keel disc, or the ring of a step
            line_to(db / 2, zb)
        line_to(dt / 2, zt)
    if subs[-1][1] < 0.0 and pts[-1][0] > 0.0:      # a fully submerged hull: its top disc
        line_to(0.0, subs[-1][1])
    return np.array([(r, 0.0, z) for r, z in pts])


def _mesh(points: np.ndarray, n_theta: int):
    """The RotationSymmetricMesh of the profile (capytaine's from_profile_points sorts the points by z, which
    would reorder a ring at one height; this builds the wedge from the points in their profile order)."""
    import capytaine as cpt
    c, s = math.cos(2 * math.pi / n_theta), math.sin(2 * math.pi / n_theta)
    rot = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    n = len(points)
    verts = np.concatenate([points, points @ rot.T])
    # vertex order (i, i + n, i + n + 1, i + 1): the normal points out of the body for a profile that goes up
    # along the side (capytaine's own convention for from_profile_points)
    faces = np.array([(i, i + n, i + n + 1, i + 1) for i in range(n - 1)])
    wedge = cpt.Mesh(vertices=verts, faces=faces)
    return cpt.RotationSymmetricMesh(wedge=wedge, n=n_theta)


def added_mass(sections, rho: float, water_depth: float = math.inf, n_theta: int = N_THETA, *,
               source: str = 'hull', names=None) -> PanelAddedMass:
    """A11, A15, A33, A55 at infinite frequency about MSL of the hull ``sections`` (m) in water of density rho
    (kg/m^3) and depth water_depth (m; inf = deep water).  A geometry that is not one closed body of revolution
    below MSL raises ConfigError naming source and the section (names[i], default 'section i')."""
    if not isinstance(n_theta, int) or n_theta < 4:
        raise ConfigError(f'{source}: n_theta {n_theta!r}: expected an integer >= 4')
    if not (math.isfinite(rho) and rho > 0):
        raise ConfigError(f'{source}: water density {rho!r}: expected > 0 kg/m^3')
    if not water_depth > 0:
        raise ConfigError(f'{source}: water depth {water_depth!r}: expected > 0 m (inf: deep water)')
    secs = _check_sections(sections, water_depth, source, names)
    import capytaine as cpt
    mesh = _mesh(profile_points(secs, n_theta), n_theta)
    body = cpt.FloatingBody(mesh=mesh, dofs=cpt.rigid_body_dofs(rotation_center=(0.0, 0.0, 0.0)))
    solver = cpt.BEMSolver(method='direct')     # direct: the potential formulation (module docstring)
    log = logging.getLogger('capytaine')
    level = log.level
    log.setLevel(logging.ERROR)   # its "deep finite water depth" advice at omega = inf is not for us
    try:
        # one solver, one mesh: the influence matrices and their LU decomposition are built once for the
        # three problems. _check_wavelength=False: the check of irregular frequencies (a mesh-connectivity
        # estimate, about 1 s on 1000 panels) cannot apply at omega = inf. n_threads=1 (through threadpoolctl):
        # the matrices of a wedge are 70 x 70; with the default threads the Fortran's OpenMP workers spin while
        # OpenBLAS's threads do the small block products, and a solve took 1 to 7 s instead of 0.6 s.
        res = {dof: solver.solve(cpt.RadiationProblem(body=body, radiating_dof=dof, omega=np.inf,
                                                      water_depth=water_depth, rho=rho),
                                 keep_details=False, n_threads=1, _check_wavelength=False).added_mass
               for dof in ('Surge', 'Heave', 'Pitch')}
    finally:
        log.setLevel(level)
    a = {'A11': res['Surge']['Surge'], 'A15': res['Surge']['Pitch'], 'A33': res['Heave']['Heave'],
         'A55': res['Pitch']['Pitch']}
    a = {k: float(np.real(v)) for k, v in a.items()}
    if not all(math.isfinite(v) for v in a.values()) or a['A11'] <= 0 or a['A55'] <= 0 or a['A33'] < 0:
        raise ConfigError(f'{source}: the panel method gave no usable added mass ({a}); the mesh of '
                          f'{mesh.nb_faces} panels is degenerate')
    return PanelAddedMass(**a, panels=int(mesh.nb_faces), n_theta=n_theta, water_depth=float(water_depth),
                          version=cpt.__version__)
