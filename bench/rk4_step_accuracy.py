#!/usr/bin/env python3
"""Accuracy of the RK4 step (issue 18): one step of 50 ms per control step (substeps 1) or two of 25 ms
(substeps 2), each against a reference of eight steps of 6.25 ms (substeps 8). RK4's error falls 16x per halving
of the step in theory; measured from substeps 1 to 2: 15-16x (9-DOF), 2.5-16x (4-DOF): docs/model.md §2.2.

Cases: the shipped scenarios (default: step 16 m/s, still water, 600 s; turbulent: IEC class A 16 m/s with the
Table 3 sea state, 1 h, and the same in still water; eog; learn: 600 s with waves), the catenary platform
(config/platforms/oc3_hywind_catenary.yaml) in the turbulent scenario, and the records of the gain optimization
(optimize.yaml / paper.yaml full profile: 2100 s, no waves, 300 s transient) with gains inside and past the linear
stability boundary (where the platform pitch builds up a limit cycle, the most sensitive motion), each with the
4-DOF and the 9-DOF model. Reported per case:

* per channel max_k |y_k(substeps s) − y_k(substeps 8)| / std(y(substeps 8)), the worst channel of the record;
* the study figures after the transient: rotor-speed std, tower-base fore-aft DEL (m = 4, N_eq = 1 Hz × the
  analysed time, fwt_studies.fatigue), platform-pitch std, limit-cycle growth and kurtosis, pitch travel
  (fwt_compose.motion_metrics), each as the relative change of substeps 1 and 2 from the reference and
  |figure(1) − figure(2)| over the seed-to-seed standard deviation of the figure (seeds 1-3, substeps 2) where
  the case has turbulence seeds;
* the stability margin: fwt_sim.stepsize.max_stable_step at the steady states of the shipped platforms from
  4 to 25 m/s, against the 50-ms step.

--paper instead runs the paper's quick chain (`fwt paper --quick`) with substeps 1 and compares it with the
regression baseline test/baselines/paper_quick.yaml (made with the shipped substeps 2): a copy of the committed
tree (git archive HEAD) in a temporary directory, its four defaults of substeps (config/scenarios/default.yaml,
config/studies/optimize.yaml, fwt_compose/scenario.py, fwt_studies/sweep_config.py) set to 1, the chain run there;
reported: every number beyond its tolerance and, per group, the largest relative change against the tolerance.

    .venv/bin/python bench/rk4_step_accuracy.py [--quick]     # --quick: 600-s turbulent records
    .venv/bin/python bench/rk4_step_accuracy.py --paper       # about 8 min on a loaded 2-core machine
"""
import argparse
import math
import os
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, ROOT)

import numpy as np  # noqa: E402

SUBSTEPS = (1, 2)
REFERENCE = 8
SEEDS = (1, 2, 3)
FIGURES = ('rotor_speed_std', 'tower_base_del', 'platform_pitch_std', 'limit_cycle_growth',
           'platform_pitch_kurtosis', 'pitch_travel_per_hour')


def _turbulent(seed: int, duration: float, mean: float = 16.0) -> dict:
    return {'type': 'turbulent', 'mean': mean, 'class': 'A', 'seed': seed, 'duration': duration + 60.0, 'dt': 0.05}


def cases(quick: bool) -> list:
    """(label, scenario name, overrides without seed, transient s, seeded: f(seed) -> overrides or None)."""
    T = 600.0 if quick else 3600.0

    def turb(platform='spar1', waves=True, duration=T, gains=None):
        def f(seed):
            o = {'platform': platform, 'duration': duration, 'wind': _turbulent(seed, duration)}
            o['waves'] = {'type': 'jonswap', 'Hs': 4.3, 'Tp': 13.5, 'seed': seed} if waves else None
            if gains:
                o['controller'] = {'gains': {'kp': gains[0], 'Ti': gains[1]}}
            return o
        return f
    return [
        ('default (step 16 m/s, still water, 600 s)', 'default', {}, 60.0, None),
        (f'turbulent (Table 3 waves, {T:.0f} s)', 'turbulent', None, 60.0, turb()),
        (f'turbulent, still water ({T:.0f} s)', 'turbulent', None, 60.0, turb(waves=False)),
        ('eog (still water, 900 s)', 'eog', {}, 60.0, None),
        ('learn (Table 3 waves, 600 s)', 'learn', {}, 60.0, None),
        (f'catenary OC3, turbulent, waves ({T:.0f} s)', 'turbulent', None, 60.0, turb('oc3_hywind_catenary')),
        (f'catenary OC3, turbulent, still water ({T:.0f} s)', 'turbulent', None, 60.0,
         turb('oc3_hywind_catenary', waves=False)),
        # the optimize records of the full paper profile (2100 s, 300-s transient, no waves): spar 1 with its
        # boundary-discon optimum (kp 0.01744 s, Ti 100 s; on the linear boundary) and spar 3 with kp 0.02867 s,
        # Ti 36.67 s (the quick chain's grid optimum, past the boundary: a platform-pitch limit cycle builds up)
        ('optimize record, spar 1 on the boundary (2100 s)', 'turbulent', None, 300.0,
         turb(waves=False, duration=2100.0, gains=(0.01744, 100.0))),
        ('optimize record, spar 3 past the boundary (2100 s)', 'turbulent', None, 300.0,
         turb('spar3', waves=False, duration=2100.0, gains=(0.02867, 36.67))),
    ]


def figures(r, transient: float) -> dict:
    from fwt_compose.motion_metrics import motion_metrics
    from fwt_studies.fatigue import damage_equivalent_load
    t = r['time']
    keep = t >= transient - 1e-9
    m = motion_metrics(r, transient)
    return {'rotor_speed_std': float(np.std(r['rotor_speed'][keep])),
            'tower_base_del': damage_equivalent_load(r['tower_base_moment'][keep], float(t[keep][-1] - t[keep][0]),
                                                     4.0, 1.0),
            'platform_pitch_std': m['platform_pitch_std'], 'limit_cycle_growth': m['limit_cycle_growth'],
            'platform_pitch_kurtosis': m['platform_pitch_kurtosis'],
            'pitch_travel_per_hour': m['pitch_travel_per_hour']}


def simulate(name: str, over: dict, model: str, substeps: int):
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    scn = load_scenario(name, {**over, 'substeps': substeps, 'variant': {'model': model}})
    r = run(scn)
    if r.stopped_early:
        raise RuntimeError(f'{name} {model} substeps {substeps}: {r.stopped_early}')
    return r


def channel_errors(r, ref) -> tuple[float, str, dict]:
    """(max over channels of max|Δ|/std, that channel, {channel: ratio}); channels of zero spread are skipped."""
    out = {}
    for i, name in enumerate(ref.names):
        if name == 'time':
            continue
        s = float(np.std(ref.data[:, i]))
        if not s > 1e-12 * max(1.0, float(np.max(np.abs(ref.data[:, i])))):
            continue
        out[name] = float(np.max(np.abs(r.data[:, i] - ref.data[:, i]))) / s
    worst = max(out, key=out.get)
    return out[worst], worst, out


def stability_table(models) -> list[str]:
    from fwt_compose.scenario import build_controller, build_model_for, load_scenario
    from fwt_compose.simulate import initial_state
    from fwt_sim.stepsize import jacobian, max_stable_step
    lines = ['| model | platform | wind range (m/s) | smallest stable RK4 step h_max (s) | at (m/s) | limiting mode '
             '(period, s) | 50 ms / h_max |', '|---|---|---|---|---|---|---|']
    winds = (4.0, 8.0, 11.4, 14.0, 16.0, 18.0, 20.0, 25.0)
    for model in models:
        for platform in ('spar1', 'spar2', 'spar3', 'oc3_hywind', 'oc3_hywind_catenary'):
            scn = load_scenario('default', {'platform': platform, 'variant': {'model': model}})
            mdl, ctl = build_model_for(scn), build_controller(scn)
            worst = (math.inf, None, None)
            for v in winds:
                x0, p0, t0 = initial_state(mdl, ctl, v, 'steady')
                h, lam = max_stable_step(np.linalg.eigvals(jacobian(mdl, x0, v, p0, t0)))
                if h < worst[0]:
                    worst = (h, v, lam)
            h, v, lam = worst
            lines.append(f'| {model} | {platform} | {winds[0]:g}-{winds[-1]:g} | {h:.4f} | {v:g} | '
                         f'{2 * math.pi / abs(lam):.3g} | {0.05 / h:.3f} |')
    return lines


_SUBSTEP_DEFAULTS = (('config/scenarios/default.yaml', 'substeps: 2 ', 'substeps: 1 '),
                     ('config/studies/optimize.yaml', 'substeps: 2 ', 'substeps: 1 '),
                     ('fwt_compose/scenario.py', "'substeps': Field('int', 1, 1000, default=2)",
                      "'substeps': Field('int', 1, 1000, default=1)"),
                     ('fwt_studies/sweep_config.py', "'substeps': Field('int', 1, 1000, default=2)",
                      "'substeps': Field('int', 1, 1000, default=1)"))

_COMPARE = """
import json, math, sys
from fwt_studies import paper_baseline
from fwt_studies.paper import load_paper_study, run_chain
chain = run_chain(load_paper_study('paper'), sys.argv[1], quick=True, progress=False)
nums, base = paper_baseline.key_numbers(chain), paper_baseline.read_baseline()
bad = paper_baseline.compare(nums, base)
print(f'{len(bad)} of {sum(len(v) for v in base["values"].values())} numbers beyond their tolerance')
for line in bad:
    print('  ' + line)
print('| group | tolerance (rel.) | largest relative change | of |')
print('|---|---|---|---|')
for g, vals in base['values'].items():
    worst = (0.0, '-')
    for k, b in vals.items():
        a, b = nums.get(g, {}).get(k), float(b)
        if a is not None and b and math.isfinite(a) and math.isfinite(b) and abs(a - b) / abs(b) > worst[0]:
            worst = (abs(a - b) / abs(b), k)
    print(f'| {g} | {base["tolerances"][g]["rel"]:g} | {worst[0]:.2e} | {worst[1]} |')
"""


def paper_quick_substeps_1() -> int:
    """The quick chain with every default of substeps set to 1, against the shipped baseline."""
    import io
    import subprocess
    import tarfile
    import tempfile
    with tempfile.TemporaryDirectory(prefix='fwt-rk4-') as tmp:
        src = os.path.join(tmp, 'src')
        tar = subprocess.run(['git', '-C', ROOT, 'archive', 'HEAD'], capture_output=True, check=True).stdout
        tarfile.open(fileobj=io.BytesIO(tar)).extractall(src)
        for rel, old, new in _SUBSTEP_DEFAULTS:
            path = os.path.join(src, rel)
            text = open(path).read()
            if text.count(old) != 1:
                raise SystemExit(f'{rel}: expected one {old!r} (the shipped default of substeps)')
            with open(path, 'w') as fh:
                fh.write(text.replace(old, new))
        env = dict(os.environ, PYTHONPATH=src)
        out = os.path.join(tmp, 'q')
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'paper', '--quick', '--out', out], cwd=src,
                           env=env, capture_output=True, text=True)
        print(f'fwt paper --quick with substeps 1: exit {r.returncode}, {time.perf_counter() - t0:.0f} s')
        if not os.path.isdir(os.path.join(out, 'stages')) and r.returncode != 0:
            print(r.stdout[-3000:], r.stderr[-3000:])
            return 1
        c = subprocess.run([sys.executable, '-c', _COMPARE, out], cwd=src, env=env, capture_output=True, text=True)
        print(c.stdout, c.stderr[-3000:] if c.returncode else '')
        return c.returncode


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--quick', action='store_true', help='600-s turbulent records instead of 1 h')
    ap.add_argument('--models', default='4dof,9dof')
    ap.add_argument('--paper', action='store_true', help='the quick chain with substeps 1 against its baseline')
    args = ap.parse_args()
    if args.paper:
        print(f'load average at start: {os.getloadavg()}')
        rc = paper_quick_substeps_1()
        print(f'load average at end: {os.getloadavg()}')
        return rc
    models = args.models.split(',')
    t_start = time.perf_counter()
    print(f'load average at start: {os.getloadavg()}')
    err_lines = ['| case | model | substeps 1: max\\|Δ\\|/std (channel) | substeps 2: max\\|Δ\\|/std (channel) |',
                 '|---|---|---|---|']
    fig_lines = ['| case | model | figure | reference (substeps 8) | rel. change, substeps 1 | rel. change, '
                 'substeps 2 | \\|fig(1) − fig(2)\\| / seed std | seed std / mean |', '|---|---|---|---|---|---|---|---|']
    worst_err, worst_ratio = 0.0, 0.0
    for label, name, fixed, transient, seeded in cases(args.quick):
        for model in models:
            over = fixed if seeded is None else seeded(SEEDS[0])
            ref = simulate(name, over, model, REFERENCE)
            runs = {s: simulate(name, over, model, s) for s in SUBSTEPS}
            errs = {s: channel_errors(runs[s], ref) for s in SUBSTEPS}
            worst_err = max(worst_err, errs[1][0])
            err_lines.append(f'| {label} | {model} | ' + ' | '.join(f'{errs[s][0]:.2e} ({errs[s][1]})'
                                                                    for s in SUBSTEPS) + ' |')
            f_ref = figures(ref, transient)
            f_s = {s: figures(runs[s], transient) for s in SUBSTEPS}
            spread = None
            if seeded is not None:
                per_seed = [f_s[2]] + [figures(simulate(name, seeded(k), model, 2), transient) for k in SEEDS[1:]]
                spread = {k: statistics.stdev([f[k] for f in per_seed]) for k in FIGURES}
                means = {k: statistics.mean([f[k] for f in per_seed]) for k in FIGURES}
            for k in FIGURES:
                ref_v = f_ref[k]
                rel = [(f_s[s][k] - ref_v) / abs(ref_v) if ref_v else float('nan') for s in SUBSTEPS]
                if spread is not None and spread[k] > 0:
                    ratio = abs(f_s[1][k] - f_s[2][k]) / spread[k]
                    worst_ratio = max(worst_ratio, ratio)
                    tail = f'{ratio:.1e} | {spread[k] / abs(means[k]):.3f}'
                else:
                    tail = '- | -'
                fig_lines.append(f'| {label} | {model} | {k} | {ref_v:.6g} | {rel[0]:+.1e} | {rel[1]:+.1e} | {tail} |')
            print(f'  {label}, {model}: substeps 1 {errs[1][0]:.2e} ({errs[1][1]}), substeps 2 {errs[2][0]:.2e} '
                  f'({errs[2][1]})', flush=True)
    print('\n## Largest per-channel error against substeps 8\n')
    print('\n'.join(err_lines))
    print('\n## Study figures\n')
    print('\n'.join(fig_lines))
    print('\n## Stability margin (steady states, fwt_sim.stepsize.max_stable_step)\n')
    print('\n'.join(stability_table(models)))
    print(f'\nworst channel error of substeps 1: {worst_err:.2e} of the std (criterion <= 1e-3); worst '
          f'|fig(1) - fig(2)| / seed std: {worst_ratio:.1e}')
    print(f'load average at end: {os.getloadavg()}; {time.perf_counter() - t_start:.0f} s')
    return 0


if __name__ == '__main__':
    sys.exit(main())
