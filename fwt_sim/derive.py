"""Symbolic derivation of the reduced multibody equations of motion (paper eq. 4-7).

The paper sets up the Newton-Euler equations of the bodies platform, tower and
rotor-nacelle assembly (RNA) in a symbolic environment and projects them on the
generalized coordinates (eq. 4-6).  For a scleronomic holonomic system this is
the same as Lagrange's equations of the second kind, which is what is done here
with sympy:

    M(q) q̈ = f(q, q̇) + Q_nc,      M = ∂²T/∂q̇²,
    f_i = ∂T/∂q_i − Σ_j ∂²T/∂q̇_i∂q_j q̇_j − ∂V/∂q_i        (eq. 7: q̈ = M⁻¹(p − k))

with q = [x_p, β_p, x_t, φ] (eq. 5):

* x_p: surge of the platform reference point, the point of the spar axis at
  mean sea level (MSL) in the undisplaced position; no heave: it stays at z = 0.
* β_p: platform pitch, positive tilting the top downwind (+x), rotation about +y.
* x_t: tower-top displacement in platform coordinates.  The tower is a rigid
  body hinged at the tower base; its angle α relative to the platform is
  α = asin(x_t / L_t), so x_t is exactly the tower-top displacement normal to
  the platform axis.  The RNA is rigidly attached to the tower top.
* φ: rotor azimuth.  In the planar model the spin axis lies in the x-z plane and
  the rotor's spin kinetic energy is ½ J φ̇² (no gyroscopic coupling in 2-D).

Nothing is linearized: the sines and cosines of β_p and α stay exact.

Conservative forces enter through the potential V: gravity of every body,
the tower spring, buoyancy (a constant vertical force ρgV at the body-fixed
centre of buoyancy), the waterplane moment, the surge mooring spring at its
body-fixed attachment point and the constant vertical mooring pretension at the
fairlead.  The added mass of the hull is a kinetic-energy term (Kirchhoff form):
T_add = ½ (A11 u_n² + 2 A15 u_n β̇ + A55 β̇²), u_n = ẋ_p cos β_p the velocity of the
reference point normal to the hull axis.  Non-conservative forces (aerodynamic
thrust and torque, Morison drag, tower damping, generator torque) are applied
numerically through the Jacobians generated here.

Run ``python -m fwt_sim.derive`` to regenerate ``fwt_sim/_eom4.py``; the test
suite checks that the generated file is up to date.
"""
from __future__ import annotations

import os
import sys

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

#: Parameter vector of the generated code, in order.  Lengths in m (z up from
#: MSL along the platform axis, or in the tower-top frame), masses in kg,
#: inertias in kg·m² about the body's own CM, forces in N.
PARAM_NAMES = (
    'g',            # gravity, m/s²
    'm_p', 'zc_p', 'I_p',          # platform mass, CM on the axis, pitch inertia
    'A11', 'A15', 'A55',           # hull added mass about the MSL reference, body axes
    'F_b', 'z_b', 'C_wp',          # buoyancy ρgV, centre of buoyancy, waterplane ρgI_wp
    'c_m', 'z_m', 'F_v', 'z_v',    # mooring surge stiffness & attachment, vertical pretension & fairlead
    'z_tb', 'L_t', 'd_t', 'm_t', 'I_t',   # tower base, length, CM from base, mass, inertia
    'k_t',                         # tower equivalent stiffness on x_t, N/m
    'm_n', 'x_n', 'z_n', 'I_n',    # RNA mass, CM offset in the tower-top frame, pitch inertia
    'x_h', 'z_h',                  # hub (rotor apex) offset in the tower-top frame
    'J_r',                         # drivetrain inertia on the low-speed shaft
)

N_DOF = 4
KIN_NAMES = ('G0', 'G1', 'G2', 'G3',   # generalized-force coefficients of a thrust along the rotor axis
             'v_ax',                   # hub velocity along the rotor axis, m/s
             'x_top', 'xd_top',        # absolute x of the tower top and its velocity
             'x_hub', 'z_hub', 'xd_hub',
             'cos_axis')               # cos of the rotor-axis inclination (β_p + α)


def derive():
    """Return the sympy expressions (M, f, kin, T, V) and the symbols."""
    q = sp.symbols('q0:4', real=True)
    u = sp.symbols('u0:4', real=True)
    P = {n: sp.Symbol(n, real=True) for n in PARAM_NAMES}
    x, b, xt, phi = q
    xd, bd, xtd, phid = u
    t = sp.Symbol('t')
    # Time-dependent stand-ins so that velocities follow from positions by differentiation.
    qf = [sp.Function(f'Q{i}')(t) for i in range(4)]
    sub_q = {qf[i]: q[i] for i in range(4)}
    sub_u = {sp.Derivative(qf[i], t): u[i] for i in range(4)}

    X, B, XT = qf[0], qf[1], qf[2]
    a = sp.asin(XT / P['L_t'])                       # tower angle relative to the platform
    ea = sp.Matrix([sp.sin(B), sp.cos(B)])           # platform axis (x, z)
    gam = B + a
    et = sp.Matrix([sp.sin(gam), sp.cos(gam)])        # tower axis
    en = sp.Matrix([sp.cos(gam), -sp.sin(gam)])       # rotor axis (downwind normal to the tower)
    O = sp.Matrix([X, 0])

    r_p = O + P['zc_p'] * ea
    r_tb = O + P['z_tb'] * ea
    r_t = r_tb + P['d_t'] * et
    r_top = r_tb + P['L_t'] * et
    r_n = r_top + P['x_n'] * en + P['z_n'] * et
    r_hub = r_top + P['x_h'] * en + P['z_h'] * et

    def vel(r):
        return r.diff(t)

    def to_qu(e):
        return e.subs(sub_u).subs(sub_q)

    def ke_point(m, r):
        v = vel(r)
        return sp.Rational(1, 2) * m * (v.T * v)[0]

    bdot = sp.Derivative(B, t)
    gdot = sp.diff(gam, t)
    un = sp.Derivative(X, t) * sp.cos(B)
    T = (ke_point(P['m_p'], r_p) + sp.Rational(1, 2) * P['I_p'] * bdot**2
         + sp.Rational(1, 2) * (P['A11'] * un**2 + 2 * P['A15'] * un * bdot + P['A55'] * bdot**2)
         + ke_point(P['m_t'], r_t) + sp.Rational(1, 2) * P['I_t'] * gdot**2
         + ke_point(P['m_n'], r_n) + sp.Rational(1, 2) * P['I_n'] * gdot**2
         + sp.Rational(1, 2) * P['J_r'] * sp.Derivative(qf[3], t)**2)
    V = (P['g'] * (P['m_p'] * r_p[1] + P['m_t'] * r_t[1] + P['m_n'] * r_n[1])
         + sp.Rational(1, 2) * P['k_t'] * XT**2
         - P['F_b'] * P['z_b'] * sp.cos(B)                       # buoyancy at the body-fixed CB
         + P['C_wp'] * (1 - sp.cos(B))                           # waterplane restoring
         + sp.Rational(1, 2) * P['c_m'] * (X + P['z_m'] * sp.sin(B))**2   # surge spring
         + P['F_v'] * P['z_v'] * sp.cos(B))                      # downward pretension at the fairlead
    T = to_qu(T)
    V = to_qu(V)

    M = sp.zeros(4, 4)
    dT_du = [sp.diff(T, ui) for ui in u]
    for i in range(4):
        for j in range(4):
            M[i, j] = sp.diff(dT_du[i], u[j])
    f = sp.zeros(4, 1)
    for i in range(4):
        f[i] = (sp.diff(T, q[i]) - sum(sp.diff(dT_du[i], q[j]) * u[j] for j in range(4))
                - sp.diff(V, q[i]))

    r_hub_q = r_hub.subs(sub_q)
    en_q = en.subs(sub_q)
    G = [(r_hub_q.diff(q[i]).T * en_q)[0] for i in range(4)]
    v_hub = to_qu(vel(r_hub))
    v_top = to_qu(vel(r_top))
    kin = G + [sum(G[i] * u[i] for i in range(4)),
               r_top.subs(sub_q)[0], v_top[0],
               r_hub_q[0], r_hub_q[1], v_hub[0],
               sp.cos(gam.subs(sub_q))]
    return dict(q=q, u=u, P=P, M=M, f=f, kin=kin, T=T, V=V)


HEADER = '''"""Equations of motion of the 4-DOF model, generated by ``python -m fwt_sim.derive``.

Do not edit: the derivation is in fwt_sim/derive.py (paper eq. 4-7).
"""
# flake8: noqa
import math

import numba

PARAM_NAMES = {params!r}
KIN_NAMES = {kin!r}
'''


def _emit(name, args, outputs, out_name, scalar=False):
    """Python source of an njit function computing ``outputs`` with common subexpressions."""
    repl, reduced = sp.cse(outputs, symbols=sp.numbered_symbols('c'), optimizations='basic')
    printer = PythonCodePrinter({'fully_qualified_modules': True,
                                                    'standard': 'python3'})
    lines = ['', '', '@numba.njit(cache=True, fastmath=False)', f'def {name}({", ".join(args)}):']
    lines.append('    q0, q1, q2, q3 = q[0], q[1], q[2], q[3]')
    if 'u' in args:
        lines.append('    u0, u1, u2, u3 = u[0], u[1], u[2], u[3]')
    for k, n in enumerate(PARAM_NAMES):
        lines.append(f'    {n} = p[{k}]')
    for sym, expr in repl:
        lines.append(f'    {sym} = {printer.doprint(expr)}')
    if scalar:
        lines.append('    return ' + ', '.join(printer.doprint(e) for e in reduced))
    else:
        for idx, e in zip(out_name, reduced):
            lines.append(f'    {idx} = {printer.doprint(e)}')
    return '\n'.join(lines) + '\n'


def generate() -> str:
    """Source text of the generated module."""
    d = derive()
    M, f, kin = d['M'], d['f'], d['kin']
    parts = [HEADER.format(params=PARAM_NAMES, kin=KIN_NAMES)]
    m_entries = [M[i, j] for i in range(4) for j in range(i, 4)]
    m_idx = [f'M[{i}, {j}]' for i in range(4) for j in range(i, 4)]
    src = _emit('mass_matrix', ['q', 'p', 'M'], m_entries, m_idx)
    src = src.rstrip('\n') + '\n' + ''.join(
        f'    M[{j}, {i}] = M[{i}, {j}]\n' for i in range(4) for j in range(i + 1, 4))
    parts.append(src)
    parts.append(_emit('forcing', ['q', 'u', 'p', 'f'], list(f), [f'f[{i}]' for i in range(4)]))
    parts.append(_emit('kinematics', ['q', 'u', 'p', 'k'], kin, [f'k[{i}]' for i in range(len(kin))]))
    parts.append(_emit('energy', ['q', 'u', 'p'], [d['T'], d['V']], None, scalar=True))
    return '\n'.join(parts)


GENERATED_PATH = os.path.join(os.path.dirname(os.path.abspath(__file__)), '_eom4.py')


def main(argv=None) -> int:
    src = generate()
    with open(GENERATED_PATH, 'w', encoding='utf-8') as fh:
        fh.write(src)
    print(f'wrote {GENERATED_PATH} ({len(src.splitlines())} lines)')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
