"""``fwt optimize`` (nonlinear PI-gain sweep, paper Fig. 8) and ``fwt gust`` (EOG, Fig. 9).

``fwt optimize`` writes the optimal gains per spar and candidate set to the results file
(fwt_studies.gains_file, docs/results.md); ``fwt gust`` reads it by default.

Registered by fwt_cli/main.py through :func:`register`.  User errors raise ConfigError (one line,
exit status 2).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import re

from fwt_config.schema import ConfigError
from .args import (add_variant_args, float_arg as _pos_float, int_arg as _pos_int, named_arg, output_arg,
                      text_arg)

RPM = 30.0 / math.pi


def _grid(text: str) -> tuple[int, int]:
    from fwt_studies.sweep_config import GRID_MAX
    m = re.fullmatch(r'\s*(\d+)\s*[xX×]\s*(\d+)\s*', text)
    if not m or not (1 <= int(m.group(1)) <= GRID_MAX and 1 <= int(m.group(2)) <= GRID_MAX):
        raise argparse.ArgumentTypeError(f'{text!r}: expected NxM, N kp values by M Ti values, '
                                         f'each in [1, {GRID_MAX}], e.g. 10x10')
    return int(m.group(1)), int(m.group(2))


def _scheduler(text: str) -> str:
    """A dask.distributed scheduler address: [tcp://|tls://]HOST:PORT, PORT in [1, 65535]."""
    m = re.fullmatch(r'((?:tcp|tls|inproc|ucx)://)?(\[[0-9a-fA-F:]+\]|[A-Za-z0-9_.-]+):(\d+)', text.strip())
    if not m or not 1 <= int(m.group(3)) <= 65535:
        raise argparse.ArgumentTypeError(f'{text!r}: expected a scheduler address [tcp://]HOST:PORT with PORT in '
                                         f'[1, 65535], e.g. tcp://10.0.0.5:8786')
    return text.strip()


def _spars(text: str) -> list[str]:
    v = [s.strip() for s in text.split(',')]
    if not v or not all(v):
        raise argparse.ArgumentTypeError(f'{text!r}: expected a comma-separated list of platform names such as '
                                         f'spar1,spar2,spar3 (no empty items)')
    if len(set(v)) != len(v):
        raise argparse.ArgumentTypeError(f'{text!r}: a platform is named twice')
    return v


def _overrides(args) -> dict:
    o: dict = {}
    if getattr(args, 'spars', None):
        o['spars'] = args.spars
    if getattr(args, 'seeds', None):
        o['seeds'] = args.seeds
    if getattr(args, 'duration', None):
        o['duration'] = args.duration
    if getattr(args, 'transient', None) is not None:
        o['transient'] = args.transient
    if getattr(args, 'grid', None):
        o['grid'] = {'n_kp': args.grid[0], 'n_Ti': args.grid[1]}
    if getattr(args, 'added_mass', None):
        o.setdefault('variant', {})['added_mass'] = args.added_mass
    if getattr(args, 'model', None):
        o.setdefault('variant', {})['model'] = args.model
    if getattr(args, 'results', None):
        o['results'] = args.results
    if getattr(args, 'optimum', None) and args.command == 'optimize':
        o['optimum'] = args.optimum
    if getattr(args, 'max_pitch_std', None) is not None:
        o.setdefault('motion_limit', {})['platform_pitch_std'] = math.radians(args.max_pitch_std)
    if getattr(args, 'allow_limit_cycle', False):
        o.setdefault('motion_limit', {})['no_limit_cycle'] = False
    return o


def _table(cfg, optima: dict, ref_pts: dict) -> list[str]:
    lines = [f'{"spar":8s} {"gains":17s} {"kp [s]":>10} {"Ti [s]":>8} {"J":>8} {"±seeds":>7} '
             f'{"σφ̇ [rpm]":>9} {"σx_t [m]":>9} {"σM_yT [MNm]":>11} {"overshoot":>9} '
             f'{"P [MW]":>7} {"σβp [°]":>8} {"max|βp| [°]":>11} {"LC":>5} {"β travel [rad/h]":>16} '
             f'{"rate-lim":>8} {"fine":>6} {"seeds":>5}']
    for spar in cfg['spars']:
        entries = [(_LABELS.get(k, k), v.get(spar)) for k, v in optima.items()]
        for label, p in entries + [('OC3 (file) gains', ref_pts.get(spar))]:
            if p is None:
                if label == _LABELS['motion-limit']:
                    lines.append(f'{spar:8s} {label:17s} no point of the sweep meets the platform-motion limit')
                continue
            lines.append(f'{spar:8s} {label:17s} {p["kp"]:10.5g} {p["Ti"]:8.4g} {p["J"]:8.4f} '
                         f'{p["J_std"]:7.4f} {p["sigma_rotor_speed"] * RPM:9.4f} '
                         f'{p["sigma_tower_top"]:9.4f} {p["sigma_tower_base_moment"] / 1e6:11.3f} '
                         f'{100 * p["overshoot"]:8.2f}% {p["mean_power"] / 1e6:7.3f} '
                         f'{math.degrees(p["platform_pitch_std"]):8.3f} '
                         f'{math.degrees(p["platform_pitch_max_seeds"]):11.2f} '
                         f'{p["limit_cycles"]:>2d}/{p["n_seeds"]:<2d} {p["pitch_travel_per_hour"]:16.2f} '
                         f'{100 * p["pitch_rate_limit_fraction"]:7.2f}% {100 * p["fine_pitch_fraction"]:5.1f}% '
                         f'{p["n_seeds"]:5d}')
    return lines


_LABELS = {'all': 'optimal (all)', 'grid': 'optimal (grid)', 'boundary-paper': 'on paper boundary',
           'boundary-discon': 'on discon bound.', 'motion-limit': 'motion-limited'}
#: the three optima of issue 19, in the order printed: unconstrained, on the stability boundary (the paper's
#: candidates; the sweep's own schedule), under the platform-motion limit
THREE = ('all', 'boundary', 'motion-limit')


def three_optima(cfg, optima: dict) -> dict:
    """{spar: {'unconstrained', 'boundary', 'motion_limited': point or None}}: the three optima of issue 19 (the
    boundary one on the linear boundary of the sweep's own schedule, grid.schedule)."""
    b = f'boundary-{cfg["grid"]["schedule"]}'
    return {s: {'unconstrained': optima['all'].get(s), 'boundary': optima.get(b, {}).get(s),
                'motion_limited': optima['motion-limit'].get(s)} for s in cfg['spars']}


def _trend(cfg, opt: dict) -> str:
    names = [s for s in ('spar1', 'spar2', 'spar3') if s in opt]
    if len(names) < 2:
        return ''
    kp = [opt[s]['kp'] for s in names]
    Ti = [opt[s]['Ti'] for s in names]
    dec = lambda v: all(a > b for a, b in zip(v, v[1:]))      # noqa: E731
    nonin = lambda v: all(a >= b for a, b in zip(v, v[1:]))   # noqa: E731
    def word(v):
        return 'decreasing' if dec(v) else ('non-increasing' if nonin(v) else 'NOT decreasing')
    return (f'kp {word(kp)} '
            f'({", ".join(f"{k:.4g}" for k in kp)} s), Ti {word(Ti)} '
            f'({", ".join(f"{t:.3g}" for t in Ti)} s)')


def cmd_optimize(args) -> int:
    from fwt_studies import gains_file, optimum, sweep_config, sweep_file, sweep_plots, sweep_run
    from fwt_config.files import check_output
    cfg = sweep_config.load_config(args.config, _overrides(args))
    out = args.out or cfg['output']
    if args.workers is not None and args.scheduler:
        raise ConfigError('give either --workers (local pool) or --scheduler (Dask cluster), not both')
    src = cfg['_source']
    check_output(out, '--out' if args.out else f"{src}: key 'output'", [src], ('.csv',))
    results = check_output(cfg['results'], '--results' if args.results else f"{src}: key 'results'", [src],
                           ('.json',), [out])
    png = None if args.no_plot else check_output(args.plot or os.path.splitext(out)[0] + '.png', '--plot', [src],
                                                 ('.png',), [out, results])
    try:
        res = sweep_run.sweep(cfg, out, workers=args.workers, scheduler=args.scheduler,
                            progress=not args.quiet)
    except KeyboardInterrupt:
        import sys
        print(f'fwt optimize: interrupted; the finished runs are in {os.path.abspath(out)}, rerun the '
              f'same command to resume', file=sys.stderr)
        raise
    rows = [r for r in res.rows if r['spar'] in cfg['spars']]
    missing = res.total - len({sweep_file.task_key(r) for r in rows})
    optima = optimum.three_optima(rows, res.grids, cfg)
    opt = optima['all']
    three = three_optima(cfg, optima)
    ref = sweep_config.reference_gains(cfg)
    summ = optimum.summarize(rows)
    ref_pts = {s: p for s in summ for p in summ[s] if (p['kp'], p['Ti']) == ref}
    if png and rows:
        png = sweep_plots.plot_cost_surface(rows, png, cfg, res.grids)
    # Only a complete sweep hands its optima on: a partial one would pass on a different optimum.
    written = gains_file.write_from_sweep(cfg, res, results) if missing <= 0 else None
    if args.json:
        print(json.dumps({
            'file': res.path, 'results': written, 'runs_total': res.total, 'runs_skipped': res.skipped,
            'runs_computed': res.computed, 'wall_time': res.wall_time, 'plot': png,
            'grid': {s: {'kp': g.kp, 'Ti': g.Ti, 'boundary': g.boundary,
                         'kp_boundary_max': g.kp_boundary_max} for s, g in res.grids.items()},
            'optimal': opt, 'optima': optima, 'three_optima': three, 'motion_limit': cfg['motion_limit'],
            'use': cfg['optimum'], 'reference': ref_pts}, indent=2))
        return 0 if missing <= 0 else 1
    print(f'fwt optimize: {res.computed} runs computed, {res.skipped} already in {res.path}, '
          f'{res.total} in the sweep; {res.wall_time:.1f} s wall')
    print(f'J = σ²({cfg["cost"]["k_phi"]:g}·φ̇) + σ²({cfg["cost"]["k_xt"]:g}·x_t) (eq. 15), turbulent '
          f'{cfg["wind"]["mean"]:g} m/s class {cfg["wind"]["class"]}, {cfg["duration"]:g} s runs, first '
          f'{cfg["transient"]:g} s discarded; seed means (±: seed std of J)')
    for s, g in res.grids.items():
        print(f'  grid {s}: kp {g.kp[0]:.4g} .. {g.kp[-1]:.4g} s ({len(g.kp)}), Ti {g.Ti[0]:.3g} .. '
              f'{g.Ti[-1]:.3g} s ({len(g.Ti)}); largest linear boundary kp '
              f'{g.kp_boundary_max:.4g} s ({cfg["grid"]["schedule"]} schedule)')
    lim = cfg['motion_limit']
    print(f'three optima: unconstrained (all points), on the linear stability boundary ({cfg["grid"]["schedule"]} '
          f'schedule, the paper\'s candidates), under the platform-motion limit (seed-mean σβp <= '
          f'{math.degrees(lim["platform_pitch_std"]):.3g}°' + (', no seed in a limit cycle)' if lim['no_limit_cycle']
                                                              else ')') + '; LC: seeds in a platform-pitch limit cycle')
    for line in _table(cfg, {k: v for k, v in optima.items() if k != 'grid'}, ref_pts):
        print(line)
    edge = [s for s, p in opt.items() if s in res.grids and (
        p['kp'] in (res.grids[s].kp[0], res.grids[s].kp[-1]) or p['Ti'] in (res.grids[s].Ti[0],
                                                                          res.grids[s].Ti[-1]))]
    if edge:
        print(f'note: the overall optimum lies on the edge of the grid for {", ".join(edge)}')
    print('paper trend: spar 1 highest kp and highest Ti, both decreasing for spars 2 and 3; here:')
    for name, o in optima.items():
        if name == 'grid':
            continue
        trend = _trend(cfg, o)
        if trend:
            print(f'  {_LABELS.get(name, name):17s}: {trend}')
    if png:
        print(f'plot: {png}')
    if missing > 0:
        print(f'incomplete: {missing} runs still to do; rerun the same command to resume (the results '
              f'file {results} is written when the sweep is complete)')
        return 1
    print(f'results: {written} (next studies use the optima {_LABELS.get(cfg["optimum"], cfg["optimum"])})')
    return 0


def parse_gains_args(items, flag: str = '--gains') -> tuple[str | None, dict]:
    """(source, {spar: (kp, Ti)}) from repeated ``--gains`` values: 'reference' or a results file
    (at most one), and SPAR=KP,TI pairs for single spars."""
    source, given = None, {}
    for it in items or []:
        if '=' not in it:
            if source is not None and source != it:
                raise ConfigError(f'{flag} {it!r}: one source only (already {source!r}); give a results '
                                  f'file or reference once, and SPAR=KP,TI for single spars')
            source = it
            continue
        from fwt_studies.gains_file import KP_MAX, TI_MAX, TI_MIN, valid_Ti, valid_kp
        m = re.fullmatch(r'\s*([^=\s]+)\s*=\s*([^,\s]+)\s*,\s*([^,\s]+)\s*', it)
        try:
            if not m:
                raise ValueError
            kp, Ti = float(m.group(2)), float(m.group(3))
            if not (valid_kp(kp) and valid_Ti(Ti)):
                raise ValueError
        except ValueError:
            raise ConfigError(f'{flag} {it!r}: expected SPAR=KP,TI with kp in (0, {KP_MAX:g}] s and Ti in '
                              f'[{TI_MIN:g}, {TI_MAX:g}] s, e.g. spar1=0.0095,60') from None
        if m.group(1) in given and given[m.group(1)] != (kp, Ti):
            raise ConfigError(f'{flag} {it!r}: {m.group(1)} has gains already ({flag} {m.group(1)}='
                              f'{given[m.group(1)][0]:g},{given[m.group(1)][1]:g}); give each platform once')
        given[m.group(1)] = (kp, Ti)
    return source, given


def cmd_gust(args) -> int:
    from fwt_studies import gains_file, sweep_config
    from fwt_studies.gust import gust_metrics, plot_gust, run_gust
    from fwt_config.files import check_output
    over = _overrides(args)
    if args.start_time is not None:
        over.setdefault('gust', {})['start_time'] = args.start_time
    if args.gust_duration is not None:
        over.setdefault('gust', {})['duration'] = args.gust_duration
    cfg = sweep_config.load_config(args.config, over)
    source, given = parse_gains_args(args.gains)
    if args.optimum and (source == 'reference' or (given and set(given) >= set(cfg['spars']))):
        raise ConfigError('--optimum chooses a candidate set of a results file; these --gains read none')
    stray = sorted(set(given) - set(cfg['spars']))
    if stray:
        raise ConfigError(f"--gains {stray[0]}=...: {stray[0]} is not a platform of this run "
                          f"({', '.join(cfg['spars'])}); add it with --spars or drop the gains")
    png = None if args.no_plot else check_output(args.plot or cfg['gust']['output'], '--plot' if args.plot else
                                                 f"{cfg['_source']}: key 'gust.output'", [cfg['_source']], ('.png',))
    missing = [s for s in cfg['spars'] if s not in given]
    opt, label = {}, 'given gains'
    if missing and source != 'reference':
        # The gust runs the sweep's plant and controller: the file must come from the same ones and
        # the same integration settings.
        sig = sweep_config.settings_signature(cfg)
        opt, label, _ = gains_file.for_consumer(
            source or cfg['results'], spars=missing, turbine=cfg['turbine'], controller=cfg['controller'],
            added_mass=cfg['variant']['added_mass'], model=cfg['variant']['model'], what='fwt gust',
            set_name=args.optimum, settings={k: sig[k] for k in ('dt', 'substeps')})
    ref = sweep_config.reference_gains(cfg)
    runs, table = [], []
    ref_label = 'OC3 gains' if cfg['controller'] == 'nrel5mw_oc3' else 'file gains'
    for spar in cfg['spars']:
        sets = [(ref_label, ref, True)]
        if spar in given:
            sets.append(('given gains', given[spar], False))
        elif spar in opt:
            sets.append(('optimal gains', opt[spar], False))
        for lab, (kp, Ti), is_ref in sets:
            res, over_ = run_gust(cfg, spar, kp, Ti)
            runs.append((spar, f'{lab} kp={kp:.4g}, Ti={Ti:.3g}', res, over_, is_ref))
            table.append({'spar': spar, 'gains': lab, 'kp': kp, 'Ti': Ti, **gust_metrics(res, cfg)})
    if png:
        png = plot_gust(runs, png, cfg)
    g = cfg['gust']
    if args.json:
        rows = [{k: (None if isinstance(v, float) and not math.isfinite(v) else v) for k, v in r.items()}
                for r in table]              # JSON has no NaN: undefined figures are null
        print(json.dumps({'gust': {k: g[k] for k in ('mean', 'class', 'turbine_class', 'start_time',
                                                       'duration')},
                          'gains_source': label if opt else source or 'given',
                          'rated_rotor_speed': sweep_config.rated_rotor_speed(cfg),
                          'runs': rows, 'plot': png}, indent=2))
        return 0
    print(f'EOG at {g["mean"]:g} m/s, class {g["turbine_class"]}{g["class"]}, from t = '
          f'{g["start_time"]:g} s, {g["duration"]:g} s simulated; rated rotor speed '
          f'{sweep_config.rated_rotor_speed(cfg) * RPM:.3f} rpm')
    if opt:
        print(f'optimal gains from {label}')
    print(f'{"spar":8s} {"gains":14s} {"kp [s]":>10} {"Ti [s]":>8} {"max φ̇ [rpm]":>12} '
          f'{"overshoot":>9} {"RMS φ̇ err [rpm]":>16} {"max x_t,isys [m]":>16} {"range [m]":>9} '
          f'{"σ x_t after [m]":>15}')
    def num(v, width, fmt, scale=1.0):
        return f'{v * scale:{width}{fmt}}' if math.isfinite(v) else f'{"n/a":>{width}}'
    undefined = False
    for r in table:
        undefined |= not (math.isfinite(r['rms_speed_error']) and math.isfinite(r['sigma_tower_top_abs_after']))
        print(f'{r["spar"]:8s} {r["gains"]:14s} {r["kp"]:10.5g} {r["Ti"]:8.4g} '
              f'{r["max_rotor_speed"] * RPM:12.3f} {100 * r["overshoot"]:8.2f}% '
              f'{num(r["rms_speed_error"], 16, ".4f", RPM)} {r["max_tower_top_abs"]:16.3f} '
              f'{r["range_tower_top_abs"]:9.3f} {num(r["sigma_tower_top_abs_after"], 15, ".4f")}'
              + (f'  stopped: {r["stopped"]}' if r['stopped'] else ''))
    if undefined:
        print('n/a: the run ends before the gust or before its aftermath (lengthen --duration)')
    if png:
        print(f'plot: {png}')
    return 0


def _common(s, plot_default):
    s.add_argument('--config', default='optimize', type=named_arg('studies', 'sweep file'),
                   help='sweep YAML or shipped name (default %(default)s: config/studies/optimize.yaml)')
    s.add_argument('--spars', type=_spars, help='comma-separated platforms (default from the config: '
                   'spar1,spar2,spar3)')
    s.add_argument('--json', action='store_true', help='print JSON (SI units) instead of a table')
    s.add_argument('--no-plot', action='store_true', help='do not write the PNG plot')
    s.add_argument('--plot', type=output_arg('.png'), help=f'PNG path (default: {plot_default})')


def register(sub) -> None:
    s = sub.add_parser(
        'optimize', help='nonlinear PI-gain sweep per spar, turbulent 16 m/s (Fig. 8)',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='Nonlinear PI-gain sweep (paper eq. 15, Fig. 8).\n\n'
        'For each spar, the cost J = var(10 * rotor speed [rad/s]) + var(tower-top x_t [m]) of\n'
        'nonlinear runs in IEC turbulence (16 m/s, no waves; first seconds discarded) over a\n'
        '(kp, Ti) grid that covers the linear stability region plus a margin beyond it, plus the\n'
        'gains on the linear boundary and the OC3 gains, for several seeds.\n\n'
        'Runs on all local cores, or on a Dask cluster with --scheduler. Every finished run is\n'
        'appended as one CSV row (spar, kp, Ti, seed, J, sigmas, overshoot, power, platform\n'
        'motion, pitch duty); rerunning the same command after an interrupt computes only the\n'
        'missing runs. Prints the optimal gains\n'
        '(minimum of the seed-mean J) per candidate set (the grid, on the eq. 14 boundary, on the\n'
        'DISCON-schedule boundary, overall) and the three optima of issue 19: unconstrained, on\n'
        'the stability boundary (the paper\'s), and under a platform-motion limit (seed-mean\n'
        'platform-pitch std <= 2 deg and no limit cycle by default; --max-pitch-std,\n'
        '--allow-limit-cycle), each with its platform motion and blade-pitch duty (docs/results.md\n'
        '§5). It writes the cost-surface PNG beside the CSV and, once the sweep is complete,\n'
        'the results file (--results) that fwt gust, fwt compare-spars,\n'
        'fwt stability and fwt paper read: gains per spar and set, settings, variant, the input\n'
        'files with their SHA-256, seeds, grid and fwt version (docs/results.md).',
        epilog='examples:\n  fwt optimize                                # shipped sweep, 3 spars\n'
        '  fwt optimize --grid 5x5 --seeds 2 --duration 300 --out out/quick.csv --results out/quick.json\n'
        '  fwt optimize --added-mass table1 --out out/optimize_table1.csv --results out/gains_table1.json\n'
        '  fwt optimize --scheduler tcp://10.0.0.5:8786  # on a Dask cluster')
    _common(s, 'the CSV path with .png')
    s.add_argument('--seeds', type=_pos_int(1, 1000), help='number of turbulence seeds (default: config)')
    s.add_argument('--duration', type=_pos_float(1.0, 1e5, 's'), help='simulated seconds per run')
    s.add_argument('--transient', type=_pos_float(0.0, 1e5, 's'),
                   help='initial seconds discarded before statistics')
    s.add_argument('--grid', type=_grid, metavar='NxM', help='N kp values by M Ti values (default: config)')
    s.add_argument('--workers', type=_pos_int(1, 4096), help='local worker processes (default: all cores; '
                   '1 = in this process)')
    s.add_argument('--scheduler', metavar='ADDR', type=_scheduler, help='dask.distributed scheduler address, e.g. '
                   'tcp://host:8786, instead of the local pool')
    s.add_argument('--out', metavar='FILE', type=output_arg('.csv'),
                   help='result CSV, appended and resumed (default: config output)')
    s.add_argument('--results', metavar='FILE', type=output_arg('.json'), help='optimal-gains results file written when the sweep is '
                   'complete (default: config results, out/optimal_gains.json; format: docs/results.md)')
    s.add_argument('--optimum', choices=('grid', 'boundary-paper', 'boundary-discon', 'all', 'motion-limit'),
                   help='candidate set whose optima the next studies use (default: config optimum, '
                   'boundary-discon: on the linear boundary of the simulated DISCON schedule)')
    s.add_argument('--max-pitch-std', metavar='DEG', type=_pos_float(0.001, 28.0, 'deg'),
                   help='platform-motion limit of the third optimum: the seed-mean platform-pitch standard '
                   'deviation at most DEG degrees (default: config motion_limit.platform_pitch_std, 2 deg)')
    s.add_argument('--allow-limit-cycle', action='store_true',
                   help='the platform-motion limit admits gains whose platform pitch is in a limit cycle '
                   '(default: config motion_limit.no_limit_cycle, true: it does not)')
    s.add_argument('--quiet', action='store_true', help='no progress line on stderr')
    add_variant_args(s)
    s.set_defaults(func=cmd_optimize)

    s = sub.add_parser(
        'gust', help='extreme operating gust at 16 m/s, OC3 vs optimal gains (Fig. 9)',
        formatter_class=argparse.RawDescriptionHelpFormatter,
        description='Extreme operating gust (paper Fig. 9).\n\n'
        'IEC 61400-1 EOG at the config\'s mean wind (16 m/s, class IA) for each spar, with the\n'
        'controller file\'s gains (OC3, dashed) and with the spar\'s optimal gains (solid) from the\n'
        'results file of `fwt optimize` (default: the config\'s results, out/optimal_gains.json).\n'
        'The file must come from the same variant, platform, turbine and controller files and\n'
        'integration settings; otherwise, or if it is missing, the command stops and says why.\n'
        'Prints the rotor-speed overshoot (max rotor speed / rated - 1), the RMS rotor-speed error,\n'
        'the tower-top motion and its settling after the gust, and writes a PNG of rotor speed and\n'
        'absolute tower-top displacement x_t,isys.',
        epilog='examples:\n  fwt gust                                     # optimal gains from out/optimal_gains.json\n'
        '  fwt gust --gains reference                   # only the controller file\'s (OC3) gains\n'
        '  fwt gust --gains spar1=0.0095,60 --spars spar1')
    _common(s, 'gust.output of the config, out/gust.png')
    s.add_argument('--gains', action='append', metavar='FILE|reference|SPAR=KP,TI',
                   type=text_arg('a results file, reference or SPAR=KP,TI'),
                   help='where the optimal gains come from: a results file of fwt optimize (default: the '
                   'config results), "reference" (the controller file\'s gains only), or SPAR=KP,TI (s, s) '
                   'for one spar (repeat for several; overrides the file for that spar)')
    s.add_argument('--optimum', choices=('grid', 'boundary-paper', 'boundary-discon', 'all', 'motion-limit'),
                   help='which optimum of the results file: the grid, on the eq. 14 or DISCON boundary, or '
                   'overall (default: the set the file names, its "use")')
    s.add_argument('--start-time', type=_pos_float(0.0, 1e5, 's'), help='gust start, s')
    s.add_argument('--duration', dest='gust_duration', type=_pos_float(1.0, 1e5, 's'),
                   help='simulated seconds')
    add_variant_args(s)
    s.set_defaults(func=cmd_gust)
