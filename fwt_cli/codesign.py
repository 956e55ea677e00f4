"""``fwt codesign``: hull radius and controller gains optimized together (issue 19), a Pareto front of rotor-speed
variance, tower-base DEL and hull mass under platform-motion constraints (fwt_studies.codesign).

Registered by fwt_cli/main.py through :func:`register`; pymoo is imported only when the command runs.  User errors
raise ConfigError (one line, exit status 2).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

from fwt_config.schema import ConfigError
from .args import float_arg, input_file_arg, int_arg, named_arg, output_arg, output_dir_arg, text_arg
from .optimize import _scheduler

RPM = 30.0 / math.pi

#: the --quick profile: a small front on short records, for CI and a first look (about 20 s after compilation)
QUICK = {'optimizer': {'population': 8, 'generations': 2}, 'seeds': [1, 2], 'duration': 260.0, 'transient': 60.0,
         'recheck_max': 3}


def _overrides(args) -> dict:
    o: dict = {}
    if args.quick:
        o = json.loads(json.dumps(QUICK))
    if args.population is not None:
        o.setdefault('optimizer', {})['population'] = args.population
    if args.generations is not None:
        o.setdefault('optimizer', {})['generations'] = args.generations
    if args.seeds is not None:
        o['seeds'] = list(range(1, args.seeds + 1))
    if args.duration is not None:
        o['duration'] = args.duration
    if args.transient is not None:
        o['transient'] = args.transient
    for name in ('radius', 'kp', 'Ti', 'C55', 'k_nv'):
        v = getattr(args, name.lower(), None)
        if v is not None:
            o.setdefault('variables', {})[name] = {'min': v[0], 'max': v[1]}
    return o


def _range(unit: str, lo: float, hi: float):
    def parse(text: str):
        parts = text.split(',') if ',' in text else text.split(':')
        try:
            a, b = (float(p) for p in parts)
        except ValueError:
            raise argparse.ArgumentTypeError(f'{text!r}: expected MIN,MAX in {unit} within [{lo:g}, {hi:g}], '
                                             f'e.g. {lo:g},{hi:g}') from None
        if not (math.isfinite(a) and math.isfinite(b)) or not (lo <= a <= hi and lo <= b <= hi):
            raise argparse.ArgumentTypeError(f'{text!r}: out of range; expected MIN,MAX within [{lo:g}, {hi:g}] {unit}')
        if b < a:
            raise argparse.ArgumentTypeError(f'{text!r}: an inverted range (MAX {b:g} < MIN {a:g}); expected '
                                             f'MIN <= MAX (MIN = MAX fixes the variable)')
        return a, b
    return parse


def _gains_from_file(cfg: dict, path: str) -> None:
    """Replace the paper spars' gains with the optima of an fwt optimize results file (checked against this study's
    turbine and controller)."""
    from fwt_studies.gains_file import for_consumer
    opt, label, _ = for_consumer(path, spars=cfg['paper_spars']['spars'], turbine=cfg['turbine'],
                                 controller=cfg['controller'], added_mass='platform', model=cfg['model'],
                                 what='fwt codesign')
    cfg['paper_spars']['gains'] = {s: {'kp': float(k), 'Ti': float(t)} for s, (k, t) in opt.items()}
    cfg['paper_spars']['gains_source'] = label


def _fmt_front(res: dict) -> list[str]:
    free = res['settings']['free_variables']
    head = (f'{"#":>3} {"R [m]":>6} {"draft [m]":>9} ' + ('C55 [GN m/rad] ' if 'C55' in free else '')
            + f'{"kp [s]":>8} {"Ti [s]":>7} ' + ('k_nv ' if 'k_nv' in free else '')
            + f'{"σ²(φ̇) [1e-3 (rad/s)²]":>24} {"DEL [1e8 N m]":>17} {"hull mass [t]":>13} {"pitch std [°]":>13} '
              f'{"growth":>6}')
    lines = [head]
    rows = [('', f) for f in res['front']] + [(p['spar'], p) for p in res['paper_spars']]
    for i, (label, e) in enumerate(rows):
        d, o, se, fg = e['design'], e['objectives'], e['std_error'], e['figures']
        tag = label or f'{i:3d}'
        best = ' *' if not label and i == res['best_compromise'] else ''
        lines.append(f'{tag:>3} {d["radius"]:6.3f} {fg["draft"]:9.2f} '
                     + (f'{d["C55"] / 1e9:15.4f} ' if 'C55' in free else '')
                     + f'{d["kp"]:8.5f} {d["Ti"]:7.2f} ' + (f'{d["k_nv"]:5.3f} ' if 'k_nv' in free else '')
                     + f'{1e3 * o["rotor_speed_var"]:13.4f} ± {1e3 * se["rotor_speed_var"]:7.4f} '
                     f'{o["tower_base_del"] / 1e8:8.4f} ± {se["tower_base_del"] / 1e8:6.4f} '
                     f'{o["hull_mass"] / 1e3:13.1f} {math.degrees(fg["pitch_std"]):13.3f} '
                     f'{fg["limit_cycle_growth"]:6.2f}{best}')
    return lines


def _nan(v):
    return v if v is not None else math.nan


def cmd_codesign(args) -> int:
    from fwt_studies import codesign, codesign_problem
    if args.workers is not None and args.scheduler:
        raise ConfigError('give either --workers (local pool) or --scheduler (Dask cluster), not both')
    cfg = codesign_problem.load_codesign(args.config, _overrides(args))
    if args.quick and not args.out:
        cfg['output'] = os.path.join(os.path.dirname(cfg['output']) or '.', 'codesign_quick')
    out = args.out or cfg['output']
    if os.path.exists(out) and not os.path.isdir(out):
        raise ConfigError(f'--out {out}: exists and is not a directory; expected the output directory of the study')
    if args.gains:
        _gains_from_file(cfg, args.gains)
    if args.baseline:
        codesign.read_baseline(args.baseline)       # a bad baseline file fails now, not after the study
    try:
        res = codesign.run(cfg, out, workers=args.workers, scheduler=args.scheduler, progress=not args.quiet,
                           recheck=not args.no_recheck)
    except KeyboardInterrupt:
        print(f'fwt codesign: interrupted; the evaluated designs are in '
              f'{os.path.join(os.path.abspath(out), codesign.CACHE_NAME)}, rerun the same command to resume',
              file=sys.stderr)
        raise
    plots = []
    if not args.no_plot:
        from fwt_studies.codesign_plots import plot_front
        plots = plot_front(res, os.path.abspath(out))
    res['plots'] = plots
    failures = []
    if args.baseline:
        failures = codesign.check_baseline(res, args.baseline)
    if args.update_baseline:
        codesign.write_baseline(res, args.update_baseline)
    if args.json:
        print(json.dumps(codesign._json_safe({k: res[k] for k in (
            'results', 'evaluations', 'front', 'best_compromise', 'paper_spars', 'recheck', 'timings', 'plots')}
            | {'baseline_failures': failures}), indent=1))
        return 1 if failures else 0
    ev, t = res['evaluations'], res['timings']
    print(f'fwt codesign: {ev["designs"]} designs ({ev["computed"]} computed, {ev["reused"]} from the cache), '
          f'{ev["feasible"]} feasible, {len(res["front"])} on the front; {ev["records_per_design"]} records per design '
          f'({len(cfg["sea_states"])} Table 3 cases x {len(cfg["seeds"])} seeds, {cfg["duration"]:g} s, first '
          f'{cfg["transient"]:g} s discarded); {t["total"]:.0f} s wall')
    print(f'front ({cfg["model"]}; ± standard error over seeds; * best compromise), then the paper spars with their '
          f'own gains:')
    for line in _fmt_front(res):
        print('  ' + line)
    for p in res['paper_spars']:
        sig = p['significantly_dominated_by']
        print(f'  {p["spar"]}: {"feasible" if p["feasible"] else "infeasible (" + ", ".join(k for k, v in p["constraints"].items() if v > 0) + ")"}, '
              f'{"on the front" if p["on_front"] else ("dominated" if p["dominated_by"] else "not dominated by any feasible design")}'
              + (f'; dominated by front designs {p["dominated_by"]}' if p['dominated_by'] else '')
              + (f', beyond 2 paired standard errors by {sig}' if sig else ''))
    r = res['recheck']
    if r:
        print(f'{r["model"]} re-evaluation of {len(r["front"])} front designs: {r["still_feasible"]} feasible, '
              f'{r["still_non_dominated"]} non-dominated among them')
        for p in r['paper_spars']:
            print(f'  {p["spar"]} ({r["model"]}): dominated by {len(p["dominated_by"])} rechecked front designs'
                  f' ({len(p["significantly_dominated_by"])} beyond 2 paired standard errors)')
    print(f'results: {res["results"]}')
    for p in plots:
        print(f'plot: {p}')
    if failures:
        print('baseline check FAILED:\n  ' + '\n  '.join(failures), file=sys.stderr)
        return 1
    if args.baseline:
        print(f'baseline: {args.baseline} matches')
    return 0


def register(sub) -> None:
    s = sub.add_parser(
        'codesign', help='hull and controller optimized together: Pareto front (issue 19)',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='Integrated co-design: NSGA-II (pymoo) over the hull radius R (draft from C55, eq. 1),\n'
        'optionally C55, the PI gains kp, Ti and optionally the nacelle-feedback gain, on the Table 3 load\n'
        'cases (16/18/20 m/s with their sea states) x seeds, the same seeds for every design.\n'
        'Objectives: rotor-speed variance, tower-base DEL (unnormalized, m = 4), hull mass (steel +\n'
        'ballast). Constraints: static pitch at rated thrust, platform-pitch std, no limit cycle, draft\n'
        'margin, blade-pitch duty. The search runs the 4-DOF model; the front is re-evaluated with the\n'
        '9-DOF model. Writes <out>/evaluations.jsonl (resumable cache), <out>/codesign.json (every\n'
        'design, objectives with seed standard errors, constraints, provenance) and the front plots.',
        epilog='examples:\n  fwt codesign                         # shipped study, about 10 min on 2 cores\n'
        '  fwt codesign --quick                 # a small front on short records (CI)\n'
        '  fwt codesign --seeds 4 --generations 20 --out out/codesign_wide\n'
        '  fwt codesign --scheduler tcp://10.0.0.5:8786')
    s.add_argument('--config', default='codesign', type=named_arg('studies', 'co-design study'),
                   help='study YAML or shipped name (default %(default)s: config/studies/codesign.yaml)')
    s.add_argument('--quick', action='store_true', help='small population, 2 generations, 200-s windows (CI; too short to see a limit cycle)')
    s.add_argument('--population', type=int_arg(1, 10000), help='designs per generation (default: study file)')
    s.add_argument('--generations', type=int_arg(1, 10000), help='generations (default: study file)')
    s.add_argument('--seeds', type=int_arg(1, 1000), help='seeds 1..N per load case (default: study file)')
    s.add_argument('--duration', type=float_arg(60.0, 1e5, 's'), help='simulated seconds per record')
    s.add_argument('--transient', type=float_arg(0.0, 1e4, 's'), help='initial seconds discarded')
    s.add_argument('--radius', type=_range('m', 1.0, 20.0), metavar='MIN,MAX', help='hull radius range, m')
    s.add_argument('--c55', type=_range('N m/rad', 1e8, 1e11), metavar='MIN,MAX', help='C55 range, N m/rad')
    s.add_argument('--kp', type=_range('s', 1e-5, 1.0), metavar='MIN,MAX', help='kp range, s')
    s.add_argument('--ti', type=_range('s', 0.1, 1000.0), metavar='MIN,MAX', help='Ti range, s')
    s.add_argument('--k-nv', dest='k_nv', type=_range('rad/(m/s)', -1.0, 1.0), metavar='MIN,MAX',
                   help='nacelle-feedback gain range, rad/(m/s) (0,0: no feedback)')
    s.add_argument('--gains', type=text_arg('a results file of fwt optimize'), metavar='FILE',
                   help="the paper spars' own gains from a results file of fwt optimize (default: the study file's)")
    s.add_argument('--workers', type=int_arg(1, 4096), help='local worker processes (default: all cores; 1 = here)')
    s.add_argument('--scheduler', metavar='ADDR', type=_scheduler, help='dask.distributed scheduler address')
    s.add_argument('--out', metavar='DIR', type=output_dir_arg(), help='output directory (default: study output, out/codesign; '
                   'out/codesign_quick with --quick)')
    s.add_argument('--no-recheck', action='store_true', help='skip the re-evaluation with the second model')
    s.add_argument('--no-plot', action='store_true', help='no PNG plots')
    s.add_argument('--baseline', metavar='FILE', type=input_file_arg('a baseline YAML of fwt codesign'), help='compare with a stored baseline (front size, paper spars); '
                   'exit 1 if it differs')
    s.add_argument('--update-baseline', metavar='FILE', type=output_arg('.yaml'), help='write the baseline of this run')
    s.add_argument('--json', action='store_true', help='print JSON (SI units)')
    s.add_argument('--quiet', action='store_true', help='no progress line')
    s.set_defaults(func=cmd_codesign)
