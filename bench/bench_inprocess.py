#!/usr/bin/env python3
"""Real-time factor of the in-process simulation (issue 2: >= 1000x; issue 9/12: 9-DOF >= 1000/2000x with waves).

1 h at a 16 m/s mean with a turbulent-like wind (IEC class A rotor-effective turbulence,
seed 1) and the OC3 baseline controller at 20 Hz, RK4 at 25 ms, optionally with the Table 3 sea
state (JONSWAP Hs 4.3 m, Tp 13.5 s, 500 components). Reports the real-time factor (simulated /
wall time, median of --repeat runs) and a breakdown of the cost per control step.

    .venv/bin/python bench/bench_inprocess.py [--model 4dof|9dof] [--waves] [--platform spar1] [--repeat 3]
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def _per_call(fn, n):
    """CPU time per call (process time: robust to other load on the machine)."""
    t0 = time.process_time()
    for _ in range(n):
        fn()
    return (time.process_time() - t0) / n


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--platform', default='spar1')
    ap.add_argument('--model', choices=('4dof', '9dof'), default='4dof')
    ap.add_argument('--waves', action='store_true', help='Table 3 sea state at 16 m/s (Hs 4.3 m, Tp 13.5 s)')
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--duration', type=float, default=3600.0)
    args = ap.parse_args()
    import numpy as np

    from fwt_controller.baseline import Measurement
    from fwt_sim.scenario import load_scenario
    from fwt_sim.simulate import make_plant, run

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, 'bench.yaml')
        waves = 'waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 1, depth: 320}\n' if args.waves else ''
        with open(path, 'w') as fh:
            fh.write(f'name: bench\nplatform: {args.platform}\n'
                     f'wind: {{type: turbulent, mean: 16.0, class: A, seed: 1, '
                     f'duration: {args.duration + 10:g}, dt: 0.05}}\n'
                     f'duration: {args.duration:g}\nsubsteps: 2\nvariant: {{model: {args.model}}}\n{waves}')
        scn = load_scenario(path)
        run(load_scenario(path, {'duration': 10.0}))  # compile / load the numba cache
        rtfs, cpus = [], []
        for _ in range(args.repeat):
            t0, c0 = time.perf_counter(), time.process_time()
            r = run(scn)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
            rtfs.append(args.duration / wall)
            cpus.append(args.duration / cpu)
        label = f'{args.model}, {args.platform}' + (', Table 3 waves' if args.waves else ', still water')
        print(f'in-process, {label}, {args.duration:.0f} s turbulent 16 m/s, 20 Hz controller, '
              f'RK4 25 ms: real-time factor {np.median(rtfs):.0f}x (runs: '
              f'{", ".join(f"{x:.0f}" for x in rtfs)}); per CPU second of this process {np.median(cpus):.0f}x '
              f'(robust to other load on a shared machine); rotor-speed std '
              f'{np.std(r["rotor_speed"]) * 30 / np.pi:.3f} rpm')
        # Cost breakdown per control step (medians of 5 batches).
        model, ctl, wind, plant = make_plant(scn)
        n = 20000
        x = plant.x.copy()
        w = (plant.waves.at(10), plant.waves.at(11)) if plant.waves is not None else None
        out = np.empty(len(model.channels))
        m = Measurement(0.0, 122.9, 0.2, 0.0)

        def med(fn):
            return float(np.median([_per_call(fn, n // 5) for _ in range(5)]))
        t_adv = med(lambda: model.advance(x, 0.05, 2, 16.0, 16.0, 0.2, 43093.55, w))
        t_out = med(lambda: model.outputs(0.0, x, 16.0, 0.2, 43093.55, out, w=None if w is None else w[0]))
        t_ctl = med(lambda: ctl.step(m))
        t_meas = med(plant.measure)
        parts = (f'integrate (2 RK4 steps) {t_adv * 1e6:.1f} us, outputs {t_out * 1e6:.1f} us, '
                 f'measure {t_meas * 1e6:.1f} us, controller {t_ctl * 1e6:.1f} us')
        if plant.waves is not None:
            sk = plant.waves
            ks = iter(range(10**9))
            t_wav = med(lambda: sk.at(next(ks)))
            parts += f', wave kinematics {t_wav * 1e6:.1f} us'
        # the right-hand side alone, in compiled code (advance / 8 evaluations minus the loop)
        from fwt_sim.model import derivatives
        dx = np.empty(model.n_state)
        wv = model.still_water if w is None else w[0]
        t_rhs = med(lambda: derivatives(x, model.p, model.ap, model.strips, 16.0, 0.2, 43093.55, wv, dx))
        print(f'per control step: {parts}; one right-hand side called from Python {t_rhs * 1e6:.2f} us')
    return 0


if __name__ == '__main__':
    sys.exit(main())
