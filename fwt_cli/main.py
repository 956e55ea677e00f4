"""The ``fwt`` command line.

Every subcommand has ``--help``.  User errors (bad YAML, bad values, missing
files) print one line naming the file, key and accepted range, and exit with
status 2; no traceback.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys

from .args import OneLineParser, add_variant_args, float_arg as _positive_float, named_arg, output_arg
from fwt_config.schema import ConfigError



def _turbine_platform(args):
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    turbine = load_turbine(args.turbine)
    return turbine, load_platform(args.platform, turbine, getattr(args, 'added_mass', None))


def cmd_design_space(args) -> int:
    from fwt_sim.hydrostatics import load_design_space, turbine_parts
    from fwt_studies.design_space import design_space
    from fwt_studies.plots import plot_design_space
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    cfg = load_design_space(args.config)
    turbine = load_turbine(cfg['turbine'])
    if args.rmin is not None:
        cfg['radius']['min'] = args.rmin
    if args.rmax is not None:
        cfg['radius']['max'] = args.rmax
    if cfg['radius']['max'] <= cfg['radius']['min']:
        raise ConfigError(f"--rmax {cfg['radius']['max']:g} m is not above --rmin {cfg['radius']['min']:g} m; "
                          f"expected a range of radii")
    designs = design_space(cfg, turbine, target_c55=args.c55)
    c55 = args.c55 or cfg['target_C55']
    rows = [dict(radius=d.radius, draft=d.draft, system_mass=d.system_mass,
                 system_cm_z=d.system_cm_z, C55=d.C55, I22=d.I22, I22a=d.I22a, T55=d.T55,
                 ballast_height=d.ballast_height) for d in designs]
    # The Table 1 spars as shipped (radius and draft from Table 1, mass from the hull model).
    payload = sum(x.mass for x in turbine_parts(turbine))
    marks = []
    for name in ('spar1', 'spar2', 'spar3'):
        p = load_platform(name, turbine)
        marks.append((name, p.sections[0][2] / 2, p.draft, p.mass + payload))
    png = plot_design_space(designs, args.plot, marks, c55)
    if args.json:
        print(json.dumps({'C55': c55, 'designs': rows, 'plot': png}, indent=2))
        return 0
    print(f'Spar design space at C55 = {c55:.4g} N m/rad (eq. 1), hull mass model of {cfg["source"]}')
    print(f'{"R [m]":>7} {"draft [m]":>10} {"mass [t]":>10} {"z_CM [m]":>9} {"I22 [kg m2]":>12} '
          f'{"I22a [kg m2]":>12} {"T55 [s]":>8} {"ballast [m]":>11}')
    for d in designs:
        print(f'{d.radius:7.2f} {d.draft:10.2f} {d.system_mass / 1e3:10.1f} {d.system_cm_z:9.2f} '
              f'{d.I22:12.4g} {d.I22a:12.4g} {d.T55:8.2f} {d.ballast_height:11.2f}')
    print(f'plot: {png}')
    return 0


def _controller_for(args):
    from fwt_controller.baseline import BaselineController, load_controller_params
    from fwt_config.schema import resolve_named
    path = resolve_named(args.controller, 'controller', 'controller')
    return BaselineController(load_controller_params(path))


def cmd_oppoint(args) -> int:
    from fwt_sim.model import build_model
    from fwt_sim.oppoint import NoEquilibriumError, SteadyStateError, operating_point
    turbine, platform = _turbine_platform(args)
    model = build_model(turbine, platform, model=args.model or '4dof')
    try:
        op = operating_point(model, _controller_for(args), args.wind)
    except NoEquilibriumError as exc:   # the platform's own fault: the message names its file and key
        raise ConfigError(str(exc)) from None
    except SteadyStateError as exc:
        raise ConfigError(f'--wind {args.wind:g}: {exc} ({model.model} model, platform {platform.source})') \
            from None
    if args.json:
        print(json.dumps(op.as_dict(), indent=2))
        return 0
    rpm = 30 / math.pi
    print(f'Steady state of {platform.name} at {args.wind:g} m/s ({op.region}, {model.model} model)')
    rows = [
        ('blade pitch', math.degrees(op.blade_pitch), 'deg'),
        ('rotor speed', op.rotor_speed * rpm, 'rpm'),
        ('generator speed', op.gen_speed * rpm, 'rpm'),
        ('generator torque', op.gen_torque / 1e3, 'kN m'),
        ('thrust', op.thrust / 1e3, 'kN'),
        ('aerodynamic power', op.aero_power / 1e6, 'MW'),
        ('electrical power', op.gen_power / 1e6, 'MW'),
        ('tip-speed ratio', op.tsr, '-'),
        ('platform surge', op.surge, 'm'),
        ('platform pitch', math.degrees(op.platform_pitch), 'deg'),
        ('tower-top deflection', op.tower_top, 'm'),
        ('tower-base moment', op.tower_base_moment / 1e6, 'MN m'),
    ]
    if model.model == '9dof':
        x = op.state
        out = model.outputs(0.0, x, args.wind, op.blade_pitch, op.gen_torque)
        ci = model.channel_index
        rows += [('platform sway', out[ci['sway']], 'm'), ('platform heave', out[ci['heave']], 'm'),
                 ('platform roll', math.degrees(out[ci['roll']]), 'deg'),
                 ('platform yaw', math.degrees(out[ci['yaw']]), 'deg'),
                 ('tower-top side-side', out[ci['tower_top_ss']], 'm'),
                 ('tower-base moment s-s', out[ci['tower_base_moment_ss']] / 1e6, 'MN m')]
    for label, v, unit in rows:
        print(f'  {label:22s} {v:12.4f} {unit}')
    return 0


#: scenario key -> the command-line option that overrides it (errors name the option)
SCENARIO_OPTION_LABELS = {'platform': '--platform', 'duration': '--duration', 'wind': '--wind',
                          'output': '--output', 'variant': '--added-mass'}


def _scenario_overrides(args) -> dict:
    o = {}
    if getattr(args, 'platform', None):
        o['platform'] = args.platform
    if getattr(args, 'duration', None):
        o['duration'] = args.duration
    if getattr(args, 'wind', None) is not None:
        o['wind'] = {'type': 'constant', 'speed': args.wind}
    if getattr(args, 'output', None) is not None:
        o['output'] = args.output
    if getattr(args, 'added_mass', None):
        o.setdefault('variant', {})['added_mass'] = args.added_mass
    if getattr(args, 'model', None):
        o.setdefault('variant', {})['model'] = args.model
    return o


def cmd_simulate(args) -> int:
    from fwt_config.files import check_output, partial_path
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run, summary, write_result
    from fwt_config import collector
    scn = load_scenario(args.scenario, _scenario_overrides(args), SCENARIO_OPTION_LABELS)
    where = '--output' if args.output is not None else f"{scn.source}: key 'output'"
    inputs = scn.input_files()
    path = check_output(scn.output, where, inputs, suffixes=RESULT_SUFFIXES)
    png = None
    if not args.no_plot:
        png = check_output(os.path.splitext(path)[0] + '.png', f'the plot beside {where}', inputs, others=[path])
    result = run(scn, progress=not args.quiet)
    collector.resume()       # the start-up is over (fwt_config/collector.py): writing and plotting make garbage
    stopped = bool(result.stopped_early)
    if stopped:  # never replace a complete result with a partial one (fwt_config/files.py, rule 3)
        path = partial_path(path)
        png = partial_path(png) if png else None
    reached = float(result.data[-1, 0] - result.data[0, 0]) if len(result.data) else 0.0
    if len(result.data):
        if path.lower().endswith(OPENFAST_SUFFIXES):
            from fwt_compose.openfast_output import write_result_openfast
            write_result_openfast(result, path)
        else:
            write_result(result, path)
    print(f'{scn.name}: {reached:.10g} of {scn.duration:g} s simulated in {result.wall_time:.2f} s '
          f'({reached / max(result.wall_time, 1e-9):.0f}x real time), platform {scn.data["platform"]}')
    if stopped:
        print(f'stopped early: {result.stopped_early}')
    if len(result.data) < 2:
        print('no result written: the run stopped before its second step')
        return 1
    print(f'{"channel":24s} {"unit":>6} {"mean":>11} {"std":>10} {"min":>11} {"max":>11}')
    for label, unit, mean, std, lo, hi in summary(result):
        print(f'{label:24s} {unit:>6} {mean:11.4f} {std:10.4f} {lo:11.4f} {hi:11.4f}')
    print(f'{"partial result" if stopped else "output"}: {path}')
    if png:
        from fwt_studies.plots import plot_time_series      # here: --no-plot needs none of it
        plot_time_series({name: result.data[:, i] for i, name in enumerate(result.names)}, png,
                         f'{scn.name} ({scn.data["platform"]})'
                         + (' - stopped early' if stopped else ''))
        print(f'plot: {png}')
    return 1 if stopped else 0


#: the OpenFAST output formats (fwt_compose/openfast_output.py SUFFIXES; repeated here: that module's import
#: is put off until a run writes one)
OPENFAST_SUFFIXES = ('.outb', '.out')
#: what ``fwt simulate --output`` writes: fwt's CSV or .npz, or an OpenFAST output file
RESULT_SUFFIXES = ('.csv', '.npz') + OPENFAST_SUFFIXES


#: The subcommands defined in this module: for these, build_parser need not import the other areas.
OWN_COMMANDS = ('design-space', 'oppoint', 'simulate')


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser of every subcommand; with ``command`` one of OWN_COMMANDS, of the ones of this module only
    (the other areas' modules import their layers: a fifth of the start-up of ``fwt simulate``)."""
    p = OneLineParser(
        prog='fwt', description='Floating wind turbine simulator and design toolkit '
        '(Sandner et al., OMAE 2014). SI units; degrees and rpm only in printed tables.')
    sub = p.add_subparsers(dest='command', metavar='COMMAND')

    s = sub.add_parser('design-space', help='spar hulls of equal hydrostatic stiffness (Fig. 1, eq. 1-2)',
                       description='Draft, mass, pitch inertia and eigenperiod of straight spars with '
                       'a given hydrostatic stiffness C55 over a range of radii; prints the table '
                       'and writes the Fig. 1 plot.')
    s.add_argument('--config', type=named_arg('', 'design space'), default='design_space',
                   help='design-space YAML (default: shipped)')
    s.add_argument('--c55', type=_positive_float(1e7, 1e12, 'N m/rad'), help='target C55 in N m/rad')
    s.add_argument('--rmin', type=_positive_float(0.5, 50, 'm'), help='smallest radius, m')
    s.add_argument('--rmax', type=_positive_float(0.5, 50, 'm'), help='largest radius, m')
    s.add_argument('--plot', type=output_arg('.png'), default='out/design_space.png',
                   help='PNG path (default %(default)s)')
    s.add_argument('--json', action='store_true', help='print JSON instead of a table')
    s.set_defaults(func=cmd_design_space)

    s = sub.add_parser('oppoint', help='steady state at constant wind',
                       description='Steady operating point at constant wind: blade pitch, rotor and '
                       'generator speed, thrust, power, platform offsets, tower deflection.')
    s.add_argument('--platform', type=named_arg('platforms', 'platform'), default='spar1',
                   help='platform name or YAML (default %(default)s)')
    s.add_argument('--turbine', type=named_arg('turbine', 'turbine'), default='nrel5mw',
                   help='turbine name or YAML (default %(default)s)')
    s.add_argument('--controller', type=named_arg('controller', 'controller'), default='nrel5mw_oc3',
                   help='controller name or YAML')
    s.add_argument('--wind', type=_positive_float(3.0, 25.0, 'm/s (cut-in to cut-out)'),
                   required=True, help='wind speed in m/s, cut-in 3 to cut-out 25')
    s.add_argument('--json', action='store_true', help='print JSON (SI units)')
    add_variant_args(s)
    s.set_defaults(func=cmd_oppoint)

    s = sub.add_parser('simulate', help='in-process time simulation of a scenario',
                       description='Run a scenario in one process (fixed-step RK4, controller at its '
                       'sample time). Writes every channel to CSV (or .npz, or an OpenFAST .outb/.out file) and a PNG plot.')
    s.add_argument('scenario', nargs='?', default='default', type=named_arg('scenarios', 'scenario'),
                   help='scenario YAML or shipped name (default %(default)s)')
    s.add_argument('--platform', type=named_arg('platforms', 'platform'), help='override the platform')
    s.add_argument('--wind', type=_positive_float(0.5, 70, 'm/s'), help='override: constant wind, m/s')
    s.add_argument('--duration', type=_positive_float(0.05, 1e6, 's'), help='override the duration, s')
    s.add_argument('--output', type=output_arg(*RESULT_SUFFIXES), help='override the output path (.csv or .npz; '
                   '.outb or .out: OpenFAST binary or text output, OpenFAST channel names and units, docs/openfast.md; '
                   'the PNG goes beside it). A complete '
                   'result replaces an earlier file there; a run that stops early writes <stem>.partial.csv '
                   'instead and exits 1 (README, "Output files")')
    s.add_argument('--no-plot', action='store_true', help='do not write the PNG plot')
    s.add_argument('--quiet', action='store_true', help='no progress line')
    add_variant_args(s)
    s.set_defaults(func=cmd_simulate)

    # Subcommands of the other areas register themselves here (node graph, bags, linear
    # analysis, optimization); each module owns its parser and handler.
    if command in OWN_COMMANDS:
        return p
    import importlib
    for mod in ('fwt_cli.run', 'fwt_cli.export', 'fwt_cli.linear', 'fwt_cli.optimize',
                'fwt_cli.compare', 'fwt_cli.paper', 'fwt_cli.codesign', 'fwt_cli.import_openfast'):
        try:
            m = importlib.import_module(mod)
        except ModuleNotFoundError as exc:
            if not (exc.name and mod.startswith(exc.name)):
                raise
            continue
        m.register(sub)
    return p


class _PipeSafeStdout:
    """sys.stdout that survives a reader closing the pipe (``fwt run | head``): further output is
    dropped, the command runs to its end and main() returns the command's own exit status, so a
    failed run does not exit 0 just because nobody reads its summary."""

    def __init__(self, stream):
        self._s = stream
        self.broken = False

    def write(self, text):
        if not self.broken:
            try:
                return self._s.write(text)
            except BrokenPipeError:
                self._drop()
        return len(text)

    def flush(self):
        if not self.broken:
            try:
                self._s.flush()
            except BrokenPipeError:
                self._drop()

    def _drop(self):
        self.broken = True
        try:
            os.dup2(os.open(os.devnull, os.O_WRONLY), self._s.fileno())
        except (OSError, ValueError):
            pass

    def __getattr__(self, name):
        return getattr(self._s, name)


def _option_of(parser, args, path: str) -> str | None:
    """'--output run.csv' when ``path`` is the file (or lies in the directory) an option of the command named,
    as the user wrote it; None if no option did."""
    sub = next((a for a in parser._actions if isinstance(a, argparse._SubParsersAction)), None)
    actions = sub.choices[args.command]._actions if sub and args.command in sub.choices else []
    for a in actions:
        value = getattr(args, a.dest, None)
        for v in (value if isinstance(value, list) else [value]):
            if not isinstance(v, str) or not v.strip():
                continue
            try:
                p = os.path.abspath(os.path.expanduser(v))
            except (OSError, ValueError):
                continue
            name = a.option_strings[-1] if a.option_strings else (a.metavar or a.dest).upper()
            if path == p:
                return f'{name} {v}'
            if path.startswith(p.rstrip(os.sep) + os.sep):
                return f'{name} {v}: {os.path.relpath(path, p)}'
    return None


def _errno_text(exc: OSError) -> str:
    reason = exc.strerror or str(exc)
    return f'{reason} (errno {exc.errno})' if exc.errno else reason


def _escape_bytes(exc):
    """Codec error handler: a byte of a non-UTF-8 path (carried as a surrogate escape) prints as \\xff, any other
    character the stream cannot encode as \\uXXXX."""
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    out = ''.join(f'\\x{ord(c) - 0xDC00:02x}' if 0xDC80 <= ord(c) <= 0xDCFF else
                  c.encode('ascii', 'backslashreplace').decode('ascii') for c in exc.object[exc.start:exc.end])
    return out, exc.end


def main(argv=None) -> int:
    import codecs
    import signal
    from fwt_config.files import OutputError
    # A file over ``ulimit -f`` fails its write with EFBIG (a clean error below) instead of the default
    # SIGXFSZ killing the process mid-write; child processes get the default back (Popen restore_signals).
    try:
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    except (AttributeError, ValueError):        # no SIGXFSZ here; not the main thread
        pass
    codecs.register_error('fwt-escape-bytes', _escape_bytes)
    for stream in (sys.stdout, sys.stderr):     # a non-UTF-8 path in a message prints as \xff, not a traceback
        try:
            stream.reconfigure(errors='fwt-escape-bytes')
        except (AttributeError, ValueError, OSError):
            pass
    if not isinstance(sys.stdout, _PipeSafeStdout):
        sys.stdout = _PipeSafeStdout(sys.stdout)
    argv = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(argv[0] if argv else None)
    args = parser.parse_args(argv)
    if not getattr(args, 'func', None):
        parser.print_help()
        return 2
    if args.command != 'simulate':       # simulate resumes the collector after its run (fwt_config/collector.py)
        from fwt_config import collector
        collector.resume()
    try:
        return args.func(args)
    except OutputError as exc:
        opt = _option_of(parser, args, exc.path)
        print(f'fwt {args.command}: error: {opt or exc.path}: {exc.detail}', file=sys.stderr)
        return 2
    except ConfigError as exc:
        print(f'fwt {args.command}: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f'fwt {args.command}: interrupted', file=sys.stderr)
        return 130
    except BrokenPipeError:  # a pipe other than stdout closed early
        return 1
    except OSError as exc:   # the system refused a file operation no check foresaw (full disk, name too long)
        name = exc.filename if isinstance(exc.filename, str) else None
        opt = _option_of(parser, args, os.path.abspath(name)) if name else None
        where = f'{opt or name}: ' if name else 'a file could not be written or read: '
        print(f'fwt {args.command}: error: {where}{_errno_text(exc)}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
