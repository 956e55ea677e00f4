#!/usr/bin/env python3
"""Wall time of the full 3-spar nonlinear gain sweep (issue 5 speed target).

Runs the shipped sweep (config/studies/optimize.yaml: spars 1-3, 10 x 10 (kp, Ti) grid, plus the
gains on the 'paper' and 'discon' linear stability boundaries and the OC3 gains, 3 seeds, 600 s
each) from scratch into a temporary file on all local cores, then times a few of the same runs in
one process to give the single-core cost per run and the parallel efficiency.

    .venv/bin/python bench/bench_sweep.py [--workers N] [--grid 10x10] [--seeds 3] [--duration 600]
                                          [--grid-only] [--out FILE] [--serial-sample 6]

--grid-only drops the boundary and OC3 points (exactly 10 x 10 x 3 x 3 = 900 runs).
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--workers', type=int, default=None, help='local processes (default: all cores)')
    ap.add_argument('--grid', default='10x10', help='NxM kp by Ti (default %(default)s)')
    ap.add_argument('--seeds', type=int, default=3)
    ap.add_argument('--duration', type=float, default=600.0)
    ap.add_argument('--grid-only', action='store_true', help='no boundary or reference points')
    ap.add_argument('--out', help='result CSV (default: a temporary file, removed afterwards)')
    ap.add_argument('--serial-sample', type=int, default=6, help='runs timed in one process')
    args = ap.parse_args()

    from fwt_studies import optimize as opt
    n_kp, n_Ti = (int(x) for x in args.grid.lower().split('x'))
    over = {'seeds': args.seeds, 'duration': args.duration, 'grid': {'n_kp': n_kp, 'n_Ti': n_Ti}}
    if args.grid_only:
        over['grid'].update({'boundary_points': [], 'include_reference': False})
    cfg = opt.load_config('optimize', over)
    workers = args.workers or opt.default_workers()

    with tempfile.TemporaryDirectory() as tmp:
        out = args.out or os.path.join(tmp, 'bench_sweep.csv')
        if os.path.exists(out):
            os.unlink(out)
        load0 = os.getloadavg()[0]
        t0 = time.perf_counter()
        res = opt.sweep(cfg, out, workers=workers, progress=True)
        wall = time.perf_counter() - t0
        load1 = os.getloadavg()[0]
        n = res.computed
        # single-core cost per run: a few runs of the same sweep, in this process (models warm)
        tasks = opt.make_tasks(cfg, res.grids)[:max(1, args.serial_sample)]
        winds = opt.sweep_winds(tasks)
        opt.evaluate(tasks[0], winds[tasks[0]['seed']])
        t1 = time.perf_counter()
        for t in tasks:
            opt.evaluate(t, winds[t['seed']])
        per_run = (time.perf_counter() - t1) / len(tasks)
        best = opt.optimal_gains(res.rows, cfg['spars'])

    sim_h = n * cfg['duration'] / 3600.0
    ideal = n * per_run / workers
    print(f'full sweep: {len(cfg["spars"])} spars x {n // (len(cfg["spars"]) * cfg["seeds"])} gain pairs '
          f'x {cfg["seeds"]} seeds x {cfg["duration"]:g} s = {n} runs ({sim_h:.0f} h simulated) on '
          f'{workers} worker processes ({opt.default_workers()} cores): wall time {wall:.1f} s '
          f'({wall / 60:.2f} min), {n / wall:.2f} runs/s, {sim_h * 3600 / wall:.0f}x real time overall')
    print(f'single core: {per_run:.3f} s per {cfg["duration"]:g} s run '
          f'({cfg["duration"] / per_run:.0f}x real time); ideal {workers}-core wall {ideal:.1f} s; '
          f'parallel efficiency {ideal / wall:.2f}')
    print(f'estimate for P cores: {n} x {per_run:.3f} s / P + ~{max(0.0, wall - ideal):.0f} s fixed '
          f'(pool start-up, grid linearization, wind generation, stragglers)')
    print(f'1-min load average at start / end: {load0:.2f} / {load1:.2f} (above {workers} means other '
          f'processes shared the cores and the wall time is pessimistic)')
    for s, p in best.items():
        print(f'  optimum {s}: kp = {p["kp"]:.4g} s, Ti = {p["Ti"]:.3g} s, J = {p["J"]:.4f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
