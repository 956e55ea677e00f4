#!/usr/bin/env python3
"""Real-time factor of the in-process simulation (issue 2 speed target: >= 1000x).

1 h at a 16 m/s mean with a turbulent-like wind (IEC class A rotor-effective turbulence,
seed 1) and the OC3 baseline controller at 20 Hz, RK4 at 25 ms. Reports the real-time
factor (simulated / wall time) and a breakdown of the cost per control step.

    .venv/bin/python bench/bench_inprocess.py [--platform spar1] [--repeat 3]
"""
import argparse
import os
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--platform', default='spar1')
    ap.add_argument('--repeat', type=int, default=3)
    ap.add_argument('--duration', type=float, default=3600.0)
    args = ap.parse_args()
    import numpy as np

    from fwt_controller.baseline import Measurement
    from fwt_sim.scenario import load_scenario
    from fwt_sim.simulate import make_plant, run

    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, 'bench.yaml')
        with open(path, 'w') as fh:
            fh.write(f'name: bench\nplatform: {args.platform}\n'
                     f'wind: {{type: turbulent, mean: 16.0, class: A, seed: 1, '
                     f'duration: {args.duration + 10:g}, dt: 0.05}}\n'
                     f'duration: {args.duration:g}\nsubsteps: 2\n')
        scn = load_scenario(path)
        run(load_scenario(path, {'duration': 10.0}))  # compile / load the numba cache
        rtfs = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            r = run(scn)
            wall = time.perf_counter() - t0
            rtfs.append(args.duration / wall)
        print(f'in-process, {args.platform}, {args.duration:.0f} s turbulent 16 m/s, 20 Hz controller, '
              f'RK4 25 ms: real-time factor {np.median(rtfs):.0f}x (runs: '
              f'{", ".join(f"{x:.0f}" for x in rtfs)}); rotor-speed std '
              f'{np.std(r["rotor_speed"]) * 30 / np.pi:.3f} rpm')
        # Cost breakdown per control step.
        model, ctl, wind, plant = make_plant(scn)
        n = 20000
        x = plant.x.copy()
        t0 = time.perf_counter()
        for _ in range(n):
            model.advance(x, 0.05, 2, 16.0, 16.0, 0.2, 43093.55)
        t_adv = (time.perf_counter() - t0) / n
        out = np.empty(24)
        t0 = time.perf_counter()
        for _ in range(n):
            model.outputs(0.0, x, 16.0, 0.2, 43093.55, out)
        t_out = (time.perf_counter() - t0) / n
        m = Measurement(0.0, 122.9, 0.2, 0.0)
        t0 = time.perf_counter()
        for _ in range(n):
            ctl.step(m)
        t_ctl = (time.perf_counter() - t0) / n
        t0 = time.perf_counter()
        for _ in range(n):
            plant.measure()
        t_meas = (time.perf_counter() - t0) / n
        print(f'per control step: integrate (2 RK4 steps) {t_adv * 1e6:.1f} us, outputs '
              f'{t_out * 1e6:.1f} us, measure {t_meas * 1e6:.1f} us, controller {t_ctl * 1e6:.1f} us')
    return 0


if __name__ == '__main__':
    sys.exit(main())
