#!/usr/bin/env python3
"""Wall time of the full 3-spar nonlinear gain sweep (issue 12 target: under 60 s on 2 cores).

Runs the shipped sweep (config/studies/optimize.yaml: spars 1-3, 10 x 10 (kp, Ti) grid, plus the gains on the
'paper' and 'discon' linear stability boundaries and the OC3 gains, 3 seeds, 600 s each = 1089 runs) from
scratch into a temporary file on the local process pool, --repeat times, then times a few of the same runs in
this process for the single-core cost per run and the parallel efficiency.

    .venv/bin/python bench/bench_sweep.py [--workers N] [--grid 10x10] [--seeds 3] [--duration 600] [--grid-only]
                                          [--repeat 1] [--dask] [--compare FILE] [--memory] [--out FILE]

--grid-only  drops the boundary and OC3 points: exactly 10 x 10 x 3 x 3 = 900 runs.
--dask       also runs the sweep on a dask.distributed LocalCluster with 2 worker processes (1 thread each).
--compare    checks that every row equals the row of the same (spar, kp, Ti, seed) in FILE bit for bit (a
             sweep file written by another version or another executor).
--memory     runs `fwt optimize` itself (full sweep, --no-plot) in a child process and reports its peak
             resident memory and that of its largest worker.
"""
import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

def _tree(pid: int) -> list[int]:
    """pid and all its descendants (from /proc/PID/task/TID/children)."""
    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        try:
            for tid in os.listdir(f'/proc/{p}/task'):
                with open(f'/proc/{p}/task/{tid}/children') as fh:
                    todo.extend(int(c) for c in fh.read().split())
        except OSError:
            pass
    return out


def _hwm_kib(pid: int) -> int:
    try:
        with open(f'/proc/{pid}/status') as fh:
            return int([ln.split()[1] for ln in fh if ln.startswith('VmHWM:')][0])
    except (OSError, IndexError):
        return 0


def peak_memory(cmd, cwd) -> tuple[float, float, float]:
    """(wall s, peak RSS MiB of the process, largest peak RSS MiB of its descendants) of a command, sampled from
    /proc every 0.1 s (VmHWM of each process: getrusage would credit a child with its parent's peak)."""
    t0 = time.perf_counter()
    p = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ, PYTHONPATH=ROOT))
    peaks: dict = {}
    while p.poll() is None:
        for q in _tree(p.pid):
            peaks[q] = max(peaks.get(q, 0), _hwm_kib(q))
        time.sleep(0.1)
    if p.returncode != 0:
        raise RuntimeError(p.stderr.read()[-2000:])
    main_kib = peaks.pop(p.pid, 0)
    return time.perf_counter() - t0, main_kib / 1024, max(peaks.values(), default=0) / 1024


def _cpu() -> float:
    """CPU seconds of this process and of its finished children (pool workers are reaped at shutdown)."""
    a = resource.getrusage(resource.RUSAGE_SELF)
    b = resource.getrusage(resource.RUSAGE_CHILDREN)
    return a.ru_utime + a.ru_stime + b.ru_utime + b.ru_stime


def _compare(rows, path) -> str:
    from fwt_studies import sweep_file
    ref = {sweep_file.task_key(r): r for r in sweep_file.read_rows(path)}
    diff = [r for r in rows if sweep_file.task_key(r) in ref and ref[sweep_file.task_key(r)] != r]
    common = sum(sweep_file.task_key(r) in ref for r in rows)
    return f'{common} rows in common with {path}, {len(diff)} differ'


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--workers', type=int, default=None, help='local processes (default: all cores)')
    ap.add_argument('--grid', default='10x10', help='NxM kp by Ti (default %(default)s)')
    ap.add_argument('--seeds', type=int, default=3)
    ap.add_argument('--duration', type=float, default=600.0)
    ap.add_argument('--grid-only', action='store_true', help='no boundary or reference points')
    ap.add_argument('--repeat', type=int, default=1, help='local-pool sweeps to time (median reported)')
    ap.add_argument('--dask', action='store_true', help='also on a Dask LocalCluster with 2 workers')
    ap.add_argument('--compare', metavar='FILE', help='reference sweep file: rows must be identical')
    ap.add_argument('--memory', action='store_true', help='peak RSS of `fwt optimize` (child process)')
    ap.add_argument('--out', help='result CSV of the (last) local sweep (default: temporary, removed)')
    ap.add_argument('--serial-sample', type=int, default=12, help='runs timed in one process')
    args = ap.parse_args()

    from fwt_studies import optimum, sweep_config, sweep_file, sweep_grid, sweep_run, sweep_task
    n_kp, n_Ti = (int(x) for x in args.grid.lower().split('x'))
    over = {'seeds': args.seeds, 'duration': args.duration, 'grid': {'n_kp': n_kp, 'n_Ti': n_Ti}}
    if args.grid_only:
        over['grid'].update({'boundary_points': [], 'include_reference': False})
        over['optimum'] = 'grid'
    cfg = sweep_config.load_config('optimize', over)
    workers = args.workers or sweep_run.default_workers()
    print(f'load average at start: {os.getloadavg()}')

    with tempfile.TemporaryDirectory() as tmp:
        walls, cpus = [], []
        for i in range(args.repeat):
            out = args.out if (args.out and i == args.repeat - 1) else os.path.join(tmp, f'sweep{i}.csv')
            if os.path.exists(out):
                os.unlink(out)
            c0, t0 = _cpu(), time.perf_counter()
            res = sweep_run.sweep(cfg, out, workers=workers, progress=True)
            walls.append(time.perf_counter() - t0)
            cpus.append(_cpu() - c0)
        wall = statistics.median(walls)
        cpu = statistics.median(cpus)
        n = res.computed
        rows = res.rows
        # fixed costs, in this process: grids (linearization, stability boundaries) and turbulence records
        t0 = time.perf_counter()
        grids = {s: sweep_grid.build_grid(cfg, s) for s in cfg['spars']}
        t_grid = time.perf_counter() - t0
        tasks = sweep_grid.make_tasks(cfg, grids)
        sweep_task._WINDS.clear()
        t0 = time.perf_counter()
        winds = sweep_task.sweep_winds(tasks)
        t_wind = time.perf_counter() - t0
        # single-core cost per run, in this process (models, steady states, wind warm)
        sample = tasks[:max(1, args.serial_sample)]
        sweep_task.evaluate(sample[0], winds[sample[0]['seed']])
        t0 = time.process_time()
        for t in sample:
            sweep_task.evaluate(t, winds[t['seed']])
        per_run = (time.process_time() - t0) / len(sample)     # CPU time: other work does not count
        best = optimum.optimal_gains(rows, cfg['spars'])
        dask_wall = None
        if args.dask:
            import distributed
            dc0 = _cpu()
            with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host='127.0.0.1',
                                          dashboard_address=None) as cluster:
                t0 = time.perf_counter()
                rd = sweep_run.sweep(cfg, os.path.join(tmp, 'dask.csv'), scheduler=cluster.scheduler_address,
                               progress=True)
                dask_wall = time.perf_counter() - t0
            dask_cpu = _cpu() - dc0
            key = sweep_file.task_key
            dask_same = sorted(rd.rows, key=key) == sorted(rows, key=key)

    sim_h = n * cfg['duration'] / 3600.0
    ideal = n * per_run / workers
    per_spar_seed = n // (len(cfg['spars']) * cfg['seeds'])
    print(f'full sweep: {len(cfg["spars"])} spars x {per_spar_seed} gain pairs x {cfg["seeds"]} seeds x '
          f'{cfg["duration"]:g} s = {n} runs ({sim_h:.0f} h simulated) on {workers} worker processes '
          f'({sweep_run.default_workers()} cores): wall time {wall:.1f} s (median of {len(walls)}: '
          f'{", ".join(f"{w:.1f}" for w in walls)}), {n / wall:.1f} runs/s, {sim_h * 3600 / wall:.0f}x real time')
    print(f'CPU time of the sweep, all processes: {cpu:.1f} s (median; {", ".join(f"{c:.1f}" for c in cpus)}), '
          f'i.e. {cpu / workers:.1f} s of wall time on {workers} otherwise idle cores; on this shared machine '
          f'the sweep got {cpu / wall:.2f} cores on average')
    print(f'single core: {per_run * 1e3:.1f} ms CPU per {cfg["duration"]:g} s run '
          f'({cfg["duration"] / per_run:.0f}x real time); ideal {workers}-core wall {ideal:.1f} s; '
          f'parallel efficiency {ideal / wall:.2f}')
    print(f'fixed costs in the submitting process: grids (linearization + boundaries) {t_grid:.2f} s, '
          f'turbulence records {t_wind:.2f} s; the rest of {max(0.0, wall - ideal):.1f} s is pool start-up '
          f'(numba cache loads) and stragglers')
    if dask_wall is not None:
        print(f'Dask LocalCluster, 2 workers x 1 thread: wall time {dask_wall:.1f} s, {n / dask_wall:.1f} runs/s; '
              f'CPU time {dask_cpu:.1f} s with cluster start and stop ({dask_cpu / 2:.1f} s on 2 idle cores); '
              f'rows identical to the local pool: {dask_same}')
    if args.compare:
        print('compare: ' + _compare(rows, args.compare))
    for s, p in best.items():
        print(f'  optimum {s}: kp = {p["kp"]:.4g} s, Ti = {p["Ti"]:.3g} s, J = {p["J"]:.4f}')
    if args.memory:
        with tempfile.TemporaryDirectory() as tmp:
            argv = ['optimize', '--out', os.path.join(tmp, 'm.csv'), '--no-plot', '--quiet', '--seeds',
                    str(args.seeds), '--duration', str(args.duration), '--grid', args.grid]
            wall_m, main_mib, worker_mib = peak_memory([sys.executable, '-m', 'fwt_cli.main', *argv], tmp)
            print(f'peak resident memory of `fwt optimize` (full sweep, {wall_m:.0f} s): main process '
                  f'{main_mib:.0f} MiB, largest worker {worker_mib:.0f} MiB')
    print(f'load average at end: {os.getloadavg()}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
