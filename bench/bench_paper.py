#!/usr/bin/env python3
"""Wall and CPU time of `fwt paper` (issue 8: the quick chain under 2 min, the full chain under 15 min on
2 cores), from scratch into a temporary folder, then a second call that must reuse every stage.

    .venv/bin/python bench/bench_paper.py [--quick] [--workers N] [--keep DIR]

Prints the wall time, the CPU time of this process and its workers (user + system), the mean load of the
machine while it ran (other work on a shared machine stretches the wall time; CPU time / cores is the
unloaded estimate), the time per stage and the time of the second call.
"""
import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--quick', action='store_true')
    ap.add_argument('--workers', type=int)
    ap.add_argument('--keep', metavar='DIR', help='output folder to keep (default: a temporary one)')
    args = ap.parse_args()
    out = args.keep or tempfile.mkdtemp(prefix='fwt-bench-paper-')
    cmd = [sys.executable, '-m', 'fwt_cli.main', 'paper', '--out', out] + (['--quick'] if args.quick else []) \
        + (['--workers', str(args.workers)] if args.workers else [])
    load0 = os.getloadavg()[0]
    c0, t0 = _cpu(), time.perf_counter()
    r = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall, cpu = time.perf_counter() - t0, _cpu() - c0
    load1 = os.getloadavg()[0]
    if r.returncode not in (0, 1):
        print(r.stdout + r.stderr)
        return r.returncode
    stages = [ln for ln in r.stderr.replace('\r', '\n').splitlines() if ln.startswith('fwt paper [') and 'done in' in ln]
    t1 = time.perf_counter()
    r2 = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True)
    wall2 = time.perf_counter() - t1
    ncpu = len(os.sched_getaffinity(0))
    print(f"fwt paper{' --quick' if args.quick else ''}: {wall:.1f} s wall, {cpu:.1f} s CPU "
          f"({cpu / ncpu:.1f} s on {ncpu} cores without other load); machine load {load0:.1f} -> {load1:.1f}")
    for ln in stages:
        print('  ' + ln)
    print(f'second call: {wall2:.1f} s wall; ' + r2.stdout.splitlines()[0])
    if not args.keep:
        shutil.rmtree(out, ignore_errors=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
