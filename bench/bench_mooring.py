#!/usr/bin/env python3
"""Cost of the catenary mooring (issue 21.4): OC3-Hywind with its linear 6 x 6 mooring (oc3_hywind) against the
same spar with its three tabulated catenary lines (oc3_hywind_catenary), 9-DOF, 1 h of IEC class A turbulence at
a 16 m/s mean, Table 3 waves (JONSWAP Hs 4.3 m, Tp 13.5 s), the OC3 baseline controller at 20 Hz, RK4 at 25 ms.

The machine is shared: the two platforms run interleaved (linear, catenary, linear, ...) so that both see the
same load; the figure that matters is the RATIO catenary / linear of the medians of CPU time per control step,
measured in the same minute.  Also reported, per platform, the compiled kernels per control step (advance: 8
right-hand sides; outputs: the channel row, fairlead tensions included), timed inside compiled loops as
bench_inprocess.py does.

--callgrind N also counts instructions per control step under ``valgrind --tool=callgrind`` (no other job's
load changes them; this VM has no hardware counters for ``perf stat -e instructions``): the model kernels of the
loop (sensors' kinematics, output row, advance; bench/_mooring_count.py, one cached compiled function) per
platform, a process that runs N steps against one that runs N/2 (start-up, imports and the numba cache load
cancel in the difference); --callgrind-only skips the timings.

    .venv/bin/python bench/bench_mooring.py [--repeat 7] [--duration 3600] [--no-kernels] [--callgrind 2000]
                                            [--callgrind-only]
"""
import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)
sys.path.insert(0, os.path.join(ROOT, 'bench'))

PLATFORMS = ('oc3_hywind', 'oc3_hywind_catenary')


def _scenario(platform, duration):
    from fwt_compose.scenario import load_scenario
    return load_scenario('turbulent', {'platform': platform, 'duration': duration, 'variant': {'model': '9dof'}})


def _cpu_run(scn):
    from fwt_compose.simulate import run
    c0 = time.process_time()
    r = run(scn)
    return r, time.process_time() - c0


class _Kernels:
    """The compiled loop's two model kernels per control step, each in a compiled loop over m steps (no Python
    dispatch; bench_inprocess.kernel_loops, compiled once for both platforms)."""

    def __init__(self, scn, m: int = 20000):
        import numpy as np

        from fwt_compose import closed_loop as cl
        from fwt_compose.simulate import make_plant
        from fwt_sim.model import work_size
        model, _, _, plant = make_plant(scn)
        self.p, self.ap, self.strips = cl.model_arrays(model)
        self.i_speed = cl.plant_checks(plant)[0]
        self.x = plant.x.copy()
        self.substeps = plant.substeps
        self.w = np.array([plant.waves.at(k) for k in range(m + 1)])
        self.kin = np.empty(plant._kin.shape[0])
        self.out = np.empty(len(model.channels))
        nx = self.x.shape[0]
        self.M, self.work, self.xn = np.empty((nx // 2, nx // 2)), np.empty(work_size(nx, self.strips[5][5])), \
            np.empty(nx)
        self.m = m
        self.time('advance', 10)
        self.time('outputs', 10)

    def time(self, part: str, m: int = 0) -> float:
        """ns per control step of ``part`` (advance or outputs) over m steps (default: all)."""
        m = m or self.m
        from bench_inprocess import kernel_loops
        t_advance, t_outputs = kernel_loops()
        t0 = time.process_time()
        if part == 'advance':
            t_advance(m, self.x, self.p, self.ap, self.strips, self.w, self.M, self.work, self.xn, self.substeps)
        else:
            t_outputs(m, self.x, self.p, self.ap, self.strips, self.w, self.out, self.kin, self.i_speed)
        return (time.process_time() - t0) / m * 1e9


def prepare(path: str, n: int) -> None:
    """Initial state, held command and n + 1 wave vectors of each platform (its scenario's plant) into path."""
    import numpy as np

    from fwt_compose.simulate import make_plant
    d = {}
    for pf in PLATFORMS:
        _, _, _, plant = make_plant(_scenario(pf, n * 0.05))
        d[pf + '/x'] = plant.x.copy()
        d[pf + '/w'] = np.array([plant.waves.at(k) for k in range(n + 1)])
        d[pf + '/cmd'] = np.array([plant.pitch, plant.gen_torque])
    np.savez(path, **d)


def callgrind(n: int) -> dict:
    """Instructions (callgrind's Ir) per control step of the model kernels of each platform (bench/_mooring_count.py:
    sensors' kinematics, output row, advance): a process that runs n steps against one that runs n/2, the
    difference over n/2 (start-up, imports and the numba cache load cancel)."""
    with tempfile.TemporaryDirectory() as tmp:
        prep = os.path.join(tmp, 'prep.npz')
        prepare(prep, n)
        drv = os.path.join(ROOT, 'bench', '_mooring_count.py')
        # numba keys its cache on the CPU's name and features, which valgrind's emulated CPU does not share: with
        # a generic target both see the same key, and the valgrind processes load what the native ones compiled
        # (compiling under valgrind takes tens of minutes)
        env = dict(os.environ, NUMBA_CPU_NAME='generic', NUMBA_CPU_FEATURES='', PYTHONHASHSEED='0')
        for pf in PLATFORMS:
            subprocess.run([sys.executable, drv, prep, pf, '2'], cwd=ROOT, check=True, capture_output=True, env=env)
        from bench_instructions import counted_ir
        res = {}
        for pf in PLATFORMS:
            irs = {m: counted_ir([sys.executable, drv, prep, pf, str(m)], env) for m in (n // 2, n)}
            res[pf] = (irs[n] - irs[n // 2]) / (n - n // 2)
    return res


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--repeat', type=int, default=7)
    ap.add_argument('--duration', type=float, default=3600.0)
    ap.add_argument('--no-kernels', action='store_true', help='skip the per-kernel breakdown')
    ap.add_argument('--callgrind', type=int, default=0, metavar='N',
                    help='also count instructions per step under valgrind (runs of N and N/2 steps)')
    ap.add_argument('--callgrind-only', action='store_true', help='only the instruction counts')
    args = ap.parse_args()
    if args.callgrind_only:
        ir = callgrind(args.callgrind or 2000)
        a, b = ir[PLATFORMS[0]], ir[PLATFORMS[1]]
        print(f'instructions per control step of the model kernels (callgrind): linear {a:.0f}, catenary {b:.0f}, '
              f'ratio {b / a:.4f} ({b - a:+.0f})')
        return 0
    print(f'load average at start: {os.getloadavg()}')
    scns = {pf: _scenario(pf, args.duration) for pf in PLATFORMS}
    n = int(round(args.duration / scns[PLATFORMS[0]].dt))
    for pf in PLATFORMS:                        # compile or load the numba cache; fill the wave cache
        _cpu_run(_scenario(pf, 10.0))
        _cpu_run(scns[pf])
    cpu = {pf: [] for pf in PLATFORMS}
    for _ in range(args.repeat):
        for pf in PLATFORMS:
            r, c = _cpu_run(scns[pf])
            cpu[pf].append(c / n * 1e6)
    med = {pf: statistics.median(v) for pf, v in cpu.items()}
    for pf in PLATFORMS:
        print(f'{pf:22s} 9dof, {args.duration:.0f} s turbulent 16 m/s, Table 3 waves, compiled loop: '
              f'{med[pf]:.2f} us CPU per control step (median of {args.repeat}: '
              f'{", ".join(f"{x:.2f}" for x in cpu[pf])})')
    ratio = med[PLATFORMS[1]] / med[PLATFORMS[0]]
    pair = statistics.median(c / l_ for l_, c in zip(*cpu.values()))    # a repeat's two runs share their minute
    print(f'ratio catenary / linear: pairwise median {pair:.3f} (of the medians {ratio:.3f}); idle projection at '
          f'13.6 us per step for the linear mooring: {0.05 / (13.6e-6 * pair):.0f}x real time')
    if not args.no_kernels:
        kern = {pf: _Kernels(scns[pf]) for pf in PLATFORMS}
        t = {pf: {'advance': [], 'outputs': []} for pf in PLATFORMS}
        for _ in range(args.repeat):
            for pf in PLATFORMS:
                for part in ('advance', 'outputs'):
                    t[pf][part].append(kern[pf].time(part))
        for part, label in (('advance', 'advance (2 RK4 steps = 8 right-hand sides)'),
                            ('outputs', 'outputs (the channel row)')):
            a, b = (statistics.median(t[pf][part]) for pf in PLATFORMS)
            print(f'    {label:44s} linear {a:6.0f} ns, catenary {b:6.0f} ns per step ({b - a:+5.0f} ns, '
                  f'ratio {b / a:.3f})')
    if args.callgrind:
        ir = callgrind(args.callgrind)
        a, b = ir[PLATFORMS[0]], ir[PLATFORMS[1]]
        print(f'instructions per control step of the model kernels (callgrind, {args.callgrind} vs '
              f'{args.callgrind // 2} steps): linear {a:.0f}, catenary {b:.0f}, ratio {b / a:.4f} ({b - a:+.0f})')
    print(f'load average at end: {os.getloadavg()}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
