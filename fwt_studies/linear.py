"""Linearized model and closed-loop analysis (paper eq. 8-14, Fig. 4, 6, 7, Table 2).

The nonlinear model is linearized about its steady state at wind v0 (eq. 8-9):
x = x0 + Δx, u = u0 + Δu with inputs u = [v, θ, T_g] (wind, blade pitch, generator
torque).  The rotor azimuth φ is cyclic (nothing depends on it), so the linear state
is, for the 4-DOF model, the 7-vector of eq. 13,

    Δx = [Δx_p, Δβ_p, Δx_t, Δẋ_p, Δβ̇_p, Δẋ_t, Δφ̇],

and for the 9-DOF model the 17 positions and velocities of all coordinates but the azimuth
(positions first, the rotor speed last: LinearModel.state_names), and Δẋ = A Δx + B Δu (eq. 10),
Δy = C Δx + D Δu with outputs y = [x_t,isys (absolute tower-top displacement, eq. 13), φ̇, β_p,
M_yT (tower-base moment)] (9-DOF: + side-side moment, roll, absolute side-side tower-top position).

A, B, C and D are central differences of the nonlinear right-hand side and outputs
(the full nonlinear model: structure, Morison drag, mooring and the aerodynamics
through the bilinear Cp/Ct interpolant).  Because the interpolant is piecewise
bilinear, a central difference with a step inside one table cell *is* the exact
derivative of the interpolant; the aerodynamic partials ∂c/∂λ and ∂c/∂θ of
eq. 11-12 are also given separately (:func:`aero_partials`), both ways.

Closed loop (eq. 14): the PI pitch controller acts on the generator-speed error,

    Δθ = g_s (k_p N Δφ̇ + k_p/T_i ψ),   ψ̇ = N Δφ̇,

with the gain-schedule factor g_s = f_gain(θ0) = 1/(1 + θ0/θ_K) of eq. 14 (``schedule
= 'paper'``).  DISCON multiplies the stored integral by the *current* GK, which adds
∂GK/∂θ·θ0/GK to the loop and reduces the small-signal factor to 1/(1 + 2θ0/θ_K)
(``schedule = 'discon'``, what the nonlinear simulation does).  The generator-speed
filter is left out as in the paper (Fig. 5); the generator torque is constant above
rated (OC3 variant).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from fwt_sim.model import Model
from fwt_sim.oppoint import OperatingPoint, operating_point

#: Linear state of the 4-DOF model (the 9-DOF one: LinearModel.state_names).
STATE_NAMES = ('surge', 'pitch', 'tower_top', 'surge_velocity', 'pitch_velocity',
               'tower_top_velocity', 'rotor_speed')
INPUT_NAMES = ('wind', 'blade_pitch', 'gen_torque')
OUTPUT_NAMES = ('tower_top_abs', 'rotor_speed', 'pitch', 'tower_base_moment')
OUTPUT_NAMES_9DOF = OUTPUT_NAMES + ('tower_base_moment_ss', 'roll', 'tower_top_abs_y')
_STEPS_U = np.array([1e-3, 1e-5, 1.0])
#: central-difference steps by coordinate (position, velocity), m or rad
_STEPS = {'platform_surge': (1e-3, 1e-4), 'platform_sway': (1e-3, 1e-4), 'platform_heave': (1e-4, 1e-4),
          'platform_roll': (1e-5, 1e-6), 'platform_pitch': (1e-5, 1e-6), 'platform_yaw': (1e-5, 1e-6),
          'tower_top_fore_aft': (1e-4, 1e-5), 'tower_top_side_side': (1e-4, 1e-5), 'rotor_azimuth': (None, 1e-5)}
#: typical amplitudes of each coordinate (m, rad; rotor: rad/s) to compare their shares in a mode
_SCALE = {'platform_surge': 10.0, 'platform_sway': 10.0, 'platform_heave': 1.0, 'platform_roll': 0.05,
          'platform_pitch': 0.05, 'platform_yaw': 0.05, 'tower_top_fore_aft': 0.3,
          'tower_top_side_side': 0.3, 'rotor_azimuth': 0.1}
#: mode names by dominant coordinate (9-DOF model)
MODE_NAMES = {'platform_surge': 'surge', 'platform_sway': 'sway', 'platform_heave': 'heave',
              'platform_roll': 'roll', 'platform_pitch': 'combi', 'platform_yaw': 'yaw',
              'tower_top_fore_aft': 'tower', 'tower_top_side_side': 'tower_ss', 'rotor_azimuth': 'rotor'}


def linear_states(model: Model) -> tuple[list[int], list[str], list[str]]:
    """(indices in the full state, state names, coordinate of each) of the linear model: every position
    but the azimuth's, then every velocity; locked coordinates are left out."""
    n = model.n_dof
    free = [c for c in model.dof_names if c not in model.locked]
    pos = [c for c in free if c != 'rotor_azimuth']
    idx = [model.dof(c) for c in pos] + [n + model.dof(c) for c in free]
    ch = model.channel_index
    from fwt_sim.model import _STATE_CHANNELS
    names = [_STATE_CHANNELS[c][0] for c in pos] + [_STATE_CHANNELS[c][1] for c in free]
    assert all(nm in ch for nm in names)
    return idx, names, pos + free


@dataclass
class LinearModel:
    """Δẋ = A Δx + B Δu, Δy = C Δx + D Δu about an operating point (SI)."""

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    op: OperatingPoint
    gearbox_ratio: float
    platform: str
    state_names: tuple = STATE_NAMES
    coordinates: tuple = ('platform_surge', 'platform_pitch', 'tower_top_fore_aft', 'platform_surge',
                          'platform_pitch', 'tower_top_fore_aft', 'rotor_azimuth')
    output_names: tuple = OUTPUT_NAMES
    model: str = '4dof'

    @property
    def rotor_speed_index(self) -> int:
        return self.state_names.index('rotor_speed')

    def ss(self, inputs=None, outputs=None):
        """A python-control StateSpace, optionally restricted to some inputs/outputs (names)."""
        import control
        iu = [INPUT_NAMES.index(n) for n in (inputs or INPUT_NAMES)]
        iy = [self.output_names.index(n) for n in (outputs or self.output_names)]
        return control.ss(self.A, self.B[:, iu], self.C[iy], self.D[np.ix_(iy, iu)])


def linearize(model: Model, controller, wind: float, op: OperatingPoint | None = None) -> LinearModel:
    """Linearize ``model`` about its steady state at ``wind`` (central differences)."""
    op = op or operating_point(model, controller, wind)
    x0 = np.array(op.state)
    u0 = np.array([wind, op.blade_pitch, op.gen_torque])
    full, names, coords = linear_states(model)
    npos = len(coords) - len(set(coords))       # positions: every coordinate but the azimuth
    steps = np.array([_STEPS[c][0] for c in coords[:npos]] + [_STEPS[c][1] for c in coords[npos:]])
    outs = OUTPUT_NAMES if model.model == '4dof' else OUTPUT_NAMES_9DOF
    iy = [model.channel_index[nm] for nm in outs]
    nx, ny = len(full), len(outs)

    def f(xl, u):
        x = x0.copy()
        x[full] = xl
        d = model.derivatives(x, u[0], u[1], u[2])
        return d[full]

    def y(xl, u):
        x = x0.copy()
        x[full] = xl
        o = model.outputs(0.0, x, u[0], u[1], u[2])
        return o[iy]

    xl0 = x0[full]
    A = np.empty((nx, nx))
    C = np.empty((ny, nx))
    for j, h in enumerate(steps):
        e = np.zeros(nx)
        e[j] = h
        A[:, j] = (f(xl0 + e, u0) - f(xl0 - e, u0)) / (2 * h)
        C[:, j] = (y(xl0 + e, u0) - y(xl0 - e, u0)) / (2 * h)
    B = np.empty((nx, 3))
    D = np.empty((ny, 3))
    for j, h in enumerate(_STEPS_U):
        e = np.zeros(3)
        e[j] = h
        B[:, j] = (f(xl0, u0 + e) - f(xl0, u0 - e)) / (2 * h)
        D[:, j] = (y(xl0, u0 + e) - y(xl0, u0 - e)) / (2 * h)
    return LinearModel(A, B, C, D, op, model.gearbox_ratio, model.platform.name, tuple(names), tuple(coords),
                       tuple(outs), model.model)


def aero_partials(table, tsr: float, pitch: float, h_tsr: float = 1e-4, h_pitch: float = 1e-6,
                  method: str = 'central'):
    """∂c_P/∂λ, ∂c_P/∂θ, ∂c_T/∂λ, ∂c_T/∂θ at (λ, θ) (θ and ∂/∂θ in rad).

    method 'central': central differences of the interpolant (the paper's scheme);
    'exact': the derivative of the bilinear interpolant inside its cell.
    """
    if method == 'central':
        out = []
        for tab in (table.cp, table.ct):
            from fwt_sim.aero import interp2
            dl = (interp2(table.tsr, table.pitch, tab, tsr + h_tsr, pitch)
                  - interp2(table.tsr, table.pitch, tab, tsr - h_tsr, pitch)) / (2 * h_tsr)
            dt = (interp2(table.tsr, table.pitch, tab, tsr, pitch + h_pitch)
                  - interp2(table.tsr, table.pitch, tab, tsr, pitch - h_pitch)) / (2 * h_pitch)
            out += [dl, dt]
        return tuple(out)
    i = int(np.clip(np.searchsorted(table.tsr, tsr) - 1, 0, len(table.tsr) - 2))
    j = int(np.clip(np.searchsorted(table.pitch, pitch) - 1, 0, len(table.pitch) - 2))
    x0, x1 = table.tsr[i], table.tsr[i + 1]
    y0, y1 = table.pitch[j], table.pitch[j + 1]
    wx = (tsr - x0) / (x1 - x0)
    wy = (pitch - y0) / (y1 - y0)
    out = []
    for tab in (table.cp, table.ct):
        f00, f01, f10, f11 = tab[i, j], tab[i, j + 1], tab[i + 1, j], tab[i + 1, j + 1]
        dl = ((1 - wy) * (f10 - f00) + wy * (f11 - f01)) / (x1 - x0)
        dt = ((1 - wx) * (f01 - f00) + wx * (f11 - f10)) / (y1 - y0)
        out += [dl, dt]
    return tuple(out)


def schedule_factor(pitch0: float, theta_k: float, schedule: str = 'paper') -> float:
    """Small-signal gain-schedule factor: eq. 14 f_gain, or DISCON's effective value."""
    if schedule == 'paper':
        return 1.0 / (1.0 + pitch0 / theta_k)
    if schedule == 'discon':
        return 1.0 / (1.0 + 2.0 * pitch0 / theta_k)
    raise ValueError(f"schedule must be 'paper' or 'discon', got {schedule!r}")


def closed_loop(lin: LinearModel, kp: float, Ti: float, theta_k: float,
                schedule: str = 'paper'):
    """(A_cl, B_cl_wind, C_cl) of the PI closed loop (eq. 14) with state [Δx, ψ]."""
    N = lin.gearbox_ratio
    g = schedule_factor(lin.op.blade_pitch, theta_k, schedule)
    nx = lin.A.shape[0]
    iw = lin.rotor_speed_index
    K = np.zeros(nx + 1)
    K[iw] = g * kp * N           # on Δφ̇
    K[nx] = g * kp / Ti          # on ψ, the integral of the generator-speed error
    A = np.zeros((nx + 1, nx + 1))
    A[:nx, :nx] = lin.A
    A[:nx, :] += np.outer(lin.B[:, 1], K)
    A[nx, iw] = N
    B = np.zeros((nx + 1, 1))
    B[:nx, 0] = lin.B[:, 0]
    C = np.zeros((lin.C.shape[0], nx + 1))
    C[:, :nx] = lin.C
    C[:, :] += np.outer(lin.D[:, 1], K)
    return A, B, C


@dataclass(frozen=True)
class Mode:
    """A named eigenmode: eigenvalue (rad/s), natural frequency (rad/s), damping ratio."""

    name: str
    eigenvalue: complex
    omega: float
    zeta: float


def _participation(vec):
    """Share of each coordinate (surge, pitch, tower, rotor) in an eigenvector of the 4-DOF model.

    Position and velocity parts are combined; each coordinate is scaled by a
    typical amplitude (m, rad, m, rad/s) so that the shares are comparable.
    """
    v = np.abs(vec)
    scale = np.array([10.0, 0.05, 0.3, 0.1])
    s = np.array([max(v[0], v[3]), max(v[1], v[4]), max(v[2], v[5]), v[6]]) / scale
    return s / s.sum()


def _name_modes_planar(A: np.ndarray) -> list[Mode]:
    """The 4-DOF model's modes: surge, combi (platform pitch/tower/rotor), tower, rotor, integrator."""
    w, V = np.linalg.eig(A)
    modes = []
    osc = [(i, w[i]) for i in range(len(w)) if w[i].imag > 1e-9]
    real = [(i, w[i]) for i in range(len(w)) if abs(w[i].imag) <= 1e-9]
    # Oscillatory modes: the highest is the tower; of the others, the lowest is surge,
    # the remaining one the combined platform-pitch mode.
    osc.sort(key=lambda t: abs(t[1]))
    names = {}
    if osc:
        names[osc[-1][0]] = 'tower'
        if len(osc) >= 2:
            names[osc[0][0]] = 'surge'
        for i, _ in osc[1:-1]:
            names[i] = 'combi' if 'combi' not in names.values() else 'other'
    for i, lam in osc:
        om = abs(lam)
        modes.append(Mode(names[i], complex(lam), om, -lam.real / om))
    for i, lam in real:
        p = _participation(V[:7, i]) if A.shape[0] >= 7 else None
        name = 'rotor' if p is not None and np.argmax(p) == 3 else 'real'
        if A.shape[0] == 8 and abs(V[7, i]) > 0.9 * np.max(np.abs(V[:, i])) and name != 'rotor':
            name = 'integrator'
        modes.append(Mode(name, complex(lam), abs(lam.real), 1.0 if lam.real < 0 else -1.0))
    order = {'surge': 0, 'combi': 1, 'tower': 2, 'rotor': 3}
    modes.sort(key=lambda m: (order.get(m.name, 9), m.omega))
    return modes


def _name_modes_by_participation(A: np.ndarray, coords) -> list[Mode]:
    """Modes named by their dominant coordinate (MODE_NAMES), each name given once: the pairs (mode,
    coordinate) are taken in the order of falling share.  coords: the coordinate of each linear
    state (positions, then velocities); a closed-loop A has one more state, the integrator."""
    w, V = np.linalg.eig(A)
    nx = len(coords)
    cset = list(dict.fromkeys(coords))
    npos = nx - len(cset)
    pos_of = {coords[k]: k for k in range(npos)}
    vel_of = {coords[k]: k for k in range(npos, nx)}
    cand = [i for i in range(len(w)) if w[i].imag > -1e-9]     # one of each complex pair
    shares, names = {}, {}
    for i in cand:
        lam, v = w[i], V[:, i]
        s = np.array([(abs(v[vel_of[c]]) if c == 'rotor_azimuth' else
                       max(abs(v[pos_of[c]]), abs(v[vel_of[c]]) / max(abs(lam), 1e-12))) / _SCALE[c]
                      for c in cset])
        s = s / s.sum()
        if abs(lam.imag) <= 1e-9:      # real: rotor, the integrator of a closed loop, or another
            if cset[int(np.argmax(s))] == 'rotor_azimuth':
                names[i] = 'rotor'
            elif A.shape[0] > nx and abs(v[nx]) > 0.9 * np.max(np.abs(v)):
                names[i] = 'integrator'
            else:
                names[i] = 'real'
        else:
            shares[i] = s
    taken = set()
    for _, i, k in sorted(((shares[i][k], i, k) for i in shares for k in range(len(cset))), reverse=True):
        if i in names:
            continue
        nm = MODE_NAMES[cset[k]]
        if nm == 'rotor' or nm in taken:
            continue     # the rotor is a first-order mode; an oscillation it dominates is named by the next coordinate
        names[i] = nm
        taken.add(nm)
    modes = []
    for i in cand:
        lam = w[i]
        nm = names.get(i, 'other')
        if lam.imag > 1e-9:
            om = abs(lam)
            modes.append(Mode(nm, complex(lam), om, -lam.real / om))
        else:
            modes.append(Mode(nm, complex(lam), abs(lam.real), 1.0 if lam.real < 0 else -1.0))
    order = {nm: k for k, nm in enumerate(('surge', 'sway', 'heave', 'roll', 'combi', 'yaw', 'tower',
                                           'tower_ss', 'rotor'))}
    modes.sort(key=lambda m: (order.get(m.name, 99), m.omega))
    return modes


def name_modes(A: np.ndarray, coords=None) -> list[Mode]:
    """Eigenvalues of A with names.

    4-DOF model (coords None or its 7 states): surge, combi (platform pitch/tower/rotor), tower, rotor,
    integrator, by frequency order (one name per oscillatory pair: the member with positive imaginary
    part is listed; real eigenvalues are named by their dominant coordinate).  9-DOF model (coords =
    LinearModel.coordinates): each mode by its dominant coordinate, surge, sway, heave, roll, combi
    (platform pitch), yaw, tower (fore-aft), tower_ss (side-side), rotor, integrator.
    """
    if coords is None or len(set(coords)) <= 4:
        return _name_modes_planar(A)
    return _name_modes_by_participation(A, coords)


def lin_modes(lin: LinearModel, A: np.ndarray | None = None) -> list[Mode]:
    """Named modes of lin.A (or of a closed-loop A of the same model)."""
    return name_modes(lin.A if A is None else A, lin.coordinates)


def surge_pole(lin: LinearModel, A: np.ndarray | None = None) -> complex:
    """The surge eigenvalue (positive imaginary part) of lin.A or of a closed-loop A: Re > 0 is the negatively
    damped surge of issue 8 §2."""
    for m in lin_modes(lin, A):
        if m.name == 'surge':
            return m.eigenvalue
    raise KeyError('surge')


def mode(A: np.ndarray, name: str, coords=None) -> Mode:
    for m in name_modes(A, coords):
        if m.name == name:
            return m
    raise KeyError(name)


#: Tracking a closed-loop mode over k_p by the overlap of its eigenvectors (MAC) between steps: an
#: eigenvector is compared through its platform and tower positions, each divided by its typical amplitude
#: (_SCALE), so that shapes in metres and radians weigh alike (the rotor speed and the integrator state are
#: left out: in SI their entries dwarf the rest and are nearly parallel in every slow mode).
_TRACK_H_MAX = 1e-3        # s, largest k_p step of the tracker
_TRACK_H_MIN = 1e-9        # s, smallest step (a step this small is taken even if still ambiguous)
#: open-loop damping ratio below which a mode counts as marginal: undamped with quadratic drag alone
#: (the spars' sway, roll, yaw, heave in the 9-DOF model); left out of the rightmost-real-part check
MARGINAL_ZETA = 1e-3
#: slow drift modes left out of the rightmost-real-part check: the closed loop removes their aerodynamic
#: damping and with quadratic drag alone (the paper's spars) surge's real part is positive from small gains
#: on (k_p ≈ 0.005 s for spar 1; issue 8 §2, docs/model.md §7), a separate limitation, not the boundary
DRIFT_MODES = ('surge', 'sway')


def _shape(lin: LinearModel):
    npos = len(lin.coordinates) - len(set(lin.coordinates))
    return npos, np.array([1.0 / _SCALE[c] for c in lin.coordinates[:npos]])


def _overlap(u: np.ndarray, V: np.ndarray, shape) -> np.ndarray:
    """MAC |u^H v| / (|u| |v|) of the scaled positions of eigenvector u with each column of V."""
    npos, wts = shape
    a = u[:npos] * wts
    B = V[:npos] * wts[:, None]
    return np.abs(a.conj() @ B) / (np.linalg.norm(a) * np.linalg.norm(B, axis=0) + 1e-300)


def _eig_cl(lin, kp, Ti, theta_k, schedule):
    A, _, _ = closed_loop(lin, kp, Ti, theta_k, schedule)
    return np.linalg.eig(A)


def _march(lin, vecs, k0: float, k1: float, Ti, theta_k, schedule, shape):
    """Continue the oscillatory modes whose eigenvectors at k_p = k0 are ``vecs`` to k_p = k1 > k0 by
    eigenvector overlap.  A step is taken when each mode's best match is unambiguous, its mismatch
    1 - MAC under a quarter of the runner-up's (two modes that exchange character have nearly parallel
    shapes near the exchange: MAC 0.92 for OC3-Hywind's heave and pitch); otherwise the step is halved.
    Only the member of each pair with positive imaginary part is a candidate (an eigenvector and its
    conjugate have the same scaled magnitudes).  Returns (eigenvalues, eigenvectors of the modes, all
    eigenvalues, their indices among them) at k1."""
    k, h = k0, _TRACK_H_MAX
    while True:
        kn = min(k + h, k1) if k1 > k0 else k1
        w, V = _eig_cl(lin, kn, Ti, theta_k, schedule)
        upper = w.imag > 1e-9
        picks, ok = [], True
        for u in vecs:
            m = np.where(upper, _overlap(u, V, shape), 0.0)
            o = np.argsort(-m)
            best, second = m[o[0]], (m[o[1]] if len(o) > 1 else 0.0)
            if best < 0.9 or (1.0 - best) > 0.25 * (1.0 - second) or o[0] in picks:
                ok = False
            picks.append(int(o[0]))
        if not ok and kn - k > _TRACK_H_MIN:
            h = 0.5 * (kn - k)
            continue
        vecs = [V[:, i] for i in picks]
        if kn >= k1:
            return w[picks], vecs, w, picks
        k, h = kn, min(2.0 * h, _TRACK_H_MAX)


def _start(lin: LinearModel, Ti, theta_k, schedule, names):
    """Eigenvectors at k_p = 0 (the open loop with the integrator state) of the named open-loop modes."""
    w, V = _eig_cl(lin, 0.0, Ti, theta_k, schedule)
    vecs = []
    for m in lin_modes(lin):
        if m.name in names:
            vecs.append(V[:, int(np.argmin(np.where(w.imag > 1e-9, np.abs(w - m.eigenvalue), np.inf)))])
    return vecs


def _excluded_names(lin: LinearModel) -> list[str]:
    """The open-loop modes left out of the rightmost-real-part check: the drift modes and the marginal
    ones (ζ below MARGINAL_ZETA), never the combi mode."""
    return [m.name for m in lin_modes(lin) if m.name != 'combi' and abs(m.eigenvalue.imag) > 1e-9
            and (m.name in DRIFT_MODES or m.zeta < MARGINAL_ZETA)]


def combi_track(lin: LinearModel, kps, Ti: float, theta_k: float, schedule='paper') -> np.ndarray:
    """The combined platform mode's closed-loop eigenvalue (positive imaginary part) at each k_p of
    ``kps`` (s, >= 0), followed by continuity from the open-loop combi mode at k_p = 0 (eigenvector
    overlap, :func:`_march`).  Where two modes exchange character (the 9-DOF OC3-Hywind: pitch and heave,
    both near 0.20 rad/s) this is the branch that starts as the combi mode, not the one nearest its
    frequency."""
    kps = np.atleast_1d(np.asarray(kps, dtype=float))
    shape = _shape(lin)
    vecs = _start(lin, Ti, theta_k, schedule, ('combi',))
    out = np.empty(len(kps), dtype=complex)
    k = 0.0
    for j in np.argsort(kps, kind='stable'):
        lam, vecs, _, _ = _march(lin, vecs, k, float(kps[j]), Ti, theta_k, schedule, shape)
        out[j], k = lam[0], float(kps[j])
    return out


def combi_pole(lin: LinearModel, kp: float, Ti: float, theta_k: float, schedule='paper') -> complex:
    """The combined platform mode's closed-loop eigenvalue (positive imaginary part) at one k_p, followed
    by continuity from the open-loop combi mode (:func:`combi_track`)."""
    return complex(combi_track(lin, [kp], Ti, theta_k, schedule)[0])


def _rightmost(w, picks_excluded) -> float:
    """Largest real part of the eigenvalues w but the excluded modes' (and their conjugates)."""
    keep = np.ones(len(w), dtype=bool)
    for i in picks_excluded:
        keep &= np.abs(w - w[i]) > 1e-12
        keep &= np.abs(w - np.conj(w[i])) > 1e-12
    return float(np.max(w.real[keep]))


def rightmost_real(lin: LinearModel, kp: float, Ti: float, theta_k: float, schedule='paper') -> float:
    """Largest real part (1/s) of the closed-loop eigenvalues at (k_p, T_i), leaving out the drift modes
    and the marginal ones (:func:`_excluded_names`, followed by continuity from k_p = 0).  Negative:
    every other mode of the loop is stable."""
    names = _excluded_names(lin)
    vecs = _start(lin, Ti, theta_k, schedule, names)
    if not vecs:
        A, _, _ = closed_loop(lin, kp, Ti, theta_k, schedule)
        return float(np.max(np.linalg.eigvals(A).real))
    _, _, w, picks = _march(lin, vecs, 0.0, kp, Ti, theta_k, schedule, _shape(lin))
    return _rightmost(w, picks)


#: the k_p grid on which the boundary's sign change is looked for (finer at small k_p), s
def _kp_grid(kp_max):
    return np.concatenate([np.linspace(1e-4, 0.02, 21), np.linspace(0.02, kp_max, 40)[1:]])


def boundary_crossings(lin: LinearModel, Ti: float, theta_k: float, kp_max: float = 0.2,
                       schedule='paper', xtol: float = 1e-10) -> dict:
    """Where the closed loop at T_i loses stability as k_p grows from 0 (s), two ways.

    'kp': the smallest k_p at which one of the oscillatory modes, each followed by continuity from its
    open-loop eigenvector at k_p = 0 (:func:`_march`), crosses the imaginary axis; 'mode': the open-loop
    name of that branch ('combi' for the 4-DOF model; for the 9-DOF OC3-Hywind above T_i ≈ 20 s the branch
    that starts as heave and, after exchanging character with the combi mode near k_p = 0.03 s, carries
    the platform pitch, docs/model.md §6); 'combi': where the branch that starts as the combi mode
    crosses (NaN if it stays stable).  'rightmost': the sign change of the rightmost real part of all
    eigenvalues but the drift and marginal modes (:func:`rightmost_real`), the cross-check of 'kp'.
    Each sign change is found on a grid (:func:`_kp_grid`) and refined by brentq to ``xtol`` with the
    modes continued from the left end of its grid interval; NaN: no crossing from stable to unstable on
    (0, kp_max].  The drift and marginal modes are followed too (to leave them out) but never decide."""
    from scipy.optimize import brentq
    shape = _shape(lin)
    excl = set(_excluded_names(lin))
    ol = [m for m in lin_modes(lin) if abs(m.eigenvalue.imag) > 1e-9]
    names = [m.name for m in ol if m.name not in excl] + [m.name for m in ol if m.name in excl]
    nkeep = len(names) - len([n for n in names if n in excl])
    w0, V0 = _eig_cl(lin, 0.0, Ti, theta_k, schedule)
    lam_of = {m.name: m.eigenvalue for m in ol}
    vecs = [V0[:, int(np.argmin(np.where(w0.imag > 1e-9, np.abs(w0 - lam_of[n]), np.inf)))] for n in names]

    def values(vs, k0, k):
        """(real parts of the kept branches..., rightmost real part), eigenvectors at k"""
        lam, vs2, w, picks = _march(lin, vs, k0, k, Ti, theta_k, schedule, shape)
        return list(lam[:nkeep].real) + [_rightmost(w, picks[nkeep:])], vs2

    out = {'kp': math.nan, 'mode': None, 'combi': math.nan, 'rightmost': math.nan}
    ic = names.index('combi')
    k_prev, prev = 0.0, None
    for k in _kp_grid(kp_max):
        cur, vnew = values(vecs, k_prev, k)
        if prev is not None:
            def root(i, v=vecs, k0=k_prev, k1=k):
                return brentq(lambda x: values(v, k0, x)[0][i], k0, k1, xtol=xtol)
            if math.isnan(out['kp']):
                roots = [(root(i), names[i]) for i in range(nkeep) if prev[i] < 0.0 <= cur[i]]
                if roots:
                    out['kp'], out['mode'] = min(roots)
            if math.isnan(out['combi']) and prev[ic] < 0.0 <= cur[ic]:
                out['combi'] = root(ic)
            if math.isnan(out['rightmost']) and prev[-1] < 0.0 <= cur[-1]:
                out['rightmost'] = root(nkeep)
        prev, vecs, k_prev = cur, vnew, k
        if not (math.isnan(out['kp']) or math.isnan(out['combi']) or math.isnan(out['rightmost'])):
            break
    return out


def stability_boundary(lin: LinearModel, Ti_values, theta_k: float, kp_max: float = 0.2,
                       schedule='paper') -> list[tuple[float, float]]:
    """For each T_i the proportional gain k_p at which the closed loop loses stability: a platform mode
    (the combi mode, or the mode it exchanged character with) on the imaginary axis.

    Each oscillatory mode is followed by continuity over k_p from its open-loop eigenvector, not by
    frequency (two modes near the combi frequency may exchange character: OC3-Hywind's pitch and heave in
    the 9-DOF model, docs/model.md §6); the first sign change of a real part on (0, kp_max] is refined
    by brentq (xtol 1e-10 s); NaN where no mode goes from stable to unstable (:func:`boundary_crossings`).
    Cross-check: the rightmost eigenvalue of the whole loop but the drift and marginal modes crosses at
    the same k_p; a warning names the T_i where it does not (a real eigenvalue crossed first).
    """
    return [(b['Ti'], b['kp']) for b in boundary_details(lin, Ti_values, theta_k, kp_max, schedule)]


def boundary_details(lin: LinearModel, Ti_values, theta_k: float, kp_max: float = 0.2,
                     schedule='paper') -> list[dict]:
    """:func:`boundary_crossings` at each T_i, as dicts with 'Ti' added (see :func:`stability_boundary`)."""
    import warnings
    out = []
    for Ti in Ti_values:
        c = boundary_crossings(lin, float(Ti), theta_k, kp_max, schedule)
        a, b = c['kp'], c['rightmost']
        if not (math.isnan(a) and math.isnan(b)) and not abs(a - b) <= 1e-8:
            warnings.warn(f'T_i = {float(Ti):g} s: the first platform mode crosses the imaginary axis at '
                          f'k_p = {a:.6g} s, the rightmost eigenvalue at {b:.6g} s', stacklevel=2)
        out.append(dict(Ti=float(Ti), **c))
    return out


def implied_schedule(model: Model, controller, winds=None):
    """The gain schedule that the rotor table implies (ROSCO-style bandwidth view).

    At each above-rated operating point, ∂P/∂θ = Ω J ∂φ̈/∂θ is taken from the linearized
    model (full system, aerodynamics through the table).  DISCON's schedule assumes
    ∂P/∂θ(θ) = ∂P/∂θ(0)·(1 + θ/θ_K); a least-squares fit of that line gives the table's own
    ∂P/∂θ(0) and θ_K.  Returns (rows [(wind, θ0, ∂P/∂θ)], dPdθ0, θ_K).
    """
    winds = np.arange(12.0, 25.01, 1.0) if winds is None else winds
    rows = []
    J = model.param('J_r')
    for v in winds:
        lin = linearize(model, controller, float(v))
        rows.append((float(v), lin.op.blade_pitch, lin.op.rotor_speed * J * lin.B[lin.rotor_speed_index, 1]))
    # The fit skips the points within 5 deg of fine pitch, where region 2.5 and the
    # table's steep low-pitch slope distort the line (the report fits 5-25 deg as well).
    sel = [r for r in rows if r[1] >= math.radians(5.0)] or rows
    th = np.array([r[1] for r in sel])
    dp = np.array([r[2] for r in sel])
    slope, icpt = np.polyfit(th, dp, 1)
    return rows, float(icpt), float(icpt / slope)
