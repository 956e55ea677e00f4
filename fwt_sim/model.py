"""The reduced nonlinear floating wind turbine: the paper's 4-DOF and 9-DOF models (eq. 3-7, 11-12).

State x = [q, q̇]; q are the coordinates of fwt_sim/derive.py (4-DOF: surge, pitch, tower-top
fore-aft, rotor azimuth; 9-DOF: surge, sway, heave, roll, pitch, yaw, tower-top fore-aft and
side-side, rotor azimuth).  Inputs: rotor-effective wind speed v (m/s, along +x), collective
blade pitch θ (rad) and generator torque T_g (N m, high-speed shaft).

The equations of motion M(q) q̈ = f(q, q̇) + Q are generated from one symbolic derivation
(fwt_sim/_eom4.py, fwt_sim/_eom9.py: inertia incl. gyroscopic terms, gravity, tower springs,
hydrostatics, mooring).  The applied loads Q are written here once, in 3-D, for both models
(the 4-DOF model is the 3-D force model with the other coordinates locked at zero):

* aerodynamic thrust along the rotor axis e_n (tower-top x axis) at the hub and torque M_a on the
  rotor about the shaft axis e_s, at the relative wind v_rel = v (e_n·e_x) − (hub velocity along
  e_n), λ = R Ω / v_rel (eq. 11-12, nonlinear; fwt_sim/aero.py).  The torque acts on the rotor;
  the generator torque N T_g is an internal pair between rotor and nacelle, so the nacelle feels
  the reaction of the drivetrain (it excites roll and side-side) unless ``torque_reaction = 0``;
* Morison drag at the relative velocity normal to the hull axis (cross-flow principle) and the
  Morison inertia of the water acceleration normal to the axis, strip-integrated (eq. 3):
  dF = ½ ρ C_D D dz |u_r,n| u_r,n + ρ (1 + C_a) A dz u̇_w,n; the body's own added mass is in M.
  Water kinematics are horizontal, along the wave heading, at the undisplaced strip;
* the vertical Froude-Krylov force of the incident wave, Σ p_dyn ΔA over the horizontal faces of
  the hull (keel, tapers), along the hull axis;
* the axial (end) drag of those faces, ½ ρ C_d,end A_end |w_r| w_r along the hull axis (RAFT's CdEnd;
  HydroDyn's AxCd = 2 C_d,end), w_r = −v_O·a₃ the axial relative velocity of the axis (still water below the
  keel: the wave vector has no vertical water velocity, whose e^{−k|z|} decay leaves < 12 % of the
  surface value at a 120 m keel for a 15 s swell and < 1 % at 10 s).  Only where heave is a free
  coordinate: the 4-DOF model (and the 9-DOF one with heave locked) stays the paper's cross-flow
  model, the term's projection on surge through the pitch angle being ∝ sin³β;
* linear hydrodynamic damping, a 6 × 6 matrix B in platform axes about a point on the axis;
* tower dampers c_t ẋ_t, c_ts ẏ_t; drivetrain: rigid.

Kernel entry points (numba; all arrays float64; the compiled closed loop points at these):

``advance(x, p, ap, strips, dt, n_sub, v0, v1, pitch, gen_torque, w0, w1) -> x_new``
    n_sub classical RK4 steps over one control interval dt; wind and the wave vector vary
    linearly from (v0, w0) to (v1, w1), pitch and torque are held.
``outputs(t, x, p, ap, strips, v_wind, pitch, gen_torque, w, out)``
    every output channel (Model.channels) at state x into ``out``.
``nacelle_motion(x, p, k) -> (x_top, xd_top)``
    absolute fore-aft tower-top position and velocity, kinematics only (k: work, N_KIN floats).

``p`` is the EOM parameter vector (derive.PARAM_NAMES, then the model's parameter-only constants DERIVED_NAMES of
the generated module, build_model appends them), ``ap`` = AP_NAMES, ``strips`` the tuple
STRIPS_FIELDS (its ``hydro`` array laid out as HYDRO_FIELDS), ``w`` the wave vector
[cos χ, sin χ, u (n_strips), u̇ (n_strips), p_dyn (n_pressure)] (χ: wave heading from +x; u, u̇:
horizontal water velocity and acceleration along the heading at the strips; p_dyn: dynamic
pressure at the pressure points, Pa; still water: Model.still_water; waves:
fwt_compose.wave_kinematics.StripKinematics.at).  Model.p, Model.ap, Model.strips hold the packed arguments;
the model is chosen by the length of x (8: 4-DOF, 18: 9-DOF).  No allocation happens inside the
right-hand side: advance allocates its work arrays once per call, and its body advance_in takes them from the
caller (the compiled closed loop: once per block of steps).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import numba
import numpy as np
from numba.core import event as _numba_event

from . import _eom4
from .aero import rotor_loads
from .borrowed import borrow, hold
from .hydrostatics import combine, turbine_parts

MODEL_NAMES = ('4dof', '9dof')
N_DOF = 4            # of the 4-DOF model (module-level constants kept for the planar model)
N_STATE = 8
#: Names of the generalized coordinates of the 4-DOF model (Model.dof_names gives each model's).
DOF_NAMES = _eom4.DOF_NAMES

_NK = len(_eom4.KIN_SCALARS)
_K = {name: i for i, name in enumerate(_eom4.KIN_SCALARS)}

#: ap vector: rotor radius, air density, gearbox ratio, tower fore-aft damping, generator efficiency,
#: tower side-side damping, torque-reaction switch (1: the drivetrain reacts on the nacelle),
#: linear-damping reference height z_B, any-linear-damping flag, any-locked-DOF flag, axial end-drag
#: factor ½ρC_d,end A_end (kg/m; 0 without a free heave coordinate).
AP_NAMES = ('R', 'rho_air', 'N_gear', 'c_t', 'eta_gen', 'c_ts', 'torque_reaction', 'z_B', 'has_B',
            'has_locked', 'k_end')
#: strips tuple: rotor table (tsr grid, pitch grid, cp, ct), the hydrodynamic arrays in one float
#: vector ``hydro`` (HYDRO_FIELDS) and the integer ``layout`` (LAYOUT_FIELDS, then the output channel
#: of each state entry).  Few arrays: each costs time when Python calls a kernel.
STRIPS_FIELDS = ('tsr', 'pitch', 'cp', 'ct', 'hydro', 'layout')
#: hydro = [Morison strips: z (n_s), drag factor ½ρC_D D dz (n_s), inertia factor ρ(1+C_a)A dz (n_s);
#: Froude-Krylov pressure points: z (n_p), signed area (n_p); linear damping matrix B (36, row major,
#: platform axes about z_B); free-DOF mask (n: 1 free, 0 locked)]
HYDRO_FIELDS = ('strip_z', 'strip_kd', 'strip_ki', 'pressure_z', 'pressure_area', 'B', 'free')
LAYOUT_FIELDS = ('n_dof', 'i_fore_aft', 'i_side_side', 'i_azimuth', 'n_channels', 'n_strips', 'n_pressure')


def _ch(name, unit, desc):
    return (name, unit, desc)


#: Output channels of the 4-DOF model: (name, unit, description).  The 9-DOF model has these,
#: in the same order and meaning, followed by CHANNELS_9DOF_EXTRA.
CHANNELS = (
    _ch('time', 's', 'simulation time'),
    _ch('wind', 'm/s', 'rotor-effective wind speed'),
    _ch('surge', 'm', 'platform surge x_p (MSL reference point)'),
    _ch('pitch', 'rad', 'platform pitch beta_p'),
    _ch('tower_top', 'm', 'tower-top displacement x_t in platform coordinates'),
    _ch('azimuth', 'rad', 'rotor azimuth phi'),
    _ch('surge_velocity', 'm/s', 'd x_p / dt'),
    _ch('pitch_velocity', 'rad/s', 'd beta_p / dt'),
    _ch('tower_top_velocity', 'm/s', 'd x_t / dt'),
    _ch('rotor_speed', 'rad/s', 'rotor speed d phi / dt'),
    _ch('gen_speed', 'rad/s', 'generator speed (HSS)'),
    _ch('blade_pitch', 'rad', 'collective blade pitch (applied)'),
    _ch('gen_torque', 'N m', 'generator torque (HSS, applied)'),
    _ch('thrust', 'N', 'aerodynamic thrust'),
    _ch('aero_torque', 'N m', 'aerodynamic torque (LSS)'),
    _ch('aero_power', 'W', 'aerodynamic power'),
    _ch('gen_power', 'W', 'electrical power (generator efficiency applied)'),
    _ch('tower_base_moment', 'N m', 'tower-base fore-aft bending moment'),
    _ch('v_rel', 'm/s', 'relative rotor-effective wind speed'),
    _ch('tsr', '-', 'tip-speed ratio'),
    _ch('cp', '-', 'power coefficient'),
    _ch('ct', '-', 'thrust coefficient'),
    _ch('tower_top_abs', 'm', 'absolute tower-top displacement x_t,isys (eq. 13)'),
    _ch('nacelle_velocity', 'm/s', 'absolute fore-aft velocity of the tower top'),
)
CHANNELS_9DOF_EXTRA = (
    _ch('sway', 'm', 'platform sway (MSL reference point)'),
    _ch('heave', 'm', 'platform heave (MSL reference point)'),
    _ch('roll', 'rad', 'platform roll'),
    _ch('yaw', 'rad', 'platform yaw'),
    _ch('tower_top_ss', 'm', 'tower-top side-side displacement y_t in platform coordinates'),
    _ch('sway_velocity', 'm/s', 'd sway / dt'),
    _ch('heave_velocity', 'm/s', 'd heave / dt'),
    _ch('roll_velocity', 'rad/s', 'd roll / dt'),
    _ch('yaw_velocity', 'rad/s', 'd yaw / dt'),
    _ch('tower_top_ss_velocity', 'm/s', 'd y_t / dt'),
    _ch('tower_base_moment_ss', 'N m', 'tower-base side-side bending moment'),
    _ch('keel_fk_force', 'N', 'vertical Froude-Krylov force of the incident wave on the hull (keel, tapers)'),
    _ch('tower_top_abs_y', 'm', 'absolute side-side (y) position of the tower top'),
    _ch('nacelle_velocity_y', 'm/s', 'absolute side-side (y) velocity of the tower top'),
)
CHANNEL_INDEX = {name: i for i, (name, _, _) in enumerate(CHANNELS)}
CHANNELS_9DOF = CHANNELS + CHANNELS_9DOF_EXTRA
MODEL_CHANNELS = {'4dof': CHANNELS, '9dof': CHANNELS_9DOF}


def line_channels(n_lines: int) -> tuple:
    """The channels a model with catenary mooring lines has after its model's (MODEL_CHANNELS): the fairlead
    tension of each line (fwt_sim.mooring), in the order of the platform file's ``mooring.lines``."""
    return tuple(_ch(f'fairlead_tension_{i + 1}', 'N', f'fairlead tension of mooring line {i + 1} (catenary)')
                 for i in range(n_lines))

#: Output channel of each coordinate (position, velocity), by coordinate name.
_STATE_CHANNELS = {
    'platform_surge': ('surge', 'surge_velocity'), 'platform_sway': ('sway', 'sway_velocity'),
    'platform_heave': ('heave', 'heave_velocity'), 'platform_roll': ('roll', 'roll_velocity'),
    'platform_pitch': ('pitch', 'pitch_velocity'), 'platform_yaw': ('yaw', 'yaw_velocity'),
    'tower_top_fore_aft': ('tower_top', 'tower_top_velocity'),
    'tower_top_side_side': ('tower_top_ss', 'tower_top_ss_velocity'),
    'rotor_azimuth': ('azimuth', 'rotor_speed'),
}
_N_AUX = 8   # thrust, torque, power, v_rel, tsr, cp, ct, Froude-Krylov force
_MOOR_HEAD = 13   # fwt_sim.mooring.N_HEAD
_MAX_LINES = 12   # fwt_sim.mooring.MAX_LINES: aux[_N_AUX + 6 + l] holds line l's fairlead tension


@numba.njit(cache=True, inline='always')
def _eval(q, u, p, M, f, k):
    if q.shape[0] == 4:
        _eom4.evaluate(q, u, p, M, f, k)
    else:
        _eom9.evaluate(q, u, p, M, f, k)


@numba.njit(cache=True)
def _okin(q, u, p, k):
    if q.shape[0] == 4:
        _eom4.output_kinematics(q, u, p, k)
    else:
        _eom9.output_kinematics(q, u, p, k)


@numba.njit(cache=True, inline='always')
def _solve(M, b, hy, ofree, locked, out):
    """Solve M out = b for the symmetric positive-definite M (LDLᵀ, the lower triangle of M is
    overwritten with L and D; b is overwritten).

    Locked coordinates (hy[ofree + i] == 0, when ``locked``) get zero acceleration: their rows and
    columns are replaced by the identity, which leaves the principal sub-block of the free ones.
    Without locked coordinates the generated straight-line solve of the model (_eom4/_eom9.solve, fwt_sim/derive.py)
    does the same operations in the same order, without the loops and the structural zeros of M: the same
    floats in about half the time (bench/profile_step.py).
    """
    n = b.shape[0]
    if not locked:
        if n == 9:
            _eom9.solve(M, b, out)
            return
        if n == 4:
            _eom4.solve(M, b, out)
            return
    if locked:
        for i in range(n):
            if hy[ofree + i] == 0.0:
                for j in range(n):
                    M[i, j] = 0.0
                    M[j, i] = 0.0
                M[i, i] = 1.0
                b[i] = 0.0
    # M = L D Lᵀ: L strictly lower in M[i, j] (i > j), D on the diagonal; out used as scratch
    for j in range(n):
        d = M[j, j]
        for k in range(j):
            out[k] = M[j, k] * M[k, k]          # L[j, k] d_k
            d -= M[j, k] * out[k]
        M[j, j] = d
        inv = 1.0 / d
        for i in range(j + 1, n):
            s = M[i, j]
            for k in range(j):
                s -= M[i, k] * out[k]
            M[i, j] = s * inv
    for i in range(n):                           # L y = b
        s = b[i]
        for k in range(i):
            s -= M[i, k] * b[k]
        b[i] = s
    for i in range(n - 1, -1, -1):               # D Lᵀ x = y
        s = b[i] * (1.0 / M[i, i])             # y_i r_i, as the generated solve
        for k in range(i + 1, n):
            s -= M[k, i] * out[k]
        out[i] = s


@numba.njit(cache=True, inline='always')
def _hermite(hy, o, nx, nz, x0, rhx, z0, rhz, X, Z):
    """(H, V) of a mooring-line table at hy[o:] (fwt_sim.mooring.cell_coefficients: per cell the power-basis
    coefficients of the bicubic Hermite interpolant, 16 for H then 16 for V) at span X, height Z; X, Z clamped
    to the grid (nx × nz points from (x0, z0), steps 1/rhx, 1/rhz: the header's reciprocals, no division)."""
    u = min(max((X - x0) * rhx, 0.0), nx - 1.0)
    v = min(max((Z - z0) * rhz, 0.0), nz - 1.0)
    i = min(int(u), nx - 2)
    j = min(int(v), nz - 2)
    s = u - i
    t = v - j
    c = o + 32 * (i * (nz - 1) + j)
    # the cell's coefficients as a view: numba then indexes with constants, which need no check for negative
    # indices (hy[c + k] tests c + k < 0 for each of the 32; a borrowed hy makes the view free of reference counts)
    e = hy[c:c + 32]
    # Estrin's scheme (pairs, then the squares) rather than Horner: the same polynomial in half the dependent
    # multiply-adds (the lookup's latency is what a right-hand side waits for)
    t2 = t * t
    s2 = s * s
    p0 = (e[0] + e[1] * t) + t2 * (e[2] + e[3] * t)
    p1 = (e[4] + e[5] * t) + t2 * (e[6] + e[7] * t)
    p2 = (e[8] + e[9] * t) + t2 * (e[10] + e[11] * t)
    p3 = (e[12] + e[13] * t) + t2 * (e[14] + e[15] * t)
    r0 = (p0 + p1 * s) + s2 * (p2 + p3 * s)
    p0 = (e[16] + e[17] * t) + t2 * (e[18] + e[19] * t)
    p1 = (e[20] + e[21] * t) + t2 * (e[22] + e[23] * t)
    p2 = (e[24] + e[25] * t) + t2 * (e[26] + e[27] * t)
    p3 = (e[28] + e[29] * t) + t2 * (e[30] + e[31] * t)
    r1 = (p0 + p1 * s) + s2 * (p2 + p3 * s)
    return r0, r1


@numba.njit(cache=True, inline='always')
def _line_force(hy, om, ln, nx, nz, x0, rhx, z0, rhz, ox, oy, oz, a1x, a1y, a1z, a2x, a2y, a2z, a3x, a3y, a3z):
    """Force (world axes, N) of catenary line ln (the mooring block at hy[om:], fwt_sim.mooring.pack) on its
    fairlead, the fairlead's lever from O (m) and the line's (H, V) there (N), for
    the platform at O = (ox, oy, oz) with body axes a1, a2, a3: the line's table (grid nx, nz, x0, rhx, z0, rhz
    from the block's header, read once by the caller) at the fairlead's exact span and height."""
    b = om + _MOOR_HEAD + 7 * ln
    ld = hy[b:b + 7]                                  # a view: constant indices (see _hermite)
    rbx, rby, rbz = ld[3], ld[4], ld[5]
    dx = rbx * a1x + rby * a2x + rbz * a3x          # fairlead from O, world axes
    dy = rbx * a1y + rby * a2y + rbz * a3y
    dz = rbx * a1z + rby * a2z + rbz * a3z
    ex = ox + dx - ld[0]
    ey = oy + dy - ld[1]
    X = math.sqrt(ex * ex + ey * ey)
    Z = oz + dz - ld[2]
    rX = 1.0 / X          # the horizontal direction: divided while the table is read, not after
    cx = ex * rX
    cy = ey * rX
    H, V = _hermite(hy, om + int(ld[6]), nx, nz, x0, rhx, z0, rhz, X, Z)
    return -H * cx, -H * cy, -V, dx, dy, dz, H, V


@numba.njit(cache=True)
def _tensions_at(x, hy, om, out, nb):
    """Fairlead tensions into out[nb:] at state x from the pose alone (z-y-x Tait-Bryan angles, as derive.py:
    R = R_z(yaw) R_y(pitch) R_x(roll); test_mooring checks them against the loads' own kinematics).  Scalars
    only: a list here (numba allocates it on the heap) cost more than the three lines' tables."""
    i0, i1, i2 = int(hy[om + 7]), int(hy[om + 8]), int(hy[om + 9])
    i3, i4, i5 = int(hy[om + 10]), int(hy[om + 11]), int(hy[om + 12])
    ox = x[i0] if i0 >= 0 else 0.0
    oy = x[i1] if i1 >= 0 else 0.0
    oz = x[i2] if i2 >= 0 else 0.0
    roll = x[i3] if i3 >= 0 else 0.0
    pitch = x[i4] if i4 >= 0 else 0.0
    yaw = x[i5] if i5 >= 0 else 0.0
    cf, sf = math.cos(roll), math.sin(roll)
    ct, st = math.cos(pitch), math.sin(pitch)
    cp, sp = math.cos(yaw), math.sin(yaw)
    a1x, a1y, a1z = cp * ct, sp * ct, -st
    a2x, a2y, a2z = cp * st * sf - sp * cf, sp * st * sf + cp * cf, ct * sf
    a3x, a3y, a3z = cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf
    nx, nz = int(hy[om + 1]), int(hy[om + 2])
    x0, rhx, z0, rhz = hy[om + 3], hy[om + 4], hy[om + 5], hy[om + 6]
    for ln in range(int(hy[om])):
        r = _line_force(hy, om, ln, nx, nz, x0, rhx, z0, rhz, ox, oy, oz,
                        a1x, a1y, a1z, a2x, a2y, a2z, a3x, a3y, a3z)
        out[nb + ln] = math.sqrt(r[6] * r[6] + r[7] * r[7])


@numba.njit(cache=True, fastmath={'reassoc'})
def _strip_sums(fs, hy, ns):
    """Σ_j dF_j and Σ_j z_j dF_j of the Morison strip forces fs = [fx, fy, fz] (N) at heights hy[:ns] (m).

    The sums may be reassociated (``reassoc``): the compiler sums in vector lanes, in an order fixed by the
    compiled code (the same for every call), at rounding level from the sequential order.
    """
    Fx = 0.0
    Fy = 0.0
    Fz = 0.0
    Sx = 0.0
    Sy = 0.0
    Sz = 0.0
    for j in range(ns):
        z = hy[j]
        fx = fs[j]
        fy = fs[ns + j]
        fz = fs[2 * ns + j]
        Fx += fx
        Fy += fy
        Fz += fz
        Sx += z * fx
        Sy += z * fy
        Sz += z * fz
    return Fx, Fy, Fz, Sx, Sy, Sz


@numba.njit(cache=True, inline='always')
def _loads(x, p, ap, strips, v_wind, pitch, gen_torque, w0, w1, alpha, M, f, k, Q, aux, fs):
    """M, and the total generalized force Q = f + applied loads at state x (aux: see _N_AUX; fs: scratch
    of 3 n_strips floats).

    The wave vector is w0 + alpha (w1 − w0) (linear in time over the control interval).
    """
    tsr_grid, pitch_grid, cp_tab, ct_tab, hy, lay = strips
    n = lay[0]
    ns = lay[5]
    npk = lay[6]
    # offsets in hy (HYDRO_FIELDS); indexing instead of slicing: a view costs reference counting
    okd = ns
    oki = 2 * ns
    opa = 3 * ns + npk
    ob = 3 * ns + 2 * npk
    q = x[:n]
    u = x[n:]
    _eval(q, u, p, M, f, k)
    i_fa, i_ss, i_az = lay[1], lay[2], lay[3]
    # --- rotor -------------------------------------------------------------------------------
    v_rel = v_wind * k[15] - k[18]
    thrust, torque, power, tsr, cp, ct = rotor_loads(v_rel, u[i_az], pitch, ap[0], ap[1],
                                                     tsr_grid, pitch_grid, cp_tab, ct_tab)
    react = ap[6]
    g0 = _NK
    h0 = _NK + n
    for i in range(n):
        h = k[h0 + i] if i == i_az else react * k[h0 + i]
        Q[i] = f[i] + thrust * k[g0 + i] + torque * h
    Q[i_az] -= ap[2] * gen_torque
    Q[i_fa] -= ap[3] * u[i_fa]
    if i_ss >= 0:
        Q[i_ss] -= ap[5] * u[i_ss]
    # --- hydrodynamics: a wrench (F, Mo) at O, world axes --------------------------------------
    a1x, a1y, a1z = k[0], k[1], k[2]
    a2x, a2y, a2z = k[3], k[4], k[5]
    a3x, a3y, a3z = k[6], k[7], k[8]
    vx, vy, vz = k[9], k[10], k[11]
    wx, wy, wz = k[12], k[13], k[14]
    # velocity of the axis point at height z: v_O + z (ω × a3); ω × a3 is normal to the axis, so
    # the normal relative velocity is u hn − vn − z b with hn, vn the normal parts of the heading
    # and of v_O
    bx = wy * a3z - wz * a3y
    by = wz * a3x - wx * a3z
    bz = wx * a3y - wy * a3x
    ch = w0[0] + alpha * (w1[0] - w0[0])
    sh = w0[1] + alpha * (w1[1] - w0[1])
    ha = ch * a3x + sh * a3y
    hnx = ch - ha * a3x
    hny = sh - ha * a3y
    hnz = -ha * a3z
    va = vx * a3x + vy * a3y + vz * a3z
    vnx = vx - va * a3x
    vny = vy - va * a3y
    vnz = vz - va * a3z
    # pass 1, per strip (vectorizable): the strip force, into fs = [fx, fy, fz]
    for j in range(ns):
        z = hy[j]
        uw = w0[2 + j] + alpha * (w1[2 + j] - w0[2 + j])
        aw = w0[2 + ns + j] + alpha * (w1[2 + ns + j] - w0[2 + ns + j])
        rx = uw * hnx - vnx - z * bx
        ry = uw * hny - vny - z * by
        rz = uw * hnz - vnz - z * bz
        d = hy[okd + j] * math.sqrt(rx * rx + ry * ry + rz * rz)
        c = hy[oki + j] * aw
        fs[j] = d * rx + c * hnx
        fs[ns + j] = d * ry + c * hny
        fs[2 * ns + j] = d * rz + c * hnz
    # pass 2: the sums Σ dF and Σ z dF (vectorized: see _strip_sums)
    Fx, Fy, Fz, Sx, Sy, Sz = _strip_sums(fs, hy, ns)
    # moment about O of the strip forces: a3 × Σ z dF
    Mx = a3y * Sz - a3z * Sy
    My = a3z * Sx - a3x * Sz
    Mz = a3x * Sy - a3y * Sx
    # vertical Froude-Krylov force along the hull axis (no moment about O)
    o = 2 + 2 * ns
    fk = 0.0
    for j in range(npk):
        fk += hy[opa + j] * (w0[o + j] + alpha * (w1[o + j] - w0[o + j]))
    Fx += fk * a3x
    Fy += fk * a3y
    Fz += fk * a3z
    if ap[10] != 0.0:
        # axial end drag: every point of the axis moves along it at va (ω × a3 is normal to the axis);
        # the faces are on the axis, so no moment about O
        fa = -ap[10] * abs(va) * va
        Fx += fa * a3x
        Fy += fa * a3y
        Fz += fa * a3z
    if ap[8] != 0.0:
        # linear damping about z_B in platform axes
        zb = ap[7]
        px = vx + zb * bx
        py = vy + zb * by
        pz_ = vz + zb * bz
        nu0 = a1x * px + a1y * py + a1z * pz_
        nu1 = a2x * px + a2y * py + a2z * pz_
        nu2 = a3x * px + a3y * py + a3z * pz_
        nu3 = a1x * wx + a1y * wy + a1z * wz
        nu4 = a2x * wx + a2y * wy + a2z * wz
        nu5 = a3x * wx + a3y * wy + a3z * wz
        for r in range(6):
            o6 = ob + 6 * r
            aux[_N_AUX + r] = -(hy[o6] * nu0 + hy[o6 + 1] * nu1 + hy[o6 + 2] * nu2 + hy[o6 + 3] * nu3
                                + hy[o6 + 4] * nu4 + hy[o6 + 5] * nu5)
        b0, b1, b2 = aux[_N_AUX], aux[_N_AUX + 1], aux[_N_AUX + 2]
        b3, b4, b5 = aux[_N_AUX + 3], aux[_N_AUX + 4], aux[_N_AUX + 5]
        gx = a1x * b0 + a2x * b1 + a3x * b2
        gy = a1y * b0 + a2y * b1 + a3y * b2
        gz = a1z * b0 + a2z * b1 + a3z * b2
        Fx += gx
        Fy += gy
        Fz += gz
        Mx += a1x * b3 + a2x * b4 + a3x * b5 + zb * (a3y * gz - a3z * gy)
        My += a1y * b3 + a2y * b4 + a3y * b5 + zb * (a3z * gx - a3x * gz)
        Mz += a1z * b3 + a2z * b4 + a3z * b5 + zb * (a3x * gy - a3y * gx)
    if hy.shape[0] > ob + 36 + n:
        # catenary mooring lines (fwt_sim.mooring): tabulated fairlead tension at the exact fairlead position
        om = ob + 36 + n
        i0, i1, i2 = int(hy[om + 7]), int(hy[om + 8]), int(hy[om + 9])
        ox = q[i0] if i0 >= 0 else 0.0
        oy = q[i1] if i1 >= 0 else 0.0
        oz = q[i2] if i2 >= 0 else 0.0
        nx, nz = int(hy[om + 1]), int(hy[om + 2])
        x0, rhx, z0, rhz = hy[om + 3], hy[om + 4], hy[om + 5], hy[om + 6]
        # the tensions only where the scratch holds them (_line_tensions'); the loop's work array has no room
        keep = aux.shape[0] > _N_AUX + 6
        for ln in range(int(hy[om])):
            fx, fy, fz, dx, dy, dz, H, V = _line_force(hy, om, ln, nx, nz, x0, rhx, z0, rhz,
                                                       ox, oy, oz, a1x, a1y, a1z, a2x, a2y, a2z, a3x, a3y, a3z)
            Fx += fx
            Fy += fy
            Fz += fz
            Mx += dy * fz - dz * fy
            My += dz * fx - dx * fz
            Mz += dx * fy - dy * fx
            if keep:
                aux[_N_AUX + 6 + ln] = math.sqrt(H * H + V * V)
    jo = _NK + 2 * n
    jw = _NK + 5 * n
    for i in range(n):
        Q[i] += (k[jo + i] * Fx + k[jo + n + i] * Fy + k[jo + 2 * n + i] * Fz
                 + k[jw + i] * Mx + k[jw + n + i] * My + k[jw + 2 * n + i] * Mz)
    aux[0] = thrust
    aux[1] = torque
    aux[2] = power
    aux[3] = v_rel
    aux[4] = tsr
    aux[5] = cp
    aux[6] = ct
    aux[7] = fk


@numba.njit(cache=True)
def _scratch(n, ns):
    """The scratch arrays of a right-hand side: M, f, k, Q, aux, fs (3 n_strips), acc."""
    return (np.empty((n, n)), np.empty(n), np.empty(_NK + 8 * n), np.empty(n), np.empty(_N_AUX + 6 + _MAX_LINES),
            np.empty(3 * ns), np.empty(n))


@numba.njit(cache=True)
def work_size(n_state, n_strips):
    """Floats of the work array of advance_in (state of n_state floats, n_strips strips)."""
    n = n_state // 2
    return 3 * n + (_NK + 8 * n) + (_N_AUX + 6) + 3 * n_strips + 5 * n_state


@numba.njit(cache=True)
def _carve(work, n, ns):
    """(f, k, Q, aux, fs, acc, buf): consecutive pieces of the work array (views: borrowed if work is)."""
    o = 0
    f = work[o:o + n]
    o += n
    k = work[o:o + _NK + 8 * n]
    o += _NK + 8 * n
    Q = work[o:o + n]
    o += n
    aux = work[o:o + _N_AUX + 6]
    o += _N_AUX + 6
    fs = work[o:o + 3 * ns]
    o += 3 * ns
    acc = work[o:o + n]
    o += n
    buf = work[o:o + 10 * n]
    return f, k, Q, aux, fs, acc, buf


@numba.njit(cache=True, inline='always')
def _rhs(x, p, ap, strips, v_wind, pitch, gen_torque, w0, w1, alpha, M, f, k, Q, aux, fs, acc, dx):
    """State derivative dx = [q̇, q̈] (eq. 7) into dx; M ... acc: scratch from _scratch (no allocation here)."""
    lay = strips[5]
    n = lay[0]
    _loads(x, p, ap, strips, v_wind, pitch, gen_torque, w0, w1, alpha, M, f, k, Q, aux, fs)
    _solve(M, Q, strips[4], 3 * lay[5] + 2 * lay[6] + 36, ap[9] != 0.0, acc)
    for i in range(n):
        dx[i] = x[n + i]
        dx[n + i] = acc[i]


@numba.njit(cache=True)
def derivatives(x, p, ap, strips, v_wind, pitch, gen_torque, w, dx):
    """State derivative dx = [q̇, q̈] (eq. 7) with the wave vector w."""
    lay = strips[5]
    M, f, k, Q, aux, fs, acc = _scratch(lay[0], lay[5])
    _rhs(x, p, ap, strips, v_wind, pitch, gen_torque, w, w, 0.0, M, f, k, Q, aux, fs, acc, dx)


@numba.njit(cache=True)
def advance(x, p, ap, strips, dt, n_sub, v0, v1, pitch, gen_torque, w0, w1):
    """Integrate over one control interval of length dt with n_sub classical RK4 steps.

    The wind and the wave vector vary linearly from their values at the start (v0, w0) to those
    at the end (v1, w1) of the interval; pitch and generator torque are held (zero-order hold of
    the controller output).  Returns the new state.  (advance_in with its work arrays allocated here.)
    """
    ns = x.shape[0]
    M_ = np.empty((ns // 2, ns // 2))
    work_ = np.empty(work_size(ns, strips[5][5]))
    xs = np.empty(ns)
    # borrowed views (fwt_sim.borrowed): the arrays live until the hold below
    advance_in(borrow(x), borrow(p), borrow(ap), (borrow(strips[0]), borrow(strips[1]), borrow(strips[2]),
                                                  borrow(strips[3]), borrow(strips[4]), borrow(strips[5])),
               dt, n_sub, v0, v1, pitch, gen_torque, borrow(w0), borrow(w1), borrow(M_), borrow(work_), borrow(xs))
    hold(M_, work_)
    return xs


@numba.njit(cache=True)
def advance_in(x, p, ap, strips, dt, n_sub, v0, v1, pitch, gen_torque, w0, w1, M, work, xs):
    """advance() into xs (the new state; must not be x), with the caller's work arrays: M (n × n) and work
    (work_size floats).  Called with borrowed views of every array (fwt_sim.borrowed): numba then counts no
    references in the 4 n_sub right-hand sides (two atomic instructions per array and call otherwise, a third
    of the time of a 4-DOF step), and the closed loop allocates the work arrays once per block, not per step.
    """
    ns = x.shape[0]
    f, k, Q, aux, fs, acc, buf = _carve(work, ns // 2, strips[5][5])
    for i in range(ns):
        xs[i] = x[i]
    h = dt / n_sub
    xin = buf[4 * ns:]
    for s in range(n_sub):
        # the four stages of classical RK4 with one call site of the (inlined) right-hand side: stage r is
        # evaluated at xs + c_r h k_(r-1), c = (0, 1/2, 1/2, 1), into buf[r ns:(r + 1) ns]
        for r in range(4):
            if r == 0:
                a = s / n_sub
                for i in range(ns):
                    xin[i] = xs[i]
            else:
                c = 1.0 if r == 3 else 0.5
                a = (s + c) / n_sub
                ch = c * h
                for i in range(ns):
                    xin[i] = xs[i] + ch * buf[(r - 1) * ns + i]
            _rhs(xin, p, ap, strips, v0 + (v1 - v0) * a, pitch, gen_torque, w0, w1, a, M, f, k, Q, aux, fs, acc,
                 buf[r * ns:(r + 1) * ns])
        for i in range(ns):
            xs[i] += h / 6.0 * (buf[i] + 2.0 * buf[ns + i] + 2.0 * buf[2 * ns + i] + buf[3 * ns + i])


@numba.njit(cache=True)
def outputs(t, x, p, ap, strips, v_wind, pitch, gen_torque, w, out):
    """Fill the channel vector ``out`` (Model.channels) at state x (outputs_k after nacelle_motion)."""
    n = strips[5][0]
    k_ = np.empty(_NK + 8 * n)
    k, x, p = borrow(k_), borrow(x), borrow(p)      # borrowed views: see advance
    nacelle_motion(x, p, k)
    outputs_k(t, x, p, borrow(ap), (borrow(strips[0]), borrow(strips[1]), borrow(strips[2]), borrow(strips[3]),
                                    borrow(strips[4]), borrow(strips[5])),
              v_wind, pitch, gen_torque, borrow(w), borrow(out), k)
    hold(k_)


@numba.njit(cache=True)
def outputs_k(t, x, p, ap, strips, v_wind, pitch, gen_torque, w, out, k):
    """outputs() with k holding the output kinematics at x (``nacelle_motion(x, p, k)`` computes them: the
    compiled loop's sensors have done so at the same state).

    The channels need the rotor loads, the Froude-Krylov force and the tower-top motion, not M, f or the Morison
    strips: the loads are those of _loads at the same state and inputs (the same formulas; the kinematics of
    derive.OUTPUT_KIN come from their own generated function, equal up to rounding).
    """
    tsr_grid, pitch_grid, cp_tab, ct_tab, hy, lay = strips
    n = lay[0]
    ns = lay[5]
    npk = lay[6]
    v_rel = v_wind * k[15] - k[18]
    thrust, torque, power, tsr, cp, ct = rotor_loads(v_rel, x[n + lay[3]], pitch, ap[0], ap[1],
                                                     tsr_grid, pitch_grid, cp_tab, ct_tab)
    opa = 3 * ns + npk
    o = 2 + 2 * ns
    fk = 0.0
    for j in range(npk):
        fk += hy[opa + j] * w[o + j]
    aux = (thrust, torque, power, v_rel, tsr, cp, ct, fk)
    i_fa, i_ss, i_az = lay[1], lay[2], lay[3]
    L = p[_P_L]
    s = x[i_fa] / L
    sy = x[i_ss] / L if i_ss >= 0 else 0.0
    cos_a = math.sqrt(1.0 - s * s - sy * sy)
    out[0] = t
    out[1] = v_wind
    for i in range(2 * n):
        out[lay[7 + i]] = x[i]
    omega = x[n + i_az]
    out[10] = omega * ap[2]
    out[11] = pitch
    out[12] = gen_torque
    out[13] = aux[0]
    out[14] = aux[1]
    out[15] = aux[2]
    out[16] = gen_torque * omega * ap[2] * ap[4]
    out[17] = L * cos_a * (p[_P_KT] * x[i_fa] + ap[3] * x[n + i_fa])
    out[18] = aux[3]
    out[19] = aux[4]
    out[20] = aux[5]
    out[21] = aux[6]
    out[22] = k[_K_XTOP]
    out[23] = k[_K_XDTOP]
    nb = 24
    if i_ss >= 0:
        nb = 38
        out[34] = L * cos_a * (p[_P_KTS] * x[i_ss] + ap[5] * x[n + i_ss])
        out[35] = aux[7]
        out[36] = k[_K_YTOP]
        out[37] = k[_K_YDTOP]
    if lay[4] > nb:                              # catenary lines: fairlead tensions (line_channels)
        _tensions_at(x, hy, 3 * ns + 2 * npk + 36 + n, out, nb)


@numba.njit(cache=True)
def _line_tensions(x, p, ap, strips, v_wind, pitch, gen_torque, w):
    lay = strips[5]
    M, f, k, Q, aux, fs, acc = _scratch(lay[0], lay[5])
    _loads(x, p, ap, strips, v_wind, pitch, gen_torque, w, w, 0.0, M, f, k, Q, aux, fs)
    return Q, aux[_N_AUX + 6:]


@numba.njit(cache=True)
def nacelle_motion(x, p, k):
    """(absolute fore-aft tower-top position m, velocity m/s), kinematics only; k: N_KIN work floats, of which
    the entries derive.OUTPUT_KIN are set (the output kinematics)."""
    n = x.shape[0] // 2
    _okin(x[:n], x[n:], p, k)
    return k[_K_XTOP], k[_K_XDTOP]


_P_L = _eom4.PARAM_NAMES.index('L_t')
_P_KT = _eom4.PARAM_NAMES.index('k_t')
_P_KTS = _eom4.PARAM_NAMES.index('k_ts')
_K_XTOP = _K['x_top']
_K_XDTOP = _K['xd_top']
_K_YTOP = _K['y_top']
_K_YDTOP = _K['yd_top']


def _eom_module(model: str):
    return _eom4 if model == '4dof' else _eom9_module() if model == '9dof' else {}[model]


def _eom9_module():
    """fwt_sim._eom9, imported on first use (a 4-DOF run that loads its kernels from numba's cache needs none of
    its 1400 lines), or before numba compiles anything: the kernels above name it."""
    global _eom9
    from . import _eom9
    return _eom9


class _Eom9BeforeCompile(_numba_event.Listener):
    def on_start(self, event):
        if '_eom9' not in globals():
            _eom9_module()

    def on_end(self, event):
        pass


_numba_event.register('numba:compile', _Eom9BeforeCompile())


@dataclass
class Model:
    """A floating turbine ready to integrate: packed parameters and compiled kernels.

    Build it with :func:`build_model`.  All quantities SI.
    """

    turbine: object
    platform: object
    p: np.ndarray            # EOM parameter vector: derive.PARAM_NAMES, then the generated DERIVED_NAMES
    ap: np.ndarray           # AP_NAMES
    strips: tuple            # STRIPS_FIELDS
    system_mass: float
    system_cm_z: float
    tower_damping: float
    tower_fixed_base_omega: float
    model: str = '4dof'
    tower_damping_ss: float = 0.0
    tower_fixed_base_omega_ss: float = 0.0
    locked: tuple = ()
    water_rho_g: float = 1025.0 * 9.80665
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def variant(self) -> dict:
        """The model variant really used (fwt_sim.variant): degrees of freedom, added-mass model and, for catenary
        lines, ``mooring: catenary``."""
        v = {'model': self.model, 'added_mass': self.platform.added_mass_model}
        moor = getattr(self.platform, 'mooring_model', 'linear')
        if moor != 'linear':       # absent = linear: the files written before catenary lines existed stay valid
            v['mooring'] = moor
        return v

    @property
    def dof_names(self) -> tuple:
        """Names of the generalized coordinates q, in state order (x = [q, q̇])."""
        return _eom_module(self.model).DOF_NAMES

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    @property
    def n_state(self) -> int:
        return 2 * self.n_dof

    def dof(self, name: str) -> int:
        """State index of the coordinate ``name`` (its velocity is at n_dof + index)."""
        return self.dof_names.index(name)

    @property
    def channels(self) -> tuple:
        """Output channels (name, unit, description) of this model, in order (with catenary lines, their
        fairlead tensions last: line_channels)."""
        return self._channels

    @property
    def channel_index(self) -> dict:
        return self._channel_index

    @property
    def channel_names(self) -> list:
        return [c[0] for c in self.channels]

    def param(self, name: str) -> float:
        return float(self.p[_eom4.PARAM_NAMES.index(name)])

    @property
    def gearbox_ratio(self) -> float:
        return float(self.ap[2])

    @property
    def n_strips(self) -> int:
        return int(self.strips[5][5])

    @property
    def n_pressure(self) -> int:
        return int(self.strips[5][6])

    def hydro(self, name: str) -> np.ndarray:
        """A field of the hydro array (HYDRO_FIELDS) of the kernels, as a view."""
        ns, npk, n = self.n_strips, self.n_pressure, self.n_dof
        sizes = {'strip_z': ns, 'strip_kd': ns, 'strip_ki': ns, 'pressure_z': npk, 'pressure_area': npk,
                 'B': 36, 'free': n}
        o = 0
        for f in HYDRO_FIELDS:
            if f == name:
                return self.strips[4][o:o + sizes[f]]
            o += sizes[f]
        raise KeyError(name)

    @property
    def strip_z(self) -> np.ndarray:
        return self.hydro('strip_z')

    @property
    def pressure_z(self) -> np.ndarray:
        return self.hydro('pressure_z')

    @property
    def wave_size(self) -> int:
        """Length of the wave vector w (see the module docstring)."""
        return 2 + 2 * self.n_strips + self.n_pressure

    @property
    def still_water(self) -> np.ndarray:
        """The wave vector of still water (heading along +x)."""
        return self._still

    def __post_init__(self):
        self._still = np.zeros(2 + 2 * self.n_strips + self.n_pressure)
        self._still[0] = 1.0
        self._kin = np.empty(_eom_module(self.model).N_KIN)
        self._channels = MODEL_CHANNELS[self.model] + line_channels(self.n_lines)
        self._channel_index = {name: i for i, (name, _, _) in enumerate(self.channels)}

    def wave_vector(self, uw=None, aw=None, pk=None, heading: float = 0.0) -> np.ndarray:
        """Pack water velocity/acceleration at the strips and dynamic pressure (default zero)."""
        w = self._still.copy()
        w[0], w[1] = math.cos(heading), math.sin(heading)
        ns = self.n_strips
        if uw is not None:
            w[2:2 + ns] = uw
        if aw is not None:
            w[2 + ns:2 + 2 * ns] = aw
        if pk is not None:
            w[2 + 2 * ns:] = pk
        return w

    def derivatives(self, x, wind: float, pitch: float, gen_torque: float,
                    uw=None, aw=None, pk=None, heading: float = 0.0) -> np.ndarray:
        """State derivative; uw, aw: water velocity and acceleration at the strips along the heading,
        pk: dynamic pressure at the pressure points (default still water)."""
        dx = np.empty(self.n_state)
        w = self._still if uw is None and aw is None and pk is None and heading == 0.0 else \
            self.wave_vector(uw, aw, pk, heading)
        derivatives(np.asarray(x, dtype=float), self.p, self.ap, self.strips, float(wind),
                    float(pitch), float(gen_torque), w, dx)
        return dx

    def advance(self, x, dt: float, n_sub: int, v0: float, v1: float, pitch: float,
                gen_torque: float, waves=None) -> np.ndarray:
        """One control interval; waves = (w0, w1) wave vectors at its ends, or None (still water)."""
        if waves is None:
            w = self._still
            return advance(x, self.p, self.ap, self.strips, dt, n_sub, v0, v1, pitch, gen_torque, w, w)
        return advance(x, self.p, self.ap, self.strips, dt, n_sub, v0, v1, pitch, gen_torque, *waves)

    def outputs(self, t: float, x, wind: float, pitch: float, gen_torque: float,
                out: np.ndarray | None = None, w=None, uw=None, aw=None, pk=None) -> np.ndarray:
        """Every channel at state x; w: the wave vector (or uw, aw, pk to pack one)."""
        if out is None:
            out = np.empty(len(self.channels))
        if w is None:
            w = self._still if uw is None and aw is None and pk is None else self.wave_vector(uw, aw, pk)
        outputs(t, np.asarray(x, dtype=float), self.p, self.ap, self.strips, wind, pitch, gen_torque, w, out)
        return out

    def nacelle_motion(self, x) -> tuple[float, float]:
        """Absolute fore-aft position (m, x_t,isys of eq. 13) and velocity (m/s) of the tower top.

        Kinematics only: no loads are evaluated.
        """
        pos, vel = nacelle_motion(np.asarray(x, dtype=float), self.p, self._kin)
        return float(pos), float(vel)

    def kinematics(self, x) -> dict:
        """The kinematic quantities of derive.KIN_SCALARS at state x, by name."""
        x = np.asarray(x, dtype=float)
        n = self.n_dof
        k = np.empty(_eom_module(self.model).N_KIN)
        _eom_module(self.model).kinematics(x[:n], x[n:], self.p, k)
        return {name: float(k[i]) for i, name in enumerate(_eom4.KIN_SCALARS)}

    def rotor_coefficients(self, x) -> tuple[np.ndarray, np.ndarray]:
        """(G, H): generalized forces per unit thrust (e_n·∂r_hub/∂q_i) and per unit rotor torque
        (e_s·∂ω_rotor/∂q̇_i) at state x."""
        x = np.asarray(x, dtype=float)
        n = self.n_dof
        mod = _eom_module(self.model)
        k = np.empty(mod.N_KIN)
        mod.kinematics(x[:n], x[n:], self.p, k)
        return k[_NK:_NK + n].copy(), k[_NK + n:_NK + 2 * n].copy()

    def energy(self, x) -> tuple[float, float]:
        """(kinetic, potential) energy in J of the conservative multibody part (T = ½ q̇ᵀ M q̇)."""
        x = np.asarray(x, dtype=float)
        n = self.n_dof
        mod = _eom_module(self.model)
        M = np.empty((n, n))
        f = np.empty(n)
        k = np.empty(mod.N_KIN)
        mod.evaluate(x[:n], x[n:], self.p, M, f, k)
        M = _symmetric(M)
        u = x[n:]
        return 0.5 * float(u @ M @ u), float(mod.potential(x[:n], self.p))

    def mass_matrix(self, q) -> np.ndarray:
        n = self.n_dof
        mod = _eom_module(self.model)
        M = np.empty((n, n))
        mod.evaluate(np.asarray(q, dtype=float), np.zeros(n), self.p, M, np.empty(n), np.empty(mod.N_KIN))
        return _symmetric(M)

    @property
    def n_lines(self) -> int:
        """Number of catenary mooring lines (0 for a linear mooring)."""
        o = 3 * self.n_strips + 2 * self.n_pressure + 36 + self.n_dof
        return int(self.strips[4][o]) if self.strips[4].shape[0] > o else 0

    def fairlead_tensions(self, x, wind: float = 0.0, pitch: float = 0.0, gen_torque: float = 0.0,
                          w=None) -> np.ndarray:
        """Fairlead tension of each catenary line at state x, N (empty for a linear mooring)."""
        nl = self.n_lines
        if nl == 0:
            return np.zeros(0)
        x = np.asarray(x, dtype=float)
        return _line_tensions(x, self.p, self.ap, self.strips, float(wind), float(pitch), float(gen_torque),
                              self._still if w is None else w)[1][:nl].copy()

    def generalized_forces(self, x, wind: float = 0.0, pitch: float = 0.0, gen_torque: float = 0.0,
                           w=None) -> np.ndarray:
        """Q = f(q, q̇) + applied loads at state x (the right-hand side of M q̈ = Q), N or N m."""
        x = np.asarray(x, dtype=float)
        return _line_tensions(x, self.p, self.ap, self.strips, float(wind), float(pitch), float(gen_torque),
                              self._still if w is None else w)[0].copy()

    def static_forces(self, q) -> np.ndarray:
        """f(q, 0): the conservative generalized forces (gravity, hydrostatics, mooring, springs) at rest.

        With catenary mooring lines (applied in the loads kernel, not in the generated f) their forces are
        included: the loads at zero velocity, still water and no wind are exactly these."""
        n = self.n_dof
        if self.n_lines:
            x = np.zeros(2 * n)
            x[:n] = q
            return self.generalized_forces(x)
        mod = _eom_module(self.model)
        f = np.empty(n)
        mod.evaluate(np.asarray(q, dtype=float), np.zeros(n), self.p, np.empty((n, n)), f, np.empty(mod.N_KIN))
        return f


def _symmetric(M):
    """The whole symmetric matrix from the lower triangle the generated evaluate writes."""
    return np.tril(M) + np.tril(M, -1).T


def _fixed_base_tower(mod, p, i_t, n):
    """(equivalent mass, stiffness incl. gravity) of tower coordinate i_t with everything else clamped."""
    M = np.empty((n, n))
    f_plus, f_minus = np.empty(n), np.empty(n)
    k = np.empty(mod.N_KIN)
    mod.evaluate(np.zeros(n), np.zeros(n), p, M, np.empty(n), k)
    h = 1e-4
    q = np.zeros(n)
    q[i_t] = h
    mod.evaluate(q, np.zeros(n), p, np.empty((n, n)), f_plus, k)
    q[i_t] = -h
    mod.evaluate(q, np.zeros(n), p, np.empty((n, n)), f_minus, k)
    return M[i_t, i_t], -(f_plus[i_t] - f_minus[i_t]) / (2 * h)


def build_model(turbine, platform, overrides: dict | None = None, model: str = '4dof',
                locked=()) -> Model:
    """Pack turbine and platform into the parameters of the generated EOM and the force model.

    model: '4dof' or '9dof'.  locked: coordinate names held at zero (their acceleration is
    zero; with all five extra coordinates locked the 9-DOF model integrates the 4-DOF one).
    overrides: optional {param name: value} applied last (used by tests, e.g. to switch off
    damping or the tower spring).  Extra keys: 'drag_coefficient', 'tower_damping',
    'tower_damping_ss', 'air_density' (0 switches the aerodynamics off), 'torque_reaction' (0: the
    drivetrain torque is reacted by the ground, not by the nacelle), 'gyroscopic' (0: no spin
    coupling, J_x = 0), 'froude_krylov' (0: no vertical Froude-Krylov force), 'morison_inertia'
    (0: no Morison inertia term), 'linear_damping' (a 6 × 6 matrix about 'linear_damping_z', in
    place of the platform's), 'end_drag_coefficient' (C_d,end of the axial end drag in place of the
    platform's; the term acts only where heave is a free coordinate).
    """
    if model not in MODEL_NAMES:
        raise ValueError(f"model {model!r}: expected one of {', '.join(MODEL_NAMES)}")
    mod = _eom_module(model)
    overrides = dict(overrides or {})
    env, rna, tw, rot = turbine.env, turbine.rna, turbine.tower, turbine.rotor
    g, rho = env['gravity'], env['water_density']
    parts = list(platform.parts) + turbine_parts(turbine)
    m_sys, z_sys, _ = combine(parts)
    zP = z_sys if platform.mooring_reference == 'system_cm' else platform.mooring_reference
    N = rot['gearbox_ratio']
    J_G = rot['generator_inertia']
    J = rot['drivetrain_inertia']
    J_R = J - N * N * J_G
    tilt = rna['shaft_tilt']
    a11, a15, a55 = platform.added_mass
    vals = dict(
        g=g, m_p=platform.mass, zc_p=platform.cm_z, I_p=platform.pitch_inertia, I_pz=platform.yaw_inertia,
        A11=a11, A15=a15, A55=a55, A33=platform.heave_added_mass, A66=0.0,
        F_b=rho * g * platform.volume, z_b=platform.cb_z, C33=rho * g * platform.waterplane_area,
        C_wp=rho * g * platform.waterplane_inertia,
        z_P=zP, F_v=platform.mooring_pretension,
        z_tb=tw.base_z, L_t=tw.length, d_t=tw.cm_from_base, m_t=tw.mass, I_t=tw.inertia_cm,
        I_tz=tw.polar_inertia, k_t=tw.tip_stiffness, k_ts=tw.tip_stiffness,
        m_n=rna['mass'], x_n=rna['cm_x'], z_n=rna['cm_z'], I_n=rna['pitch_inertia'],
        I_nx=rna['roll_inertia'], I_nz=rna['yaw_inertia'], I_nxz=rna['product_xz'],
        x_h=rna['hub_x'], z_h=rna['hub_z'],
        J_r=J, J_x=J_R + N * J_G, cos_tilt=math.cos(tilt), sin_tilt=math.sin(tilt),
    )
    Kmat = np.asarray(platform.mooring_matrix, dtype=float)
    for i in range(6):
        for j in range(i, 6):
            vals[f'K{i + 1}{j + 1}'] = float(Kmat[i, j])
    if 'gyroscopic' in overrides:
        vals['J_x'] *= float(overrides.pop('gyroscopic'))
    for key in list(overrides):
        if key in vals:
            vals[key] = float(overrides.pop(key))
    base = [float(vals[nm]) for nm in mod.PARAM_NAMES]
    # followed by the generated code's parameter-only constants (L_t**-2, m_n + m_p + m_t, ...), computed once here
    p = np.array(base + list(mod.derived_parameters(base)), dtype=float)
    names = mod.DOF_NAMES
    n = len(names)
    i_fa = names.index('tower_top_fore_aft')
    i_ss = names.index('tower_top_side_side') if 'tower_top_side_side' in names else -1
    i_az = names.index('rotor_azimuth')
    # Fixed-base tower: mass and stiffness of x_t (y_t) alone, gravity (P-delta) included.
    m_eq, k_eff = _fixed_base_tower(mod, p, i_fa, n)
    omega_fixed = math.sqrt(max(k_eff, 0.0) / m_eq)
    c_t = overrides.pop('tower_damping', 2 * tw.damping_ratio * math.sqrt(max(k_eff, 0.0) * m_eq))
    c_ts, omega_ss = 0.0, 0.0
    if i_ss >= 0:
        m_ss, k_ss = _fixed_base_tower(mod, p, i_ss, n)
        omega_ss = math.sqrt(max(k_ss, 0.0) / m_ss)
        c_ts = 2 * tw.damping_ratio * math.sqrt(max(k_ss, 0.0) * m_ss)
    c_ts = overrides.pop('tower_damping_ss', c_ts)
    cd = overrides.pop('drag_coefficient', platform.drag_coefficient)
    rho_air = overrides.pop('air_density', env['air_density'])
    react = float(overrides.pop('torque_reaction', 1.0))
    fk_on = float(overrides.pop('froude_krylov', 1.0))
    mi_on = float(overrides.pop('morison_inertia', 1.0))
    B = np.array(overrides.pop('linear_damping', platform.linear_damping), dtype=float).reshape(6, 6)
    zB = float(overrides.pop('linear_damping_z', platform.linear_damping_z))
    cd_end = float(overrides.pop('end_drag_coefficient', platform.end_drag_coefficient))
    if overrides:
        raise KeyError(f'unknown model overrides: {sorted(overrides)}')
    unknown = [c for c in locked if c not in names]
    if unknown:
        raise ValueError(f"cannot lock {unknown}: the {model} model's coordinates are {', '.join(names)}")
    free = np.array([0.0 if c in locked else 1.0 for c in names])
    heave_free = 'platform_heave' in names and 'platform_heave' not in locked
    k_end = 0.5 * rho * cd_end * platform.end_area if heave_free else 0.0
    ap = np.array([rot['radius'], rho_air, N, c_t, rot['generator_efficiency'], c_ts, react, zB,
                   1.0 if np.any(B != 0.0) else 0.0, 1.0 if locked else 0.0, k_end], dtype=float)
    kd = 0.5 * rho * cd * platform.strip_d * platform.strip_dz
    ki = mi_on * rho * (1.0 + platform.added_mass_coefficient) * math.pi / 4 * platform.strip_d**2 * \
        platform.strip_dz
    chans = MODEL_CHANNELS[model] + line_channels(len(platform.mooring_lines)
                                                  if getattr(platform, 'mooring_model', 'linear') == 'catenary' else 0)
    cidx = {c[0]: i for i, c in enumerate(chans)}
    state_ch = [cidx[_STATE_CHANNELS[c][0]] for c in names] + [cidx[_STATE_CHANNELS[c][1]] for c in names]
    pz = np.asarray(platform.pressure_z, dtype=float)
    lay = np.array([n, i_fa, i_ss, i_az, len(chans), len(platform.strip_z), len(pz), *state_ch], dtype=np.int64)
    moor = np.zeros(0)
    if getattr(platform, 'mooring_model', 'linear') == 'catenary':
        from .mooring import pack
        moor = pack(platform.mooring_lines, rho, g, names, platform.source)
    hydro = np.concatenate([platform.strip_z.astype(float), kd.astype(float), ki.astype(float), pz,
                            fk_on * np.asarray(platform.pressure_area, dtype=float), B.ravel(), free, moor])
    tab = turbine.table
    strips = (tab.tsr.copy(), tab.pitch.copy(), np.ascontiguousarray(tab.cp),
              np.ascontiguousarray(tab.ct), hydro, lay)
    return Model(turbine=turbine, platform=platform, p=p, ap=ap, strips=strips,
                 system_mass=m_sys, system_cm_z=z_sys, tower_damping=float(c_t),
                 tower_fixed_base_omega=omega_fixed, model=model, tower_damping_ss=float(c_ts),
                 tower_fixed_base_omega_ss=omega_ss, locked=tuple(locked), water_rho_g=rho * g)
