"""The reduced nonlinear 4-DOF floating wind turbine (paper eq. 3-7, 11-12).

State x = [q, q̇], q = [x_p, β_p, x_t, φ] (see fwt_sim/derive.py for the coordinates).
Inputs: rotor-effective wind speed v (m/s), collective blade pitch θ (rad) and
generator torque T_g (N m, high-speed shaft).  Forces:

* multibody inertia, gravity, buoyancy, waterplane, mooring spring and tower spring:
  generated from the symbolic derivation (fwt_sim/_eom4.py);
* aerodynamic thrust along the rotor axis at the hub and torque on the rotor,
  at the relative wind v_rel = v·cos(β_p + α) − (hub velocity along the rotor axis),
  λ = R Ω / v_rel (eq. 11-12, nonlinear form; fwt_sim/aero.py);
* Morison drag, velocity term, strip-integrated over the submerged hull with the
  velocity of each strip normal to the hull axis (eq. 3):
  dF = ½ ρ C_D D dz |u_r| u_r, u_r = u_water,n − (ẋ_p cos β_p + z β̇_p);
  in waves also the Morison inertia term of the water acceleration (Froude-Krylov plus
  diffraction), dF = ρ (1 + C_a) A dz u̇_water,n; the body's own added mass is in M.
  Wave kinematics are those of the undisplaced strip (slender-body, linear waves);
* tower damping c_t ẋ_t; drivetrain: rigid, J φ̈ = M_a − N T_g.

The numeric kernels are compiled with numba; :class:`Model` packs the parameters
and exposes them to Python (simulation, steady state, linearization, ROS nodes).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np

from . import _eom4 as eom
from .aero import rotor_loads
from .hydrostatics import combine, turbine_parts

N_DOF = 4
N_STATE = 8
#: Names of the generalized coordinates, in state order (the joint names of /fwt/state).
DOF_NAMES = ('platform_surge', 'platform_pitch', 'tower_top_fore_aft', 'rotor_azimuth')

#: Output channels recorded at every control step: (name, unit, description).
CHANNELS = (
    ('time', 's', 'simulation time'),
    ('wind', 'm/s', 'rotor-effective wind speed'),
    ('surge', 'm', 'platform surge x_p (MSL reference point)'),
    ('pitch', 'rad', 'platform pitch beta_p'),
    ('tower_top', 'm', 'tower-top displacement x_t in platform coordinates'),
    ('azimuth', 'rad', 'rotor azimuth phi'),
    ('surge_velocity', 'm/s', 'd x_p / dt'),
    ('pitch_velocity', 'rad/s', 'd beta_p / dt'),
    ('tower_top_velocity', 'm/s', 'd x_t / dt'),
    ('rotor_speed', 'rad/s', 'rotor speed d phi / dt'),
    ('gen_speed', 'rad/s', 'generator speed (HSS)'),
    ('blade_pitch', 'rad', 'collective blade pitch (applied)'),
    ('gen_torque', 'N m', 'generator torque (HSS, applied)'),
    ('thrust', 'N', 'aerodynamic thrust'),
    ('aero_torque', 'N m', 'aerodynamic torque (LSS)'),
    ('aero_power', 'W', 'aerodynamic power'),
    ('gen_power', 'W', 'electrical power (generator efficiency applied)'),
    ('tower_base_moment', 'N m', 'tower-base fore-aft bending moment'),
    ('v_rel', 'm/s', 'relative rotor-effective wind speed'),
    ('tsr', '-', 'tip-speed ratio'),
    ('cp', '-', 'power coefficient'),
    ('ct', '-', 'thrust coefficient'),
    ('tower_top_abs', 'm', 'absolute tower-top displacement x_t,isys (eq. 13)'),
    ('nacelle_velocity', 'm/s', 'absolute fore-aft velocity of the tower top'),
)
CHANNEL_INDEX = {name: i for i, (name, _, _) in enumerate(CHANNELS)}


@numba.njit(cache=True)
def _solve_spd(M, b, out):
    """Solve M out = b for a small symmetric positive-definite M (Gauss, no pivoting)."""
    n = b.shape[0]
    A = M.copy()
    y = b.copy()
    for k in range(n):
        piv = A[k, k]
        for i in range(k + 1, n):
            if A[i, k] != 0.0:
                fct = A[i, k] / piv
                for j in range(k, n):
                    A[i, j] -= fct * A[k, j]
                y[i] -= fct * y[k]
    for i in range(n - 1, -1, -1):
        s = y[i]
        for j in range(i + 1, n):
            s -= A[i, j] * out[j]
        out[i] = s / A[i, i]


@numba.njit(cache=True)
def _loads(x, p, ap, strips, v_wind, pitch, gen_torque, uw, aw, Q, aux):
    """Generalized forces Q (4) and auxiliary outputs aux at state x.

    ap = [R, rho_air, N_gear, c_t, generator efficiency]; strips = (tsr grid, pitch grid,
    cp, ct, strip z, drag factor ½ρC_D D dz, inertia factor ρ(1+C_a)A dz).
    uw, aw: horizontal water velocity (m/s) and acceleration (m/s²) at each strip.
    aux = [thrust, aero_torque, aero_power, v_rel, tsr, cp, ct, x_top, xd_top]
    """
    q = x[:4]
    u = x[4:]
    f = np.empty(4)
    eom.forcing(q, u, p, f)
    k = np.empty(11)
    eom.kinematics(q, u, p, k)
    v_rel = v_wind * k[10] - k[4]
    tsr_grid, pitch_grid, cp_tab, ct_tab, sz, kd, ki = strips
    thrust, torque, power, tsr, cp, ct = rotor_loads(v_rel, u[3], pitch, ap[0], ap[1],
                                                     tsr_grid, pitch_grid, cp_tab, ct_tab)
    for i in range(4):
        Q[i] = f[i] + thrust * k[i]
    Q[3] += torque - ap[2] * gen_torque
    Q[2] -= ap[3] * u[2]
    cb = math.cos(q[1])
    q0 = 0.0
    q1 = 0.0
    for j in range(sz.shape[0]):
        ur = uw[j] * cb - (u[0] * cb + sz[j] * u[1])
        dF = kd[j] * abs(ur) * ur + ki[j] * aw[j] * cb
        q0 += dF
        q1 += dF * sz[j]
    Q[0] += q0 * cb
    Q[1] += q1
    aux[0] = thrust
    aux[1] = torque
    aux[2] = power
    aux[3] = v_rel
    aux[4] = tsr
    aux[5] = cp
    aux[6] = ct
    aux[7] = k[5]
    aux[8] = k[6]


@numba.njit(cache=True)
def derivatives(x, p, ap, strips, v_wind, pitch, gen_torque, uw, aw, dx):
    """State derivative dx = [q̇, q̈] (eq. 7)."""
    Q = np.empty(4)
    aux = np.empty(9)
    _loads(x, p, ap, strips, v_wind, pitch, gen_torque, uw, aw, Q, aux)
    M = np.empty((4, 4))
    eom.mass_matrix(x[:4], p, M)
    acc = np.empty(4)
    _solve_spd(M, Q, acc)
    for i in range(4):
        dx[i] = x[4 + i]
        dx[4 + i] = acc[i]


@numba.njit(cache=True)
def advance(x, p, ap, strips, dt, n_sub, v0, v1, pitch, gen_torque, uw0, uw1, aw0, aw1):
    """Integrate over one control interval of length dt with n_sub classical RK4 steps.

    The wind (and the wave kinematics at the strips) vary linearly from their values at
    the start (v0, uw0, aw0) to those at the end (v1, uw1, aw1) of the interval; pitch
    and generator torque are held (zero-order hold of the controller output).
    Returns the new state.
    """
    ns = uw0.shape[0]
    uwa = np.empty(ns)
    awa = np.empty(ns)
    uwm = np.empty(ns)
    awm = np.empty(ns)
    uwb = np.empty(ns)
    awb = np.empty(ns)
    h = dt / n_sub
    xs = x.copy()
    k1 = np.empty(8)
    k2 = np.empty(8)
    k3 = np.empty(8)
    k4 = np.empty(8)
    tmp = np.empty(8)
    for s in range(n_sub):
        a0 = s / n_sub
        am = (s + 0.5) / n_sub
        a1 = (s + 1.0) / n_sub
        va = v0 + (v1 - v0) * a0
        vm = v0 + (v1 - v0) * am
        vb = v0 + (v1 - v0) * a1
        for j in range(ns):
            uwa[j] = uw0[j] + (uw1[j] - uw0[j]) * a0
            uwm[j] = uw0[j] + (uw1[j] - uw0[j]) * am
            uwb[j] = uw0[j] + (uw1[j] - uw0[j]) * a1
            awa[j] = aw0[j] + (aw1[j] - aw0[j]) * a0
            awm[j] = aw0[j] + (aw1[j] - aw0[j]) * am
            awb[j] = aw0[j] + (aw1[j] - aw0[j]) * a1
        derivatives(xs, p, ap, strips, va, pitch, gen_torque, uwa, awa, k1)
        for i in range(8):
            tmp[i] = xs[i] + 0.5 * h * k1[i]
        derivatives(tmp, p, ap, strips, vm, pitch, gen_torque, uwm, awm, k2)
        for i in range(8):
            tmp[i] = xs[i] + 0.5 * h * k2[i]
        derivatives(tmp, p, ap, strips, vm, pitch, gen_torque, uwm, awm, k3)
        for i in range(8):
            tmp[i] = xs[i] + h * k3[i]
        derivatives(tmp, p, ap, strips, vb, pitch, gen_torque, uwb, awb, k4)
        for i in range(8):
            xs[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
    return xs


@numba.njit(cache=True)
def outputs(t, x, p, ap, strips, v_wind, pitch, gen_torque, uw, aw, out):
    """Fill the CHANNELS vector ``out`` at state x."""
    Q = np.empty(4)
    aux = np.empty(9)
    _loads(x, p, ap, strips, v_wind, pitch, gen_torque, uw, aw, Q, aux)
    L = p[15]
    kt = p[19]
    s = x[2] / L
    cos_a = math.sqrt(1.0 - s * s)
    out[0] = t
    out[1] = v_wind
    for i in range(8):
        out[2 + i] = x[i]
    out[10] = x[7] * ap[2]
    out[11] = pitch
    out[12] = gen_torque
    out[13] = aux[0]
    out[14] = aux[1]
    out[15] = aux[2]
    out[16] = gen_torque * x[7] * ap[2] * ap[4]
    out[17] = L * cos_a * (kt * x[2] + ap[3] * x[6])
    out[18] = aux[3]
    out[19] = aux[4]
    out[20] = aux[5]
    out[21] = aux[6]
    out[22] = aux[7]
    out[23] = aux[8]


@dataclass
class Model:
    """A floating turbine ready to integrate: packed parameters and compiled kernels.

    Build it with :func:`build_model`.  All quantities SI.
    """

    turbine: object
    platform: object
    p: np.ndarray            # EOM parameter vector, order eom.PARAM_NAMES
    ap: np.ndarray           # [R, rho_air, gearbox ratio, tower damping c_t, generator efficiency]
    strips: tuple            # (tsr grid, pitch grid, cp, ct, strip z, strip drag factor)
    system_mass: float
    system_cm_z: float
    tower_damping: float
    tower_fixed_base_omega: float

    @property
    def variant(self) -> dict:
        """The model variant really used (fwt_sim.variant): degrees of freedom and added-mass model."""
        return {'model': '4dof', 'added_mass': self.platform.added_mass_model}

    @property
    def dof_names(self) -> tuple:
        """Names of the generalized coordinates q, in state order (x = [q, q̇])."""
        return DOF_NAMES

    @property
    def n_dof(self) -> int:
        return len(self.dof_names)

    def param(self, name: str) -> float:
        return float(self.p[eom.PARAM_NAMES.index(name)])

    @property
    def gearbox_ratio(self) -> float:
        return float(self.ap[2])

    @property
    def n_strips(self) -> int:
        return self.strips[4].shape[0]

    @property
    def still_water(self) -> np.ndarray:
        """Zero water velocity/acceleration at every strip."""
        return self._zeros

    def __post_init__(self):
        self._zeros = np.zeros(self.strips[4].shape[0])
        self._kin = np.empty(len(eom.KIN_NAMES))

    def derivatives(self, x, wind: float, pitch: float, gen_torque: float,
                    uw=None, aw=None) -> np.ndarray:
        """State derivative; uw, aw: water velocity and acceleration at the strips (default still water)."""
        dx = np.empty(N_STATE)
        z = self._zeros
        derivatives(np.asarray(x, dtype=float), self.p, self.ap, self.strips, float(wind),
                    float(pitch), float(gen_torque), z if uw is None else uw,
                    z if aw is None else aw, dx)
        return dx

    def advance(self, x, dt: float, n_sub: int, v0: float, v1: float, pitch: float,
                gen_torque: float, waves=None) -> np.ndarray:
        """One control interval; waves = (uw0, uw1, aw0, aw1) at the strips, or None (still water)."""
        if waves is None:
            z = self._zeros
            return advance(x, self.p, self.ap, self.strips, dt, n_sub, v0, v1, pitch, gen_torque,
                           z, z, z, z)
        return advance(x, self.p, self.ap, self.strips, dt, n_sub, v0, v1, pitch, gen_torque,
                       *waves)

    def outputs(self, t: float, x, wind: float, pitch: float, gen_torque: float,
                out: np.ndarray | None = None, uw=None, aw=None) -> np.ndarray:
        if out is None:
            out = np.empty(len(CHANNELS))
        z = self._zeros
        outputs(t, x, self.p, self.ap, self.strips, wind, pitch, gen_torque,
                z if uw is None else uw, z if aw is None else aw, out)
        return out

    def nacelle_motion(self, x) -> tuple[float, float]:
        """Absolute fore-aft position (m, x_t,isys of eq. 13) and velocity (m/s) of the tower top.

        Kinematics only: no loads are evaluated.
        """
        k = self._kin
        x = np.asarray(x, dtype=float)
        eom.kinematics(x[:4], x[4:], self.p, k)
        return float(k[5]), float(k[6])

    def energy(self, x) -> tuple[float, float]:
        """(kinetic, potential) energy in J of the conservative multibody part."""
        x = np.asarray(x, dtype=float)
        return eom.energy(x[:4], x[4:], self.p)

    def mass_matrix(self, q) -> np.ndarray:
        M = np.empty((4, 4))
        eom.mass_matrix(np.asarray(q, dtype=float), self.p, M)
        return M


def build_model(turbine, platform, overrides: dict | None = None) -> Model:
    """Pack turbine and platform into the parameter vector of the generated EOM.

    overrides: optional {param name: value} applied last (used by tests, e.g. to
    switch off damping or the tower spring).  Extra keys: 'drag_coefficient',
    'tower_damping', 'air_density' (0 switches the aerodynamics off).
    """
    overrides = dict(overrides or {})
    env, rna, tw = turbine.env, turbine.rna, turbine.tower
    g, rho = env['gravity'], env['water_density']
    parts = list(platform.parts) + turbine_parts(turbine)
    m_sys, z_sys, _ = combine(parts)
    attach = z_sys if platform.mooring_attachment == 'system_cm' else platform.mooring_attachment
    vals = dict(
        g=g, m_p=platform.mass, zc_p=platform.cm_z, I_p=platform.pitch_inertia,
        A11=platform.added_mass[0], A15=platform.added_mass[1], A55=platform.added_mass[2],
        F_b=rho * g * platform.volume, z_b=platform.cb_z, C_wp=rho * g * platform.waterplane_inertia,
        c_m=platform.mooring_stiffness, z_m=attach, F_v=platform.mooring_pretension,
        z_v=platform.fairlead_z,
        z_tb=tw.base_z, L_t=tw.length, d_t=tw.cm_from_base, m_t=tw.mass, I_t=tw.inertia_cm,
        k_t=tw.tip_stiffness,
        m_n=rna['mass'], x_n=rna['cm_x'], z_n=rna['cm_z'], I_n=rna['pitch_inertia'],
        x_h=rna['hub_x'], z_h=rna['hub_z'], J_r=turbine.rotor['drivetrain_inertia'],
    )
    for k in list(overrides):
        if k in vals:
            vals[k] = float(overrides.pop(k))
    p = np.array([vals[n] for n in eom.PARAM_NAMES], dtype=float)
    # Fixed-base tower: mass and stiffness of x_t alone, gravity (P-delta) included.
    M = np.empty((4, 4))
    eom.mass_matrix(np.zeros(4), p, M)
    m_eq = M[2, 2]
    f_plus, f_minus = np.empty(4), np.empty(4)
    h = 1e-4
    eom.forcing(np.array([0, 0, h, 0.0]), np.zeros(4), p, f_plus)
    eom.forcing(np.array([0, 0, -h, 0.0]), np.zeros(4), p, f_minus)
    k_eff = -(f_plus[2] - f_minus[2]) / (2 * h)
    omega_fixed = math.sqrt(max(k_eff, 0.0) / m_eq)
    c_t = overrides.pop('tower_damping', 2 * tw.damping_ratio * math.sqrt(k_eff * m_eq))
    cd = overrides.pop('drag_coefficient', platform.drag_coefficient)
    rho_air = overrides.pop('air_density', env['air_density'])
    if overrides:
        raise KeyError(f'unknown model overrides: {sorted(overrides)}')
    ap = np.array([turbine.rotor['radius'], rho_air, turbine.rotor['gearbox_ratio'],
                   c_t, turbine.rotor['generator_efficiency']], dtype=float)
    kd = 0.5 * rho * cd * platform.strip_d * platform.strip_dz
    ki = rho * (1.0 + platform.added_mass_coefficient) * math.pi / 4 * platform.strip_d**2 * \
        platform.strip_dz
    tab = turbine.table
    strips = (tab.tsr.copy(), tab.pitch.copy(), np.ascontiguousarray(tab.cp),
              np.ascontiguousarray(tab.ct), platform.strip_z.astype(float).copy(), kd.astype(float),
              ki.astype(float))
    return Model(turbine=turbine, platform=platform, p=p, ap=ap, strips=strips,
                 system_mass=m_sys, system_cm_z=z_sys, tower_damping=float(c_t),
                 tower_fixed_base_omega=omega_fixed)
