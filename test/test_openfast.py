"""OpenFAST output files (issue 21 items 1, 2, 5): ``fwt simulate --output X.outb|X.out`` and ``fwt export BAG
X.outb|X.out`` read back by the OpenFAST team's reader (openfast_io) and by pCrunch, channel by channel against
fwt's CSV of the same run; the tower-base DEL of ``fwt compare-spars`` recomputed by pCrunch; the channel table
against OpenFAST's output lists and docs/openfast.md; bad input.

Tolerances (the formats' precision, fwt_compose/openfast_output.py):
* .outb (OpenFAST's compressed binary): each channel is packed to int16 over its min-max range with a float32
  scale and offset: one count, (max - min) / 65535, plus the float32 rounding of the offset, 2^-24 of the
  channel's largest magnitude (doubled here for the rounding of the scale); time as start + k * increment.
* .out (text): time printed with 4 decimals (1e-9 s of every step here), the rest with 8 significant digits
  (%.7E): half a unit of the 8th digit, 5e-8 of the value.
"""
from __future__ import annotations

import math
import os
import re

import numpy as np
import pytest

from fwt_cli.main import main
from fwt_compose.openfast_output import channel_map, columns, file_unit
from fwt_compose.simulate import read_result

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

SCENARIO = """name: of_roundtrip
platform: spar1
controller: {file: nrel5mw_oc3, kind: baseline, dt: 0.05}
wind: {type: turbulent, mean: 16.0, class: A, seed: 1, duration: 40.0, dt: 0.05}
waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 1}
duration: 30.0
variant: {model: 9dof}
"""


@pytest.fixture(scope='module')
def runs(tmp_path_factory):
    """The same 9-DOF run with waves (30 s) as fwt's CSV, as .outb and as .out (fwt simulate is deterministic:
    the three runs compute the same numbers bit for bit)."""
    d = tmp_path_factory.mktemp('openfast')
    scn = d / 'of_roundtrip.yaml'
    scn.write_text(SCENARIO, encoding='utf-8')
    out = {}
    for ext in ('csv', 'outb', 'out'):
        out[ext] = str(d / f'run.{ext}')
        assert main(['simulate', str(scn), '--output', out[ext], '--quiet', '--no-plot']) == 0
    out['dir'], out['scenario'] = d, str(scn)
    return out


def _expected(runs):
    """[(Channel, values)] the OpenFAST file must hold: fwt's CSV through the channel table, and the sea state's
    elevation at x = 0 (Wave1Elev: fwt's CSV has no wave column)."""
    from fwt_compose.scenario import load_scenario
    from fwt_compose.openfast_output import run_wave_elevation
    from fwt_sim.model import CHANNELS_9DOF
    csv = read_result(runs['csv'])
    units = {n: u for n, u, _ in CHANNELS_9DOF}
    eta = run_wave_elevation(load_scenario(runs['scenario']), csv['time'])
    assert eta is not None and np.std(eta) > 0.3           # a real sea (Hs 4.3 m: std about 1 m)
    return columns(csv, units, eta)


def _tolerance(ext: str, name: str, x: np.ndarray) -> np.ndarray:
    if name == 'Time':
        return np.full_like(x, 1e-9)
    if ext == 'out':
        return 5e-8 * np.abs(x) + 1e-300
    rng = max(float(np.ptp(x)), 0.0) or 1.0                # weio: a constant channel gets range 1
    return np.full_like(x, rng / 65535 * (1 + 1e-6) + 2.0**-23 * float(np.max(np.abs(x))))


def _read_openfast_io(path):
    from openfast_io.FAST_output_reader import FASTOutputFile
    f = FASTOutputFile(path)
    return f.info['attribute_names'], f.info['attribute_units'], f.data


def _read_pcrunch(path):
    import pCrunch
    o = pCrunch.read(path)
    return list(o.channels), list(o.units), np.asarray(o.data)


@pytest.mark.parametrize('ext', ['outb', 'out'])
@pytest.mark.parametrize('reader', [_read_openfast_io, _read_pcrunch], ids=['openfast_io', 'pcrunch'])
def test_simulate_file_reads_back_as_fwt_csv(runs, ext, reader):
    """Every channel of the file, read by the OpenFAST team's reader and by pCrunch, has the OpenFAST name and
    unit of the table (fwt's name and SI unit for the rest) and fwt's CSV values within the format's precision."""
    expected = _expected(runs)
    names, units, data = reader(runs[ext])
    assert names == [c.name for c, _ in expected]
    assert units == [c.unit for c, _ in expected]
    assert data.shape == (len(expected[0][1]), len(expected))
    for i, (c, x) in enumerate(expected):
        err = np.abs(data[:, i] - x)
        if c.wrap:                                   # Azimuth: an angle in [0, 360), compared on the circle
            err = np.minimum(err, c.wrap - err)
        tol = _tolerance(ext, c.name, x)
        assert np.all(err <= tol), (c.name, float(np.max(err - tol)), float(np.max(err)))
    for name in ('Time', 'Wind1VelX', 'PtfmSurge', 'PtfmSway', 'PtfmHeave', 'PtfmRoll', 'PtfmPitch', 'PtfmYaw',
                 'TTDspFA', 'TTDspSS', 'RotSpeed', 'GenSpeed', 'BldPitch1', 'GenTq', 'GenPwr', 'RotThrust',
                 'TwrBsMyt', 'TwrBsMxt', 'Wave1Elev'):       # the list, all in a 9-DOF run with waves
        assert name in names
    # OpenFAST's units: rated 12.1 rpm, 5 MW, the tower base in kN-m (tens of MN m), pitch in degrees
    col = {n: data[:, i] for i, n in enumerate(names)}
    assert 11.0 < np.mean(col['RotSpeed']) < 13.0 and 4.5e3 < np.mean(col['GenPwr']) < 5.1e3
    assert 1e4 < np.mean(col['TwrBsMyt']) < 1e5 and 0.5 < np.mean(col['PtfmPitch']) < 10.0


def test_channel_table_is_openfasts_and_the_docs(runs):
    """Every OpenFAST name and unit of config/openfast/channels.yaml is one of OpenFAST's output channels with
    that unit (OpenFAST's output lists as openfast_io ships them), every conversion is the unit change, and
    docs/openfast.md lists every row."""
    import openfast_io
    path = os.path.join(list(openfast_io.__path__)[0], 'FAST_vars_out.py')
    with open(path, encoding='utf-8') as fh:
        lists = fh.read()
    cmap = channel_map()
    with open(os.path.join(ROOT, 'docs', 'openfast.md'), encoding='utf-8') as fh:
        doc = fh.read()
    factors = {('rad', 'deg'): 180 / math.pi, ('rad/s', 'rpm'): 60 / (2 * math.pi), ('rad/s', 'deg/s'): 180 / math.pi,
               ('N', 'kN'): 1e-3, ('N m', 'kN-m'): 1e-3, ('W', 'kW'): 1e-3}
    for key, c in cmap.items():
        if c.name == 'Time':        # OpenFAST's first column of every file, not an entry of its output lists
            assert (c.unit, c.factor) == ('s', 1.0)
            continue
        m = re.search(r"^\w+\['" + re.escape(c.name) + r"'\]\s*=\s*(?:True|False)\s*#\s*\(([^)]*)\)", lists, re.M)
        assert m, f'{c.name} is not an OpenFAST output channel'
        assert m.group(1) == c.unit, (c.name, m.group(1), c.unit)
        f = factors.get((c.fwt_unit, c.unit), 1.0 if file_unit(c.fwt_unit) == c.unit else None)
        assert f is not None and abs(abs(c.factor) - f) <= 1e-15 * f, (key, c.factor, f)
        row = re.search(r'^\| `' + re.escape(key) + r'` \| ' + re.escape(c.fwt_unit) + r' \| `' + re.escape(c.name)
                        + r'` \| ' + re.escape(c.unit) + r' \|', doc, re.M)
        assert row, f'docs/openfast.md has no row for {key} -> {c.name}'
    # the two sign changes of the table are OpenFAST's conventions, not mistakes: TwrBsMxt only
    assert [k for k, c in cmap.items() if c.factor < 0] == ['tower_base_moment_ss']


def _write_bag(path, csv_path, eta=None, names=True, outputs=True):
    """A bag as fwt run records it (rosbags' Writer, the recorder's; CDR of fwt_ros.topics.Packer, the plant's
    and environment's): /fwt/outputs/names, /fwt/outputs per step, /fwt/wave_elevation, /fwt/status."""
    from fwt_ros import topics as T
    from fwt_ros.bag import typestore
    from fwt_ros.recorder_node import open_writer
    from fwt_sim.model import CHANNELS_9DOF
    with open(csv_path, encoding='utf-8') as fh:
        header = fh.readline().strip()
    data = np.loadtxt(csv_path, delimiter=',', skiprows=1)
    assert header == ','.join(f'{n}[{u}]' for n, u, _ in CHANNELS_9DOF)
    ts, pk = typestore(), T.Packer()
    w = open_writer(str(path), 'mcap', False)
    conn = {t: w.add_connection(t, T.TYPES[t], typestore=ts)
            for t in (T.OUTPUT_NAMES, T.OUTPUTS, T.WAVE_ELEVATION, T.STATUS, T.WIND)}
    if names:
        w.write(conn[T.OUTPUT_NAMES], 0, pk.string(header))
    for k, row in enumerate(data):
        t_ns = T.stamp_ns(row[0])
        w.write(conn[T.WIND], t_ns, pk.wind(t_ns, row[1]))
        if outputs:
            w.write(conn[T.OUTPUTS], t_ns, pk.outputs(row))
        if eta is not None:
            w.write(conn[T.WAVE_ELEVATION], t_ns, pk.wave_elevation(t_ns, eta[k]))
    w.write(conn[T.STATUS], T.stamp_ns(data[-1, 0]), pk.string('{"state": "done", "t": %r}' % data[-1, 0]))
    w.close()
    return str(path)


@pytest.fixture(scope='module')
def bag(runs):
    from fwt_compose.scenario import load_scenario
    from fwt_compose.openfast_output import run_wave_elevation
    csv = read_result(runs['csv'])
    eta = run_wave_elevation(load_scenario(runs['scenario']), csv['time'])
    return _write_bag(runs['dir'] / 'bag', runs['csv'], eta)


@pytest.mark.parametrize('ext', ['outb', 'out'])
def test_export_of_a_bag_is_the_simulate_file(runs, bag, ext, capsys):
    """fwt export of the run's bag writes the channels fwt simulate wrote: the same names, units and numbers."""
    out = str(runs['dir'] / f'export.{ext}')
    assert main(['export', bag, out]) == 0
    assert 'with Wave1Elev' in capsys.readouterr().out
    a, b = _read_openfast_io(out), _read_openfast_io(runs[ext])
    assert a[0] == b[0] and a[1] == b[1]
    assert np.array_equal(a[2], b[2])


def _fails(capsys, argv, *needles):
    with pytest.raises(SystemExit) as exc:
        rc = main(argv)
        raise SystemExit(rc)
    err = capsys.readouterr().err
    assert exc.value.code == 2, err
    assert len(err.strip().splitlines()) == 1 and 'Traceback' not in err, err
    for n in needles:
        assert n in err, err
    return err


def test_bad_output_paths_and_bags(runs, bag, capsys, tmp_path):
    """One-line errors (exit 2) before any work, nothing written: an unknown extension, a directory, a path inside
    the bag, no such bag, a bag without /fwt/outputs or without the names of its channels."""
    _fails(capsys, ['simulate', runs['scenario'], '--output', str(tmp_path / 'run.txt')],
           'run.txt', '.csv or .npz or .outb or .out')
    _fails(capsys, ['export', bag, str(tmp_path / 'run.csv')], 'run.csv', '.outb or .out')
    (tmp_path / 'dir.outb').mkdir()
    _fails(capsys, ['export', bag, str(tmp_path / 'dir.outb')], 'is a directory')
    _fails(capsys, ['export', bag, os.path.join(bag, 'x.outb')], 'inside the bag directory')
    _fails(capsys, ['export', str(tmp_path / 'nobag'), str(tmp_path / 'a.outb')], 'nobag', 'no such bag')
    no_out = _write_bag(tmp_path / 'wind_only', runs['csv'], outputs=False)
    _fails(capsys, ['export', no_out, str(tmp_path / 'b.outb')], 'wind_only', 'no /fwt/outputs messages',
           '/fwt/outputs/names')
    no_names = _write_bag(tmp_path / 'no_names', runs['csv'], names=False)
    _fails(capsys, ['export', no_names, str(tmp_path / 'c.outb')], 'no_names', '/fwt/outputs')
    assert sorted(os.listdir(tmp_path)) == ['dir.outb', 'no_names', 'wind_only']     # nothing half-written


def test_tower_base_del_of_compare_spars_is_pcrunchs(tmp_path):
    """The tower-base DEL of a fwt compare-spars record (9-DOF, spar 1, 16 m/s, Hs 4.3 m, seed 1, the study's
    1 h and 60 s transient), from pCrunch reading the run's .outb (FatigueParams(slope=m), get_DELs: fatpack's
    rainflow), equals fwt's (ASTM E1049, the rainflow package) within 0.5 %, 1 Hz and unnormalized.

    The two counts differ by their conventions, which the tolerance covers on a 1-h record only: fatpack puts
    the reversals into 256 classes and the ranges into 100 bins (a few 0.01 %), and counts the residue (the
    unclosed half cycles) as full cycles where ASTM counts halves; the residue holds a few of the largest
    ranges, so its weight falls as 1/record length: 0.01-0.4 % on 24 1-h records of the study, 0.2-2 % on 10-min
    ones, 3 % on 1 min (docs/openfast.md)."""
    import pCrunch
    from fwt_compose.openfast_output import write_result_openfast
    from fwt_compose.simulate import run
    from fwt_studies.comparison import _scenario, case_record, load_comparison
    from fwt_studies.gains_file import reference
    cfg = load_comparison('fig10')
    sea, gains = cfg['sea_states'][0], reference('nrel5mw_oc3')
    assert cfg['duration'] == 3600.0 and cfg['transient'] == 60.0 and cfg['wohler_exponent'] == 4.0
    r = run(_scenario('spar1', sea, 1, cfg, '9dof', gains))
    rec = case_record(r, 'spar1', sea, 1, cfg, '9dof', gains)
    path = write_result_openfast(r, str(tmp_path / 'case.outb'))
    o = pCrunch.read(path)
    o.trim_data(cfg['transient'])
    assert o.elapsed_time == pytest.approx(rec['analysed_duration'], abs=1e-6)   # the same record
    fp = pCrunch.FatigueParams(slope=cfg['wohler_exponent'])
    o.fc = {'TwrBsMyt': fp}
    dels, _ = o.get_DELs()                       # pCrunch's pipeline: the 1 Hz DEL over its elapsed time
    unnormalized = fp.compute_del(o['TwrBsMyt'], 1.0)      # N_eq = 1
    for key, del_kNm in (('tower_base_del', dels['TwrBsMyt']), ('tower_base_del_unnormalized', unnormalized)):
        assert del_kNm * 1e3 == pytest.approx(rec[key], rel=5e-3), (key, del_kNm * 1e3 / rec[key] - 1)
        print(f'{key}: fwt {rec[key]:.6g} N m, pCrunch {del_kNm * 1e3:.6g} N m ({100 * (del_kNm * 1e3 / rec[key] - 1):+.3f} %)')
