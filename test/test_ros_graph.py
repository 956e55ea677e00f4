"""Node graph over real DDS on loopback (separate processes) versus the in-process run.

Every run uses its own ROS_DOMAIN_ID and LOCALHOST discovery (ros_helpers.domain_id).
Tolerances: the graph runs the same float64 operations in the same order as
fwt_compose.simulate.run and float64 crosses the messages unchanged, so the trajectories
must agree to 1e-9 (the issue's bound; in practice they are bit-identical).
"""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from fwt_ros.bag import read_bag
from fwt_compose.scenario import load_scenario
from fwt_compose.simulate import run
from ros_helpers import domain_id, write_scenario

TOL = 1e-9
STEP_TOPICS = ('/clock', '/fwt/wind', '/fwt/measurement', '/fwt/command', '/fwt/state', '/fwt/outputs',
               '/fwt/rotor_loads', '/fwt/tower_base_loads')


def _graph(scn_path, bag, **kw):
    from fwt_studies.launcher import run_graph
    r = run_graph(scn_path, bag=str(bag), domain_id=domain_id(), progress=False,
                  log_dir=str(bag) + '.logs', **kw)
    assert r.rc == 0, (r.message, r.logs and {k: open(v).read()[-2000:] for k, v in r.logs.items()})
    return r


def _max_diff(bag_outputs, result):
    return max(float(np.max(np.abs(bag_outputs[name] - result.data[:, i]))) for i, name in enumerate(result.names))


@pytest.fixture(scope='module')
def work(tmp_path_factory):
    d = tmp_path_factory.mktemp('graph')
    scn = write_scenario(d, duration=20.0)
    bag_a = d / 'baseline'
    _graph(scn, bag_a)
    return {'dir': d, 'scn': scn, 'bag_a': bag_a}


def test_graph_matches_in_process_run(work):
    """Every channel of the graph run equals fwt_compose.simulate.run to 1e-9; every step topic holds
    one message per control step (n + 1 = 401), none lost, none duplicated."""
    b = read_bag(work['bag_a'])
    ref = run(load_scenario(work['scn']))
    n1 = ref.data.shape[0]
    assert n1 == 401
    for topic in STEP_TOPICS:
        assert b.counts[topic] == n1, topic
    assert _max_diff(b.outputs, ref) <= TOL
    assert b.final_status['state'] == 'done' and b.final_status['k'] == 400


def test_bag_round_trip_fields(work):
    """The decoded fields of every topic are the physical quantities of the in-process run:
    wind samples are the scenario's (bit-identical), commands are the applied actuator values,
    state/loads/measurement equal the corresponding output channels (exact float64 copies)."""
    from fwt_compose.scenario import build_wind
    scn = load_scenario(work['scn'])
    b = read_bag(work['bag_a'])
    ref = run(scn)
    times = np.arange(401) * scn.dt
    # stamps are integer nanoseconds: the sample times agree to the 1 ns stamp resolution
    assert np.max(np.abs(b.wind[0] - b.outputs['time'])) <= 1e-9
    assert np.array_equal(b.wind[1], build_wind(scn).speed(times))
    assert np.max(np.abs(b.command['pitch'] - ref['blade_pitch'])) <= TOL
    assert np.max(np.abs(b.command['gen_torque'] - ref['gen_torque'])) <= TOL
    for i, ch in enumerate(('surge', 'pitch', 'tower_top', 'azimuth')):
        assert np.max(np.abs(b.state['q'][:, i] - ref[ch])) <= TOL
    for i, ch in enumerate(('surge_velocity', 'pitch_velocity', 'tower_top_velocity', 'rotor_speed')):
        assert np.max(np.abs(b.state['qd'][:, i] - ref[ch])) <= TOL
    assert np.max(np.abs(b.loads['thrust'] - ref['thrust'])) <= TOL
    assert np.max(np.abs(b.loads['tower_base_moment'] - ref['tower_base_moment'])) <= TOL
    assert np.max(np.abs(b.measurement['gen_speed'] - ref['gen_speed'])) <= TOL
    assert np.max(np.abs(b.measurement['nacelle_velocity'] - ref['nacelle_velocity'])) <= TOL
    assert np.max(np.abs(b.measurement['nacelle_displacement'] - ref['tower_top_abs'])) <= TOL
    # the pitch a measurement reports is the one applied during the previous interval
    assert np.max(np.abs(b.measurement['pitch'][1:] - ref['blade_pitch'][:-1])) <= TOL
    assert np.max(np.abs(b.clock - b.outputs['time'])) <= 1e-9


def test_repeatable_and_sqlite3(work):
    """A second run (sqlite3 storage this time) gives bit-identical trajectories."""
    bag = work['dir'] / 'baseline_sqlite'
    _graph(work['scn'], bag, storage='sqlite3')
    assert any(f.endswith('.db3') for f in os.listdir(bag))
    a, b = read_bag(work['bag_a']), read_bag(bag)
    for name in a.outputs:
        assert np.array_equal(a.outputs[name], b.outputs[name]), name


def test_swap_and_replay(work):
    """Nacelle-feedback controller on the wind replayed from the baseline bag: the disturbance is
    bit-identical, the trajectories follow the in-process nacelle-feedback run to 1e-9, and differ
    from the baseline (its extra pitch term k_nv * nacelle velocity is of order 1e-4 rad here)."""
    bag_b = work['dir'] / 'nacelle'
    _graph(work['scn'], bag_b, controller='nacelle_feedback', replay_wind=str(work['bag_a']))
    a, b = read_bag(work['bag_a']), read_bag(bag_b)
    assert np.array_equal(a.wind[0], b.wind[0]) and np.array_equal(a.wind[1], b.wind[1])
    ref_b = run(load_scenario(work['scn'], {'controller': {'kind': 'nacelle_feedback'}}))
    assert _max_diff(b.outputs, ref_b) <= TOL
    dpitch = np.max(np.abs(a['blade_pitch'] - b['blade_pitch']))
    assert dpitch > 1e-5, dpitch
    # CLI: compare and analyze read the bags without ROS
    env = dict(os.environ)
    out = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'compare', str(work['bag_a']), str(bag_b),
                          '--out', str(work['dir'] / 'cmp')], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    assert 'same disturbance: yes (401 wind samples identical)' in out.stdout
    assert 'rotor_speed_variance' in out.stdout
    for png in ('timeseries.png', 'psd.png'):
        assert os.path.getsize(work['dir'] / 'cmp' / png) > 10_000


def test_analyze_cli(work):
    """fwt analyze prints the statistics; the rotor-speed variance it reports equals numpy's
    variance of the recorded rotor speed (same samples, relative 1e-12 for formatting-free JSON)."""
    import json
    out = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'analyze', str(work['bag_a']), '--json',
                          '--out', str(work['dir'] / 'an')], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    d = json.loads(out.stdout)
    ref = run(load_scenario(work['scn']))
    assert d['key_figures']['rotor_speed_variance'] == pytest.approx(np.var(ref['rotor_speed']), rel=1e-12)
    assert d['statistics']['tower_top']['max'] == pytest.approx(ref['tower_top'].max(), rel=1e-12)
    assert 'rclpy' not in subprocess.run(
        [sys.executable, '-c', 'import sys; from fwt_ros.bag import read_bag; '
         f'read_bag({str(work["bag_a"])!r}); print(" ".join(sys.modules))'],
        capture_output=True, text=True, timeout=60).stdout.split()
    for png in ('timeseries.png', 'psd.png'):
        assert os.path.getsize(work['dir'] / 'an' / png) > 10_000


def test_fwt_run_cli_default_scenario(tmp_path):
    """`fwt run` with no scenario runs the built-in default (spar 1, 16 m/s; shortened to 2 s here with
    --duration): exit 0, a summary with 40 of 40 steps, and a bag whose outputs equal the in-process
    run of the same scenario to 1e-9."""
    bag = tmp_path / 'bag'
    out = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'run', '--duration', '2', '--quiet', '--bag', str(bag),
                          '--domain-id', str(domain_id())], capture_output=True, text=True, timeout=180)
    assert out.returncode == 0, out.stdout + out.stderr
    assert 'run: done' in out.stdout and '40 of 40 steps' in out.stdout and 'messages (mcap)' in out.stdout
    ref = run(load_scenario('default', {'duration': 2.0}))
    assert _max_diff(read_bag(bag).outputs, ref) <= TOL


def test_graph_with_waves_matches_in_process_run(work, tmp_path):
    """With an irregular sea the plant node evaluates the same wave kinematics at its hull strips
    (same sea state and seed as the in-process run), so the graph still equals the in-process run
    to 1e-9. The wind is replayed (--replay-wind) from the baseline bag (the same step wind, recorded
    without waves): the player publishes the scenario's elevation and latched sea state too, one per step
    (issue 20.6; test/test_ros_9dof.py checks the environment's)."""
    scn = write_scenario(tmp_path, name='sea', duration=10.0,
                         extra='waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 2, depth: 320.0}')
    bag = tmp_path / 'bag'
    _graph(scn, bag, replay_wind=str(work['bag_a']))
    b = read_bag(bag)
    ref = run(load_scenario(scn))
    assert _max_diff(b.outputs, ref) <= TOL
    assert np.std(ref['pitch']) > 0 and b.counts['/fwt/sea_state'] == 1
    assert b.counts['/fwt/wave_elevation'] >= ref.data.shape[0]
