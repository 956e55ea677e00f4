"""Rotor aerodynamics: Cp/Ct tables and the quasi-steady thrust and torque (paper eq. 11-12).

The rotor is an actuator disc whose power and thrust coefficients are looked up
in tables over tip-speed ratio λ = R·Ω/v_rel and collective blade pitch θ.
The paper writes the torque and thrust in their linearized form (eq. 11-12);
here they are evaluated in their nonlinear form, at the relative rotor-effective
wind speed v_rel (wind minus the hub velocity along the rotor axis):

    M_a = ½ ρ π R² v_rel³ c_P(λ, θ) / Ω          (eq. 11, nonlinear)
    F_a = ½ ρ π R² v_rel² c_T(λ, θ)              (eq. 12, nonlinear)

The tables are interpolated bilinearly, as the paper does ("interpolating
linearly between the data points").  The bilinear surface has kinks on the grid
lines, which limit how far a linearization holds; ``interpolation: cubic`` in the
turbine file instead samples an interpolating bicubic spline of the table on a grid
``refine`` times finer (the kinks shrink by about that factor, the tabulated values are
kept exactly).  Outside the table the nearest edge value is used (the operating
points of interest are well inside it).

Table format: the ROSCO ``Cp_Ct_Cq.*.txt`` text format (pitch vector in deg,
TSR vector, wind-speed vector, then the Cp, Ct and Cq blocks with TSR as rows
and pitch as columns).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from fwt_config.schema import ConfigError


@dataclass(frozen=True)
class RotorTable:
    """Steady rotor coefficients on a rectangular (λ, θ) grid.

    tsr: tip-speed ratios, strictly increasing, shape (n_tsr,)
    pitch: blade pitch angles in rad, strictly increasing, shape (n_pitch,)
    cp, ct: power and thrust coefficients, shape (n_tsr, n_pitch)
    source: file the table was read from
    """

    tsr: np.ndarray
    pitch: np.ndarray
    cp: np.ndarray
    ct: np.ndarray
    source: str = ''

    def coefficients(self, tsr: float, pitch: float) -> tuple[float, float]:
        """(c_P, c_T) at tip-speed ratio ``tsr`` and pitch ``pitch`` (rad)."""
        return interp2(self.tsr, self.pitch, self.cp, tsr, pitch), \
            interp2(self.tsr, self.pitch, self.ct, tsr, pitch)

    def cp_max(self) -> tuple[float, float, float]:
        """Largest tabulated c_P and where it is: (c_P, λ, θ [rad])."""
        i, j = np.unravel_index(np.argmax(self.cp), self.cp.shape)
        return float(self.cp[i, j]), float(self.tsr[i]), float(self.pitch[j])


def refined(table: RotorTable, factor: int) -> RotorTable:
    """The table resampled from its interpolating bicubic spline on a ``factor`` times finer grid.

    The result is kept in fwt_config.diskcache (keyed by the table's numbers and the sources of fwt_sim):
    scipy.interpolate, which computes it, costs a quarter of a second to import in every ``fwt simulate``.
    """
    if factor <= 1:
        return table
    from fwt_config import diskcache

    def compute():
        from scipy.interpolate import RectBivariateSpline

        def fine(g):
            return np.concatenate([np.linspace(a, b, factor, endpoint=False)
                                   for a, b in zip(g[:-1], g[1:])] + [g[-1:]])
        tsr, pitch = fine(table.tsr), fine(table.pitch)
        out = {'tsr': tsr, 'pitch': pitch}
        for name, tab in (('cp', table.cp), ('ct', table.ct)):
            spl = RectBivariateSpline(table.tsr, table.pitch, tab, kx=3, ky=3, s=0)
            out[name] = np.ascontiguousarray(spl(tsr, pitch))
        return out
    r = diskcache.cached(diskcache.key('rotor-table', ('fwt_sim',), np.asarray(table.tsr, dtype=float),
                                       np.asarray(table.pitch, dtype=float), np.asarray(table.cp, dtype=float),
                                       np.asarray(table.ct, dtype=float), int(factor)), compute)
    return RotorTable(r['tsr'], r['pitch'], r['cp'], r['ct'], source=f'{table.source} (bicubic x{factor})')


#: accepted ranges of rotor-table entries (plausibility, see read_rotor_table)
CP_RANGE = (-100.0, 16 / 27)
CT_RANGE = (-20.0, 5.0)
TSR_RANGE = (0.0, 30.0)


def _numbers(line: str, path: str, lineno: int) -> list[float]:
    try:
        return [float(x) for x in line.split()]
    except ValueError:
        raise ConfigError(f'{path}: line {lineno}: expected numbers, got {line.strip()[:60]!r}') from None


def read_rotor_table(path: str) -> RotorTable:
    """Read a rotor performance table in the ROSCO Cp_Ct_Cq text format.

    Raises ConfigError naming the file and line for a missing block, ragged
    rows, a non-increasing grid or non-finite values.
    """
    try:
        with open(path, encoding='utf-8') as fh:
            lines = fh.read().splitlines()
    except FileNotFoundError:
        raise ConfigError(f'{path}: rotor table file not found') from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f'{path}: cannot read rotor table: {exc}') from None

    def find(title: str) -> int:
        for i, line in enumerate(lines):
            if line.strip().startswith('#') and title.lower() in line.lower():
                return i
        raise ConfigError(f"{path}: no '{title}' section; expected the ROSCO Cp_Ct_Cq format "
                          '(pitch vector, TSR vector, wind speed, Power/Thrust coefficient blocks)')

    def vector_after(i_header: int) -> list[float]:
        for j in range(i_header + 1, len(lines)):
            if lines[j].strip():
                return _numbers(lines[j], path, j + 1)
        raise ConfigError(f'{path}: line {i_header + 1}: vector missing after header')

    pitch_deg = vector_after(find('Pitch angle vector'))
    tsr = vector_after(find('TSR vector'))

    def block(title: str) -> np.ndarray:
        start = find(title)
        rows, j = [], start + 1
        while j < len(lines) and not lines[j].strip():
            j += 1
        while j < len(lines) and lines[j].strip() and not lines[j].strip().startswith('#'):
            row = _numbers(lines[j], path, j + 1)
            if len(row) != len(pitch_deg):
                raise ConfigError(f'{path}: line {j + 1}: {title} row has {len(row)} values, '
                                  f'expected {len(pitch_deg)} (one per pitch angle); ragged table')
            rows.append(row)
            j += 1
        if len(rows) != len(tsr):
            raise ConfigError(f'{path}: {title} block has {len(rows)} rows, expected {len(tsr)} '
                              '(one per tip-speed ratio)')
        arr = np.array(rows, dtype=float)
        if not np.all(np.isfinite(arr)):
            raise ConfigError(f'{path}: {title} block holds non-finite values')
        return arr

    cp = block('Power coefficient')
    ct = block('Thrust coefficient')
    pitch = np.deg2rad(np.array(pitch_deg, dtype=float))
    tsr_arr = np.array(tsr, dtype=float)
    for name, v in (('pitch angle vector', pitch), ('TSR vector', tsr_arr)):
        if len(v) < 2 or np.any(np.diff(v) <= 0):
            raise ConfigError(f'{path}: {name} must hold at least 2 strictly increasing values')
    if np.any(cp > 16 / 27 + 1e-9):
        raise ConfigError(f'{path}: Power coefficient exceeds the Betz limit 16/27 = 0.593; '
                          'expected values in [-inf, 0.593]')
    # Plausibility bounds, loose enough for any real rotor (the NREL 5-MW table spans Cp -11.9 .. 0.466 and
    # Ct -2.8 .. 1.66 over lambda 2-14.5 and pitch -5..30 deg): a 1e30 is a corrupted file, not physics.
    for name, v, lo, hi, unit in (('Power coefficient', cp, CP_RANGE[0], CP_RANGE[1], ''),
                                  ('Thrust coefficient', ct, CT_RANGE[0], CT_RANGE[1], ''),
                                  ('TSR vector', tsr_arr, TSR_RANGE[0], TSR_RANGE[1], ''),
                                  ('pitch angle vector', np.rad2deg(pitch), -90.0, 90.0, ' deg')):
        bad = np.argwhere((v < lo) | (v > hi))
        if bad.size:
            idx = tuple(int(i) for i in bad[0])
            raise ConfigError(f'{path}: {name} value {float(v[idx]):g}{unit} at index {list(idx)} is out of range; '
                              f'expected values in [{lo:g}, {hi:g}]{unit}')
    return RotorTable(tsr_arr, pitch, cp, ct, source=path)


@numba.njit(cache=True, inline='always')
def _locate(grid, x):
    """Index i and weight w with x ≈ (1-w)·grid[i] + w·grid[i+1], clamped to the grid."""
    n = grid.shape[0]
    if x <= grid[0]:
        return 0, 0.0
    if x >= grid[n - 1]:
        return n - 2, 1.0
    # the cell grid[lo] <= x < grid[lo + 1] is unique: guessed as if the grid were uniform (the shipped tables
    # are), then walked to; a non-uniform grid only walks further (fewer branches than a bisection)
    g = (x - grid[0]) * ((n - 1) / (grid[n - 1] - grid[0]))
    lo = int(g) if g < n - 2 else n - 2        # a NaN x takes the else branch: no undefined int(NaN)
    while lo < n - 2 and grid[lo + 1] <= x:
        lo += 1
    while lo > 0 and grid[lo] > x:
        lo -= 1
    return lo, (x - grid[lo]) / (grid[lo + 1] - grid[lo])


@numba.njit(cache=True)
def interp2(xg, yg, table, x, y):
    """Bilinear interpolation of table[i, j] = f(xg[i], yg[j]) at (x, y), clamped at the edges."""
    i, wx = _locate(xg, x)
    j, wy = _locate(yg, y)
    return ((1.0 - wx) * ((1.0 - wy) * table[i, j] + wy * table[i, j + 1])
            + wx * ((1.0 - wy) * table[i + 1, j] + wy * table[i + 1, j + 1]))


@numba.njit(cache=True, inline='always')
def rotor_loads(v_rel, omega, pitch, radius, rho_air, tsr_grid, pitch_grid, cp_tab, ct_tab):
    """Aerodynamic thrust F_a [N] and torque M_a [N·m] on the rotor (eq. 11-12, nonlinear).

    v_rel: relative rotor-effective wind speed along the rotor axis, m/s
    omega: rotor speed, rad/s; pitch: collective blade pitch, rad.
    Returns (thrust, torque, power, tsr, cp, ct).
    The torque is computed as P/Ω; at standstill (Ω→0) the power is taken as 0.
    """
    area = math.pi * radius * radius
    v = v_rel if v_rel > 0.1 else 0.1  # keep λ finite in a (non-physical) reverse flow
    tsr = omega * radius / v
    # interp2 on both tables, the cell located once (same arithmetic, same bits)
    i, wx = _locate(tsr_grid, tsr)
    j, wy = _locate(pitch_grid, pitch)
    cp = ((1.0 - wx) * ((1.0 - wy) * cp_tab[i, j] + wy * cp_tab[i, j + 1])
          + wx * ((1.0 - wy) * cp_tab[i + 1, j] + wy * cp_tab[i + 1, j + 1]))
    ct = ((1.0 - wx) * ((1.0 - wy) * ct_tab[i, j] + wy * ct_tab[i, j + 1])
          + wx * ((1.0 - wy) * ct_tab[i + 1, j] + wy * ct_tab[i + 1, j + 1]))
    q = 0.5 * rho_air * area
    thrust = q * v_rel * abs(v_rel) * ct
    power = q * v * v * v * cp
    torque = power / omega if abs(omega) > 1e-6 else 0.0
    return thrust, torque, power, tsr, cp, ct
