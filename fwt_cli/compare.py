"""``fwt compare-spars``: the final comparison of the spars under wind and waves (paper Fig. 10)."""
from __future__ import annotations

import argparse
import json

from fwt_config.schema import ConfigError


def _overrides(args) -> dict:
    o: dict = {}
    if args.duration:
        o['duration'] = args.duration
        if args.transient is None:
            # keep the study's transient, but never more than half of a shorter run
            from fwt_studies.comparison import load_comparison
            o['transient'] = min(load_comparison(args.config)['transient'], 0.5 * args.duration)
    if args.transient is not None:
        o['transient'] = args.transient
    if args.seeds:
        o['seeds'] = list(range(1, args.seeds + 1))
    if args.models and args.model and args.models != [args.model]:
        raise ConfigError(f'--model {args.model} and --models {" ".join(args.models)} disagree; give one of them')
    if args.models or args.model:
        models = args.models or [args.model]
        o['models'] = models
        o.setdefault('variant', {})['model'] = models[0]
    if args.added_mass:
        o.setdefault('variant', {})['added_mass'] = args.added_mass
    if args.out:
        o['output'] = args.out
    if args.plot:
        o['plot'] = args.plot
    return o


def cmd_compare_spars(args) -> int:
    from fwt_studies.comparison import (compare, load_comparison, plot_comparison, print_summary, ranking,
                             resolve_gains, summarize)
    from fwt_config.files import check_output
    cfg = load_comparison(args.config, _overrides(args))
    inputs = [cfg['source']]
    log = check_output(cfg['output'], '--out' if args.out else f"{cfg['source']}: key 'output'", inputs,
                       ('.jsonl',))
    png = None if args.no_plot else check_output(cfg['plot'], '--plot' if args.plot else
                                                 f"{cfg['source']}: key 'plot'", inputs, ('.png',), [log])
    if args.optimum and args.gains == 'reference':
        raise ConfigError('--optimum chooses a candidate set of a results file; --gains reference reads none')
    gains, label = resolve_gains(cfg, args.gains, args.optimum)
    res = compare(cfg, gains, log, workers=args.workers, progress=not (args.json or args.quiet))
    summary = summarize(res['records'])
    if png:
        png = plot_comparison(summary, png)
    if args.json:
        print(json.dumps({'runs': res['records'], 'summary': summary, 'gains_source': label,
                          'ranking': {m: ranking(sm) for m, sm in summary.items()},
                          'computed': res['computed'], 'reused': res['reused'], 'log': res['log'],
                          'plot': png}, indent=1))
        return 0
    print(f"fwt compare-spars: {res['computed']} runs computed, {res['reused']} reused from {res['log']}")
    print(f"Table 3 cases, IEC class {cfg['turbulence_class']}, {cfg['duration']:g} s each (first "
          f"{cfg['transient']:g} s dropped), seeds {cfg['seeds']}; DEL: m = {cfg['wohler_exponent']:g}, "
          f"normalized to N_eq = {cfg['equivalent_frequency']:g} Hz x analysed duration, and unnormalized")
    if args.runs:
        print(f"{'model':6s} {'spar':8s} {'wind [m/s]':>10} {'seed':>5} {'σ²(φ̇) [(rad/s)²]':>18} "
              f"{'DEL 1 Hz [MN m]':>16} {'DEL unnorm. [1e8 N m]':>22} {'power [MW]':>11}")
        for r in res['records']:
            print(f"{r['model']:6s} {r['spar']:8s} {r['wind']:10.1f} {r['seed']:5d} {r['rotor_speed_var']:18.4e} "
                  f"{r['tower_base_del'] / 1e6:16.2f} {r['tower_base_del_unnormalized'] / 1e8:22.3f} "
                  f"{r['mean_power'] / 1e6:11.3f}")
    print_summary(summary, label)
    if png:
        print(f'plot: {png}')
    return 0


def register(sub) -> None:
    from .args import add_variant_args, float_arg, int_arg, named_arg, output_arg, text_arg
    from fwt_sim.variant import MODELS
    s = sub.add_parser(
        'compare-spars', help='spars under turbulent wind and irregular waves, own optimal gains (Fig. 10)',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='The final comparison of the spars (paper Fig. 10, Table 3).\n\n'
        'Each spar with its own optimal gains (by default from the results file of `fwt optimize`,\n'
        'checked against this study\'s variant and input files) in the Table 3 cases: 16 / 18 / 20 m/s\n'
        'IEC class A turbulence with Hs 4.3 / 4.7 / 5.1 m, Tp 13.5 / 15.1 / 14.0 s JONSWAP seas, 1 h\n'
        'each, several seeds. Prints per spar the mean rotor-speed variance and the tower-base\n'
        'damage-equivalent load, normalized (1 Hz, m = 4) and unnormalized (sum n_i S_i^m)^(1/m), and\n'
        'writes Fig. 10 with one bar per model: the shipped study runs the 9-DOF model (the paper\'s)\n'
        'and the 4-DOF model side by side. Runs on all local cores with a progress line; every\n'
        'finished run is appended to a run log and a rerun computes only the missing ones.',
        epilog='examples:\n  fwt compare-spars                         # shipped study, optimal gains\n'
        '  fwt compare-spars --gains reference       # the controller file\'s (OC3) gains for all\n'
        '  fwt compare-spars --duration 600 --seeds 1 --out out/quick.jsonl')
    s.add_argument('--config', default='fig10', type=named_arg('studies', 'comparison'),
                   help='comparison YAML (default: shipped fig10)')
    s.add_argument('--duration', type=float_arg(60.0, 1e5, 's'), help='override: seconds per simulation '
                   '(paper: 3600)')
    s.add_argument('--transient', type=float_arg(0.0, 1e4, 's'), help='override: initial seconds dropped '
                   'before statistics (default: the study\'s, at most half of --duration)')
    s.add_argument('--seeds', type=int_arg(1, 1000), help='override: number of seeds (1..N)')
    s.add_argument('--models', nargs='+', choices=MODELS, help='models to run side by side, e.g. 9dof 4dof '
                   "(default: the study's models, or its variant.model); --model M is --models M")
    s.add_argument('--gains', metavar='FILE|reference', type=text_arg('a results file or reference'), help='the gains: a results file of fwt optimize '
                   '(default: the study\'s gains block, out/optimal_gains.json), or "reference" for the '
                   'controller file\'s gains on every spar')
    s.add_argument('--optimum', choices=('grid', 'boundary-paper', 'boundary-discon', 'all', 'motion-limit'),
                   help='candidate set of the results file (default: the one the file names)')
    s.add_argument('--out', metavar='FILE', type=output_arg('.jsonl'), help='run log (JSON lines), appended and resumed '
                   '(default: the study output)')
    s.add_argument('--plot', type=output_arg('.png'), help='Fig. 10 PNG path (default: the study plot)')
    s.add_argument('--no-plot', action='store_true', help='do not write the PNG plot')
    s.add_argument('--workers', type=int_arg(1, 4096), help='local worker processes (default: all cores)')
    s.add_argument('--runs', action='store_true', help='also print every run')
    s.add_argument('--quiet', action='store_true', help='no progress line on stderr')
    s.add_argument('--json', action='store_true', help='print JSON (SI units)')
    add_variant_args(s, model_default="the study's models (shipped fig10: 9dof and 4dof); same as --models M")
    s.set_defaults(func=cmd_compare_spars)
