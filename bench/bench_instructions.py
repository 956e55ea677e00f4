#!/usr/bin/env python3
"""Instructions per control step of the in-process model kernels (issue 18), counted by valgrind's callgrind:
load-independent, where the timings of this shared VM drift by up to 2x from one minute to the next.

    .venv/bin/python bench/bench_instructions.py [--steps 400] [--model 4dof,9dof] [--compare OTHER_CHECKOUT]

What is counted: m control steps of the kernels the compiled closed loop calls per step (the sensors' kinematics,
the output row, the RK4 advance of 8 right-hand sides) at the 16 m/s operating point of spar 1 with the Table 3
wave vectors (bench/_step_count.py). A process that runs m steps against one that runs m/2: the difference over m/2
(imports, numba's cache load and the call's dispatch cancel). Not counted: the wind and wave tables, the controller
(~100 instructions) and the loop around the kernels.

The kernels are compiled for this CPU (numba's cache is keyed on the CPU's name and features, which valgrind's
emulated CPU reports differently: both processes are given the host's), so the counts include its AVX2 and FMA
instructions. --compare counts another checkout's kernels (e.g. a worktree of an older commit) the same way,
alternated with this one's, and prints the ratio.
"""
from __future__ import annotations

import argparse
import os
import re
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DRIVER = os.path.join(ROOT, 'bench', '_step_count.py')


def _env() -> dict:
    import llvmlite.binding as ll
    ll.initialize_native_target()
    return dict(os.environ, NUMBA_CPU_NAME=ll.get_host_cpu_name(),
                NUMBA_CPU_FEATURES=ll.get_host_cpu_features().flatten(), PYTHONHASHSEED='0')


def counted_ir(argv: list, env: dict) -> int:
    """Instructions (callgrind's Ir) of the counted part of the process ``argv`` (a driver that brackets it with
    getppid / getpgrp, as bench/_step_count.py does), main thread only."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, 'cg')
        r = subprocess.run(['valgrind', '--tool=callgrind', '--trace-children=yes', '--separate-threads=yes',
                            f'--callgrind-out-file={out}.%p', '--zero-before=getppid', '--dump-before=getpgrp',
                            *argv], cwd=ROOT, capture_output=True, text=True, env=env)
        if r.returncode != 0:
            raise RuntimeError(r.stderr[-3000:])
        # the ROS wheels' bootstrap (a .pth of the venv) re-executes the interpreter with its library path: valgrind
        # follows it (--trace-children). The main thread's dump of the counted part (part 1, thread 01) is what the
        # steps cost: the process's other threads run work of their own meanwhile
        dumps = [f for f in os.listdir(tmp) if f.endswith('.1-01')]
        if len(dumps) != 1:
            raise RuntimeError(f'callgrind: expected one dump of the counted part, found {dumps}')
        with open(os.path.join(tmp, dumps[0])) as fh:
            return int(re.search(r'^summary: (\d+)', fh.read(), re.M).group(1))


def count(repo: str, model: str, steps: int) -> float:
    """Instructions per control step of the kernels of checkout ``repo`` (a run of ``steps`` steps against one of
    steps/2: start-up, imports and the cache load cancel)."""
    env = _env()
    # compile (or load) natively first: compiling under valgrind takes tens of minutes
    subprocess.run([sys.executable, DRIVER, repo, model, '2'], check=True, capture_output=True, env=env)
    irs = {m: counted_ir([sys.executable, DRIVER, repo, model, str(m)], env) for m in (steps // 2, steps)}
    return (irs[steps] - irs[steps // 2]) / (steps - steps // 2)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--steps', type=int, default=400, help='control steps of the longer run (default 400)')
    ap.add_argument('--model', default='4dof,9dof', help='comma-separated: 4dof, 9dof (default both)')
    ap.add_argument('--compare', metavar='CHECKOUT', help='also count the kernels of this checkout')
    args = ap.parse_args()
    models = [m.strip() for m in args.model.split(',') if m.strip()]
    bad = [m for m in models if m not in ('4dof', '9dof')]
    if bad or args.steps < 4:
        ap.error(f'--model takes 4dof and/or 9dof (got {bad}); --steps must be >= 4 (got {args.steps})')
    if args.compare and not os.path.isfile(os.path.join(args.compare, 'fwt_sim', 'model.py')):
        ap.error(f'--compare {args.compare}: not an fwt checkout (no fwt_sim/model.py)')
    for model in models:
        here = count(ROOT, model, args.steps)
        line = f'{model}, spar 1, 16 m/s, Table 3 waves: {here:,.0f} instructions per control step'
        if args.compare:
            there = count(args.compare, model, args.steps)
            line += f'; {args.compare}: {there:,.0f} (ratio {here / there:.3f})'
        print(line, flush=True)
    return 0


if __name__ == '__main__':
    sys.exit(main())
