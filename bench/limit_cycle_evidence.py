#!/usr/bin/env python3
"""The runs behind the limit-cycle thresholds of fwt_compose/motion_metrics.py (docs/results.md §5).

Spars 1 and 3, the 4-DOF model of the shipped sweep (config/studies/optimize.yaml: turbulent 16 m/s class A, no
waves), T_i = --Ti, k_p = f × the linear stability boundary of the DISCON schedule for f in --fractions, seeds
1 .. --seeds, --duration s with the first --transient s dropped; one line per run with J and the platform-motion and
pitch-duty figures. Through the sweep's own batch (fwt_studies.sweep_task.batch_rows): 42 runs of 2100 s take
about 6 minutes on 2 busy cores.

    .venv/bin/python bench/limit_cycle_evidence.py [--duration 2100] [--transient 300] [--seeds 3] [--Ti 30]
"""
import argparse
import math
import os
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--duration', type=float, default=2100.0)
    ap.add_argument('--transient', type=float, default=300.0)
    ap.add_argument('--seeds', type=int, default=3)
    ap.add_argument('--Ti', type=float, default=30.0)
    ap.add_argument('--spars', default='spar1,spar3')
    ap.add_argument('--fractions', default='0.5,0.8,1.0,1.25,1.5,2.0,3.0')
    a = ap.parse_args()
    from fwt_studies.sweep_config import load_config, settings_signature
    from fwt_studies.sweep_grid import boundary_curve
    from fwt_studies.sweep_task import batch_rows, sweep_winds
    cfg = load_config('optimize', {'duration': a.duration, 'transient': a.transient, 'seeds': a.seeds})
    sig = settings_signature(cfg)
    tasks = []
    for spar in a.spars.split(','):
        kc = dict(boundary_curve(cfg, spar, [a.Ti]))[a.Ti]
        print(f'{spar}: k_p on the DISCON-schedule boundary at T_i = {a.Ti:g} s: {kc:.5g} s')
        for f in (float(x) for x in a.fractions.split(',')):
            for seed in range(1, a.seeds + 1):
                tasks.append(({'spar': spar, 'kp': round(f * kc, 6), 'Ti': a.Ti, 'seed': seed, 'settings': sig}, f))
    winds = sweep_winds([t for t, _ in tasks])
    t0 = time.perf_counter()
    for seed in range(1, a.seeds + 1):
        ts = [(t, f) for t, f in tasks if t['seed'] == seed]
        for (t, f), r in zip(ts, batch_rows([t for t, _ in ts], winds[seed], threads=2)):
            print(f"{t['spar']} f={f:4.2f} seed={seed} J={r['J']:.4f} std={math.degrees(r['platform_pitch_std']):.3f}deg "
                  f"max={math.degrees(r['platform_pitch_max']):.2f}deg growth={r['limit_cycle_growth']:.2f} "
                  f"amp={math.degrees(r['limit_cycle_amplitude']):.2f}deg kurt={r['platform_pitch_kurtosis']:.2f} "
                  f"lc={r['limit_cycle']} travel={r['pitch_travel_per_hour']:.2f}rad/h "
                  f"rate={r['pitch_rate_limit_fraction']:.4f} fine={r['fine_pitch_fraction']:.4f} {r['status']}",
                  flush=True)
    print(f'wall {time.perf_counter() - t0:.0f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
