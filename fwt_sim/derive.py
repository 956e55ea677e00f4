"""Symbolic derivation of the multibody equations of motion (paper eq. 4-7), for any subset of nine coordinates.

One derivation, two models: the paper's 9-DOF model and its planar 4-DOF model are the same code
below with different sets of active coordinates; the inactive ones are locked at zero *before*
differentiation, so the 4-DOF equations are exactly the 9-DOF ones restricted to q_4 (a principal
sub-block of M and the matching entries of f).  The coordinates (all SI, z up from MSL):

    0 platform_surge  x   } position of the platform reference point O, the point of the
    1 platform_sway   y   } platform axis at MSL in the undisplaced position (world frame)
    2 platform_heave  z   }
    3 platform_roll   φ   } exact 3-D rotation of the platform, R = Rz(ψ) Ry(θ) Rx(φ)
    4 platform_pitch  θ   } (Tait-Bryan z-y-x; pitch positive tilting the top downwind, +x)
    5 platform_yaw    ψ   }
    6 tower_top_fore_aft   x_t } tower-top displacement normal to the platform axis, in platform
    7 tower_top_side_side  y_t } axes.  The tower is a rigid body hinged at its base: its axis is
                                 e_t = (x_t/L, y_t/L, c), c = √(1 − (x_t² + y_t²)/L²), so x_t, y_t are
                                 exactly the lateral tip displacements (the planar model's
                                 α = asin(x_t/L) generalized); the tower frame is the minimal rotation
                                 R_t that turns e_z into e_t (no twist), R_t = I + K + K²/(1 + c),
                                 K = [e_z × e_t]×.  The rotor-nacelle assembly (RNA) is fixed to it.
    8 rotor_azimuth φ_r   rotor spin about the shaft axis e_s = (cos τ, 0, −sin τ) in the tower-top
                          frame (shaft tilt τ, positive spin clockwise seen from upwind)

Bodies and kinetic energy.  Platform (mass, CM on the axis, roll = pitch inertia, yaw inertia),
tower (mass, CM on its axis, bending and polar inertia), RNA (mass, CM offset, full inertia tensor
with the rotor included as a rigid body), the spinning drivetrain

    T_spin = ½ J φ̇_r² + J_x φ̇_r (ω_top · e_s),   J = J_R + N² J_G,  J_x = J_R + N J_G,

whose second term is the gyroscopic coupling of the rotor (and generator) spin with the rotation of
the tower top (the rotor's own ½ I_p (ω_top·e_s)² is in the RNA tensor), and the hull added mass
as a Kirchhoff kinetic energy in body axes about O, for an axisymmetric hull
T_add = ½ [A11 (v₁² + v₂²) + A33 v₃² + 2 A15 (v₁ω₂ − v₂ω₁) + A55 (ω₁² + ω₂²) + A66 ω₃²]
(v, ω: body-axis velocity of O and angular velocity of the platform).

The equations are those of Kane's method (the paper's projected Newton-Euler equations, eq. 4-6):
M = Σ m J_Tᵀ J_T + J_Rᵀ I J_R, f = −Σ [m J_Tᵀ a_b + J_Rᵀ (I α_b + ω × I ω)] − ∂V/∂q, with J_T, J_R
the partial velocities and a_b, α_b the velocity-dependent ("local") accelerations; the added mass
enters through Kirchhoff's fluid force −(Ṗ + ω × P), −(L̇ + ω × L + v × P), and T_spin through
Lagrange's equations.  Nothing is linearized: the sines and cosines stay exact.

The generated code follows that form instead of expanding each entry: it computes small shared quantities
once (symbols e<i>: R, ω_p and its partials and rate, the partial velocities B and accelerations a_b of the
bodies in platform axes, ω and α of the tower, K δ, ...) and M, f and the kinematics as their sums of
products.  Translational terms are taken in platform axes (R orthogonal: m J_Tᵀ J_T = m Bᵀ B), the tower with
the RNA is one rigid body referred to its hinge (first moment and inertia about it are constants), the spin
terms are Kane's (the spin momentum J_x φ̇_r e_s turning with the tower top) and ∂V/∂q goes by the chain
rule.  The same equations as the entry-wise expansion, up to rounding, with about half the operations.

Potential V: gravity of every body; the tower springs ½ k_t x_t² + ½ k_ts y_t²; hydrostatics, exact
for a hull whose waterline lies in a straight cylindrical part (any heave and tilt until the
waterline leaves it): with the body-fixed buoyancy F_b = ρgV₀ at the centre of buoyancy z_b of the
volume below the body plane z' = 0, and the signed slice between that plane and the water plane,

    V_h = −F_b (ζ + z_b a₃z) + [C33 ζ² + C_wp (1 − a₃z²)] / (2 a₃z),   C33 = ρgA_wp, C_wp = ρgI_wp,

(ζ: heave of O, a₃z = cos φ cos θ the vertical component of the platform axis), whose second
derivatives at rest are C33, C44 = C55 = ρg(V z_b + I_wp) − weight terms (eq. 1); the mooring: a
constant vertical pretension F_v at a point P on the axis (z_P) and a linear 6 × 6 stiffness about
P, ½ δᵀ K δ, δ = [r_P − r_P0; φ, θ, ψ].  Non-conservative loads (aerodynamic thrust and torque,
Morison drag and inertia, the keel Froude-Krylov force, linear hydrodynamic damping, tower
dampers, generator torque) are applied numerically in fwt_sim/model.py through the kinematic
quantities generated here (KIN_LAYOUT).

Run ``python -m fwt_sim.derive`` to regenerate ``fwt_sim/_eom4.py`` and ``fwt_sim/_eom9.py``
(about 10 s); the test suite checks that the generated files are up to date.
"""
from __future__ import annotations

import os
import random
import sys
import time

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

#: The nine generalized coordinates, in the state order of the 9-DOF model.
COORDINATES = ('platform_surge', 'platform_sway', 'platform_heave', 'platform_roll', 'platform_pitch',
               'platform_yaw', 'tower_top_fore_aft', 'tower_top_side_side', 'rotor_azimuth')

#: The models: their active coordinates, in state order (the others are locked at zero).
MODELS = {
    '4dof': ('platform_surge', 'platform_pitch', 'tower_top_fore_aft', 'rotor_azimuth'),
    '9dof': COORDINATES,
}

#: Mooring stiffness entries (upper triangle of the symmetric 6 × 6 K about P), in PARAM_NAMES order.
K_NAMES = tuple(f'K{i + 1}{j + 1}' for i in range(6) for j in range(i, 6))

#: Parameter vector of the generated code, in order (the same for every model).  Lengths in m
#: (platform axis z up from MSL, or tower-top frame), masses in kg, inertias in kg m² about the
#: body's own CM in its own axes, forces in N, stiffnesses in N/m, N m/rad, N/rad.
PARAM_NAMES = (
    'g',                                   # gravity, m/s²
    'm_p', 'zc_p', 'I_p', 'I_pz',          # platform mass, CM, roll/pitch and yaw inertia
    'A11', 'A15', 'A55', 'A33', 'A66',     # hull added mass about O, body axes
    'F_b', 'z_b', 'C33', 'C_wp',           # buoyancy ρgV₀, centre of buoyancy, ρgA_wp, ρgI_wp
    'z_P', 'F_v', *K_NAMES,                # mooring point, vertical pretension, 6 × 6 stiffness about P
    'z_tb', 'L_t', 'd_t', 'm_t', 'I_t', 'I_tz',   # tower base, length, CM from base, mass, inertias
    'k_t', 'k_ts',                         # tower springs on x_t and y_t, N/m
    'm_n', 'x_n', 'z_n', 'I_n', 'I_nx', 'I_nz', 'I_nxz',   # RNA mass, CM, inertia (pitch, roll, yaw, xz)
    'x_h', 'z_h',                          # hub (rotor apex) in the tower-top frame
    'J_r', 'J_x', 'cos_tilt', 'sin_tilt',  # drivetrain inertia (LSS), spin-coupling inertia, shaft tilt
)

#: Layout of the kinematics vector k (scalars first, then per-DOF blocks of length n).
KIN_SCALARS = (
    'a1x', 'a1y', 'a1z', 'a2x', 'a2y', 'a2z', 'a3x', 'a3y', 'a3z',   # platform axes (columns of R), world
    'vOx', 'vOy', 'vOz',          # velocity of O, world
    'wx', 'wy', 'wz',             # platform angular velocity, world
    'enx', 'eny', 'enz',          # rotor axis (tower-top x axis: thrust direction), world
    'v_ax',                       # hub velocity along the rotor axis
    'x_top', 'y_top', 'z_top',    # tower top (hinge axis point at L), world
    'xd_top', 'yd_top', 'zd_top',
    'x_hub', 'y_hub', 'z_hub',
    'xd_hub', 'yd_hub', 'zd_hub',
)
#: Per-DOF blocks: G thrust coefficients en·∂r_hub/∂q_i; H rotor-torque coefficients
#: e_s·∂ω_rotor/∂u_i; JO (3 rows) ∂v_O/∂u; JW (3 rows) ∂ω/∂u (world).
KIN_BLOCKS = ('G', 'H', 'JOx', 'JOy', 'JOz', 'JWx', 'JWy', 'JWz')


#: The kinematics the sensors (nacelle velocity) and the output channels read (rotor axis, hub velocity along it,
#: tower-top position and velocity): output_kinematics computes only these.
OUTPUT_KIN = ('enx', 'v_ax', 'x_top', 'y_top', 'xd_top', 'yd_top')


def kin_index(name: str, n: int, i: int = 0) -> int:
    """Index in k of a scalar (``name``) or of entry i of a per-DOF block."""
    if name in KIN_SCALARS:
        return KIN_SCALARS.index(name)
    return len(KIN_SCALARS) + KIN_BLOCKS.index(name) * n + i


class TowerCos(sp.Function):
    """c(a, b) = √(1 − a² − b²), the axial component of the tower axis; one symbol with its own
    derivative, so the generated code takes one square root per evaluation."""

    nargs = 2

    def fdiff(self, argindex=1):
        return -self.args[argindex - 1] / self


def _cross(a, b):
    return sp.Matrix([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _vanishes(e, defs) -> bool:
    """Whether e (in the symbols of defs) is identically zero: a numerical test at a random point, then sympy's
    simplify of the expanded expression as the proof."""
    for s, v in reversed(defs):
        if s in e.free_symbols:
            e = e.xreplace({s: v})
    e = e.replace(lambda x: isinstance(x, TowerCos), lambda x: sp.sqrt(1 - x.args[0]**2 - x.args[1]**2))
    rng = random.Random(1)
    at = {x: sp.Float(rng.uniform(0.1, 0.3) if x.name.startswith('q') else rng.uniform(1, 2)) for x in e.free_symbols}
    if abs(e.xreplace(at).evalf()) > 1e-9:
        return False
    return sp.simplify(sp.expand(e)) == 0


def derive(model: str = '9dof'):
    """Sympy expressions of one model: M (n×n), f (n), kin (KIN layout), V, and the symbols."""
    active = MODELS[model]
    n = len(active)
    q = sp.symbols(f'q0:{n}', real=True)
    u = sp.symbols(f'u0:{n}', real=True)
    P = {name: sp.Symbol(name, real=True) for name in PARAM_NAMES}
    full_q = {c: (q[active.index(c)] if c in active else sp.S.Zero) for c in COORDINATES}
    full_u = {c: (u[active.index(c)] if c in active else sp.S.Zero) for c in COORDINATES}
    X, Y, Z, ph, th, ps, xt, yt, _az = (full_q[c] for c in COORDINATES)
    phd, thd, psd = (full_u[c] for c in COORDINATES[3:6])
    azd = full_u['rotor_azimuth']

    def jac(vec):
        """∂vec/∂q (rows: components, columns: coordinates)."""
        return sp.Matrix([[sp.diff(e, qi) for qi in q] for e in vec])

    def dot(vec):
        """Time derivative of an expression of q along u: Σ ∂/∂q_i u_i."""
        return vec.applyfunc(lambda e: sum(sp.diff(e, qi) * ui for qi, ui in zip(q, u)))

    # --- platform ----------------------------------------------------------------------------------
    cph, sph, cth, sth, cps, sps = sp.cos(ph), sp.sin(ph), sp.cos(th), sp.sin(th), sp.cos(ps), sp.sin(ps)
    Rz = sp.Matrix([[cps, -sps, 0], [sps, cps, 0], [0, 0, 1]])
    Ry = sp.Matrix([[cth, 0, sth], [0, 1, 0], [-sth, 0, cth]])
    Rx = sp.Matrix([[1, 0, 0], [0, cph, -sph], [0, sph, cph]])
    R = Rz * Ry * Rx
    a3 = R[:, 2]
    O = sp.Matrix([X, Y, Z])
    vO = sp.Matrix([full_u['platform_surge'], full_u['platform_sway'], full_u['platform_heave']])
    w_p = sp.Matrix([phd - sth * psd, cph * thd + sph * cth * psd, -sph * thd + cph * cth * psd])  # body axes

    # --- tower: minimal rotation e_z -> e_t ----------------------------------------------------------
    L = P['L_t']
    a, b = xt / L, yt / L
    c = TowerCos(a, b)
    Kt = sp.Matrix([[0, 0, a], [0, 0, b], [-a, -b, 0]])
    Rt = sp.eye(3) + Kt + Kt * Kt / (1 + c)
    et = Rt[:, 2]
    # Angular velocity of the swing rotation relative to the platform, platform axes (closed form of
    # vee(Ṙ_t R_tᵀ)): with the tilt direction μ and angle β of e_t, ω = β̇ k̂ + μ̇ (e_z − e_t).
    ad, bd = full_u['tower_top_fore_aft'] / L, full_u['tower_top_side_side'] / L
    wt = a * bd - b * ad
    w_rel = sp.Matrix([-bd / c + a * wt / (c * (1 + c)), ad / c + b * wt / (c * (1 + c)), wt / (1 + c)])

    r_tb = O + P['z_tb'] * a3
    r_pcm = O + P['zc_p'] * a3
    r_tcm = r_tb + P['d_t'] * (R * et)
    r_top = r_tb + L * (R * et)
    r_ncm = r_top + R * Rt * sp.Matrix([P['x_n'], 0, P['z_n']])
    es = sp.Matrix([P['cos_tilt'], 0, -P['sin_tilt']])    # shaft axis, tower-top frame
    uvec = sp.Matrix(u)

    # The generated code computes small shared quantities once (the symbols e<i> of ``defs``: partial
    # velocities, velocity-dependent accelerations, angular velocities, ...) and M, f and k as their sums of
    # products, instead of cse of fully expanded entries: about half the operations.
    defs = []

    def let(e):
        """A symbol standing for the expression e (a number or a symbol stays itself)."""
        e = sp.sympify(e)
        if e.is_Number or e.is_Symbol:
            return e
        s = sp.Symbol(f'e{len(defs)}', real=True)
        defs.append((s, e))
        return s

    def lets(mat):
        return mat.applyfunc(let)

    def jac_u(vec):
        """∂vec/∂u (vec linear in u)."""
        return sp.Matrix([[sp.diff(e, ui) for ui in u] for e in vec])

    # Everything in platform axes first: a point at s(q) in platform axes (from O) has the world velocity
    # v = v_O + R (ω_p × s + ṡ), so ∂r/∂q_k = R B_k with B_k = ∂ω_p/∂u_k × s + ∂s/∂q_k (zero for the
    # translations, whose partial velocity is the world axis), and the velocity-dependent acceleration R a_b,
    # a_b = ω_p × (ω_p × s) + 2 ω_p × ṡ + α_p × s + s̈ (α_p, s̈: the velocity-dependent parts of the rates of
    # ω_p and ṡ).  As R is orthogonal, m J_Tᵀ J_T and m J_Tᵀ a are m Bᵀ B and m Bᵀ a_b, and the rows of the
    # translations read R Σ m B and R Σ m a_b.
    axis = {i: COORDINATES.index(cn) for i, cn in enumerate(active) if COORDINATES.index(cn) < 3}  # -> world axis
    M = sp.zeros(n, n)
    f = sp.zeros(n, 1)
    Rs = lets(R)
    wps, JRp, alps = lets(w_p), lets(jac_u(w_p)), lets(dot(w_p))
    m_tot = P['m_p'] + P['m_t'] + P['m_n']

    # Tower and RNA: one rigid body (the tower frame), referred to its hinge H at s_H = z_tb e_z on the platform
    # axis, with its mass m_c, first moment h = Σ m d and inertia I_H about H (tower axes, constants).  Its
    # angular velocity is ω = ω_p + ω_rel (platform axes; tower axes: ω_top = R_tᵀ ω), with the velocity-
    # dependent rate α = α_p + ω̇_rel + ω_p × ω_rel (Ṙ_t R_tᵀ = [ω_rel]×) and the partials Ω_k = ∂ω/∂u_k.  A
    # point at d from H has B_k = T_k + Ω_k × R_t d and a_b = a_H + α × R_t d + ω × (ω × R_t d) (T, a_H: those
    # of H), so Σ m Bᵀ B = m_c Tᵀ T + Tᵀ C + Cᵀ T + J_topᵀ I_H J_top with C_k = Ω_k × R_t h, and so on.  The
    # m_c terms of H are those of a point mass on the platform axis: they go with the platform, referred to O
    # (inertia about O, first moment μ e_z; O has no velocity-dependent acceleration).
    m_c = P['m_t'] + P['m_n']
    d_tb, d_nb = sp.Matrix([0, 0, P['d_t']]), sp.Matrix([P['x_n'], 0, L + P['z_n']])

    def steiner(m, d):
        return m * ((d.T * d)[0] * sp.eye(3) - d * d.T)

    I_O = sp.diag(P['I_p'], P['I_p'], P['I_pz']) + steiner(P['m_p'], sp.Matrix([0, 0, P['zc_p']])) + steiner(
        m_c, sp.Matrix([0, 0, P['z_tb']]))
    mu = sp.Matrix([0, 0, P['m_p'] * P['zc_p'] + m_c * P['z_tb']])
    M += JRp.T * I_O * JRp
    Fp = I_O * alps + _cross(wps, I_O * wps)    # the velocity-dependent torques read by ∂ω_p/∂u (f −= JRpᵀ Fp)
    SB = lets(sp.Matrix.hstack(*[_cross(JRp[:, k], mu) for k in range(n)]))     # Σ m B over the bodies
    SA = _cross(alps, mu) + _cross(wps, _cross(wps, mu))                      # Σ m a_b over the bodies

    h_H = P['m_t'] * d_tb + P['m_n'] * d_nb
    I_H = (sp.diag(P['I_t'], P['I_t'], P['I_tz'])
           + sp.Matrix([[P['I_nx'], 0, P['I_nxz']], [0, P['I_n'], 0], [P['I_nxz'], 0, P['I_nz']]])
           + steiner(P['m_t'], d_tb) + steiner(P['m_n'], d_nb))
    z_tb = sp.Matrix([0, 0, P['z_tb']])
    RtT = lets(Rt.T)
    # ω̇_rel (velocity-dependent part) by hand: along the motion ȧ, ḃ are constant, so is w_t = a ḃ − b ȧ, and
    # ċ = −(a ȧ + b ḃ)/c; the derivatives of 1/c, 1/(1 + c) and 1/(c (1 + c)) follow.
    cd = -(a * ad + b * bd) / c
    g1, g2 = 1 / c, 1 / (1 + c)
    g1d, g2d = -cd * g1**2, -cd * g2**2
    g3, g3d = g1 * g2, g1d * g2 + g1 * g2d
    dwr = lets(sp.Matrix([-bd * g1d + ad * wt * g3 + a * wt * g3d, ad * g1d + bd * wt * g3 + b * wt * g3d, wt * g2d]))
    wrs, JRr = lets(w_rel), lets(jac_u(w_rel))
    Om, Wp = lets(JRp + JRr), lets(wps + wrs)
    Ap = lets(alps + dwr + _cross(wps, wrs))
    wts, JRt, alt = lets(RtT * Wp), lets(RtT * Om), lets(RtT * Ap)
    hp = lets(RtT.T * h_H)
    T = lets(sp.Matrix.hstack(*[_cross(JRp[:, k], z_tb) for k in range(n)]))
    aH = lets(_cross(alps, z_tb) + _cross(wps, _cross(wps, z_tb)))
    C = lets(sp.Matrix.hstack(*[_cross(Om[:, k], hp) for k in range(n)]))
    bt = lets(_cross(Ap, hp) + _cross(Wp, _cross(Wp, hp)))
    IJ = lets(I_H * JRt)
    M += T.T * C + C.T * T + JRt.T * IJ
    # T_k·b = ∂ω_p/∂u_k·(z_tb e_z × b), Ω = ∂ω_p/∂u + ∂ω_rel/∂u; the spin momentum J_x φ̇_r e_s of the drivetrain
    # turns with the tower top (Kane's form of Lagrange's gyroscopic terms of T_spin).
    hxa = lets(_cross(hp, aH))
    Fp += _cross(z_tb, bt) + hxa
    f -= JRr.T * hxa + JRt.T * (I_H * alt + _cross(wts, I_H * wts + P['J_x'] * azd * es))
    SB += C
    SA += bt
    SBs = lets(SB)
    for i, ax in axis.items():
        for j in range(n):
            if j in axis:
                M[i, j] += m_tot if axis[j] == ax else 0
            else:
                M[i, j] += (Rs[ax, :] * SBs[:, j])[0]
                M[j, i] += (Rs[ax, :] * SBs[:, j])[0]

    # Added mass (Kirchhoff): ν = [Rᵀ v_O; ω_p] in body axes, whose velocity-dependent rate is [−ω_p × Rᵀ v_O; α_p].
    A = sp.zeros(6, 6)
    A[0, 0] = A[1, 1] = P['A11']
    A[2, 2] = P['A33']
    A[3, 3] = A[4, 4] = P['A55']
    A[5, 5] = P['A66']
    A[0, 4] = A[4, 0] = P['A15']
    A[1, 3] = A[3, 1] = -P['A15']
    v_b = lets(Rs.T * vO)
    Jn = sp.Matrix.vstack(sp.Matrix(3, n, lambda r_, k: Rs[axis[k], r_] if k in axis else 0), JRp)
    nu = sp.Matrix([*v_b, *wps])
    dnu = sp.Matrix([*lets(-_cross(wps, v_b)), *alps])
    mom = A * nu
    Pm, Lm = mom[:3, 0], mom[3:, 0]
    vb, wb = nu[:3, 0], nu[3:, 0]
    kirch = sp.Matrix([*_cross(wb, Pm), *(_cross(wb, Lm) + _cross(vb, Pm))])
    MA = Jn.T * A * Jn
    for i, ax in axis.items():                     # R diag(A11, A11, A33) Rᵀ = A11 I + (A33 − A11) a₃ a₃ᵀ
        for j, bx in axis.items():
            MA[i, j] = (P['A11'] if ax == bx else 0) + (P['A33'] - P['A11']) * Rs[ax, 2] * Rs[bx, 2]
    M += MA
    Y = lets(A * dnu + kirch)
    Fp += Y[3:, 0]
    f -= JRp.T * lets(Fp)
    SAs = lets(SA + Y[:3, 0])                     # Σ m a_b and the fluid's translational terms, platform axes
    for i, ax in axis.items():
        f[i] -= (Rs[ax, :] * SAs)[0]

    # Spinning drivetrain: T = ½ J φ̇² + J_x φ̇ (ω_top·e_s), ω_top·e_s = h·u; Lagrange's equations of it, in
    # Kane's form: the spin angular momentum J_x φ̇ e_s (tower axes) turning with ω_top (in the tower's f above),
    # the mass coupling J_x h and the rate e_s·α_top.
    if 'rotor_azimuth' in active:
        ia = active.index('rotor_azimuth')
        h = list(es.T * JRt)
        M[ia, ia] += P['J_r']
        for i in range(n):
            if i != ia:
                M[i, ia] += P['J_x'] * h[i]
                M[ia, i] += P['J_x'] * h[i]
        f[ia] -= P['J_x'] * (es.T * alt)[0]
        H = list(h)
        H[ia] = sp.S.One
    else:
        H = [sp.S.Zero] * n

    # Entries of M that vanish identically (e.g. heave-yaw: R₃·(Σ m B_yaw) = 0) but not term by term: exact
    # zeros, as the world-frame form has them (the straight-line solve leaves them out).
    for i in range(n):
        for j in range(i + 1, n):
            if M[i, j] != 0 and _vanishes(M[i, j], defs):
                M[i, j] = M[j, i] = sp.S.Zero

    # --- potential ----------------------------------------------------------------------------------
    a3z = a3[2]
    Kmat = sp.zeros(6, 6)
    for i in range(6):
        for j in range(i, 6):
            Kmat[i, j] = Kmat[j, i] = P[f'K{i + 1}{j + 1}']
    rP = O + P['z_P'] * a3
    delta = sp.Matrix([rP[0], rP[1], rP[2] - P['z_P'], ph, th, ps])
    springs = sp.Rational(1, 2) * (P['k_t'] * xt**2 + P['k_ts'] * yt**2)
    zz, aa = sp.Symbol('zz', real=True), sp.Symbol('aa', real=True)
    Vh = -P['F_b'] * (zz + P['z_b'] * aa) + (P['C33'] * zz**2 + P['C_wp'] * (1 - aa**2)) / (2 * aa)
    at = {zz: Z, aa: a3z}
    V = (P['g'] * (P['m_p'] * r_pcm[2] + P['m_t'] * r_tcm[2] + P['m_n'] * r_ncm[2])
         + springs + Vh.subs(at)
         + sp.Rational(1, 2) * (delta.T * Kmat * delta)[0]
         + P['F_v'] * rP[2])
    # −∂V/∂q by the chain rule through shared quantities: gravity through Σ m B (∂r/∂q_k = R B_k), the
    # hydrostatics through (ζ, a₃z), the mooring through δ and K δ.
    dVz, dVa = let(sp.diff(Vh, zz).subs(at)), let(sp.diff(Vh, aa).subs(at))
    Kd = lets(Kmat * lets(delta))
    for i in range(n):
        grad = (dVz * sp.diff(Z, q[i]) + dVa * sp.diff(a3z, q[i])
                + sum(sp.diff(delta[r_], q[i]) * Kd[r_] for r_ in range(6))
                + P['F_v'] * sp.diff(rP[2], q[i]) + sp.diff(springs, q[i]))
        if i in axis:
            grad += P['g'] * m_tot if axis[i] == 2 else 0
        else:
            grad += P['g'] * (Rs[2, :] * SBs[:, i])[0]
        f[i] -= grad

    # --- kinematics for the applied loads and outputs (platform axes first, then turned to the world) ---
    s_top_b = z_tb + L * et
    s_hub_b = s_top_b + Rt * sp.Matrix([P['x_h'], 0, P['z_h']])
    s_top, s_hub = lets(s_top_b), lets(s_hub_b)
    d_top, d_hub = lets(jac(s_top_b)), lets(jac(s_hub_b))
    enb = RtT[0, :].T                               # rotor axis, platform axes
    en = lets(Rs * enb)
    w_world = lets(Rs * wps)
    JO = jac(O)
    JW = lets(Rs * JRp)
    r_top = O + Rs * s_top
    r_hub = O + Rs * s_hub
    v_top = vO + Rs * lets(_cross(wps, s_top) + d_top * uvec)
    v_hub = vO + Rs * lets(_cross(wps, s_hub) + d_hub * uvec)
    sxe = lets(_cross(s_hub, enb))                  # en·R (ω_k × s_hub) = (s_hub × en_b)·ω_k
    G = [en[axis[i]] if i in axis else (sxe.T * JRp[:, i] + enb.T * d_hub[:, i])[0] for i in range(n)]
    kin = ([*Rs[:, 0], *Rs[:, 1], *Rs[:, 2]] + list(vO) + list(w_world) + list(en)
           + [sum(gi * ui for gi, ui in zip(G, u))] + list(r_top) + list(v_top) + list(r_hub) + list(v_hub)
           + G + H + list(JO.row(0)) + list(JO.row(1)) + list(JO.row(2))
           + list(JW.row(0)) + list(JW.row(1)) + list(JW.row(2)))
    assert len(kin) == len(KIN_SCALARS) + len(KIN_BLOCKS) * n
    return dict(q=q, u=u, P=P, M=M, f=f, kin=kin, V=V, n=n, active=active, defs=defs)


HEADER = '''"""Equations of motion of the {model} model, generated by ``python -m fwt_sim.derive``.

Do not edit: the derivation is in fwt_sim/derive.py (paper eq. 4-7).
Coordinates (state order): {coords}.
"""
# flake8: noqa
import math

import numba

MODEL = {model!r}
DOF_NAMES = {coords!r}
N_DOF = {n}
PARAM_NAMES = {params!r}
KIN_SCALARS = {kin_scalars!r}
KIN_BLOCKS = {kin_blocks!r}
N_KIN = {nkin}
#: Parameter-only constants appended to the parameter vector (derived_parameters).
DERIVED_NAMES = {derived!r}
N_PARAMS = len(PARAM_NAMES) + len(DERIVED_NAMES)
'''


class _Printer(PythonCodePrinter):
    """Python code of the generated kernels: an integer power with a negative exponent as ``1/x**n``.

    numba compiles ``x**(-n)`` (n a literal int) with a ZeroDivisionError branch whatever the error model;
    ``1/x**n`` is the same arithmetic (x**n by multiplications, then one division) without it.
    """

    def _print_Pow(self, expr, rational=False):
        b, e = expr.as_base_exp()
        if e == -1:
            return '1/' + self.parenthesize(b, 60)
        if e.is_Integer and e < 0:
            return '1/' + self.parenthesize(sp.Pow(b, -e, evaluate=False), 60)
        return super()._print_Pow(expr, rational=rational)


_PRINTER = _Printer({'fully_qualified_modules': True, 'standard': 'python3'})


class _Hoisted:
    """Parameter-only subexpressions of the generated code, computed once per model at build time.

    Each gets a symbol ``pc<i>``; the model's parameter vector is PARAM_NAMES followed by these
    (``derived_parameters`` of the generated module), so a kernel reads ``L_t**(-2)`` or ``m_n + m_p + m_t``
    from p instead of computing it in every right-hand side.
    """

    def __init__(self, params):
        self.params = set(params)
        self.known = set(params)            # parameters and hoisted symbols
        self.index = {}                      # expression -> symbol
        self.items = []                      # (symbol, expression), in dependency order

    def _is_par(self, e):
        return not e.is_Number and e.free_symbols <= self.known

    def symbol(self, e):
        if e in self.known:
            return e
        if e not in self.index:
            s = sp.Symbol(f'pc{len(self.items)}', real=True)
            self.index[e] = s
            self.items.append((s, e))
            self.known.add(s)
        return self.index[e]

    def __call__(self, e):
        """e with its parameter-only parts replaced: whole subexpressions, and the parameter-only
        factors of a product and terms of a sum grouped into one (a reassociation: rounding only)."""
        if e.is_Atom:
            return e
        if self._is_par(e):
            return self.symbol(e)
        args = [self(a) for a in e.args]
        if isinstance(e, (sp.Mul, sp.Add)):
            par = [a for a in args if a.is_Number or a in self.known]
            if len(par) >= 2 and any(not a.is_Number for a in par) and not (
                    isinstance(e, sp.Mul) and len(par) == 2 and sp.S.NegativeOne in par):   # a negation: free
                rest = [a for a in args if not (a.is_Number or a in self.known)]
                return e.func(self.symbol(e.func(*par)), *rest)
        return e.func(*args)


def _topological(lines):
    """The (symbol, expression) lines reordered so that each comes after the lines whose symbols it reads (a
    stable depth-first order: a line's inputs are placed just before it)."""
    index = {s: i for i, (s, _) in enumerate(lines)}
    done, order = set(), []
    for i0 in range(len(lines)):
        stack = [(i0, False)]
        while stack:
            i, expanded = stack.pop()
            if i in done:
                continue
            if expanded:
                done.add(i)
                order.append(lines[i])
                continue
            stack.append((i, True))
            deps = sorted((index[x] for x in lines[i][1].free_symbols if x in index and index[x] not in done),
                          reverse=True)
            stack.extend((j, False) for j in deps)
    return order


def _emit(name, args, unpack, outputs, targets, doc, hoist, tc_line=('', ()), defs=()):
    """Python source of an njit function computing ``outputs`` into ``targets`` with common subexpressions.

    ``defs``: (symbol, expression) pairs the outputs may read (computed before them, only the needed ones);
    ``unpack``: {symbol name: source line} of the inputs the code may read (only the used ones are emitted);
    ``hoist``: the model's _Hoisted, which takes the parameter-only subexpressions; ``tc_line``: (source line
    of the tower cosine tc, the symbols it reads).
    """
    tc = sp.Symbol('tc', real=True)
    nd = len(defs)
    outputs = [sp.sympify(e).replace(lambda x: isinstance(x, TowerCos), lambda x: tc)
               for e in [e for _, e in defs] + list(outputs)]
    repl, reduced = sp.cse(outputs, symbols=sp.numbered_symbols('c'), optimizations='basic')
    if nd:
        repl = _topological(list(repl) + [(s, e) for (s, _), e in zip(defs, reduced[:nd])])
        reduced = reduced[nd:]
        need = set().union(*(e.free_symbols for e in reduced))
        keep = []
        for sym, expr in reversed(repl):
            if sym in need:
                keep.append((sym, expr))
                need |= expr.free_symbols
        repl = keep[::-1]
    body = []
    sub = {}
    for sym, expr in repl:
        e = hoist(expr.xreplace(sub))
        if e in hoist.known:                # parameter-only: read from p
            sub[sym] = e
        else:
            body.append((sym, e))
    reduced = [hoist(e.xreplace(sub)) for e in reduced]
    used = set().union(*(e.free_symbols for _, e in body), *(e.free_symbols for e in reduced))
    if tc in used:
        used |= set(tc_line[1])
    lines = ['', '', '@numba.njit(cache=True, fastmath=False, error_model=\'numpy\')',
             f'def {name}({", ".join(args)}):', f'    """{doc}"""']
    lines += [line for nm, line in unpack if nm is None or sp.Symbol(nm, real=True) in used]
    lines += [f'    {s} = p[{len(PARAM_NAMES) + i}]' for i, (s, _) in enumerate(hoist.items) if s in used]
    if tc in used:
        lines.append(tc_line[0])
    for sym, expr in body:
        lines.append(f'    {sym} = {_PRINTER.doprint(expr)}')
    if targets is None:
        lines.append('    return ' + ', '.join(_PRINTER.doprint(e) for e in reduced))
    else:
        for tgt, e in zip(targets, reduced):
            lines.append(f'    {tgt} = {_PRINTER.doprint(e)}')
    return '\n'.join(lines) + '\n'


def _solve_source(n: int, zeros) -> str:
    """Python source of an njit ``solve(M, b, out)``: M out = b by LDLᵀ, straight-line code.

    The operations are those of the loop in fwt_sim/model.py (_solve), in the same order, so the result is
    the same floats; the entries of L that are zero because M has structural zeros (``zeros``: pairs (i, j)
    with M[i, j] ≡ 0, from the derivation) and no fill-in are left out, which changes no value (their terms
    are exact zeros). Reads the lower triangle of M only; M and b are left unchanged.
    """
    z = {(max(i, j), min(i, j)) for i, j in zeros}
    lnz = {}                                # (i, j), i > j: L[i, j] not identically zero
    lines = ['', '', "@numba.njit(cache=True, fastmath=False, error_model='numpy')", 'def solve(M, b, out):',
             f'    """out = M⁻¹ b for the symmetric positive-definite M (LDLᵀ, unrolled; structural zeros of M: '
             f'{sorted(z) or "none"})."""']
    for j in range(n):
        ks = [k for k in range(j) if lnz[(j, k)]]
        lines += [f'    t{j}_{k} = l{j}_{k} * d{k}' for k in ks]
        lines.append(f'    d{j} = M[{j}, {j}]' + ''.join(f' - l{j}_{k} * t{j}_{k}' for k in ks))
        lines.append(f'    r{j} = 1.0 / d{j}')
        for i in range(j + 1, n):
            ts = [k for k in ks if lnz[(i, k)]]
            lnz[(i, j)] = (i, j) not in z or bool(ts)
            if lnz[(i, j)]:
                base = '0.0' if (i, j) in z else f'M[{i}, {j}]'
                lines.append(f'    l{i}_{j} = ({base}' + ''.join(f' - l{i}_{k} * t{j}_{k}' for k in ts) + f') * r{j}')
    for i in range(n):
        lines.append(f'    y{i} = b[{i}]' + ''.join(f' - l{i}_{k} * y{k}' for k in range(i) if lnz[(i, k)]))
    for i in range(n - 1, -1, -1):
        lines.append(f'    out[{i}] = x{i} = y{i} * r{i}'
                     + ''.join(f' - l{k}_{i} * x{k}' for k in range(i + 1, n) if lnz[(k, i)]))
    return '\n'.join(lines) + '\n'


def generate(model: str = '4dof') -> str:
    """Source text of the generated module of one model."""
    d = derive(model)
    n, M, f, kin, V = d['n'], d['M'], d['f'], d['kin'], d['V']
    hoist = _Hoisted(d['P'].values())
    unpack_q = [(f'q{i}', f'    q{i} = q[{i}]') for i in range(n)]
    unpack_u = [(f'u{i}', f'    u{i} = u[{i}]') for i in range(n)]
    unpack_p = [(nm, f'    {nm} = p[{k}]') for k, nm in enumerate(PARAM_NAMES)]
    lat = [f'q{d["active"].index(c)}' for c in ('tower_top_fore_aft', 'tower_top_side_side') if c in d['active']]
    if lat:
        inv_l2 = hoist.symbol(1 / d['P']['L_t']**2)
        tc_line = (f'    tc = math.sqrt(1 - ({" + ".join(f"{x}*{x}" for x in lat)})*{inv_l2})',
                   (inv_l2, *(sp.Symbol(x, real=True) for x in lat)))
    else:
        tc_line = ('    tc = 1.0', ())
    m_entries = [M[i, j] for i in range(n) for j in range(i, n)]
    m_idx = [f'M[{j}, {i}]' for i in range(n) for j in range(i, n)]      # the lower triangle: what solve reads
    src = _emit('evaluate', ['q', 'u', 'p', 'M', 'f', 'k'], unpack_q + unpack_u + unpack_p,
                m_entries + list(f) + kin, m_idx + [f'f[{i}]' for i in range(n)]
                + [f'k[{i}]' for i in range(len(kin))],
                'Mass matrix M (its lower triangle; the strict upper one is left as it is), forcing f '
                '(M q̈ = f + Q) and kinematics k at (q, u); one pass, shared subexpressions.', hoist, tc_line,
                d['defs'])
    funcs = [src, _solve_source(n, [(i, j) for i in range(n) for j in range(i + 1, n) if M[i, j] == 0])]
    funcs.append(_emit('kinematics', ['q', 'u', 'p', 'k'], unpack_q + unpack_u + unpack_p, kin,
                       [f'k[{i}]' for i in range(len(kin))], 'Kinematics k at (q, u) (no M, f).', hoist, tc_line,
                       d['defs']))
    okin = [kin_index(nm, n) for nm in OUTPUT_KIN]
    funcs.append(_emit('output_kinematics', ['q', 'u', 'p', 'k'], unpack_q + unpack_u + unpack_p,
                       [kin[i] for i in okin], [f'k[{i}]' for i in okin],
                       f'The entries {", ".join(OUTPUT_KIN)} of the kinematics k at (q, u) (the others are left as they '
                       'are): what the sensors and the output channels read.', hoist, tc_line, d['defs']))
    funcs.append(_emit('potential', ['q', 'p'], unpack_q + unpack_p, [V], None,
                       'Potential energy V (J) of gravity, springs, hydrostatics and mooring.', hoist, tc_line))
    parts = [HEADER.format(model=model, coords=d['active'], n=n, params=PARAM_NAMES, nkin=len(kin),
                           kin_scalars=KIN_SCALARS, kin_blocks=KIN_BLOCKS,
                           derived=tuple(str(s) for s, _ in hoist.items))]
    parts.append(_derived_source(hoist))
    return '\n'.join(parts + funcs)


def _derived_source(hoist) -> str:
    """Python source of ``derived_parameters(p)``: the hoisted constants (plain Python, run once per model)."""
    used = set().union(*(e.free_symbols for _, e in hoist.items))
    lines = ['', '', 'def derived_parameters(p):',
             '    """The parameter-only constants DERIVED_NAMES of the kernels from p = PARAM_NAMES values; the '
             'kernels read them\n    at p[len(PARAM_NAMES) + i] (fwt_sim.model.build_model appends them)."""']
    lines += [f'    {nm} = p[{k}]' for k, nm in enumerate(PARAM_NAMES) if sp.Symbol(nm, real=True) in used]
    lines += [f'    {s} = {_PRINTER.doprint(e)}' for s, e in hoist.items]
    lines.append(f'    return ({", ".join(str(s) for s, _ in hoist.items)},)')
    return '\n'.join(lines) + '\n'


def generated_path(model: str) -> str:
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), f'_eom{model[0]}.py')


def main(argv=None) -> int:
    models = list(argv) if argv else list(MODELS)
    for model in models:
        t0 = time.perf_counter()
        src = generate(model)
        path = generated_path(model)
        with open(path, 'w', encoding='utf-8') as fh:
            fh.write(src)
        print(f'wrote {path} ({len(src.splitlines())} lines, {time.perf_counter() - t0:.1f} s)')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
