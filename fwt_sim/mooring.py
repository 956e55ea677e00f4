"""Platform moorings: the linear 6 × 6 stiffness, or quasi-static catenary lines (MoorPy's solver, tabulated).

``mooring.model`` of a platform file chooses (docs/model.md §6, "Mooring"):

* ``linear`` (default): a vertical pretension F_v and a 6 × 6 stiffness K about a point on the axis
  (fwt_sim/platform.py; the terms are in the generated equations of motion);
* ``catenary``: ``lines``, each ``{anchor: [x, y, z] (m, world, z up from MSL), fairlead: [x, y, z] (m,
  platform axes about the MSL reference point), length (m), diameter (m), mass_per_length (kg/m),
  EA (N), seabed_friction (-, default 0)}``.  The force of a line on the fairlead depends only on the
  fairlead's position relative to its anchor: its horizontal span X and its height Z above the anchor
  (an elastic catenary with seabed contact: MoorPy's ``Catenary.catenary``, Jonkman's FAST v7 solver).
  So each line's horizontal and vertical fairlead tension H(X, Z), V(X, Z) is tabulated once, with the
  solver's analytic derivatives, on a grid around the undisplaced span, and the loads kernel
  (fwt_sim/model.py ``_loads``) evaluates it by bicubic Hermite interpolation at every right-hand side
  from the exact fairlead positions of the pose (all six platform coordinates, no linearisation of the
  kinematics).  The interpolation error is measured against the solver at cell centres when the table is
  built (:func:`line_table`; docs/model.md gives the bound).

The table block is appended to the kernels' ``hydro`` array (:func:`pack`).  MoorPy is imported only
here, when a catenary platform's model is built.
"""
from __future__ import annotations

import math

import numpy as np

from fwt_config.schema import ConfigError, Field, check_value

#: Grid of the line tables about the undisplaced span (X0, Z0): X0 + [X_LO, X_HI], Z0 + [-Z_HALF, Z_HALF],
#: steps H_X, H_Z (m).  Covers platform offsets of about -40 ... +60 m along a line's direction and
#: ±20 m vertically at a fairlead (heave, or pitch/roll of the 70 m-deep fairleads); beyond the grid the
#: coordinate is clamped to its edge (the force stops growing): fwt's sea states stay well inside.
X_LO, X_HI, H_X = -60.0, 40.0, 2.5
Z_HALF, H_Z = 20.0, 4.0
#: at most this many lines (the kernels' scratch holds one tension per line)
MAX_LINES = 12
#: header floats of the packed block: n_lines, nx, nz, x0, 1/hx, z0, 1/hz (reciprocals: the kernel multiplies
#: instead of dividing at every lookup), the state indices of surge, sway, heave,
#: roll, pitch, yaw (-1: not a coordinate of the model); fwt_sim.model._MOOR_HEAD
N_HEAD = 13
N_PER_LINE = 7   # anchor xyz, fairlead xyz (platform axes), table offset

_LINE_FIELDS = {
    'length': Field('float', 1.0, 1e5, 'm'),
    'diameter': Field('float', 1e-3, 10.0, 'm'),
    'mass_per_length': Field('float', 1e-3, 1e5, 'kg/m'),
    'EA': Field('float', 1e3, 1e13, 'N'),
    'seabed_friction': Field('float', 0.0, 10.0, '-', default=0.0),
}


def _point(source, key, value, z_lo, z_hi):
    if not isinstance(value, (list, tuple)) or len(value) != 3:
        raise ConfigError(f"{source}: key '{key}': expected [x, y, z] in m")
    rng = ((-1e5, 1e5), (-1e5, 1e5), (z_lo, z_hi))
    return tuple(check_value(source, f'{key}[{i}]', v, Field('float', *rng[i], 'm')) for i, v in enumerate(value))


def check_lines(value, source: str, key: str) -> tuple:
    """The validated ``mooring.lines`` list: a tuple of dicts (SI)."""
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{source}: key '{key}': expected a list of lines {{anchor, fairlead, length, diameter, "
                          'mass_per_length, EA[, seabed_friction]}')
    if len(value) > MAX_LINES:
        raise ConfigError(f"{source}: key '{key}': {len(value)} lines; at most {MAX_LINES}")
    out = []
    for i, line in enumerate(value):
        k = f'{key}[{i}]'
        if not isinstance(line, dict):
            raise ConfigError(f"{source}: key '{k}': expected a mapping")
        unknown = sorted(set(line) - set(_LINE_FIELDS) - {'anchor', 'fairlead'})
        if unknown:
            raise ConfigError(f"{source}: key '{k}.{unknown[0]}': unknown key; accepted: anchor, fairlead, "
                              f"{', '.join(_LINE_FIELDS)}")
        d = {'anchor': _point(source, k + '.anchor', line.get('anchor'), -1e5, 0.0),
             'fairlead': _point(source, k + '.fairlead', line.get('fairlead'), -3000.0, 200.0)}
        for name, f in _LINE_FIELDS.items():
            if name not in line:
                if f.required:
                    raise ConfigError(f"{source}: key '{k}.{name}': missing; expected {f.describe()}")
                d[name] = f.default
            else:
                d[name] = check_value(source, f'{k}.{name}', line[name], f)
        out.append(d)
    return tuple(out)


def _solve(X, Z, line, w):
    from moorpy.Catenary import catenary   # lazy: only catenary platforms need MoorPy
    fAH, fAV, fBH, fBV, info = catenary(X, Z, line['length'], line['EA'], w, CB=line['seabed_friction'],
                                        Tol=1e-8, MaxIter=200)
    K = np.asarray(info['stiffnessB'], dtype=float)   # d(H, V)/d(X, Z) at the fairlead
    return -fBH, -fBV, K


def _weight(line, rho, g):
    """Submerged weight per length (N/m)."""
    return (line['mass_per_length'] - rho * math.pi / 4 * line['diameter'] ** 2) * g


def undisplaced_span(line):
    """(X0, Z0): horizontal span and height of the fairlead above the anchor with the platform at rest, m."""
    fx, fy, fz = line['fairlead']
    ax, ay, az = line['anchor']
    return math.hypot(fx - ax, fy - ay), fz - az


def _line_type(line):
    """The data a line's table depends on: its type and undisplaced span (not its heading)."""
    X0, Z0 = undisplaced_span(line)
    return (line['length'], line['diameter'], line['mass_per_length'], line['EA'], line['seabed_friction'],
            round(X0, 9), round(Z0, 9))


def _compute(kind, rho, g, source, where):
    length, diameter, mass, EA, CB, X0, Z0 = kind
    line = {'length': length, 'diameter': diameter, 'mass_per_length': mass, 'EA': EA, 'seabed_friction': CB}
    w = _weight(line, rho, g)
    if w <= 0.0:
        raise ConfigError(f"{source}: key '{where}.mass_per_length': {mass:g} kg/m floats (submerged weight "
                          f"{w:.4g} N/m); a catenary line needs a mass per length above the displaced water's "
                          f"rho pi d^2/4 = {rho * math.pi / 4 * diameter ** 2:.4g} kg/m")
    if Z0 <= 0.0 or X0 <= 0.0:
        raise ConfigError(f"{source}: key '{where}.anchor': the fairlead must be above its anchor and off its "
                          f'vertical (span {X0:.4g} m, height {Z0:.4g} m)')
    chord = math.hypot(X0, Z0)
    if chord > length * (1.0 + 0.01):
        raise ConfigError(f"{source}: key '{where}.length': {length:g} m is shorter than the anchor-fairlead "
                          f'distance {chord:.5g} m by more than 1 % stretch: the line cannot reach an equilibrium '
                          f'short of breaking (expected length >= {chord / 1.01:.5g} m)')
    xs = X0 + np.arange(X_LO, X_HI + 1e-9, H_X)
    zs = Z0 + np.arange(-Z_HALF, Z_HALF + 1e-9, H_Z)
    zs = zs[zs > 1.0]
    tab = np.empty((8, len(xs), len(zs)))
    for i, X in enumerate(xs):
        for j, Z in enumerate(zs):
            try:
                H, V, K = _solve(float(X), float(Z), line, w)
            except Exception as exc:   # MoorPy raises bare Exceptions when the profile has no solution
                raise ConfigError(f"{source}: key '{where}': the catenary solver finds no equilibrium of the line "
                                  f"at span {X:.5g} m, height {Z:.5g} m ({exc}); check length, EA, anchor, "
                                  'fairlead') from None
            if not (np.isfinite(H) and np.isfinite(V) and np.all(np.isfinite(K))):
                raise ConfigError(f"{source}: key '{where}': the catenary solver returns no finite tension at span "
                                  f'{X:.5g} m, height {Z:.5g} m; check length, EA, anchor, fairlead')
            tab[0, i, j], tab[1, i, j], tab[2, i, j] = H, K[0, 0], K[0, 1]
            tab[4, i, j], tab[5, i, j], tab[6, i, j] = V, K[1, 0], K[1, 1]
    # cross derivatives d²/dX dZ from the analytic first derivatives (central differences, one-sided at edges)
    tab[3] = 0.5 * (np.gradient(tab[1], zs, axis=1) + np.gradient(tab[2], xs, axis=0))
    tab[7] = 0.5 * (np.gradient(tab[5], zs, axis=1) + np.gradient(tab[6], xs, axis=0))
    H0, V0, _ = _solve(X0, Z0, line, w)
    if H0 <= 0.0 or V0 <= 0.0:
        raise ConfigError(f"{source}: key '{where}': the line holds its fairlead with no tension at rest "
                          f'(H {H0:.4g} N, V {V0:.4g} N): no catenary equilibrium')
    return {'xs': xs, 'zs': zs, 'table': tab}


_MEMO: dict = {}


def line_table(line: dict, rho: float, g: float, source: str = '<mooring>', where: str = 'mooring.lines[0]'):
    """(xs, zs, table (8, nx, nz): H, H_X, H_Z, H_XZ, V, V_X, V_Z, V_XZ) of one line, N and N/m.

    Kept in memory and on disk (fwt_config.diskcache, keyed by the line type, the span, rho, g and the sources):
    building a model again costs nothing.  A line whose catenary has no solution on the grid, too short to
    reach its anchor, or that floats is a ConfigError naming ``where``.
    """
    kind = _line_type(line)
    mk = (kind, float(rho), float(g))
    if mk not in _MEMO:
        from fwt_config import diskcache
        import moorpy
        name = diskcache.key('catenary-table', ('fwt_sim',), repr(mk), getattr(moorpy, '__version__', '?'),
                             X_LO, X_HI, H_X, Z_HALF, H_Z)
        r = diskcache.cached(name, lambda: _compute(kind, float(rho), float(g), source, where))
        _MEMO[mk] = (np.asarray(r['xs']), np.asarray(r['zs']), np.asarray(r['table']))
    return _MEMO[mk]


def tension(line: dict, rho: float, g: float, X: float, Z: float) -> tuple[float, float]:
    """(H, V) fairlead tension from the catenary solver itself (N; the tables' reference)."""
    H, V, _ = _solve(float(X), float(Z), line, _weight(line, rho, g))
    return float(H), float(V)


#: Hermite-to-power-basis matrix of one cubic: p(s) = Σ_i (A @ [f0, f1, h f'0, h f'1])_i s^i
_A = np.array([[1.0, 0.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0], [-3.0, 3.0, -2.0, -1.0], [2.0, -2.0, 1.0, 1.0]])


def cell_coefficients(tab, hx=H_X, hz=H_Z) -> np.ndarray:
    """The bicubic Hermite interpolant of a line table (8, nx, nz) as power-basis coefficients per cell:
    (nx − 1, nz − 1, 2, 4, 4), c[i, j, q, a, b] the coefficient of s^a t^b of H (q = 0) or V (q = 1) in cell
    (i, j), s, t ∈ [0, 1] the cell's local coordinates.  The kernel evaluates 2 × 16 contiguous numbers per line."""
    nx, nz = tab.shape[1:]
    out = np.empty((nx - 1, nz - 1, 2, 4, 4))
    for q in range(2):
        f, fx, fz, fxz = tab[4 * q], tab[4 * q + 1] * hx, tab[4 * q + 2] * hz, tab[4 * q + 3] * hx * hz
        G = np.empty((nx - 1, nz - 1, 4, 4))
        for a, (di, dfun) in enumerate(((0, f), (1, f), (0, fx), (1, fx))):
            for b, (dj, gfun) in enumerate(((0, None), (1, None), (0, 'z'), (1, 'z'))):
                src = dfun if gfun is None else {id(f): fz, id(fx): fxz}[id(dfun)]
                G[:, :, a, b] = src[di:di + nx - 1, dj:dj + nz - 1]
        out[:, :, q] = np.einsum('ia,xyab,jb->xyij', _A, G, _A)
    return out


def pack(lines, rho: float, g: float, dof_names, source: str = '<mooring>') -> np.ndarray:
    """The mooring block of the kernels' hydro array (fwt_sim/model.py): header, lines, tables."""
    tabs = [line_table(ln, rho, g, source, f'mooring.lines[{i}]') for i, ln in enumerate(lines)]
    # one grid for all lines: the union of their ranges at the common step (OC3's three lines are alike)
    x_lo = min(t[0][0] for t in tabs)
    z_lo = min(t[1][0] for t in tabs)
    xs_all = [t[0] for t in tabs]
    zs_all = [t[1] for t in tabs]
    same = all(len(a) == len(xs_all[0]) and np.allclose(a, xs_all[0]) for a in xs_all) and \
        all(len(a) == len(zs_all[0]) and np.allclose(a, zs_all[0]) for a in zs_all)
    if not same:
        raise ConfigError(f"{source}: key 'mooring.lines': the lines have different undisplaced spans; fwt's "
                          'catenary tables need the same anchor radius and fairlead depth for every line')
    nx, nz = len(xs_all[0]), len(zs_all[0])
    idx = {c: -1 for c in ('platform_surge', 'platform_sway', 'platform_heave', 'platform_roll', 'platform_pitch',
                           'platform_yaw')}
    for c in idx:
        if c in dof_names:
            idx[c] = dof_names.index(c)
    head = [len(lines), nx, nz, x_lo, 1.0 / H_X, z_lo, 1.0 / H_Z, *idx.values()]
    per, blobs, offsets = [], [], {}
    off = N_HEAD + N_PER_LINE * len(lines)   # relative to the block start
    for ln, t in zip(lines, tabs):
        kind = _line_type(ln)
        if kind not in offsets:               # lines of one type and span share a table
            offsets[kind] = off
            c = cell_coefficients(t[2])
            blobs.append(c.ravel())
            off += c.size
        per += [*ln['anchor'], *ln['fairlead'], offsets[kind]]
    return np.concatenate([np.array(head + per, dtype=float), *blobs])
