#!/usr/bin/env python3
"""Start-up of a whole ``fwt`` process: wall and CPU time, and where the imports go.

    .venv/bin/python bench/bench_startup.py [--repeat 5] [--top 15] [-- fwt arguments]

Runs ``fwt simulate turbulent --duration 600 --no-plot --quiet`` (or the given arguments) ``repeat`` times as
separate processes after one warm-up run (which fills numba's and fwt's caches), and prints the median and the
range of the wall time and of the CPU time (user + system of the child), the load average (on a shared
machine the wall time follows the load; the CPU time much less), then one run under ``python -X importtime``:
the top-level imports by cumulative time and the heaviest modules by own time. Findings: bench/README.md.
"""
from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DEFAULT = ['simulate', 'turbulent', '--duration', '600', '--no-plot', '--quiet']


def _run(cmd, env) -> tuple[float, float]:
    """(wall s, CPU s) of one child process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def importtime(cmd, env, top: int) -> str:
    """The -X importtime report of one run, reduced to its top items (ms, wall: the loaded machine inflates it)."""
    r = subprocess.run([cmd[0], '-X', 'importtime', *cmd[1:]], env=env, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True, check=True)
    rows = []
    for line in r.stderr.splitlines():
        if not line.startswith('import time:') or 'cumulative' in line:
            continue
        own, cum, name = line[len('import time:'):].split('|')
        rows.append((int(own), int(cum), name.rstrip()))
    tops = sorted((r for r in rows if not r[2].startswith('  ')), key=lambda r: -r[1])[:top]
    owns = sorted(rows, key=lambda r: -r[0])[:top]
    out = [f'top-level imports by cumulative time ({len(rows)} modules in all):']
    out += [f'  {c / 1e3:8.1f} ms  {n.strip()}' for _, c, n in tops]
    out += ['modules by own time:'] + [f'  {o / 1e3:8.1f} ms  {n.strip()}' for o, _, n in owns]
    # a refused import (fwt_config/jitcache.py) is listed too, in microseconds: count what took over 1 ms; the bare
    # scipy package (its __init__ and private helpers) is numba's version check
    heavy = sorted({'.'.join(n.strip().split('.')[:2]) if n.strip().startswith('scipy.') else n.strip().split('.')[0]
                    for _, c, n in rows if c > 1000
                    and n.strip().split('.')[0] in ('scipy', 'matplotlib', 'rclpy', 'coverage', 'sympy')
                    and not (n.strip().startswith(('scipy._', 'scipy.version', 'scipy.__')) or n.strip() == 'scipy')})
    out.append(f'heavy packages imported: {", ".join(heavy) or "none"}')
    return '\n'.join(out)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--repeat', type=int, default=5)
    ap.add_argument('--top', type=int, default=15)
    ap.add_argument('args', nargs='*', help='fwt arguments (default: %s)' % ' '.join(DEFAULT))
    a = ap.parse_args()
    fwt_args = a.args or DEFAULT
    with tempfile.TemporaryDirectory() as tmp:
        if '--output' not in fwt_args and fwt_args[0] == 'simulate':
            fwt_args = [*fwt_args, '--output', os.path.join(tmp, 'run.csv')]
        cmd = [sys.executable, '-m', 'fwt_cli.main', *fwt_args]
        env = dict(os.environ, PYTHONPATH=ROOT + os.pathsep + os.environ.get('PYTHONPATH', ''))
        _run(cmd, env)                                  # warm-up: compiled kernels and result caches
        runs = [_run(cmd, env) for _ in range(a.repeat)]
        load = os.getloadavg()
        wall = [r[0] for r in runs]
        cpu = [r[1] for r in runs]
        print(f'fwt {" ".join(fwt_args)}')
        print(f'  wall: median {statistics.median(wall):.3f} s (min {min(wall):.3f}, max {max(wall):.3f}) of {a.repeat}')
        print(f'  CPU:  median {statistics.median(cpu):.3f} s (min {min(cpu):.3f}, max {max(cpu):.3f}), user + system')
        print(f'  load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} CPUs')
        print(importtime(cmd, env, a.top))
    return 0


if __name__ == '__main__':
    sys.exit(main())
