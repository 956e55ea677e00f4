"""Fuzz findings of issue 16, items 6 and 9: inputs that had no equilibrium or were silently accepted.

One test per class, several cases each:

* no equilibrium: a platform without a restoring term (or with a negative one) gets one line naming the
  platform file, the key and the physical cause before anything is solved, not a SteadyStateError or a
  singular matrix; a steady state outside the plant's own range checks (fwt_sim.plant.range_limits) or
  below the sea bed is refused by ``fwt oppoint`` and by ``simulate``'s steady initial state, by its cause,
  not by the wind range;
* indefinite 6 x 6 mooring stiffness or linear damping: refused with the file, the key and the eigenvalue;
  a singular positive semi-definite one (a single line's rank-one stiffness) is accepted;
* ``fwt compare`` of two bags on different time grids: refused naming both time steps (no 'nan');
* a paper baseline whose group has no, a negative or a non-number tolerance: refused naming the key;
* a damaged stage.json of ``fwt paper``: recomputed with a warning, never reused, never a traceback, and
  never replaced by a partial result.
"""
from __future__ import annotations

import copy
import json
import math
import os

import numpy as np
import pytest
import yaml

from fwt_cli.main import main
from fwt_config.schema import ConfigError, config_path

CONFIG = os.path.dirname(config_path('platforms', 'spar1.yaml'))


def _platform(tmp_path, base: str, name: str, edit) -> str:
    """A copy of config/platforms/<base>.yaml changed by edit(doc), written to tmp_path/<name>.yaml."""
    with open(config_path('platforms', base + '.yaml')) as fh:
        doc = yaml.safe_load(fh)
    edit(doc)
    path = tmp_path / f'{name}.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


def _oppoint(capsys, *args) -> tuple[int, str, str]:
    rc = main(['oppoint', '--wind', '11', *args])
    out = capsys.readouterr()
    return rc, out.out, out.err


def _drop(*keys):
    def edit(d):
        for k in keys:
            d['mooring']['stiffness'].pop(k, None)
    return edit


def _set(section, **kv):
    def edit(d):
        for k, v in kv.items():
            if v is None:
                d[section].pop(k, None)
            else:
                d[section][k] = v
    return edit


def _chain(*edits):
    def edit(d):
        for e in edits:
            e(d)
    return edit


def _no_stiffness(d):
    d['mooring'].pop('stiffness')


def _oc3_cm(z):      # OC3 with its centre of mass at z and without the surge-pitch couplings K15, K24
    return _chain(_drop('K15', 'K24'), _set('mass_model', cm_z=z))


# --- 6. no equilibrium -------------------------------------------------------------------------------------
@pytest.mark.parametrize('base, edit, model, keys, cause', [
    # a spar has no hydrostatic yaw stiffness: without K66 the 9-DOF yaw has no equilibrium
    ('spar1', _drop('K66'), '9dof', ["'mooring.stiffness.K66'"], 'no yaw restoring'),
    # no mooring at all: surge, sway and yaw each named, once
    ('spar1', _no_stiffness, '9dof', ["'mooring.stiffness.K11'", "'mooring.stiffness.K22'",
                                      "'mooring.stiffness.K66'"], 'no surge restoring'),
    # the 4-DOF model has no sway or yaw: only surge is missing there
    ('spar1', _no_stiffness, '4dof', ["'mooring.stiffness.K11'"], 'no surge restoring'),
    ('spar2', _drop('K11', 'K22'), '9dof', ["'mooring.stiffness.K11'", "'mooring.stiffness.K22'"],
     'no sway restoring'),
    # centre of mass above the metacentre: negative pitch (and roll) restoring, the platform capsizes
    ('oc3_hywind', _oc3_cm(-69.6), '4dof', ["'mass_model'", "'mooring.stiffness.K55'"], 'negative pitch restoring'),
    ('oc3_hywind', _oc3_cm(-69.6), '9dof', ["'mooring.stiffness.K44'", "'mooring.stiffness.K55'"],
     'negative roll restoring'),
    # positive diagonal, but the surge-pitch coupling K15 outweighs a soft pitch: no stable equilibrium
    ('oc3_hywind', _set('mass_model', cm_z=-72.0), '4dof', ["'mooring.stiffness.K55'", "'mooring.stiffness.K11'"],
     'not positive definite'),
])
def test_no_restoring_is_named_before_solving(tmp_path, capsys, base, edit, model, keys, cause):
    """On main: an uncaught SteadyStateError or LinAlgError (singular matrix), or a printed 'steady state'
    with thousands of degrees of yaw. Now one line, status 2, the platform file, each key, the cause."""
    path = _platform(tmp_path, base, 'p', edit)
    rc, out, err = _oppoint(capsys, '--platform', path, '--model', model)
    assert rc == 2 and out == '' and err.count('\n') == 1, err
    assert path in err and cause in err, err
    for k in keys:
        assert k in err, (k, err)
    assert 'operating range' not in err and '--wind' not in err      # the platform's fault, not the wind's
    if model == '4dof':
        assert 'K22' not in err and 'K66' not in err and 'roll' not in err


def _shallow_turbine(tmp_path, depth: float) -> str:
    """config/turbine/nrel5mw.yaml with another water depth (its rotor table by absolute path)."""
    src = config_path('turbine', 'nrel5mw.yaml')
    with open(src) as fh:
        doc = yaml.safe_load(fh)
    doc['environment']['water_depth'] = depth
    doc['rotor']['table'] = os.path.join(os.path.dirname(src), doc['rotor']['table'])
    path = tmp_path / 'shallow.yaml'
    path.write_text(yaml.safe_dump(doc))
    return str(path)


@pytest.mark.parametrize('edit, model, shallow, what', [
    # weight 15,000 t against 7,500 t of buoyancy: heave -214 m, beyond the plant's |heave| <= draft/2 = 60 m
    (_set('mass_model', mass=1.5e7), '9dof', False, 'platform heave'),
    # a mooring pretension of 1 GN: heave about -2,900 m
    (_set('mooring', vertical_pretension=1.0e9), '9dof', False, 'platform heave'),
    # 8,880 t: heave -40 m is inside the plant's 60 m, but in 150 m of water the 120 m keel is at -160 m
    (_set('mass_model', mass=8.88e6), '9dof', True, 'below the sea bed'),
    # a centre of mass 20 m higher (pitch restoring 4e7 N m/rad): the thrust tilts it beyond 1.2 rad
    (_oc3_cm(-70.1), '4dof', False, 'platform pitch'),
    (_oc3_cm(-70.1), '9dof', False, 'platform pitch'),
])
def test_impossible_steady_state_is_refused(tmp_path, capsys, edit, model, shallow, what):
    """On main ``fwt oppoint`` printed these steady states (a keel below the sea bed, heave of kilometres) that
    ``simulate`` then stopped at on its first step; now both refuse them by their cause, with the limit of the
    plant's range check (fwt_sim.plant.range_limits: the same numbers, not a copy)."""
    path = _platform(tmp_path, 'oc3_hywind', 'p', edit)
    turbine = ['--turbine', _shallow_turbine(tmp_path, 150.0)] if shallow else []
    rc, out, err = _oppoint(capsys, '--platform', path, '--model', model, *turbine)
    assert rc == 2 and out == '' and err.count('\n') == 1, (out, err)
    assert path in err and what in err and "'mass_model'" in err, err

    # the same cause from simulate's steady initial state, not "give a wind in the operating range"
    from fwt_compose.simulate import initial_state
    from fwt_controller.baseline import BaselineController, load_controller_params
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.plant import range_limits
    from fwt_sim.turbine import load_turbine
    turb = load_turbine(turbine[1] if shallow else 'nrel5mw')
    m = build_model(turb, load_platform(path, turb), model=model)
    ctrl = BaselineController(load_controller_params(config_path('controller', 'nrel5mw_oc3.yaml')))
    with pytest.raises(ConfigError) as exc:
        initial_state(m, ctrl, 11.0, 'steady', "s.yaml: key 'wind'")
    msg = str(exc.value)
    assert what in msg and path in msg and "s.yaml: key 'wind'" in msg and 'operating range' not in msg, msg
    if not shallow:     # the limit quoted is the plant's own
        lim = {lab: lim for _, lim, lab in range_limits(m)}[what]
        assert f'<= {lim:.4g}' in msg, msg


def test_shipped_platforms_still_have_their_steady_state(capsys):
    """The checks pass every shipped platform in both models (the restoring of each is positive)."""
    from fwt_sim.model import build_model
    from fwt_sim.oppoint import check_restoring
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    turb = load_turbine('nrel5mw')
    for name in ('spar1', 'spar2', 'spar3', 'oc3_hywind'):
        for model in ('4dof', '9dof'):
            check_restoring(build_model(turb, load_platform(name, turb), model=model))
    rc, out, err = _oppoint(capsys, '--platform', 'spar1', '--model', '9dof')
    assert rc == 0 and 'platform yaw' in out, err


# --- 9. indefinite mooring stiffness and linear damping ----------------------------------------------------
def _entries(section, sub, **kv):
    def edit(d):
        d[section][sub].update(kv)
    return edit


@pytest.mark.parametrize('edit, key, needle', [
    # surge-pitch coupling beyond sqrt(K11 K55) = 3.6e6 N/rad
    (_entries('mooring', 'stiffness', K15=-1e8), "'mooring.stiffness'", 'eigenvalue'),
    # sway-roll coupling likewise
    (_entries('mooring', 'stiffness', K24=5e6), "'mooring.stiffness'", 'eigenvalue'),
    # a coupling on a row whose diagonal is zero: indefinite whatever its size
    (_entries('mooring', 'stiffness', K11=0.0), "'mooring.stiffness.K15'", 'K11 = 0'),
    (_chain(_drop('K33'), _entries('mooring', 'stiffness', K36=1.0)), "'mooring.stiffness.K36'", 'K33 = 0'),
    # surge-sway damping coupling 2e5 against B11 = B22 = 1e5 N/(m/s): eigenvalue -1e5 (-1 scaled)
    (_entries('hydrodynamics', 'linear_damping', B12=2e5), "'hydrodynamics.linear_damping'", 'eigenvalue -1'),
    (_entries('hydrodynamics', 'linear_damping', B15=1e7), "'hydrodynamics.linear_damping.B15'", 'B55 = 0'),
    (_entries('hydrodynamics', 'linear_damping', B36=1e7, B33=1e5, B66=1e5),
     "'hydrodynamics.linear_damping'", 'heave and yaw'),
])
def test_indefinite_matrices_are_refused(tmp_path, edit, key, needle):
    """On main these loaded without a word (a mooring that pushes the platform away, a damper that feeds
    energy in). The tolerance: eigenvalues of the matrix scaled to a unit diagonal >= -1e-4 max|lambda|."""
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    path = _platform(tmp_path, 'oc3_hywind', 'p', edit)
    with pytest.raises(ConfigError) as exc:
        load_platform(path, load_turbine('nrel5mw'))
    msg = str(exc.value)
    assert msg.startswith(path + ': key ' + key) and needle in msg and 'semi-definite' in msg, msg


def test_semidefinite_matrices_are_accepted(tmp_path):
    """A singular PSD stiffness, a single line's rank-one k v v^T with v = (1, 0, 0, 0, -50, 0) (surge at
    50 m below the reference) written to 5 significant digits, is accepted; so is a zero matrix."""
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    k = 41183.0
    rank1 = _entries('mooring', 'stiffness', K11=k, K15=float(f'{-50 * k:.5g}'), K55=float(f'{2500 * k:.5g}'),
                     K24=0.0, K22=k, K44=float(f'{2500 * k:.5g}'))
    turb = load_turbine('nrel5mw')

    def rank1_both(d):
        rank1(d)
        d['mooring']['stiffness']['K24'] = float(f'{50 * k:.5g}')
    for edit in (rank1_both, _set('hydrodynamics', linear_damping={'reference_z': 0.0})):
        p = load_platform(_platform(tmp_path, 'oc3_hywind', 'ok', edit), turb)
        assert np.min(np.linalg.eigvalsh(p.mooring_matrix)) > -1e-4 * np.max(np.abs(p.mooring_matrix))


# --- 9. fwt compare of bags on different grids ------------------------------------------------------------
CHANNELS = ('time', 'wind', 'rotor_speed', 'blade_pitch', 'gen_power', 'pitch', 'tower_top', 'tower_base_moment')


def _bag(path, dt: float, duration: float = 40.0, t0: float = 0.0):
    """A small fwt bag: /fwt/outputs(+names) and /fwt/wind every dt from t0 (rosbags' Writer, real CDR)."""
    from rosbags.rosbag2 import StoragePlugin, Writer
    from fwt_ros.bag import typestore
    ts = typestore()
    V3, Hd, Tm = ts.types['geometry_msgs/msg/Vector3Stamped'], ts.types['std_msgs/msg/Header'], \
        ts.types['builtin_interfaces/msg/Time']
    F64, Lay, Str = ts.types['std_msgs/msg/Float64MultiArray'], ts.types['std_msgs/msg/MultiArrayLayout'], \
        ts.types['std_msgs/msg/String']
    w = Writer(path, version=9, storage_plugin=StoragePlugin.MCAP)
    w.open()
    cw = w.add_connection('/fwt/wind', 'geometry_msgs/msg/Vector3Stamped', typestore=ts)
    co = w.add_connection('/fwt/outputs', 'std_msgs/msg/Float64MultiArray', typestore=ts)
    cn = w.add_connection('/fwt/outputs/names', 'std_msgs/msg/String', typestore=ts)
    w.write(cn, 0, ts.serialize_cdr(Str(data=','.join(f'{c}[-]' for c in CHANNELS)), 'std_msgs/msg/String'))
    for k in range(int(round(duration / dt)) + 1):
        t = int(round((t0 + k * dt) * 1e9))
        ts_ = t / 1e9
        hd = Hd(stamp=Tm(sec=t // 10**9, nanosec=t % 10**9), frame_id='world')
        w.write(cw, t, ts.serialize_cdr(V3(header=hd, vector=ts.types['geometry_msgs/msg/Vector3'](
            x=16.0, y=0.0, z=0.0)), 'geometry_msgs/msg/Vector3Stamped'))
        row = [ts_, 16.0, 1.2 + 0.01 * math.sin(0.5 * ts_), 0.0, 5e6, 0.01 * math.sin(0.2 * ts_),
               0.3 * math.sin(0.3 * ts_), 1e8 * math.sin(0.3 * ts_)]
        w.write(co, t, ts.serialize_cdr(F64(layout=Lay(dim=[], data_offset=0), data=np.array(row)),
                                        'std_msgs/msg/Float64MultiArray'))
    w.close()
    return str(path)


@pytest.mark.parametrize('dt_a, dt_b', [(0.05, 0.1), (0.1, 0.05), (0.05, 0.025), (0.05, 0.0501)])
def test_compare_refuses_bags_on_different_grids(tmp_path, capsys, dt_a, dt_b):
    """On main: a table of 'nan m/s' and 'nan%' with status 0. Now status 2 and one line with both dt."""
    a, b = _bag(tmp_path / 'a', dt_a), _bag(tmp_path / 'b', dt_b)
    rc = main(['compare', a, b, '--no-plot'])
    out = capsys.readouterr()
    assert rc == 2 and out.out == '' and out.err.count('\n') == 1, out
    assert f'{a}: time step {dt_a:.9g} s' in out.err and f'{b}: time step {dt_b:.9g} s' in out.err, out.err


def test_compare_on_one_grid_prints_no_nan(tmp_path, capsys):
    """Same dt, a blade pitch of 0 in both (0/0): '0.0%', not 'nan%'; a later start: said, not 'nan m/s'."""
    a, b, c = _bag(tmp_path / 'a', 0.05), _bag(tmp_path / 'b', 0.05), _bag(tmp_path / 'c', 0.05, t0=0.5)
    assert main(['compare', a, b, '--no-plot']) == 0
    out = capsys.readouterr().out
    assert 'nan' not in out.lower() and 'same disturbance: yes' in out, out
    assert main(['compare', a, c, '--no-plot']) == 0
    out = capsys.readouterr().out
    assert 'nan' not in out.lower() and 'different times' in out, out


# --- 9. paper baseline tolerances -------------------------------------------------------------------------
@pytest.mark.parametrize('tol, key', [
    ({}, "'tolerances.modes'"),                           # no tolerance for the group: was 0 in silence
    ({'modes': {'why': 'no number'}}, "'tolerances.modes.rel'"),
    ({'modes': {'rel': -1e-6}}, "'tolerances.modes.rel'"),  # negative: every number "moved"
    ({'modes': {'rel': float('nan')}}, "'tolerances.modes.rel'"),
    ({'modes': {'rel': 'tight'}}, "'tolerances.modes.rel'"),
    ({'modes': {'rel': True}}, "'tolerances.modes.rel'"),
    ({'modes': {'rel': 2.0}}, "'tolerances.modes.rel'"),    # > 100 %: a sign flip would pass
    ({'modes': None}, "'tolerances.modes'"),
])
def test_baseline_needs_a_tolerance_per_group(tmp_path, tol, key):
    from fwt_studies import paper_baseline
    path = tmp_path / 'b.yaml'
    path.write_text(yaml.safe_dump({'tolerances': tol, 'values': {'modes': {'a': 1.0}}}))
    with pytest.raises(ConfigError) as exc:
        paper_baseline.read_baseline(str(path))
    msg = str(exc.value)
    assert msg.startswith(f'{path}: key {key}') and '[0, 1]' in msg, msg
    with pytest.raises(ConfigError):        # also when compare() gets such a document directly
        paper_baseline.compare({'modes': {'a': 1.0}}, {'tolerances': tol, 'values': {'modes': {'a': 1.0}}})


def test_baseline_values_must_be_numbers(tmp_path):
    from fwt_studies import paper_baseline
    for vals, key in (({'modes': {'a': 'x'}}, "'values.modes.a'"), ({'modes': [1.0]}, "'values.modes'"),
                      ({'modes': {'a': None}}, "'values.modes.a'")):
        path = tmp_path / 'b.yaml'
        path.write_text(yaml.safe_dump({'tolerances': {'modes': {'rel': 1e-6}}, 'values': vals}))
        with pytest.raises(ConfigError, match=f'^{path}: key {key}'):
            paper_baseline.read_baseline(str(path))
    ok = paper_baseline.read_baseline()      # the shipped one passes
    assert set(ok['values']) <= set(ok['tolerances'])


# --- 9. damaged stage results of fwt paper ----------------------------------------------------------------
def _edit_json(change):
    def damage(raw: bytes) -> bytes:
        doc = json.loads(raw)
        change(doc)
        return json.dumps(doc).encode()
    return damage


def _set_number(doc):
    doc['data']['x'][1] = 2.5          # an edited result, the checksum left as it was


DAMAGES = {
    'truncated': lambda raw: raw[:len(raw) // 2],
    'empty': lambda raw: b'',
    'binary': lambda raw: bytes(range(256)) * 4,
    'a JSON list': lambda raw: b'[1, 2, 3]',
    'a JSON string': lambda raw: b'"stage"',
    'number edited': _edit_json(_set_number),
    'data dropped': _edit_json(lambda d: d.pop('data')),
    'data null': _edit_json(lambda d: d.update(data=None)),
    'no checksum': _edit_json(lambda d: d.pop('data_sha256')),
    'other stage': _edit_json(lambda d: d.update(stage='t')),
    'wall time text': _edit_json(lambda d: d.update(wall_time='fast')),
    'inputs hash a number': _edit_json(lambda d: d.update(inputs_sha256=7)),
}


@pytest.mark.parametrize('damage', sorted(DAMAGES))
def test_damaged_stage_is_recomputed_not_reused(tmp_path, damage):
    """On main an edited stage.json (same inputs hash) was reused as the stage's result, a JSON list gave an
    AttributeError traceback. Now: a warning naming the file, the stage computed again, a valid file after;
    an interrupted recomputation leaves the damaged file as it was (never a partial one in its place)."""
    import io
    from fwt_studies.paper import Chain, load_paper_study
    cfg = load_paper_study('paper')
    calls = []

    def fn(d):
        calls.append(d)
        return {'x': [1.0, 2.0, float(len(calls))]}
    assert Chain(cfg, str(tmp_path), progress=False).run('s', {'a': 1}, fn) == {'x': [1.0, 2.0, 1.0]}
    done = tmp_path / 'stages' / 's' / 'stage.json'
    bad = DAMAGES[damage](done.read_bytes())
    done.write_bytes(bad)

    def boom(d):
        raise KeyboardInterrupt
    err = io.StringIO()
    with pytest.raises(KeyboardInterrupt):
        Chain(cfg, str(tmp_path), progress=False, stream=err).run('s', {'a': 1}, boom)
    assert done.read_bytes() == bad and f'{done} is not a valid stage result' in err.getvalue()

    err = io.StringIO()
    got = Chain(cfg, str(tmp_path), progress=False, stream=err).run('s', {'a': 1}, fn)
    assert got == {'x': [1.0, 2.0, 2.0]} and len(calls) == 2, got          # computed, not the damaged one
    assert 'warning' in err.getvalue() and str(done) in err.getvalue() and 'Traceback' not in err.getvalue()
    from fwt_studies.paper import read_stage
    st, why = read_stage(str(done), 's', json.loads(done.read_text())['inputs_sha256'])
    assert st is not None and why == '' and st['data'] == got
    # and the good file is reused in silence
    err = io.StringIO()
    assert Chain(cfg, str(tmp_path), progress=False, stream=err).run('s', {'a': 1}, fn) == got
    assert len(calls) == 2 and err.getvalue() == ''
