"""``fwt export BAG OUTPUT``: a bag of ``fwt run`` as an OpenFAST output file (registered by fwt_cli/main.py).

The channels of /fwt/outputs (names and units from /fwt/outputs/names) go through the table of
config/openfast/channels.yaml (fwt_compose/openfast_output.py), as ``fwt simulate --output X.outb`` writes
them; /fwt/wave_elevation, when the run had waves, becomes ``Wave1Elev``.
"""
from __future__ import annotations

import os

import numpy as np

from fwt_config.schema import ConfigError

#: the topics an export needs (fwt_ros/topics.py OUTPUTS, OUTPUT_NAMES); repeated so that the parser does
#: not import the node layer
NEEDED = ('/fwt/outputs', '/fwt/outputs/names')


def _wave_elevation(b, time: np.ndarray, bag: str):
    """/fwt/wave_elevation at the output steps (stamps in ns match the steps' times), or None without it."""
    t_w, eta = b.wave_elevation
    if t_w.size == 0:
        return None
    by_ns = dict(zip(np.round(t_w * 1e9).astype(np.int64).tolist(), eta.tolist()))
    ns = np.round(np.asarray(time) * 1e9).astype(np.int64)
    missing = [float(t) for t, k in zip(time, ns.tolist()) if k not in by_ns]
    if missing:
        raise ConfigError(f'{bag}: /fwt/wave_elevation has no sample at t = {missing[0]:g} s ({len(missing)} of '
                          f'{len(time)} output steps lack one); expected one per /fwt/outputs step, as fwt run '
                          f'records them')
    return np.array([by_ns[k] for k in ns.tolist()])


def cmd_export(args) -> int:
    from fwt_compose.openfast_output import columns, write_openfast
    from fwt_config.files import check_output
    from fwt_ros.bag import read_bag
    bag = args.bag
    # the bag itself (a .mcap/.db3 given as BAG) is refused as an input; a path inside a bag directory as
    # lying inside it (fwt_config/files.py, rule 1)
    out = check_output(args.output, 'OUTPUT', [bag], suffixes=('.outb', '.out'))
    b = read_bag(bag)
    if not b.outputs or b.outputs['time'].size == 0:
        raise ConfigError(f'{bag}: no /fwt/outputs messages; fwt export needs {" and ".join(NEEDED)} (a bag of '
                          f'fwt run, recorded with its default topics)')
    if not b.counts.get('/fwt/outputs/names'):
        raise ConfigError(f'{bag}: no /fwt/outputs/names message: the channel names and units of /fwt/outputs are '
                          f'unknown; fwt export needs {" and ".join(NEEDED)} (a bag of fwt run)')
    if b.outputs['time'].size < 2:
        raise ConfigError(f'{bag}: one /fwt/outputs step; an OpenFAST file needs at least 2')
    eta = _wave_elevation(b, b.outputs['time'], bag)
    st = b.final_status
    desc = (f'fwt export of the bag {os.path.basename(os.path.normpath(bag))}: run {st.get("state", "?")}'
            + (f' ({st["message"]})' if st.get('message') else ''))
    path = write_openfast(out, columns(b.outputs, b.units, eta), desc)
    n, t = b.outputs['time'].size, b.outputs['time']
    print(f'{bag}: {n} steps, t = {t[0]:g} .. {t[-1]:g} s, {len(b.outputs) + (eta is not None)} channels'
          + (' (with Wave1Elev)' if eta is not None else ''))
    print(f'output: {path}')
    return 0


def register(sub) -> None:
    from .args import output_arg
    s = sub.add_parser('export', help='a bag of fwt run as an OpenFAST output file (.outb or .out)',
                       description='Write the /fwt/outputs channels of a bag recorded by fwt run (and '
                       '/fwt/wave_elevation as Wave1Elev, if the run had waves) as an OpenFAST binary (.outb) or '
                       'text (.out) output file, with OpenFAST channel names and units where OpenFAST has the '
                       'quantity and fwt names in SI units for the rest (docs/openfast.md). A complete file '
                       'replaces an earlier one at OUTPUT; OUTPUT must not lie inside the bag.')
    s.add_argument('bag', help='bag directory (or .mcap/.db3 file) of fwt run')
    s.add_argument('output', type=output_arg('.outb', '.out'), help='OpenFAST output file: .outb (binary) or .out (text)')
    s.set_defaults(func=cmd_export)
