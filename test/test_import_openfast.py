"""``fwt import-openfast`` (issue 21.3): OpenFAST's OC3-Hywind deck (test/data/openfast_oc3, r-test) imported as an
fwt platform gives the shipped oc3_hywind_catenary.yaml's inputs and six rigid-body periods: without the WAMIT .1
(not shipped) through the panel method's added mass (fwt_sim/potential_flow.py), within 1 %; strip theory as the
fallback without Capytaine; the WAMIT .1 reader; bad decks give one-line errors naming file and entry, exit 2,
nothing written."""
import contextlib
import dataclasses
import io
import os
import shutil
import sys

import numpy as np
import pytest

from fwt_cli.main import main
from fwt_sim.model import build_model
from fwt_sim.platform import load_platform
from fwt_studies.openfast_deck import read_wamit_added_mass
from test_mooring import eigen_periods

DECK = os.path.join(os.path.dirname(__file__), 'data', 'openfast_oc3')
FST = '5MW_OC3Spar_DLL_WTurb_WavesIrr.fst'
HD = 'NRELOffshrBsline5MW_OC3Hywind_HydroDyn.dat'
RHO = 1025.0


def _import(tmp_path, deck=DECK, name='oc3_imported', *extra):
    out = tmp_path / 'out'
    rc = main(['import-openfast', os.path.join(deck, FST), '--out', str(out), '--name', name, *extra])
    return rc, out / (name + '.yaml')


@pytest.fixture(scope='module')
def shipped(turbine):
    p = load_platform('oc3_hywind_catenary', turbine)
    m = build_model(turbine, p, model='9dof', overrides={'air_density': 0.0})
    return p, eigen_periods(m)


@pytest.fixture(scope='module')
def imported(tmp_path_factory, turbine):
    """The deck as it is (no WAMIT file): the panel method's added mass; the platform, its file, the report."""
    tmp = tmp_path_factory.mktemp('imp')
    with contextlib.redirect_stdout(io.StringIO()) as report:
        rc, path = _import(tmp)
    assert rc == 0
    return load_platform(str(path), turbine), path, report.getvalue()


@pytest.fixture(scope='module')
def imported_strip(tmp_path_factory, turbine):
    tmp = tmp_path_factory.mktemp('imp_strip')
    rc, path = _import(tmp, DECK, 'oc3_strip', '--added-mass', 'strip_theory')
    assert rc == 0
    return load_platform(str(path), turbine), path


def _periods(turbine, p):
    return eigen_periods(build_model(turbine, p, model='9dof', overrides={'air_density': 0.0}))


def test_imported_inputs_equal_the_shipped_platform(imported, shipped):
    """Hull, mass model, damping, AddCLin and the three lines equal oc3_hywind_catenary.yaml's (which was written
    from the same deck by hand): to 1e-6 relative (the importer writes line coordinates to 6 decimals, the
    shipped file to 5; 1e-5 m on 739 m)."""
    p, path, _ = imported
    ps = shipped[0]
    assert np.allclose(p.sections, ps.sections)
    assert (p.mass, p.cm_z, p.pitch_inertia, p.yaw_inertia) == pytest.approx(
        (ps.mass, ps.cm_z, ps.pitch_inertia, ps.yaw_inertia), rel=1e-9)
    assert p.drag_coefficient == ps.drag_coefficient and p.end_drag_coefficient == ps.end_drag_coefficient
    assert np.allclose(p.linear_damping, ps.linear_damping) and np.allclose(p.mooring_matrix, ps.mooring_matrix)
    assert len(p.mooring_lines) == 3
    for a, b in zip(p.mooring_lines, ps.mooring_lines):
        for k in b:
            assert np.asarray(a[k], float) == pytest.approx(np.asarray(b[k], float), rel=1e-6, abs=1e-5), k
    text = path.read_text()
    assert 'panel method (Capytaine 3.0.0, 1120 panels' in text and 'FALLBACK' in text
    assert 'Spar.1 not found' in text


def test_panel_method_added_mass_gives_the_shipped_periods_within_1_percent(imported, shipped, turbine):
    """Without the WAMIT file (not shipped) the panel method (Capytaine, omega = inf, 1120 panels, water depth 320 m)
    on the HydroDyn members gives A11, A15, A55 within 0.5 % and A33 within 1 % of WAMIT's values ([BMI] hydro_M,
    in the shipped file; measured +0.06, +0.10, +0.18, +0.26 %). The tolerances: the mesh's own error (against a
    mesh of 9840 panels: all four within 0.13 %; docs/openfast.md's convergence table) plus that of
    WAMIT's mesh, which is not known; heave's tolerance is wider because A33 comes mostly from the keel edge, where
    the panels' error is largest (the table's A33 moves by up to 0.8 % between meshes). The six periods are within
    1 % of the shipped platform's (issue 21.3; measured within 0.05 %: a period moves by less than half the
    relative change of its added mass). The report gives each value about MSL and where it came from."""
    p, _, report = imported
    src = 'panel method (Capytaine 3.0.0, 1120 panels, 16 around, omega = inf, water depth 320 m)'
    for key, value in (('A11', p.added_mass[0]), ('A15', p.added_mass[1]), ('A33', p.heave_added_mass),
                       ('A55', p.added_mass[2])):
        line = next(ln for ln in report.splitlines() if ln.startswith(f'  {key} = '))
        assert line.endswith(src) and float(line.split()[2]) == pytest.approx(value, rel=1e-6), line
    ps, per_s = shipped
    (a11, a15, a55), (w11, w15, w55) = p.added_mass, ps.added_mass
    assert a11 == pytest.approx(w11, rel=0.005) and a15 == pytest.approx(w15, rel=0.005)
    assert a55 == pytest.approx(w55, rel=0.005) and a15 < 0     # the surge force of a pitch about +y, hull below MSL
    assert p.heave_added_mass == pytest.approx(ps.heave_added_mass, rel=0.01)
    per = _periods(turbine, p)
    assert len(per) == 6 and per == pytest.approx(per_s, rel=0.01), (per, per_s)


def test_strip_fallback_moves_the_periods_by_at_most_half_the_added_mass_change(imported_strip, shipped, turbine):
    """``--added-mass strip_theory`` (and the fallback without Capytaine): strip theory (C_M = 1): A11 +6.0 %, A55
    +8.0 %, A33 (keel disc) +17.6 % over WAMIT's. A period goes with sqrt(inertia), and the added mass is only part of
    the inertia, so each period moves by less than half the relative change of its added mass: surge/sway +1.5 %
    (bound 3.0 %), roll/pitch +2.5 % (bound 4.0 %), heave +0.25 % (bound 8.8 %); yaw (A66 = 0 in both) within
    1e-4. With the WAMIT values in place of the strip ones the six periods equal the shipped ones within 1e-6
    (same inputs to 6 digits)."""
    p, path = imported_strip
    assert 'added_mass: strip_theory    # fwt import-openfast --added-mass strip_theory' in path.read_text()
    ps, per_s = shipped
    per = _periods(turbine, p)
    assert len(per) == 6 and len(per_s) == 6, (per, per_s)
    d11 = p.added_mass[0] / ps.added_mass[0] - 1
    d55 = p.added_mass[2] / ps.added_mass[2] - 1
    d33 = p.heave_added_mass / ps.heave_added_mass - 1
    # sorted periods: yaw ~8.3 s; roll, pitch ~29.6 s; heave ~30.8 s; surge, sway ~123 s
    rel = per / per_s - 1
    assert abs(rel[0]) < 1e-4
    assert 0 < rel[1] < d55 / 2 and 0 < rel[2] < d55 / 2
    assert 0 < rel[3] < d33 / 2
    assert 0 < rel[4] < d11 / 2 and 0 < rel[5] < d11 / 2
    wamit = dataclasses.replace(p, added_mass=ps.added_mass, heave_added_mass=ps.heave_added_mass)
    assert _periods(turbine, wamit) == pytest.approx(per_s, rel=1e-6)


def test_without_capytaine_the_import_falls_back_to_strip_theory(tmp_path, monkeypatch, capsys, imported_strip):
    """Capytaine not importable (None in sys.modules makes ``import capytaine`` raise ImportError): the importer
    says so and writes strip theory, the platform of ``--added-mass strip_theory``; ``--added-mass panel`` is then
    an error."""
    monkeypatch.setitem(sys.modules, 'capytaine', None)
    rc, path = _import(tmp_path)
    out = capsys.readouterr().out
    assert rc == 0 and 'Capytaine cannot be imported' in out and 'A11 = 8227363.775 kg: strip theory' in out, out
    text = path.read_text()
    assert 'added_mass: strip_theory    # FALLBACK: the WAMIT file of HydroDyn PotFile is missing and Capytaine' in text
    body = lambda t: t.split('hydrodynamics:')[1].split('# Notes')[0]      # the notes say why, differently
    assert body(text) == body(imported_strip[1].read_text())
    rc, _ = _import(tmp_path, DECK, 'x', '--added-mass', 'panel')
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "entry 'NMembers': --added-mass panel needs Capytaine" in err and '\n' not in err, err


def _copy_deck(tmp_path):
    d = tmp_path / 'deck' / 'oc3'
    shutil.copytree(DECK, d)
    return d


def _edit(path, old, new):
    text = path.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))


def test_wamit_reader_dimensionalises_the_infinite_frequency_rows(tmp_path):
    """WAMIT .1: A_ij = Abar rho L^k, k = 3 (translations), 4 (mixed), 5 (rotations); only PER = 0 rows
    (infinite frequency) count: the PER = -1 (zero frequency) and finite-period rows carry other values."""
    f = tmp_path / 'x.1'
    f.write_text(' -1.0  1 1  9.0  0.0\n  0.0  1 1  2.0  0.0\n  0.0  1 5 -3.0  0.0\n  0.0  5 1 -3.0 0.0\n'
                 '  0.0  3 3  0.5  0.0\n  0.0  5 5  7.0  0.0\n 10.0  1 1  5.0  1.0\n')
    A = read_wamit_added_mass(str(f), RHO, 2.0)
    assert A[0, 0] == pytest.approx(2.0 * RHO * 8) and A[2, 2] == pytest.approx(0.5 * RHO * 8)
    assert A[0, 4] == pytest.approx(-3.0 * RHO * 16) == A[4, 0]
    assert A[4, 4] == pytest.approx(7.0 * RHO * 32)


def test_deck_with_a_wamit_file_gives_the_shipped_periods(tmp_path, shipped, turbine):
    """A .1 file at the deck's PotFile holding OC3-Hywind's infinite-frequency added mass ([BMI] hydro_M, as
    oc3_hywind_catenary.yaml: nondimensionalised with rho = 1025 and WAMITULEN = 1) replaces the strip fallback:
    the six periods equal the shipped platform's within 1 % (in fact 1e-6: the same inputs)."""
    d = _copy_deck(tmp_path)
    ps, per_s = shipped
    a11, a15, a55 = ps.added_mass
    wam = tmp_path / 'deck' / '5MW_Baseline' / 'HydroData'
    wam.mkdir(parents=True)
    rows = [(1, 1, a11 / RHO), (2, 2, a11 / RHO), (3, 3, ps.heave_added_mass / RHO), (1, 5, a15 / RHO),
            (5, 1, a15 / RHO), (2, 4, -a15 / RHO), (4, 2, -a15 / RHO), (4, 4, a55 / RHO), (5, 5, a55 / RHO)]
    (wam / 'Spar.1').write_text(''.join(f'{-1.0:12.4e} {i} {j} {2 * v:14.7e}\n' for i, j, v in rows)
                                + ''.join(f'{0.0:12.4e} {i} {j} {v:14.7e}\n' for i, j, v in rows))
    rc, path = _import(tmp_path, str(d))
    assert rc == 0
    text = path.read_text()
    assert 'strip_theory' not in text and 'panel method' not in text and 'WAMIT infinite frequency' in text
    per = _periods(turbine, load_platform(str(path), turbine))
    assert per == pytest.approx(per_s, rel=0.01)
    assert per == pytest.approx(per_s, rel=1e-6)


@pytest.mark.parametrize('edit, message', [
    (lambda d: os.unlink(d / 'NRELOffshrBsline5MW_OC3Hywind_MAP.dat'), "entry 'MooringFile': file "),
    (lambda d: _edit(d / FST, '          1   CompMooring', '          3   CompMooring'),
     "entry 'CompMooring': 3 is not supported"),
    (lambda d: _edit(d / HD, '             1   PotMod', '             2   PotMod'), "entry 'PotMod': 2 is not supported"),
    (lambda d: _edit(d / 'NRELOffshrBsline5MW_OC3Hywind_ElastoDyn.dat', '7.46633E+06   PtfmMass', 'heavy   PtfmMass'),
     "ElastoDyn.dat: entry 'PtfmMass': 'heavy' is not a number"),
    (lambda d: _edit(d / HD, '100000             0             0             0             0             0   AddBLin',
                     '100000             0             0          zero             0             0   AddBLin'),
     "entry 'AddBLin(1,4)': 'zero' is not a number"),
    # a member off the axis (inclined, here): neither the panel method's body of revolution nor fwt's hull
    (lambda d: _edit(d / HD, '    2     0.00000     0.00000   -12.00000', '    2     1.00000     0.00000   -12.00000'),
     "entry 'NMembers': member 1 is off the platform axis"),
    # the panel method: a keel below the sea bed; a member of zero diameter; the WAMIT file demanded
    (lambda d: ('--water-depth', '100'), "entry 'NMembers': member 1: keel at z = -120 m is not above the sea bed"),
    (lambda d: _edit(d / HD, '    2        6.50000        0.00010', '    2        0.00000        0.00010'),
     "entry 'NMembers': member 3: [-4, 10, 0, 0] cannot be meshed as a body of revolution"),
    (lambda d: ('--added-mass', 'wamit'), "entry 'PotFile': WAMIT file "),
])
def test_bad_deck_one_line_error_exit_2_nothing_written(tmp_path, capsys, edit, message):
    d = _copy_deck(tmp_path)
    extra = edit(d) or ()
    rc, path = _import(tmp_path, str(d), 'oc3_imported', *extra)
    err = capsys.readouterr().err.strip()
    assert rc == 2 and message in err and '\n' not in err, err
    assert not (tmp_path / 'out').exists() or not any((tmp_path / 'out').iterdir())


def test_refuses_to_write_over_an_input(tmp_path, capsys):
    d = _copy_deck(tmp_path)
    (d / 'x.yaml').write_text('keep\n')
    rc = main(['import-openfast', str(d / FST), '--out', str(d), '--name', 'x', '--added-mass', 'strip_theory'])
    assert rc == 2 and 'is an input' in capsys.readouterr().err
    assert (d / 'x.yaml').read_text() == 'keep\n'


MAP = 'NRELOffshrBsline5MW_OC3Hywind_MAP.dat'


@pytest.mark.parametrize('old, new, message', [
    # 300 m cannot span the 884.7 m from anchor to fairlead: no equilibrium short of breaking, found by the
    # model build (fwt_sim.mooring), which the importer runs before it writes the file
    ('Material   902.2 ', 'Material   300.0 ', "key 'mooring.lines[0].length': 300 m is shorter than the "
     "anchor-fairlead distance 884.73 m"),
    ('77.7066 ', '0.5 ', "key 'mooring.lines[0].mass_per_length': 0.5 kg/m floats"),
    ('384.243E6', '-5', "key 'mooring.lines[0].EA': -5 is out of range"),
])
def test_mooring_without_equilibrium_names_the_map_entry(tmp_path, capsys, old, new, message):
    """A MAP++ line fwt cannot use is refused at import: one line naming the platform key and the MAP++ file and
    section it came from (not the importer's temporary file), exit 2, nothing written."""
    d = _copy_deck(tmp_path)
    _edit(d / MAP, old, new)
    rc, path = _import(tmp_path, str(d), 'oc3_imported', '--added-mass', 'strip_theory')   # (no panel solve)
    err = capsys.readouterr().err.strip()
    assert rc == 2 and message in err and f'(from {MAP}: ' in err and '\n' not in err, err
    assert '.tmp' not in err, err
    assert not (tmp_path / 'out').exists() or not any((tmp_path / 'out').iterdir())
