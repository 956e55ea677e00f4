#!/usr/bin/env python3
"""Records per second of fwt_compose.batch.run_batch and its parallel efficiency (issue 18.4: >= 0.9 on 2 cores).

A sweep-like batch: spar 1, the 4-DOF model, IEC A turbulence at 16 m/s (the `turbulent` scenario), --pairs
(kp, Ti) gain pairs x --seeds seeds, --duration s each, still water unless --waves (the Table 3 sea, one shared
wave table). The model, the wind records and the steady state are built once, as the sweep does. The batch runs
with 1 thread and with --threads threads, --repeat times each (median); efficiency = t_1 / (threads · t_threads)
on wall time, and the CPU time of the process is reported alongside (on a shared machine the wall time of the
threaded run includes waiting for a core), with the cores the OTHER processes kept busy during the runs
(/proc/stat's busy time minus this process's CPU time, per second of wall time; median over the repeats): the
wall efficiency means something only when that is near 0. The statistics of both runs must be identical
(checked).

Control: the CPU-time ratio 2-thread / 1-thread of a loop that touches nothing but registers and a 16 kB table
(:func:`_control_loop`: nothing shared, no memory traffic, no reference counts), measured right before and
after. On this VM it varies from 1.0 to 1.35 over minutes with the host's placement of the two vCPUs (a vCPU
whose physical core's other hyperthread is busy runs slower): a CPU ratio of run_batch above 1 by as much as
the control's is the machine's, not run_batch's.

    .venv/bin/python bench/bench_batch.py [--pairs 8] [--seeds 3] [--duration 600] [--threads 2] [--repeat 3]
                                          [--waves]
"""
import argparse
import os
import statistics
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def _busy():
    """Busy CPU time of the whole machine so far, s (None without /proc/stat)."""
    try:
        with open('/proc/stat') as f:
            v = [int(x) for x in f.readline().split()[1:9]]
    except OSError:
        return None
    return (sum(v) - v[3] - v[4]) / os.sysconf('SC_CLK_TCK')


def _control(threads: int, n: int = 100_000_000) -> tuple:
    """CPU-time ratio threads / 1 thread of _control_loop (the same total work), and the 1-thread CPU time."""
    from concurrent.futures import ThreadPoolExecutor

    import numba
    loop = _control.loop = getattr(_control, 'loop', None) or numba.njit(nogil=True)(_control_loop)
    table = np.arange(2048, dtype=np.uint64)
    loop(10, table)
    cpu = []
    for th in (1, threads):
        c0 = time.process_time()
        with ThreadPoolExecutor(th) as ex:
            list(ex.map(lambda _: loop(n // th, table), range(th)))
        cpu.append(time.process_time() - c0)
    return cpu[1] / cpu[0], cpu[0]


def _control_loop(n, table):
    """Four xorshift streams and a lookup each in a 16 kB table per iteration: integer ALUs and L1 only."""
    s0, s1, s2, s3 = np.uint64(88172645463325252), np.uint64(1234567891011), np.uint64(998877665544), \
        np.uint64(77777777777)
    a, b, c, m = np.uint64(13), np.uint64(7), np.uint64(17), np.uint64(2047)
    acc = np.uint64(0)
    for _ in range(n):
        s0 ^= s0 << a
        s0 ^= s0 >> b
        s0 ^= s0 << c
        s1 ^= s1 << a
        s1 ^= s1 >> b
        s1 ^= s1 << c
        s2 ^= s2 << a
        s2 ^= s2 >> b
        s2 ^= s2 << c
        s3 ^= s3 << a
        s3 ^= s3 >> b
        s3 ^= s3 << c
        acc += table[s0 & m] + table[s1 & m] + table[s2 & m] + table[s3 & m]
    return acc


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--pairs', type=int, default=8)
    ap.add_argument('--seeds', type=int, default=3)
    ap.add_argument('--duration', type=float, default=600.0)
    ap.add_argument('--threads', type=int, default=2)
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--waves', action='store_true', help='with the Table 3 sea (default: still water, as the sweep)')
    args = ap.parse_args()

    from fwt_compose.batch import Record, run_batch
    from fwt_compose.scenario import build_controller, build_wind, load_scenario
    from fwt_compose.simulate import build_model_for, initial_state, initial_wind

    print(f'load average at start: {os.getloadavg()}')
    over = {'duration': args.duration, **({} if args.waves else {'waves': None})}
    base = load_scenario('turbulent', over)
    model = build_model_for(base)
    winds = {s: build_wind(load_scenario('turbulent', {**over, 'wind': {'seed': s}})) for s in range(1, args.seeds + 1)}
    initial = initial_state(model, build_controller(base), initial_wind(base, winds[1]), 'steady')
    kps = np.linspace(0.004, 0.012, args.pairs)
    records = []
    for s, wind in winds.items():
        for i, kp in enumerate(kps):
            scn = load_scenario('turbulent', {**over, 'wind': {'seed': s},
                                              'controller': {'gains': {'kp': float(kp), 'Ti': 10.0 + 2.0 * i}}})
            records.append(Record(scn, model=model, wind=wind, initial=initial))
    req = [('rotor_speed', 10.0), ('tower_top', 1.0), ('rotor_speed', 1.0), ('tower_base_moment', 1.0),
           ('gen_power', 1.0)]
    run_batch(records[:2], req, 60.0, threads=args.threads)          # compile or load the numba cache
    control = [_control(args.threads)[0]]
    results = {}
    for th in (1, args.threads):
        walls, cpus, others = [], [], []
        for _ in range(args.repeat):
            b0, c0, w0 = _busy(), time.process_time(), time.perf_counter()
            res = run_batch(records, req, 60.0, threads=th)
            walls.append(time.perf_counter() - w0)
            cpus.append(time.process_time() - c0)
            b1 = _busy()
            if b0 is not None:
                others.append(max(b1 - b0 - cpus[-1], 0.0) / walls[-1])
        results[th] = (statistics.median(walls), statistics.median(cpus), res,
                       statistics.median(others) if others else float('nan'))
    control.append(_control(args.threads)[0])
    n = len(records)
    (w1, c1, r1, o1), (wt, ct, rt, ot) = results[1], results[args.threads]
    # the serial part: the per-record Python preparation (make_plant, the controller's start; the sea state, wave
    # vectors and wind samples once per batch), as run_batch does it
    from fwt_compose.batch import _prepare, _Shared
    p0 = time.process_time()
    shared = _Shared()
    for rec in records:
        _prepare(rec, shared)
    prep = time.process_time() - p0
    # idle cores: t_1 = c_1, t_threads = prep + (c_threads - prep) / threads (the threaded CPU time includes any
    # overhead of the parallel runs)
    kern = max(c1 - prep, 1e-9)
    amdahl = c1 / (args.threads * (prep + max(ct - prep, 0.0) / args.threads))
    same = np.array_equal(r1.stats, rt.stats, equal_nan=True)
    sim = n * args.duration
    print(f'{n} records ({args.pairs} gain pairs x {args.seeds} seeds x {args.duration:g} s, spar 1, 4-DOF, '
          f'{"Table 3 waves" if args.waves else "still water"}):')
    print(f'  1 thread : {w1:.2f} s wall, {c1:.2f} s CPU, {n / w1:.1f} records/s, {sim / w1:.0f}x real time; '
          f'other processes kept {o1:.2f} cores busy')
    print(f'  {args.threads} threads: {wt:.2f} s wall, {ct:.2f} s CPU, {n / wt:.1f} records/s, '
          f'{sim / wt:.0f}x real time; other processes kept {ot:.2f} cores busy')
    print(f'  efficiency t_1 / ({args.threads} t_{args.threads}) = {w1 / (args.threads * wt):.2f} (wall); CPU time '
          f'{args.threads}-thread / 1-thread = {ct / c1:.2f}; statistics identical: {same}')
    print(f'  control (registers and L1 only): CPU time {args.threads}-thread / 1-thread = {control[0]:.2f} before, '
          f'{control[1]:.2f} after')
    print(f'  serial Python preparation {prep:.3f} s CPU ({prep / n * 1e3:.1f} ms per record), compiled runs '
          f'{kern:.2f} s CPU: on {args.threads} idle cores the efficiency would be {amdahl:.2f} '
          f'(Amdahl, with the CPU time of the threaded run)')
    print(f'load average at end: {os.getloadavg()}')
    return 0 if same else 1


if __name__ == '__main__':
    sys.exit(main())
