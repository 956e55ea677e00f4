"""``fwt compare-spars``: the final comparison of the spars under wind and waves (paper Fig. 10)."""
from __future__ import annotations

import json
import sys


def cmd_compare_spars(args) -> int:
    from .comparison import compare, load_comparison, plot_comparison, summarize
    cfg = load_comparison(args.config)
    if args.duration:
        cfg['duration'] = args.duration
        cfg['transient'] = min(cfg['transient'], 0.5 * args.duration)
    if args.seeds:
        cfg['seeds'] = list(range(1, args.seeds + 1))

    def progress(done, total):
        if not args.json:
            sys.stderr.write(f'\rcompare-spars: {done}/{total} simulations done')
            sys.stderr.flush()
            if done == total:
                sys.stderr.write('\n')
    rows = compare(cfg, progress)
    summary = summarize(rows)
    png = plot_comparison(summary, args.plot)
    if args.json:
        print(json.dumps({'runs': [r.__dict__ for r in rows], 'summary': summary, 'plot': png},
                         indent=1))
        return 0
    print(f"{'spar':8s} {'wind [m/s]':>10} {'seed':>5} {'var(rotor speed) [(rad/s)^2]':>29} "
          f"{'tower-base DEL [MN m]':>22} {'power [MW]':>11}")
    for r in rows:
        print(f'{r.spar:8s} {r.wind:10.1f} {r.seed:5d} {r.rotor_speed_var:29.3e} '
              f'{r.tower_base_del / 1e6:22.2f} {r.mean_power / 1e6:11.3f}')
    print('mean over all runs (paper Fig. 10):')
    for s, d in summary.items():
        print(f"  {s:8s} var(rotor speed) {d['rotor_speed_var']:.3e} (rad/s)^2, "
              f"tower-base DEL {d['tower_base_del'] / 1e6:.2f} MN m")
    print(f'plot: {png}')
    return 0


def register(sub) -> None:
    from .cliargs import float_arg as _positive_float, int_arg as _int_arg
    s = sub.add_parser('compare-spars', help='spars under turbulent wind and irregular waves (Fig. 10)',
                       description='Rotor-speed variance and tower-base damage-equivalent load of '
                       'each spar under IEC turbulence and JONSWAP seas of Table 3 (paper Fig. 10), '
                       'with the 4-DOF model; runs in parallel on the local cores.')
    s.add_argument('--config', default='fig10', help='comparison YAML (default: shipped fig10)')
    s.add_argument('--duration', type=_positive_float(60.0, 1e5, 's'),
                   help='override: seconds per simulation (paper: 3600)')
    s.add_argument('--seeds', type=_int_arg(1, 1000), help='override: number of seeds, 1 to 1000')
    s.add_argument('--plot', default='out/fig10_spars.png', help='PNG path')
    s.add_argument('--json', action='store_true')
    s.set_defaults(func=cmd_compare_spars)
