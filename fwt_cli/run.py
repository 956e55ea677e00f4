"""``fwt run``, ``fwt analyze``, ``fwt compare`` and ``fwt recover-bag`` (registered by fwt_cli/main.py).

User errors raise fwt_config.schema.ConfigError, which the CLI prints as one line.
"""
from __future__ import annotations

import json
import math
import os
import sys
import time

from fwt_config.schema import ConfigError
from .args import float_arg as _float_range, int_arg as _int_range, output_dir_arg




#: the Foxglove WebSocket port of `fwt run --foxglove` without a number (Foxglove's own default)
FOXGLOVE_PORT = 8765


def register(sub) -> None:
    s = sub.add_parser('run', help='run the ROS 2 node graph (plant, controller, inputs, recorder)',
                       description='Start the environment (or player), controller, plant and recorder nodes as '
                       'separate processes on a private ROS_DOMAIN_ID with loopback-only discovery, run the '
                       'scenario in lockstep (default) or real time, record every topic to a rosbag2 bag '
                       'and print a summary. The bag path must not exist (it is reserved atomically at start: '
                       'fwt never overwrites a bag). Exit code: 0 done, 1 the run ended in an error or a node '
                       'failed, 2 a user error (bad option, file or parameter), 130 interrupted (SIGINT/SIGTERM).')
    s.add_argument('scenario', nargs='?', default='default',
                   help='scenario YAML or shipped name (default %(default)s: spar 1, 16 m/s, 10 min)')
    s.add_argument('--bag', help='bag directory to create (default out/bags/<scenario>-<date>); must not exist')
    s.add_argument('--no-bag', action='store_true', help='do not record')
    s.add_argument('--controller', choices=('baseline', 'nacelle_feedback', 'discon', 'external'),
                   default=None,
                   help='baseline | nacelle_feedback (fwt controllers), discon (a DISCON library, ROSCO by '
                   'default), external (start nothing: you start your own controller on the printed domain); '
                   'default baseline')
    s.add_argument('--controller-cmd', metavar='"CMD ARGS..."',
                   help='start this command as the controller, with the run\'s environment (ROS_DOMAIN_ID, ...) '
                   'and "--ros-args --params-file PARAMS" appended')
    s.add_argument('--discon-lib', metavar='PATH', help='DISCON shared library (default: ROSCO libdiscon.so)')
    s.add_argument('--discon-in', metavar='PATH', help='its parameter file (default: ROSCO NREL-5MW DISCON.IN; '
                   'config/discon/DISCON_spar*.IN are tuned for the spars)')
    s.add_argument('--real-time-factor', type=_float_range(0, 1000, '(0 = lockstep)'), default=0.0,
                   help='pace on the wall clock at this factor (0 = lockstep, as fast as possible)')
    s.add_argument('--replay-wind', metavar='BAG', help='replay /fwt/wind of an earlier bag instead of the '
                   "scenario's wind")
    s.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap', help='bag storage (default mcap)')
    s.add_argument('--domain-id', type=_int_range(0, 101),
                   help='ROS_DOMAIN_ID (default: an exported ROS_DOMAIN_ID, else a random free domain); a domain '
                   'another fwt graph uses is refused')
    s.add_argument('--namespace', default='fwt', metavar='NS',
                   help='ROS namespace of the nodes and topics (default %(default)s: /fwt/measurement, ...; with '
                   'NS: /NS/measurement, ... and /NS/clock), so that several graphs can share one domain')
    s.add_argument('--duration', type=_float_range(0.05, 1e6, 's'), help='override the duration, s')
    s.add_argument('--model', choices=('4dof', '9dof'), default=None,
                   help="degrees of freedom of the plant (as fwt simulate --model): 4dof (the paper's planar model) "
                   "or 9dof; default: the scenario's variant, else 4dof")
    s.add_argument('--command-timeout', type=_float_range(0.01, 3600, 's'), default=10.0,
                   help='stop if the controller does not answer within this many seconds (default %(default)s)')
    s.add_argument('--startup-timeout', type=_float_range(0.1, 3600, 's'), default=30.0,
                   help='wait this long for the nodes (an external controller) to appear (default %(default)s)')
    s.add_argument('--keep-logs', action='store_true', help='keep the node logs (each node\'s stdout and stderr, '
                   'a --controller-cmd controller\'s too) after a successful run; they are always kept when a '
                   'run fails or warns, and the summary prints where')
    s.add_argument('--foxglove', nargs='?', const=FOXGLOVE_PORT, type=_int_range(0, 65535), metavar='PORT',
                   help=f'live view: a Foxglove WebSocket server on ws://127.0.0.1:PORT (default {FOXGLOVE_PORT}; '
                   '0: any free port) streams the 3-D scene and every recorded topic while the graph runs '
                   '(served by the recorder: needs a bag); open it in Foxglove with "Open connection", and '
                   'config/foxglove/fwt_layout.json as the layout')
    s.add_argument('--quiet', action='store_true', help='no progress line')
    s.set_defaults(func=cmd_run)

    s = sub.add_parser('analyze', help='statistics, spectra and plots of a bag (no ROS needed)',
                       description='Read a bag recorded by fwt run: statistics per signal (mean, std, min, max), '
                       'rotor-speed variance, tower-top displacement; PNG time series and PSD (Welch).')
    s.add_argument('bag', help='bag directory (or .mcap/.db3 file)')
    s.add_argument('--out', type=output_dir_arg(), help='directory for the PNG files (default out/analysis/<bag name>)')
    s.add_argument('--from', dest='t_from', type=_float_range(0, 1e6, 's'), default=0.0,
                   help='ignore the start-up before this time, s (default 0)')
    s.add_argument('--json', action='store_true', help='print JSON (SI units)')
    s.add_argument('--no-plot', action='store_true')
    s.set_defaults(func=cmd_analyze)

    s = sub.add_parser('compare', help='two bags side by side (e.g. two controllers, same disturbance)',
                       description='Key figures of two bags side by side, whether they saw the same wind, and '
                       'overlay time-series and PSD plots.')
    s.add_argument('bag_a')
    s.add_argument('bag_b')
    s.add_argument('--out', type=output_dir_arg(), help='directory for the PNG files (default out/analysis/<A>_vs_<B>)')
    s.add_argument('--from', dest='t_from', type=_float_range(0, 1e6, 's'), default=0.0)
    s.add_argument('--json', action='store_true')
    s.add_argument('--no-plot', action='store_true')
    s.set_defaults(func=cmd_compare)

    s = sub.add_parser('recover-bag', help='rebuild a bag left without metadata by a killed recorder',
                       description='Salvage every complete record of the .mcap (or the committed rows of the '
                       '.db3) of a recording that was killed and write a new, complete bag.')
    s.add_argument('bag', help='bag directory or its .mcap/.db3 file')
    s.add_argument('-o', '--output', help='new bag directory (default BAG-recovered)')
    s.set_defaults(func=cmd_recover)


def run_options(args):
    """The RunOptions (fwt_studies.graph_spec) of ``fwt run``'s parsed arguments; ConfigError for options that
    exclude each other or a command line that does not split."""
    import shlex

    from fwt_studies.graph_spec import RunOptions
    from fwt_compose.scenario import load_scenario
    from .args import require_utf8
    # The nodes get their paths (bag, scenario, replayed bag, DISCON files) as ROS parameters: UTF-8 strings.
    require_utf8(args, 'the nodes take it as a ROS parameter, a UTF-8 string', positional=('scenario',))
    if args.no_bag and args.bag:
        raise ConfigError('--bag and --no-bag exclude each other')
    if args.no_bag and args.foxglove is not None:
        raise ConfigError('--foxglove: the live view is served by the recorder; it needs a bag (drop --no-bag)')
    if args.bag == '':
        raise ConfigError('--bag: empty path')
    bag = None
    if not args.no_bag:
        if args.bag:
            bag = args.bag
        else:
            name = load_scenario(args.scenario).name
            bag = os.path.join('out', 'bags', f'{name}-{time.strftime("%Y%m%d-%H%M%S")}')
    if args.controller_cmd is not None and args.controller is not None:
        raise ConfigError(f'--controller {args.controller} and --controller-cmd both name the controller; give one')
    if (args.discon_lib or args.discon_in) and args.controller != 'discon':
        raise ConfigError('--discon-lib/--discon-in go with --controller discon')
    cmd = None
    if args.controller_cmd is not None:
        try:
            cmd = shlex.split(args.controller_cmd)
        except ValueError as exc:            # an unterminated quote or escape
            raise ConfigError(f'--controller-cmd: {args.controller_cmd!r}: {exc}; expected a command line as a '
                              f'shell would split it') from None
        if not cmd:
            raise ConfigError('--controller-cmd: empty command')
    return RunOptions(scenario=args.scenario, bag=bag, controller=args.controller or 'baseline',
                      real_time_factor=args.real_time_factor, replay_wind=args.replay_wind, storage=args.storage,
                      domain_id=args.domain_id, duration=args.duration, command_timeout=args.command_timeout,
                      startup_timeout=args.startup_timeout, controller_cmd=cmd, discon_lib=args.discon_lib,
                      discon_in=args.discon_in, foxglove=args.foxglove, namespace=_namespace(args.namespace), model=args.model)


def _namespace(ns: str) -> str:
    from fwt_ros.topics import check_namespace
    return check_namespace(ns)


def cmd_run(args) -> int:
    from fwt_studies.launcher import run
    r = run(run_options(args), progress=not args.quiet, keep_logs=args.keep_logs)
    res = r.result
    print(f'run: {r.state}' + (f': {r.message}' if r.message else ''))
    for w in r.warnings:
        print(f'  warning: {w}')
    print(f'  ROS_DOMAIN_ID {r.domain_id} ({r.domain_how})')
    if res:
        t_out = res.get('t_outputs')
        reached = (f'outputs recorded up to t = {t_out:.2f} s' if t_out is not None else 'no step completed')
        print(f'  mode {res.get("mode")}, {res.get("steps")} of {res.get("n")} steps, t = {res.get("t", 0):.2f} s '
              f'simulated ({reached}) in {res.get("wall", 0):.2f} s of stepping ({res.get("rtf", 0):.1f}x real '
              f'time); {r.wall:.1f} s wall in total with start-up')
        pc = res.get('pacing')
        if pc:
            print(f'  pacing at {pc["target_rtf"]:g}x: mean |error| {pc["mean_abs_s"] * 1e3:.3f} ms, '
                  f'rms {pc["rms_s"] * 1e3:.3f} ms, max {pc["max_abs_s"] * 1e3:.3f} ms')
    if r.bag_state == 'closed':
        import yaml
        with open(os.path.join(r.bag, 'metadata.yaml'), encoding='utf-8') as fh:
            md = yaml.safe_load(fh)['rosbag2_bagfile_information']
        print(f'  bag {r.bag}: {md["message_count"]} messages ({md["storage_identifier"]}); '
              f'analyze with: fwt analyze {r.bag}')
    elif r.bag_state == 'unclosed':
        print(f'  bag {r.bag}: not closed cleanly; try: fwt recover-bag {r.bag}')
    elif r.bag:
        print('  no bag was written')
    if r.log_dir:
        print(f'  node logs: {r.log_dir}')
    return r.rc


def _default_out(*bags) -> str:
    names = [os.path.basename(os.path.normpath(b)) for b in bags]
    return os.path.join('out', 'analysis', '_vs_'.join(names))


def _main_rows(stats, units):
    from fwt_studies.analysis import MAIN, _SCALE
    rows = []
    for name in MAIN:
        if name not in stats:
            continue
        f, u = _SCALE.get(name, (1.0, units.get(name, '')))
        s = stats[name]
        rows.append((name, u, s['mean'] * f, s['std'] * f, s['min'] * f, s['max'] * f))
    return rows


def cmd_analyze(args) -> int:
    from fwt_studies.analysis import key_figures, plot_psd, plot_time_series, statistics
    from fwt_ros.bag import read_bag
    b = read_bag(args.bag)
    if not b.outputs or b.outputs['time'].size == 0:
        raise ConfigError(f'{args.bag}: no /fwt/outputs messages (not an fwt run bag?)')
    figs = key_figures(b.outputs, args.t_from)         # first: it refuses a --from with too few samples
    stats = statistics(b.outputs, args.t_from)
    pngs = []
    if not args.no_plot:
        out = args.out or _default_out(args.bag)
        os.makedirs(out, exist_ok=True)
        name = os.path.basename(os.path.normpath(args.bag))
        pngs.append(plot_time_series({name: b.outputs}, os.path.join(out, 'timeseries.png'), b.units, name))
        pngs.append(plot_psd({name: b.outputs}, os.path.join(out, 'psd.png'), b.units, name, args.t_from))
    if args.json:
        print(json.dumps({'bag': args.bag, 'status': b.final_status, 'counts': b.counts, 'statistics': stats,
                          'key_figures': figs, 'plots': pngs}, indent=2))
        return 0
    st = b.final_status
    print(f'{args.bag}: {b.outputs["time"].size} steps, t = {b.outputs["time"][0]:g} .. '
          f'{b.outputs["time"][-1]:g} s, run {st.get("state", "?")}' + (f' ({st["message"]})' if st.get('message')
                                                                       else ''))
    print(f'{"signal (t >= " + format(args.t_from, "g") + " s)":20s} {"unit":>6} {"mean":>12} {"std":>11} '
          f'{"min":>12} {"max":>12}')
    for name, u, mean, std, lo, hi in _main_rows(stats, b.units):
        print(f'{name:20s} {u:>6} {mean:12.5g} {std:11.5g} {lo:12.5g} {hi:12.5g}')
    print(f'from t = {figs["t_from"]:g} s:')
    print(f'  rotor-speed variance      {figs["rotor_speed_variance"]:.6g} (rad/s)^2 '
          f'(std {figs["rotor_speed_std"] * 30 / math.pi:.4g} rpm)')
    print(f'  tower-top displacement    mean {figs["tower_top_mean"]:.4g} m, std {figs["tower_top_std"]:.4g} m, '
          f'max |x| {figs["tower_top_max_abs"]:.4g} m')
    print(f'  platform pitch std        {math.degrees(figs["platform_pitch_std"]):.4g} deg')
    print(f'  tower-base moment std     {figs["tower_base_moment_std"] / 1e6:.4g} MN m')
    for p in pngs:
        print(f'plot: {p}')
    return 0


def cmd_compare(args) -> int:
    import numpy as np
    from fwt_studies.analysis import check_same_grid, compare_table, key_figures, plot_psd, plot_time_series
    from fwt_ros.bag import read_bag
    a, b = read_bag(args.bag_a), read_bag(args.bag_b)
    for path, d in ((args.bag_a, a), (args.bag_b, b)):
        if not d.outputs or d.outputs['time'].size == 0:
            raise ConfigError(f'{path}: no /fwt/outputs messages (not an fwt run bag?)')
    check_same_grid(a.outputs, b.outputs, args.bag_a, args.bag_b)   # else every row would compare apples and pears
    fa, fb = key_figures(a.outputs, args.t_from), key_figures(b.outputs, args.t_from)
    rows = compare_table(fa, fb)
    na = min(a.wind[1].size, b.wind[1].size)
    same_t = na > 0 and np.array_equal(a.wind[0][:na], b.wind[0][:na])
    dwind = float(np.max(np.abs(a.wind[1][:na] - b.wind[1][:na]))) if same_t else float('nan')
    la = os.path.basename(os.path.normpath(args.bag_a))
    lb = os.path.basename(os.path.normpath(args.bag_b))
    if la == lb:
        la, lb = 'A', 'B'
    pngs = []
    if not args.no_plot:
        out = args.out or _default_out(args.bag_a, args.bag_b)
        os.makedirs(out, exist_ok=True)
        runs = {la: a.outputs, lb: b.outputs}
        pngs.append(plot_time_series(runs, os.path.join(out, 'timeseries.png'), a.units, f'{la} vs {lb}'))
        pngs.append(plot_psd(runs, os.path.join(out, 'psd.png'), a.units, f'{la} vs {lb}', args.t_from))
    if args.json:
        print(json.dumps({'a': args.bag_a, 'b': args.bag_b, 'same_wind': bool(same_t and dwind == 0.0),
                          'max_wind_difference': dwind, 'a_figures': fa, 'b_figures': fb, 'plots': pngs},
                         indent=2))
        return 0
    if same_t and dwind == 0.0:
        print(f'same disturbance: yes ({na} wind samples identical)')
    elif same_t:
        print(f'same disturbance: NO (max |wind A - wind B| = {dwind:.6g} m/s over {na} samples)')
    else:
        print(f'same disturbance: NO (the wind samples are at different times: A starts at '
              f'{a.wind[0][0] if a.wind[0].size else float("nan"):g} s, B at '
              f'{b.wind[0][0] if b.wind[0].size else float("nan"):g} s)' if na else
              'same disturbance: unknown (a bag has no /fwt/wind samples)')
    print(f'{"figure (SI units)":28s} {la[:14]:>14} {lb[:14]:>14} {"B/A - 1":>9}')
    for k, va, vb, rel in rows:
        print(f'{k:28s} {va:14.6g} {vb:14.6g} ' + (f'{rel * 100:8.1f}%' if math.isfinite(rel) else f'{"n/a":>9}'))
    for p in pngs:
        print(f'plot: {p}')
    return 0


def cmd_recover(args) -> int:
    from fwt_ros.bag import recover_bag
    out, n = recover_bag(args.bag, args.output)
    print(f'recovered {n} messages into {out}')
    return 0 if n else 1


if __name__ == '__main__':  # pragma: no cover
    sys.exit(0)
