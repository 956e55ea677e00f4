#!/usr/bin/env python3
"""Where the time of one control step goes: every model kernel timed inside compiled loops.

    .venv/bin/python bench/profile_step.py [--model 4dof|9dof] [--platform spar1] [--n 100000] [--repeat 7]

Each kernel is called ``n`` times from an njit loop (no Python dispatch in the figure) at the 16 m/s operating
point of the platform, with the Table 3 wave vector (or still water), and the median CPU time of ``repeat``
loops is printed in ns per call. The kernels are called twice: on ordinary arrays (as Plant calls them from
Python) and on borrowed views (fwt_sim.borrowed, as the compiled closed loop calls them); the difference is
numba's reference counting. Then the parts of one right-hand side (RHS), a few primitives (an allocation, a
sin/cos pair, the reference counts of one call), the wave vectors per step, and the Python-side calls of the
step-at-a-time path (what the compiled closed loop, fwt_compose.closed_loop, removes).

Findings are summarised in bench/README.md.
"""
from __future__ import annotations

import argparse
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
    ap.add_argument('--model', choices=('4dof', '9dof'), default='4dof')
    ap.add_argument('--platform', default='spar1')
    ap.add_argument('--n', type=int, default=100_000)
    ap.add_argument('--repeat', type=int, default=7)
    ap.add_argument('--still-water', action='store_true', help='no waves in the wave vector')
    args = ap.parse_args()

    from fwt_sim import model as mdl
    from fwt_sim.aero import rotor_loads
    from fwt_sim.borrowed import borrow as B, hold
    from fwt_compose.closed_loop import _borrow_strips
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import make_plant

    over = {'platform': args.platform, 'duration': 10.0, 'variant': {'model': args.model}}
    if args.still_water:
        over['waves'] = None
    scn = load_scenario('turbulent', over)
    model, ctl, wind, plant = make_plant(scn)
    x = plant.x.copy()
    p, ap_, strips = model.p, model.ap, model.strips
    pitch, trq = plant.pitch, plant.gen_torque
    w0 = model.still_water.copy() if plant.waves is None else plant.waves.at(10).copy()
    w1 = model.still_water.copy() if plant.waves is None else plant.waves.at(11).copy()
    nd, ns = model.n_dof, model.n_strips
    n, rep = args.n, args.repeat

    # Every array is an argument: numba freezes global arrays as constants, and LLVM could then fold work away.
    @numba.njit
    def t_advance(m, x, p, ap_, strips, w0, w1, pitch, trq):
        s = 0.0
        for i in range(m):
            y = mdl.advance(x, p, ap_, strips, 0.05, 2, 16.0 + 1e-6 * (i % 7), 16.1, pitch, trq, w0, w1)
            s += y[1]
        return s

    @numba.njit
    def t_advance_borrowed(m, x, p, ap_, strips, w0, w1, pitch, trq):
        s = 0.0
        xb, pb, ab, w0b, w1b = B(x), B(p), B(ap_), B(w0), B(w1)
        sb = _borrow_strips(strips)
        for i in range(m):
            y = mdl.advance(xb, pb, ab, sb, 0.05, 2, 16.0 + 1e-6 * (i % 7), 16.1, pitch, trq, w0b, w1b)
            s += y[1]
        return s

    @numba.njit
    def t_advance_in(m, x, p, ap_, strips, w0, w1, pitch, trq):
        # as the compiled closed loop calls it: borrowed views, work arrays allocated once
        s = 0.0
        ns_ = x.shape[0]
        M_, work_, xs_ = np.empty((ns_ // 2, ns_ // 2)), np.empty(mdl.work_size(ns_, strips[5][5])), np.empty(ns_)
        xb, pb, ab, w0b, w1b, Mb, wb, xsb = B(x), B(p), B(ap_), B(w0), B(w1), B(M_), B(work_), B(xs_)
        sb = _borrow_strips(strips)
        for i in range(m):
            mdl.advance_in(xb, pb, ab, sb, 0.05, 2, 16.0 + 1e-6 * (i % 7), 16.1, pitch, trq, w0b, w1b, Mb, wb, xsb)
            s += xsb[1]
        hold(M_, work_, xs_)
        return s

    @numba.njit
    def t_sensors_outputs(m, x, p, ap_, strips, w0, w1, pitch, trq):
        # the compiled loop's sensors (nacelle_motion) and outputs_k on the kinematics they computed
        out = np.empty(strips[5][4])
        k = np.empty(mdl._NK + 8 * (x.shape[0] // 2))
        xb, pb, ab, w0b, ob, kb = B(x), B(p), B(ap_), B(w0), B(out), B(k)
        sb = _borrow_strips(strips)
        s = 0.0
        for i in range(m):
            pos, vel = mdl.nacelle_motion(xb, pb, kb)
            mdl.outputs_k(i * 0.05, xb, pb, ab, sb, 16.0, pitch, trq, w0b, ob, kb)
            s += ob[13] + vel
        hold(out, k)
        return s

    @numba.njit
    def t_outputs(m, x, p, ap_, strips, w0, w1, pitch, trq):
        out = np.empty(strips[5][4])
        xb, pb, ab, w0b, ob = B(x), B(p), B(ap_), B(w0), B(out)
        sb = _borrow_strips(strips)
        s = 0.0
        for i in range(m):
            mdl.outputs(i * 0.05, xb, pb, ab, sb, 16.0, pitch, trq, w0b, ob)
            s += ob[13]
        hold(out)                   # the owners of borrowed views live until here (fwt_sim.borrowed)
        return s

    def make_rhs(borrowed):
        @numba.njit
        def t_rhs(m, x, p, ap_, strips, w0, w1, pitch, trq):
            lay = strips[5]
            M, f, k, Q, aux, fs, acc = mdl._scratch(lay[0], lay[5])
            dx = np.empty(x.shape[0])
            if borrowed:
                xb, pb, ab, w0b, w1b = B(x), B(p), B(ap_), B(w0), B(w1)
                sb = _borrow_strips(strips)
                Mb, fb, kb, Qb, auxb, fsb, accb, dxb = B(M), B(f), B(k), B(Q), B(aux), B(fs), B(acc), B(dx)
            else:
                xb, pb, ab, w0b, w1b, sb = x, p, ap_, w0, w1, strips
                Mb, fb, kb, Qb, auxb, fsb, accb, dxb = M, f, k, Q, aux, fs, acc, dx
            s = 0.0
            for i in range(m):
                mdl._rhs(xb, pb, ab, sb, 16.0, pitch, trq, w0b, w1b, 0.5, Mb, fb, kb, Qb, auxb, fsb, accb, dxb)
                s += dxb[1]
            hold(M, f, k, Q, aux, fs, acc, dx)
            return s
        return t_rhs

    @numba.njit
    def t_eval(m, x, p, ap_, strips, w0, w1, pitch, trq):
        lay = strips[5]
        M, f, k, Q, aux, fs, acc = mdl._scratch(lay[0], lay[5])
        n_ = lay[0]
        xb, pb, Mb, fb, kb = B(x), B(p), B(M), B(f), B(k)
        s = 0.0
        for i in range(m):
            mdl._eval(xb[:n_], xb[n_:], pb, Mb, fb, kb)
            s += Mb[0, 0] + fb[1]
        hold(M, f, k)
        return s

    @numba.njit
    def t_loads(m, x, p, ap_, strips, w0, w1, pitch, trq):
        lay = strips[5]
        M, f, k, Q, aux, fs, acc = mdl._scratch(lay[0], lay[5])
        xb, pb, ab, w0b, w1b = B(x), B(p), B(ap_), B(w0), B(w1)
        sb = _borrow_strips(strips)
        Mb, fb, kb, Qb, auxb, fsb = B(M), B(f), B(k), B(Q), B(aux), B(fs)
        s = 0.0
        for i in range(m):
            mdl._loads(xb, pb, ab, sb, 16.0, pitch, trq, w0b, w1b, 0.5, Mb, fb, kb, Qb, auxb, fsb)
            s += Qb[1]
        hold(M, f, k, Q, aux, fs)
        return s

    @numba.njit
    def t_solve(m, x, p, ap_, strips, w0, w1, pitch, trq):
        lay = strips[5]
        M, f, k, Q, aux, fs, acc = mdl._scratch(lay[0], lay[5])
        n_ = lay[0]
        mdl._eval(x[:n_], x[n_:], p, M, f, k)
        M0 = M.copy()
        hy = B(strips[4])
        Mb, Qb, accb = B(M), B(Q), B(acc)
        ofree = 3 * lay[5] + 2 * lay[6] + 36
        s = 0.0
        for i in range(m):
            for r in range(n_):
                Qb[r] = 1.0 + r
                for c in range(n_):
                    Mb[r, c] = M0[r, c]
            mdl._solve(Mb, Qb, hy, ofree, ap_[9] != 0.0, accb)
            s += accb[0]
        hold(M, Q, acc)
        return s

    @numba.njit
    def t_copy_only(m, x, p, ap_, strips, w0, w1, pitch, trq):
        # the matrix copy of t_solve alone, to subtract
        lay = strips[5]
        n_ = lay[0]
        M0 = np.ones((n_, n_))
        M = np.empty((n_, n_))
        Q = np.empty(n_)
        Mb, Qb = B(M), B(Q)
        s = 0.0
        for i in range(m):
            for r in range(n_):
                Qb[r] = 1.0 + r
                for c in range(n_):
                    Mb[r, c] = M0[r, c]
            s += Mb[0, 0] + Qb[0]
        hold(M, Q)
        return s

    @numba.njit
    def t_rotor(m, x, p, ap_, strips, w0, w1, pitch, trq):
        s = 0.0
        a, b, c, d = B(strips[0]), B(strips[1]), B(strips[2]), B(strips[3])
        for i in range(m):
            r = rotor_loads(11.0 + 1e-4 * (i % 1000), 1.2671, pitch + 1e-5 * (i % 101), ap_[0], ap_[1], a, b, c, d)
            s += r[0]
        return s

    @numba.njit
    def t_empty(m, x, p, ap_, strips, w0, w1, pitch, trq):
        s = 0.0
        for _ in range(m):
            a = np.empty(4)
            a[0] = x[0]
            s += a[0]
        return s

    @numba.njit
    def _leaf(a, b, i):
        return a[i % 4] / b[0]

    @numba.njit
    def _call8(a0, a1, a2, a3, a4, a5, a6, a7, i):
        # one call of a compiled function that can raise (division): numba counts references on all 8 arrays
        return _leaf(a0, a1, i) + a2[0] + a3[0] + a4[0] + a5[0] + a6[0] + a7[0]

    @numba.njit
    def t_refcount_counted(m, x, p, ap_, strips, w0, w1, pitch, trq):
        s = 0.0
        for i in range(m):
            s += _call8(x, p, ap_, w0, w1, strips[4], strips[0], strips[1], i)
        return s

    @numba.njit
    def t_refcount_borrowed(m, x, p, ap_, strips, w0, w1, pitch, trq):
        s = 0.0
        a0, a1, a2, a3, a4, a5, a6, a7 = B(x), B(p), B(ap_), B(w0), B(w1), B(strips[4]), B(strips[0]), B(strips[1])
        for i in range(m):
            s += _call8(a0, a1, a2, a3, a4, a5, a6, a7, i)
        return s

    kargs = (x, p, ap_, strips, w0, w1, pitch, trq)
    rows = [
        ('advance: 1 control interval, 2 RK4 steps = 8 RHS (ordinary arrays)', t_advance, 8),
        ('  the same on borrowed views (as the compiled loop calls it)', t_advance_borrowed, 8),
        ('  advance_in on borrowed views and work arrays allocated once (the loop)', t_advance_in, 8),
        ('outputs: output kinematics, rotor, Froude-Krylov, the channels (borrowed)', t_outputs, 1),
        ('  nacelle_motion + outputs_k on its kinematics (the loop: sensors, record)', t_sensors_outputs, 1),
        ('one RHS, _rhs (ordinary arrays)', make_rhs(False), 1),
        ('  the same on borrowed views', make_rhs(True), 1),
        ('    _eval: generated M, f and kinematics', t_eval, 1),
        ('    _loads: _eval + rotor + Morison + Froude-Krylov (borrowed)', t_loads, 1),
        ('    _solve: LDL^T (incl. a matrix copy, see below)', t_solve, 1),
        ('      the matrix copy alone', t_copy_only, 1),
        ('    rotor_loads (c_P and c_T, one table lookup, borrowed tables)', t_rotor, 1),
        ('np.empty(4) inside njit (one allocation + free)', t_empty, 1),
        ('call of a raising kernel with 8 ordinary array arguments', t_refcount_counted, 1),
        ('  the same call with 8 borrowed views', t_refcount_borrowed, 1),
    ]
    sea = 'still water' if plant.waves is None else 'Table 3 waves'
    print(f'{args.model}, {args.platform}, 16 m/s, {sea}, {ns} Morison strips, {nd} DOF; median of {rep} loops, '
          f'ns per call (CPU time, compiled loop, no dispatch):')
    for label, fn, cost in rows:
        print(f'  {label:70s} {_median_ns(fn, max(1, n // cost), rep, kargs):9.0f} ns')

    if plant.waves is not None:
        from fwt_compose.wave_kinematics import StripKinematics
        sk = StripKinematics(plant.waves.sea, model.strip_z, 0.0, scn.dt, pressure_z=model.pressure_z,
                             rho_g=model.water_rho_g)
        ts = []
        for i in range(rep):
            t0 = time.process_time()
            sk.rows((i + 1) * sk.chunk)
            ts.append(time.process_time() - t0)
        print(f'  wave vectors per step (StripKinematics chunk of {sk.chunk}, {sk.sea.omega.size} components, '
              f'{model.wave_size} entries) {statistics.median(ts) / sk.chunk * 1e9:9.0f} ns')

    # Python side of the step-at-a-time path (what the compiled loop removes)
    from fwt_controller.baseline import Measurement
    mm = Measurement(0.0, 122.9, pitch, 0.0)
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
                      ('Plant.record()', lambda: plant.record(16.0, pitch, trq)),
                      ('advance() called from Python (dispatch + kernel)',
                       lambda: mdl.advance(x, p, ap_, strips, 0.05, 2, 16.0, 16.0, pitch, trq, w0, w1))):
        print(f'  {label:70s} {py(fn):9.0f} ns')
    return 0


if __name__ == '__main__':
    sys.exit(main())
