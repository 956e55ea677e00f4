#!/usr/bin/env python3
"""A policy against the baseline in the node graph, on seeds not used in training, with the spread.

    .venv/bin/python examples/evaluate_policy.py out/policy.npz --seeds 101 102 103 104 [--out out/eval]

For each seed: a copy of the ``learn`` scenario with that wind and wave seed, ``fwt run`` with the policy node
(examples/policy_controller.py via --controller-cmd) and with the baseline controller, then
``fwt compare BASELINE POLICY --json``; at the end, per figure, the mean and standard deviation over the seeds
of both and of their ratio, and eq. 15's J = σ²(10·φ̇) + σ²(x_t) from the figures. Training drew its seeds
from numpy's generator (31-bit numbers): small seeds such as 101-104 are not among them.
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIGS = ('rotor_speed_std', 'tower_top_std', 'platform_pitch_std', 'tower_base_del', 'blade_pitch_travel',
        'gen_power_mean')


def run(cmd, log):
    with open(log, 'w') as fh:
        return subprocess.run(cmd, stdout=fh, stderr=subprocess.STDOUT, cwd=ROOT).returncode


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('policy')
    ap.add_argument('--seeds', type=int, nargs='+', default=[101, 102, 103, 104])
    ap.add_argument('--out', default='out/eval')
    ap.add_argument('--summary-only', action='store_true', help='only summarise the comparisons already in --out')
    a = ap.parse_args(argv)
    fwt = os.path.join(os.path.dirname(sys.executable), 'fwt')
    os.makedirs(os.path.join(a.out, 'bags'), exist_ok=True)
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    os.environ.update(env)
    learn = open(os.path.join(ROOT, 'config', 'scenarios', 'learn.yaml'), encoding='utf-8').read()
    rows = []
    for s in a.seeds:
        cmp_file = os.path.join(a.out, f'compare_s{s}.json')
        if not a.summary_only:
            scn = os.path.join(a.out, f'learn_s{s}.yaml')
            with open(scn, 'w', encoding='utf-8') as fh:
                fh.write(learn.replace('name: learn', f'name: learn_s{s}').replace('seed: 1,', f'seed: {s},')
                         .replace('seed: 1}', f'seed: {s}}}'))
            for c in ('policy', 'baseline'):
                bag = os.path.join(a.out, 'bags', f'{c}_s{s}')
                extra = ['--controller-cmd', f'{sys.executable} examples/policy_controller.py {a.policy}'] \
                    if c == 'policy' else []
                code = run([fwt, 'run', scn, '--bag', bag, '--quiet', *extra], os.path.join(a.out, f'{c}_s{s}.log'))
                if code != 0:
                    print(f'seed {s}, {c}: fwt run failed (exit {code}), see {a.out}/{c}_s{s}.log', file=sys.stderr)
                    return 1
            with open(cmp_file, 'w') as fh:
                subprocess.run([fwt, 'compare', os.path.join(a.out, 'bags', f'baseline_s{s}'),
                                os.path.join(a.out, 'bags', f'policy_s{s}'), '--json', '--no-plot'], stdout=fh,
                               check=True, cwd=ROOT)
        d = json.load(open(cmp_file))
        assert d['same_wind'], f'seed {s}: the two runs saw different winds'
        rows.append((s, d['a_figures'], d['b_figures']))
    print(f"{'figure':22s} {'baseline mean ± std':>26s} {'policy mean ± std':>26s} {'policy/baseline':>18s}")
    for f in FIGS + ('J',):
        def val(fig):
            if f == 'J':
                return 100.0 * fig['rotor_speed_variance'] + fig['tower_top_std'] ** 2
            return fig[f]
        b = np.array([val(r[1]) for r in rows])
        p = np.array([val(r[2]) for r in rows])
        q = p / b
        print(f'{f:22s} {b.mean():13.4g} ± {b.std(ddof=1) if len(b) > 1 else 0:<10.3g} '
              f'{p.mean():13.4g} ± {p.std(ddof=1) if len(p) > 1 else 0:<10.3g} '
              f'{q.mean():8.3f} ± {q.std(ddof=1) if len(q) > 1 else 0:<7.3f}')
    print(f'seeds {", ".join(map(str, a.seeds))}: 600 s each, spar 1, IEC A turbulence at 16 m/s, Table 3 waves')
    return 0


if __name__ == '__main__':
    sys.exit(main())
