#!/usr/bin/env python3
"""Real-time factor of the in-process simulation (issue 12: >= 10,000x for the 4-DOF model; 9-DOF >= 2,000x with waves).

1 h of IEC class A turbulence at a 16 m/s mean (the shipped `turbulent` scenario: spar 1, seed 1) with the
OC3 baseline controller at 20 Hz and RK4 with the shipped step (substeps 2: two steps of 25 ms per control step;
--substeps 1: one of 50 ms), in still water and with the Table 3 sea state (JONSWAP Hs 4.3 m, Tp 13.5 s). Each case
runs --repeat times through `fwt_compose.simulate.run` (the compiled closed loop) and once step at a time
(engine='stepwise', the path of the node graph) for comparison; both must give the same numbers, which is checked
here too. --substeps 1,2 times both step sizes, their repeats interleaved (1, 2, 1, 2, ...: the same minutes of a
shared machine), and prints the ratio of their CPU time per control step.

Reported per case: the median real-time factor over wall time (what a user sees) and over the process's CPU
time (less sensitive to other work on a shared machine), and the cost per control step split into the
compiled kernels. --memory also runs `fwt simulate turbulent` (1 h with waves) in a child process and reports
its peak resident memory.

    .venv/bin/python bench/bench_inprocess.py [--model 4dof|9dof] [--platform spar1] [--repeat 5] [--duration 3600]
                                              [--substeps 1[,2]] [--memory]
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


def _time_run(run, scn, **kw):
    c0, w0 = time.process_time(), time.perf_counter()
    r = run(scn, **kw)
    return r, time.perf_counter() - w0, time.process_time() - c0


_LOOPS = []


def kernel_loops():
    """(t_advance, t_outputs): the loop's advance and output row, each in a compiled loop over m steps (no Python
    dispatch), as run_steps calls them on borrowed views; compiled once per process (bench_mooring.py uses them too).
    t_advance(m, x, p, ap, strips, w, M, work, xn, nsub); t_outputs(m, x, p, ap, strips, w, out, kin, i_speed)."""
    if _LOOPS:
        return _LOOPS[0]
    import numba

    from fwt_compose import closed_loop as cl
    B = cl.borrow

    @numba.njit
    def t_advance(m, x, p, ap, strips, w, M, work, xn, nsub):
        s = 0.0
        xb, pb, apb, wb, Mb, workb, xnb = B(x), B(p), B(ap), B(w), B(M), B(work), B(xn)
        sb = cl._borrow_strips(strips)
        for k in range(m):
            cl._advance(xb, pb, apb, sb, 0.05, nsub, 16.0, 16.01, 0.2, 43093.55, wb[k], wb[k + 1], Mb, workb, xnb)
            s += xnb[1]
        return s

    @numba.njit
    def t_outputs(m, x, p, ap, strips, w, out, kin, i_speed):
        xb, pb, apb, wb, ob, kb = B(x), B(p), B(ap), B(w), B(out), B(kin)
        sb = cl._borrow_strips(strips)
        cl._sensors(xb, pb, apb, kb, i_speed)          # the kinematics _record reuses, as in the loop
        s = 0.0
        for k in range(m):
            cl._record(k * 0.05, xb, pb, apb, sb, 16.0, 0.2, 43093.55, wb[k], ob, kb)
            s += ob[13]
        return s
    _LOOPS.append((t_advance, t_outputs))
    return _LOOPS[0]


def _kernel_breakdown(scn, n: int = 20000, repeat: int = 5) -> dict:
    """ns per control step of each compiled part of the loop, timed inside compiled loops (as run_steps calls them)."""
    import numba
    import numpy as np

    from fwt_controller.baseline import controller_step
    from fwt_compose import closed_loop as cl
    from fwt_compose.simulate import make_plant
    from fwt_sim.model import work_size

    model, ctl, wind, plant = make_plant(scn)
    p, ap, strips = cl.model_arrays(model)
    i_speed, cidx, clim = cl.plant_checks(plant)
    x = plant.x.copy()
    cc, cs = ctl.kernel_constants, ctl.kernel_state.copy()
    if plant.waves is not None:
        w = np.array([plant.waves.at(k) for k in range(n + 1)])
    else:
        w = np.repeat(model.still_water[None, :], n + 1, axis=0)
    kin0 = np.empty(plant._kin.shape[0])
    out0 = np.empty(len(model.channels))
    B = cl.borrow

    t_advance, t_outputs = kernel_loops()

    @numba.njit
    def t_sensors_controller_check(m, x, p, ap, cc, cs, kin, i_speed, cidx, clim):
        s = 0.0
        xb, pb, apb, kb = B(x), B(p), B(ap), B(kin)
        for k in range(m):
            g, nv = cl._sensors(xb, pb, apb, kb, i_speed)
            pitch, trq = controller_step(cc, cs, g + 1e-9 * (k % 5), 0.2, nv)
            s += pitch + cl._check(xb, cidx, clim, i_speed)
        return s

    def med(fn, *args):
        fn(10, *args)
        ts = []
        for _ in range(repeat):
            t0 = time.process_time()
            fn(n, *args)
            ts.append(time.process_time() - t0)
        return statistics.median(ts) / n * 1e9
    nx = x.shape[0]
    M, work, xn = np.empty((nx // 2, nx // 2)), np.empty(work_size(nx, strips[5][5])), np.empty(nx)
    nsub = plant.substeps
    out = {f'advance ({nsub} RK4 step{"s" if nsub > 1 else ""} = {4 * nsub} right-hand sides)':
           med(t_advance, x, p, ap, strips, w, M, work, xn, nsub),
           f'outputs (1 load evaluation + {len(model.channels)} channels)': med(t_outputs, x, p, ap, strips, w,
                                                                                 out0, kin0, i_speed),
           'sensors + controller + state check': med(t_sensors_controller_check, x, p, ap, cc, cs, kin0, i_speed,
                                                     cidx, clim)}
    if plant.waves is not None:
        from fwt_compose.wave_kinematics import StripKinematics, WaveCache
        sk = StripKinematics(plant.waves.sea, model.strip_z, 0.0, scn.dt, pressure_z=model.pressure_z,
                             rho_g=model.water_rho_g, cache=WaveCache(0))     # no sharing: the synthesis itself
        ts = []
        for i in range(repeat):
            t0 = time.process_time()
            for c in range(4):
                sk.rows((i * 4 + c) * sk.chunk)
            ts.append(time.process_time() - t0)
        out['wave vectors (NUFFT synthesis, per step)'] = statistics.median(ts) / (4 * sk.chunk) * 1e9
        d0 = time.process_time()
        ref = sk.direct(0, 1200)
        out['wave vectors (direct sum, numpy, for reference)'] = (time.process_time() - d0) / 1200 * 1e9
        del ref
    return out


# VmHWM of /proc/self/status, not getrusage: a child started by fork/vfork + exec inherits its parent's
# ru_maxrss (Linux keeps the larger of the old and the new address space's peak), VmHWM is its own.
_RSS_WRAPPER = (
    'import sys\n'
    'from fwt_cli.main import main\n'
    'rc = main(sys.argv[1:])\n'
    'kib = [ln.split()[1] for ln in open("/proc/self/status") if ln.startswith("VmHWM:")][0]\n'
    'print("PEAK_RSS_KIB", kib, file=sys.stderr)\n'
    'sys.exit(rc)\n')


def peak_rss_of_fwt(argv) -> float:
    """Peak resident memory (MiB) of `fwt ARGV` run in a child process (its VmHWM at exit)."""
    r = subprocess.run([sys.executable, '-c', _RSS_WRAPPER, *argv], cwd=ROOT, capture_output=True, text=True,
                       env=dict(os.environ, PYTHONPATH=ROOT))
    if r.returncode != 0:
        raise RuntimeError(r.stderr[-2000:])
    line = [ln for ln in r.stderr.splitlines() if ln.startswith('PEAK_RSS_KIB')][-1]
    return int(line.split()[1]) / 1024.0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--platform', default='spar1')
    ap.add_argument('--model', choices=('4dof', '9dof'), default='4dof')
    ap.add_argument('--repeat', type=int, default=5)
    ap.add_argument('--duration', type=float, default=3600.0)
    ap.add_argument('--substeps', default=None,
                    help="RK4 steps per control step, or a comma-separated list such as 1,2 timed interleaved "
                         "(default: the scenario's, the shipped 2)")
    ap.add_argument('--no-stepwise', action='store_true', help='skip the step-at-a-time comparison run')
    ap.add_argument('--memory', action='store_true', help='peak RSS of `fwt simulate turbulent` (1 h, waves)')
    args = ap.parse_args()
    import numpy as np

    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run

    try:
        substeps = [int(x) for x in args.substeps.split(',')] if args.substeps else [None]
        assert all(x is None or x >= 1 for x in substeps)
    except (ValueError, AssertionError):
        ap.error(f'--substeps {args.substeps}: expected positive integers separated by commas, e.g. 1 or 1,2')
    print(f'load average at start: {os.getloadavg()}')
    variant = {'variant': {'model': args.model}}
    run(load_scenario('turbulent', {'duration': 10.0, **variant}))       # compile or load the numba cache
    for label, over in (('still water', {'waves': None}), ('Table 3 waves (Hs 4.3 m, Tp 13.5 s)', {})):
        scns = [load_scenario('turbulent', {'platform': args.platform, 'duration': args.duration, **variant,
                                            **over, **({'substeps': s} if s else {})}) for s in substeps]
        scn = scns[0]
        n = int(round(args.duration / scn.dt))
        walls, cpus = [[] for _ in scns], [[] for _ in scns]
        results = [None] * len(scns)
        for _ in range(args.repeat):
            for i, sc in enumerate(scns):            # interleaved: every step size sees the same load
                results[i], w, c = _time_run(run, sc)
                walls[i].append(w)
                cpus[i].append(c)
        per_step = []
        for i, sc in enumerate(scns):
            wall, cpu = statistics.median(walls[i]), statistics.median(cpus[i])
            per_step.append(cpu / n * 1e6)
            h = sc.dt / sc.data['substeps']
            print(f'{label}: {args.model}, {args.platform}, {args.duration:.0f} s turbulent 16 m/s, 20 Hz, '
                  f'RK4 {h * 1e3:g} ms (substeps {sc.data["substeps"]}), compiled loop: '
                  f'{args.duration / wall:.0f}x real time (wall, median of {args.repeat}: '
                  f'{", ".join(f"{args.duration / x:.0f}" for x in walls[i])}), {args.duration / cpu:.0f}x per CPU '
                  f'second; {cpu / n * 1e6:.2f} us CPU per control step')
        if len(scns) > 1:
            print(f'    CPU per control step, substeps {substeps[0]} / substeps {substeps[1]}: '
                  f'{per_step[0] / per_step[1]:.3f} (medians of {args.repeat} interleaved runs)')
        r = results[0]
        from fwt_compose.scenario import build_waves
        if getattr(build_waves(scn), 'Hs', 0.0) > 0.0:
            # the repeats share the wave chunks (fwt_compose.wave_kinematics.CACHE, as the runs of a study with
            # one sea state do); a run with an empty cache pays the synthesis as well
            from fwt_compose import wave_kinematics
            wave_kinematics.CACHE.clear()
            _, w_cold, c_cold = _time_run(run, scn)
            print(f'    first run with this sea (empty wave cache): {args.duration / w_cold:.0f}x real time (wall), '
                  f'{c_cold / n * 1e6:.2f} us CPU per control step')
        if not args.no_stepwise:
            rs, w, c = _time_run(run, scn, engine='stepwise')
            same = np.array_equal(rs.data, r.data)
            print(f'    step at a time (Plant + Python controller): {args.duration / w:.0f}x real time (wall), '
                  f'{c / n * 1e6:.2f} us CPU per step; identical to the compiled loop: {same}')
            if not same:
                return 1
        for sc in scns:
            for part, ns in _kernel_breakdown(sc).items():
                print(f'    {part:48s} {ns:7.0f} ns per step')
        print(f'    rotor-speed std {np.std(r["rotor_speed"]) * 30 / np.pi:.3f} rpm')
    if args.memory:
        with tempfile.TemporaryDirectory() as tmp:
            # the first child may compile (after a code change) and LLVM's memory would count; the second not
            cases = [('1 s', ['--duration', '1'], 'csv'), ('1 s', ['--duration', '1'], 'csv'),
                     ('1 h', [], 'csv'), ('1 h', [], 'npz'), ('1 h, with the PNG plot', [], 'plot.csv')]
            for label, extra, ext in cases:
                plot = [] if ext.startswith('plot') else ['--no-plot']
                mib = peak_rss_of_fwt(['simulate', 'turbulent', '--model', args.model, '--quiet', *plot, *extra,
                                       '--output', os.path.join(tmp, f'run.{ext}')])
                print(f'peak resident memory of `fwt simulate turbulent --model {args.model}` ({label} with waves, '
                      f'.{ext.split(".")[-1]} output): {mib:.0f} MiB')
    print(f'load average at end: {os.getloadavg()}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
