"""``fwt import-openfast FST --out DIR``: an OpenFAST deck as an fwt platform YAML (registered by fwt_cli/main.py).

The deck reading is fwt_studies/openfast_deck.py; this module checks the paths, validates the written platform
with fwt_sim.platform.load_platform and builds the 9-DOF model of it (which solves the catenary lines, so a mooring
with no equilibrium is refused here, not at the first run), writes it to a temporary name that is renamed when
complete, and names the deck file and entry behind any value the platform rules refuse.
"""
from __future__ import annotations

import os
import re
import tempfile

from fwt_config.schema import ConfigError


def cmd_import_openfast(args) -> int:
    from fwt_config.files import check_output
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    from fwt_studies.openfast_deck import import_deck, report
    fst = os.path.abspath(args.fst)
    if not os.path.isfile(fst):
        raise ConfigError(f'FST: {args.fst}: file not found')
    turbine = load_turbine(args.turbine)
    depth = args.water_depth if args.water_depth is not None else turbine.env['water_depth']
    imp = import_deck(fst, name=args.name, water_depth=depth, added_mass=args.added_mass)
    name = args.name or os.path.splitext(os.path.basename(fst))[0]
    deck_dir = os.path.dirname(fst)
    inputs = imp.inputs + [os.path.join(deck_dir, f) for f in os.listdir(deck_dir)]
    out = check_output(os.path.join(args.out, name + '.yaml'), '--out', inputs, suffixes=('.yaml',))
    os.makedirs(os.path.dirname(out), exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix='.' + name + '.', suffix='.yaml.tmp', dir=os.path.dirname(out))
    try:
        with os.fdopen(fd, 'w') as f:
            f.write(imp.yaml)
        try:   # the written platform must load and build: an import fwt cannot use is an error, not a file
            p = load_platform(tmp, turbine)
            build_model(turbine, p, model='9dof')
        except ConfigError as exc:
            raise ConfigError(f'{fst}: the imported platform does not validate: {_in_deck_terms(exc, tmp, imp)}') \
                from None
        os.replace(tmp, out)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    a11, a15, a55 = p.added_mass     # about MSL, as fwt uses them
    print(report(imp, {'A11': a11, 'A15': a15, 'A33': p.heave_added_mass, 'A55': a55}))
    print(f'platform: {out}')
    return 0


def _in_deck_terms(exc: ConfigError, tmp: str, imp) -> str:
    """The platform rule's message about the temporary file, told of the imported platform and of the deck
    entry behind the key it names."""
    msg = str(exc).replace(tmp + ': ', '').replace(tmp, 'the imported platform')
    m = re.search(r"key '([^']+)'", msg)
    src = imp.source_of(m.group(1)) if m else None
    return f'{msg} (from {src})' if src else msg


def register(sub) -> None:
    from fwt_studies.openfast_deck import ADDED_MASS_SOURCES
    from .args import float_arg, input_file_arg, name_arg, output_dir_arg
    s = sub.add_parser('import-openfast', help='an OpenFAST deck (.fst, ElastoDyn, HydroDyn, MAP++) as an fwt '
                       'platform YAML',
                       description='Read the platform entries of an OpenFAST deck (ElastoDyn platform mass and '
                       'inertia, HydroDyn members, coefficients and additional matrices, the WAMIT .1 added mass if '
                       'present, else the panel method\'s, MAP++ lines) and write DIR/<name>.yaml in fwt\'s platform '
                       'format; print what was taken (file, entry -> key), what was not used and where each added-mass '
                       'value came from (docs/openfast.md, "Inputs").')
    s.add_argument('fst', type=input_file_arg('the OpenFAST .fst file'), help='the OpenFAST .fst file')
    s.add_argument('--out', required=True, type=output_dir_arg(), help='directory of the platform YAML')
    s.add_argument('--name', type=name_arg('a platform name'), help='platform name and file stem (default: the .fst stem)')
    s.add_argument('--turbine', default='nrel5mw', help='turbine the platform is validated with (default %(default)s)')
    s.add_argument('--water-depth', type=float_arg(1.0, 10000.0, 'm'),
                   help="MAP++'s 'depth' and the panel method's when the deck has no WtrDpth (default: the turbine's "
                   'environment.water_depth)')
    s.add_argument('--added-mass', choices=ADDED_MASS_SOURCES, default='auto',
                   help="infinite-frequency added mass: auto (default: as HydroDyn, the WAMIT .1 with PotMod = 1, "
                   'strip theory with PotMod = 0; the panel method, Capytaine, on the HydroDyn members when the .1 is '
                   'missing, strip theory when Capytaine is missing too), wamit (the .1 must exist), panel, '
                   'strip_theory')
    s.set_defaults(func=cmd_import_openfast)
