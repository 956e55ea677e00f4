#!/usr/bin/env python3
"""Where the time of one control step goes: every model kernel timed inside compiled loops.

    .venv/bin/python bench/profile_step.py [--platform spar1] [--n 200000] [--repeat 7]

Each kernel is called ``n`` times from an njit loop (no Python dispatch in the figure) at the
16 m/s operating point of the platform, and the median of ``repeat`` loops is printed in ns per
call. The parts of one right-hand side (RHS) evaluation are timed the same way, plus the pieces
that the kernels do not show on their own: the cost of an ``np.empty`` inside a compiled
function (the kernels allocate their work arrays on every call) and the strip loop of the Morison
forces. The last block times the Python-side calls of the step-at-a-time path (Plant + Python
controller), i.e. what the compiled closed loop (fwt_sim.closed_loop) removes.

Findings are summarised in bench/README.md.
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

import numba  # noqa: E402
import numpy as np  # noqa: E402


def _median_ns(fn, n: int, repeat: int, args) -> float:
    """Median CPU time per call, ns (process time: less sensitive to other work on a shared machine)."""
    fn(10, *args)                           # compile / warm
    ts = []
    for _ in range(repeat):
        t0 = time.process_time()
        fn(n, *args)
        ts.append(time.process_time() - t0)
    return statistics.median(ts) / n * 1e9


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--platform', default='spar1')
    ap.add_argument('--n', type=int, default=200_000)
    ap.add_argument('--repeat', type=int, default=7)
    args = ap.parse_args()

    from fwt_sim import _eom4 as eom
    from fwt_sim import model as mdl
    from fwt_sim.aero import rotor_loads
    from fwt_sim.borrowed import borrow
    from fwt_sim.oppoint import operating_point
    from fwt_sim.plant import _airy_u_and_a
    from fwt_sim.scenario import build_controller, load_scenario
    from fwt_sim.simulate import make_plant

    scn = load_scenario('default', {'platform': args.platform, 'duration': 10.0})
    model, ctl, wind, plant = make_plant(scn)
    op = operating_point(model, ctl, 16.0)
    x = np.array(op.state)
    p, ap_, strips = model.p, model.ap, model.strips
    pitch, trq = op.blade_pitch, op.gen_torque
    ns = model.n_strips
    z = np.zeros(ns)
    n, rep = args.n, args.repeat

    # Every array is an argument: numba freezes global arrays as constants, and LLVM could then fold
    # part of the work away.
    @numba.njit
    def t_advance(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        for _ in range(m):
            y = mdl.advance(x, p, ap_, strips, 0.05, 2, 16.0, 16.1, pitch, trq, z, z, z, z)
            s += y[0]
        return s

    @numba.njit
    def t_rhs_borrowed(m, x, p, ap_, strips, pitch, trq, z):
        dx = np.empty(8)
        w = np.empty(32)
        wm = np.empty((2, 4, 4))
        B = borrow
        xb, pb, apb, zb, dxb, wb, wmb = B(x), B(p), B(ap_), B(z), B(dx), B(w), B(wm)
        sb = (B(strips[0]), B(strips[1]), B(strips[2]), B(strips[3]), B(strips[4]), B(strips[5]), B(strips[6]))
        s = 0.0
        for _ in range(m):
            mdl._derivatives_into(xb, pb, apb, sb, 16.0, pitch, trq, zb, zb, dxb, wb, wmb)
            s += dxb[5]
        return s

    @numba.njit
    def t_rhs_counted(m, x, p, ap_, strips, pitch, trq, z):
        dx = np.empty(8)
        w = np.empty(32)
        wm = np.empty((2, 4, 4))
        s = 0.0
        for _ in range(m):
            mdl._derivatives_into(x, p, ap_, strips, 16.0, pitch, trq, z, z, dx, w, wm)
            s += dx[5]
        return s

    @numba.njit
    def t_derivatives(m, x, p, ap_, strips, pitch, trq, z):
        dx = np.empty(8)
        s = 0.0
        for _ in range(m):
            mdl.derivatives(x, p, ap_, strips, 16.0, pitch, trq, z, z, dx)
            s += dx[5]
        return s

    @numba.njit
    def t_loads(m, x, p, ap_, strips, pitch, trq, z):
        Q = np.empty(4)
        aux = np.empty(9)
        s = 0.0
        for _ in range(m):
            mdl._loads(x, p, ap_, strips, 16.0, pitch, trq, z, z, Q, aux)
            s += Q[1]
        return s

    @numba.njit
    def t_outputs(m, x, p, ap_, strips, pitch, trq, z):
        out = np.empty(24)
        s = 0.0
        for _ in range(m):
            mdl.outputs(0.0, x, p, ap_, strips, 16.0, pitch, trq, z, z, out)
            s += out[13]
        return s

    @numba.njit
    def t_mass(m, x, p, ap_, strips, pitch, trq, z):
        M = np.empty((4, 4))
        q = x[:4]
        s = 0.0
        for _ in range(m):
            eom.mass_matrix(q, p, M)
            s += M[1, 1]
        return s

    @numba.njit
    def t_forcing(m, x, p, ap_, strips, pitch, trq, z):
        f = np.empty(4)
        s = 0.0
        for _ in range(m):
            eom.forcing(x[:4], x[4:], p, f)
            s += f[1]
        return s

    @numba.njit
    def t_kin(m, x, p, ap_, strips, pitch, trq, z):
        k = np.empty(11)
        s = 0.0
        for _ in range(m):
            eom.kinematics(x[:4], x[4:], p, k)
            s += k[6]
        return s

    @numba.njit
    def t_rotor(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        a, b, c, d = borrow(strips[0]), borrow(strips[1]), borrow(strips[2]), borrow(strips[3])
        for i in range(m):
            th, tq, pw, ts, cp, ct = rotor_loads(11.0 + 1e-4 * (i % 1000), x[7], pitch + 1e-5 * (i % 101),
                                                 ap_[0], ap_[1], a, b, c, d)
            s += th
        return s

    @numba.njit
    def t_solve(m, x, p, ap_, strips, pitch, trq, z):
        M = np.empty((4, 4))
        eom.mass_matrix(x[:4], p, M)
        b = np.ones(4)
        out = np.empty(4)
        A = np.empty((4, 4))
        y = np.empty(4)
        s = 0.0
        for _ in range(m):
            mdl._solve_into(M, b, out, A, y)
            s += out[0]
        return s

    @numba.njit
    def t_morison(m, x, p, ap_, strips, pitch, trq, z):
        sz, kd, ki = strips[4], strips[5], strips[6]
        uw = z + 0.3
        aw = z + 0.1
        s = 0.0
        for i in range(m):
            cb = math.cos(x[1] + 1e-12 * i)
            q0 = 0.0
            q1 = 0.0
            for j in range(sz.shape[0]):
                ur = uw[j] * cb - (x[4] * cb + sz[j] * x[5])
                dF = kd[j] * abs(ur) * ur + ki[j] * aw[j] * cb
                q0 += dF
                q1 += dF * sz[j]
            s += q0 + q1
        return s

    @numba.njit
    def t_empty(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        for _ in range(m):
            a = np.empty(4)
            a[0] = x[0]
            s += a[0]
        return s

    @numba.njit
    def t_trig(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        for i in range(m):
            a = x[1] + 1e-9 * i
            s += math.sin(a) + math.cos(a)
        return s

    @numba.njit
    def t_pow(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        for i in range(m):
            a = 1.0 + x[2] / p[15] + 1e-12 * i
            s += a ** (-3 / 2)
        return s

    @numba.njit
    def _leaf(a, b, i):
        return a[i % 4] / b[0]

    @numba.njit
    def _call8(a0, a1, a2, a3, a4, a5, a6, a7, i):
        # one call of a compiled function that can raise (division): numba counts references on all 8 arrays
        return _leaf(a0, a1, i) + a2[0] + a3[0] + a4[0] + a5[0] + a6[0] + a7[0]

    @numba.njit
    def t_refcount_counted(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        for i in range(m):
            s += _call8(x, p, ap_, z, strips[4], strips[5], strips[6], strips[0], i)
        return s

    @numba.njit
    def t_refcount_borrowed(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        B = borrow
        a0, a1, a2, a3, a4, a5, a6, a7 = B(x), B(p), B(ap_), B(z), B(strips[4]), B(strips[5]), B(strips[6]), B(strips[0])
        for i in range(m):
            s += _call8(a0, a1, a2, a3, a4, a5, a6, a7, i)
        return s

    @numba.njit
    def t_asin_sqrt(m, x, p, ap_, strips, pitch, trq, z):
        s = 0.0
        for i in range(m):
            a = x[2] / p[15] + 1e-12 * i
            s += math.asin(a) + math.sqrt(1.0 - a * a)
        return s

    kargs = (x, p, ap_, strips, pitch, trq, z)
    rows = [
        ('advance (1 control step: 2 RK4 steps = 8 RHS)', t_advance),
        ('outputs (1 load evaluation + channels)', t_outputs),
        ('one RHS as advance runs it (_derivatives_into, borrowed views)', t_rhs_borrowed),
        ('  the same on ordinary arrays (reference counts on ~16 arrays)', t_rhs_counted),
        ('  derivatives() (allocating wrapper, ordinary arrays)', t_derivatives),
        ('  _loads (forcing + kinematics + rotor + Morison; allocates)', t_loads),
        ('  eom.mass_matrix', t_mass),
        ('  eom.forcing', t_forcing),
        ('  eom.kinematics', t_kin),
        ('  rotor_loads (c_P and c_T at one (tsr, pitch) lookup; borrowed tables)', t_rotor),
        ('  _solve_into (4x4 Gauss with copies into work arrays)', t_solve),
        (f'  Morison strip loop ({ns} strips)', t_morison),
        ('  np.empty(4) inside njit (one allocation + free)', t_empty),
        ('  math.sin + math.cos (one pair)', t_trig),
        ('  math.asin + math.sqrt (one pair)', t_asin_sqrt),
        ('  x ** (-3/2) (pow call, as in the generated forcing)', t_pow),
        ('call of a raising kernel with 8 ordinary array arguments', t_refcount_counted),
        ('  the same call with 8 borrowed views', t_refcount_borrowed),
    ]
    print(f'{args.platform}, 16 m/s operating point, {ns} Morison strips; median of {rep} loops of '
          f'{n} calls, ns per call (compiled loop, no dispatch):')
    res = {}
    for label, fn in rows:
        m = n if 'advance (' not in label else max(1, n // 8)
        res[label] = _median_ns(fn, m, rep, kargs)
        print(f'  {label:58s} {res[label]:9.0f} ns')

    # wave kinematics at the strips, one control step, the turbulent scenario's sea state
    sea_scn = load_scenario('turbulent', {'platform': args.platform, 'duration': 10.0})
    from fwt_sim.scenario import build_waves
    sea = build_waves(sea_scn)
    from fwt_sim.plant import StripKinematics
    sk = StripKinematics(sea, model.strips[4], 0.0, 0.05)
    om, ph, cu, ca = sk._airy
    nt = 1200
    t = np.arange(nt) * 0.05
    u = np.empty((nt, ns))
    a = np.empty((nt, ns))
    _airy_u_and_a(t, om, ph, cu, ca, u, a)
    ts = []
    for _ in range(rep):
        t0 = time.process_time()
        _airy_u_and_a(t, om, ph, cu, ca, u, a)
        ts.append(time.process_time() - t0)
    print(f'  wave kinematics at the strips per step ({om.size} components x {ns} strips) '
          f'{statistics.median(ts) / nt * 1e9:9.0f} ns')

    # Python-side calls of the step-at-a-time path (what the compiled loop removes)
    from fwt_controller.baseline import Measurement
    ctl = build_controller(scn)
    ctl.reset(op.gen_speed, pitch, trq)
    mm = Measurement(0.0, op.gen_speed, pitch, 0.0)
    k = 20_000

    def py(fn):
        ts = []
        for _ in range(rep):
            t0 = time.process_time()
            for _ in range(k):
                fn()
            ts.append(time.process_time() - t0)
        return statistics.median(ts) / k * 1e9
    print('Python side of the step-at-a-time path (Plant + controller object), ns per call:')
    for label, fn in (('Plant.measure()', plant.measure),
                      ('controller.step(Measurement)', lambda: ctl.step(mm)),
                      ('Measurement(...) construction', lambda: Measurement(0.0, 122.9, 0.2, 0.0)),
                      ('Plant.record() (outputs via Model.outputs)', lambda: plant.record(16.0, pitch, trq)),
                      ('Model.advance() dispatch + kernel', lambda: model.advance(x, 0.05, 2, 16.0, 16.0,
                                                                                  pitch, trq))):
        print(f'  {label:58s} {py(fn):9.0f} ns')
    return 0


if __name__ == '__main__':
    sys.exit(main())
