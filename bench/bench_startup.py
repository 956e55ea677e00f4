#!/usr/bin/env python3
"""Start-up of a whole ``fwt`` process: wall and CPU time, and where the imports go.

    .venv/bin/python bench/bench_startup.py [--repeat 5] [--top 15] [--importtime-runs 3] [--root DIR]
                                            [--compare DIR] [--floor] [-- fwt arguments]

Runs ``fwt simulate turbulent --duration 600 --no-plot --quiet`` (or the given arguments) ``repeat`` times as
separate processes after one warm-up run (which fills numba's and fwt's caches), and prints the median and the
range of the wall time and of the CPU time (user + system of the child), the load average (on a shared
machine the wall time follows the load; the CPU time much less), then ``python -X importtime``: the top-level
imports by cumulative time and the heaviest modules by own time, each the minimum over ``importtime-runs``
runs (a preempted import shows up as a slow one: the minimum is the import's own cost).

Two byte-code settings, measured in turns (same minute, same load):
* ``environment``: as the calling environment has it. With PYTHONDONTWRITEBYTECODE=1 (this machine's shells)
  and no ``__pycache__`` beside fwt's sources (an editable install), every run compiles fwt's sources anew;
* ``bytecode cached``: as any Python without that variable (and a pip install, which compiles at install time)
  runs it: the warm-up writes the byte code under a private PYTHONPYCACHEPREFIX, nothing in the source tree.

``--floor``: the CPU and wall time of ``python -c pass``, ``import numpy`` and ``import numba`` (with fwt's
lean numba import, fwt_config/jitcache.py) in the same settings: what no change to fwt can remove.
``--root``: the fwt checkout to measure (default: this one); ``--compare DIR``: a second one measured in turns
with it (a before/after in the same minutes), e.g. ``git archive main | tar -x -C /tmp/main``.
Findings: bench/README.md.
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
FLOOR = {'python -c pass': 'pass', 'import numpy': 'import numpy',
         'import numba': 'import fwt_config.jitcache, numba'}


def _in(cmd, env) -> list:
    """``cmd`` for the checkout of ``env``: one from before fwt_cli/__main__.py (the program's garbage-collector
    pause) runs ``-m fwt_cli.main``."""
    if cmd[1:3] == ['-m', 'fwt_cli'] and not os.path.exists(os.path.join(env['FWT_BENCH_ROOT'], 'fwt_cli',
                                                                          '__main__.py')):
        return [cmd[0], '-m', 'fwt_cli.main', *cmd[3:]]
    return cmd


def _run(cmd, env) -> tuple[float, float]:
    """(wall s, CPU s) of one child process (in the measured checkout: ``-m`` puts the working directory first)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                   cwd=env['FWT_BENCH_ROOT'])
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def _importtime_rows(cmd, env) -> list[tuple[int, int, str]]:
    r = subprocess.run([cmd[0], '-X', 'importtime', *cmd[1:]], env=env, stdout=subprocess.DEVNULL,
                       stderr=subprocess.PIPE, text=True, check=True, cwd=env['FWT_BENCH_ROOT'])
    rows = []
    for line in r.stderr.splitlines():
        if not line.startswith('import time:') or 'cumulative' in line:
            continue
        own, cum, name = line[len('import time:'):].split('|')
        rows.append((int(own), int(cum), name.rstrip()))
    return rows


def importtime(cmd, env, top: int, runs: int = 1) -> str:
    """The -X importtime report, reduced to its top items (ms, wall; per module the minimum over ``runs``)."""
    best: dict[str, list] = {}
    for _ in range(max(runs, 1)):
        for own, cum, name in _importtime_rows(cmd, env):
            b = best.setdefault(name, [own, cum])
            b[0], b[1] = min(b[0], own), min(b[1], cum)
    rows = [(o, c, n) for n, (o, c) in best.items()]
    tops = sorted((r for r in rows if not r[2].startswith('  ')), key=lambda r: -r[1])[:top]
    owns = sorted(rows, key=lambda r: -r[0])[:top]
    out = [f'top-level imports by cumulative time ({len(rows)} modules in all, minimum of {runs} runs):']
    out += [f'  {c / 1e3:8.1f} ms  {n.strip()}' for _, c, n in tops]
    out += ['modules by own time:'] + [f'  {o / 1e3:8.1f} ms  {n.strip()}' for o, _, n in owns]
    # a refused import (fwt_config/jitcache.py) is listed too, in microseconds: count what took over 1 ms; the bare
    # scipy package (its __init__ and private helpers) is numba's version check
    heavy = sorted({'.'.join(n.strip().split('.')[:2]) if n.strip().startswith('scipy.') else n.strip().split('.')[0]
                    for _, c, n in rows if c > 1000
                    and n.strip().split('.')[0] in ('scipy', 'matplotlib', 'rclpy', 'coverage', 'sympy')
                    and not (n.strip().startswith(('scipy._', 'scipy.version', 'scipy.__')) or n.strip() == 'scipy')})
    out.append(f'heavy packages imported: {", ".join(heavy) or "none"}')
    fwt = sorted({n.strip() for _, _, n in rows if n.strip().startswith('fwt_')})
    out.append(f'fwt modules imported ({len(fwt)}): {" ".join(fwt)}')
    return '\n'.join(out)


def _summary(label: str, runs) -> str:
    wall = [r[0] for r in runs]
    cpu = [r[1] for r in runs]
    return (f'  {label:18s}\n      wall median {statistics.median(wall):.3f} s ({min(wall):.3f}-{max(wall):.3f}), '
            f'CPU median {statistics.median(cpu):.3f} s ({min(cpu):.3f}-{max(cpu):.3f}) of {len(runs)}')


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--repeat', type=int, default=5)
    ap.add_argument('--top', type=int, default=15)
    ap.add_argument('--importtime-runs', type=int, default=3)
    ap.add_argument('--root', default=ROOT, help='fwt checkout to run (default: %(default)s)')
    ap.add_argument('--compare', metavar='DIR', help='a second checkout (e.g. an export of main), measured in turns '
                    'with --root: the same minutes, the same load')
    ap.add_argument('--floor', action='store_true', help='also time python, numpy and numba alone')
    ap.add_argument('args', nargs='*', help='fwt arguments (default: %s)' % ' '.join(DEFAULT))
    a = ap.parse_args()
    fwt_args = a.args or DEFAULT
    roots = [os.path.abspath(a.root)] + ([os.path.abspath(a.compare)] if a.compare else [])
    with tempfile.TemporaryDirectory() as tmp:
        if '--output' not in fwt_args and fwt_args[0] == 'simulate':
            fwt_args = [*fwt_args, '--output', os.path.join(tmp, 'run.csv')]
        cmd = [sys.executable, '-m', 'fwt_cli', *fwt_args]         # the fwt program (the console script)
        settings = {}
        for i, root in enumerate(roots):
            base = dict(os.environ, PYTHONPATH=root + os.pathsep + os.environ.get('PYTHONPATH', ''),
                        FWT_BENCH_ROOT=root)
            cached = {k: v for k, v in base.items() if k != 'PYTHONDONTWRITEBYTECODE'}
            cached['PYTHONPYCACHEPREFIX'] = os.path.join(tmp, f'pycache{i}')
            tag = f'{root}: ' if len(roots) > 1 else ''
            settings[f'{tag}environment'] = base
            settings[f'{tag}bytecode cached'] = cached
        jobs = {'fwt': cmd}
        if a.floor:
            jobs.update({k: [sys.executable, '-c', c] for k, c in FLOOR.items()})
        for env in settings.values():
            for c in jobs.values():
                _run(_in(c, env), env)          # warm-up: compiled kernels, result caches, byte code
        times = {(s, j): [] for s in settings for j in jobs}
        loads = []
        for _ in range(a.repeat):               # in turns: every setting sees the same load
            for s, env in settings.items():
                for j, c in jobs.items():
                    times[s, j].append(_run(_in(c, env), env))
            loads.append(os.getloadavg()[0])
        load = os.getloadavg()
        print(f'fwt {" ".join(fwt_args)}  (PYTHONDONTWRITEBYTECODE={os.environ.get("PYTHONDONTWRITEBYTECODE", "unset")})')
        for (s, j), runs in times.items():
            print(_summary(f'{s}: {j}' if a.floor else s, runs))
        print(f'  load average {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} on {os.cpu_count()} CPUs '
              f'(1-min average after each round: {" ".join(f"{x:.1f}" for x in loads)})')
        for s, env in settings.items():
            print(f'[{s}] ' + importtime(_in(cmd, env), env, a.top, a.importtime_runs))
    return 0


if __name__ == '__main__':
    sys.exit(main())
