"""``fwt import-openfast FST --out DIR``: an OpenFAST deck as an fwt platform YAML (registered by fwt_cli/main.py).

The deck reading is fwt_studies/openfast_deck.py; this module checks the paths, validates the written platform
with fwt_sim.platform.load_platform (so the file it leaves behind loads) and writes it to a temporary name that is
renamed when complete.
"""
from __future__ import annotations

import os
import tempfile

from fwt_config.schema import ConfigError


def cmd_import_openfast(args) -> int:
    from fwt_config.files import check_output
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    from fwt_studies.openfast_deck import import_deck, report
    fst = os.path.abspath(args.fst)
    if not os.path.isfile(fst):
        raise ConfigError(f'FST: {args.fst}: file not found')
    turbine = load_turbine(args.turbine)
    depth = args.water_depth if args.water_depth is not None else turbine.env['water_depth']
    imp = import_deck(fst, name=args.name, water_depth=depth)
    name = args.name or os.path.splitext(os.path.basename(fst))[0]
    deck_dir = os.path.dirname(fst)
    inputs = imp.inputs + [os.path.join(deck_dir, f) for f in os.listdir(deck_dir)]
    out = check_output(os.path.join(args.out, name + '.yaml'), '--out', inputs, suffixes=('.yaml',))
    os.makedirs(os.path.dirname(out), exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix='.' + name + '.', suffix='.yaml.tmp', dir=os.path.dirname(out))
    try:
        with os.fdopen(fd, 'w') as f:
            f.write(imp.yaml)
        try:   # the written platform must load: an import fwt cannot use is an error, not a file
            load_platform(tmp, turbine)
        except ConfigError as exc:
            raise ConfigError(f'{fst}: the imported platform does not validate: {exc}') from None
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    print(report(imp))
    print(f'platform: {out}')
    return 0


def register(sub) -> None:
    from .args import float_arg, output_dir_arg
    s = sub.add_parser('import-openfast', help='an OpenFAST deck (.fst, ElastoDyn, HydroDyn, MAP++) as an fwt '
                       'platform YAML',
                       description='Read the platform entries of an OpenFAST deck (ElastoDyn platform mass and '
                       'inertia, HydroDyn members, coefficients and additional matrices, the WAMIT .1 added mass if '
                       'present, MAP++ lines) and write DIR/<name>.yaml in fwt\'s platform format; print what was '
                       'taken (file, entry -> key) and what was not used (docs/openfast.md, "Inputs").')
    s.add_argument('fst', help='the OpenFAST .fst file')
    s.add_argument('--out', required=True, type=output_dir_arg(), help='directory of the platform YAML')
    s.add_argument('--name', help='platform name and file stem (default: the .fst stem)')
    s.add_argument('--turbine', default='nrel5mw', help='turbine the platform is validated with (default %(default)s)')
    s.add_argument('--water-depth', type=float_arg(1.0, 10000.0, 'm'),
                   help="MAP++'s 'depth' when the deck has no WtrDpth (default: the turbine's environment.water_depth)")
    s.set_defaults(func=cmd_import_openfast)
