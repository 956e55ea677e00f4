"""The node graph runs the 9-DOF model: lockstep over real DDS (separate processes) equals the in-process run.

As test/test_ros_graph.py for the 4-DOF model: each run uses its own ROS_DOMAIN_ID and LOCALHOST
discovery (ros_helpers.domain_id).  The plant node runs the same float64 operations in the same
order as fwt_compose.simulate.run and float64 crosses the messages unchanged, so every channel must agree
to 1e-9 (in practice bit for bit).  The scenario has Table 3 waves from 30 deg, so that every
coordinate moves and the wave vector (heading, strip kinematics, keel pressure) is exercised.
"""
from __future__ import annotations

import numpy as np
import pytest

from fwt_ros.bag import read_bag
from fwt_compose.scenario import load_scenario
from fwt_compose.simulate import run
from ros_helpers import domain_id, write_scenario

TOL = 1e-9
NINE = {'variant': {'model': '9dof'}}     # what fwt run --model 9dof overrides


@pytest.fixture(scope='module')
def graph9(tmp_path_factory):
    from fwt_studies.launcher import run_graph
    d = tmp_path_factory.mktemp('graph9')
    scn = write_scenario(d, name='nine', duration=20.0,
                         extra='variant: {model: 9dof}\n'
                               'waves: {type: jonswap, Hs: 4.3, Tp: 13.5, seed: 2, depth: 320, heading: 0.5236}\n')
    bag = d / 'bag9'
    # fwt run --model 9dof on top (every node takes the 'model' parameter: their scenario digests still agree)
    r = run_graph(scn, bag=str(bag), domain_id=domain_id(), progress=False, log_dir=str(bag) + '.logs', model='9dof')
    assert r.rc == 0, (r.message, r.logs and {k: open(v).read()[-2000:] for k, v in r.logs.items()})
    return {'scn': scn, 'bag': bag}


def test_9dof_graph_matches_in_process_run(graph9):
    """Every channel of the 9-DOF model (the 4-DOF ones and sway, heave, roll, yaw, side-side, the
    side-side moment, the keel Froude-Krylov force) equals the in-process run to 1e-9; /fwt/state
    names the nine coordinates and carries q and q̇ of each; every step topic has one message per
    control step."""
    b = read_bag(graph9['bag'])
    ref = run(load_scenario(graph9['scn'], NINE))
    n1 = ref.data.shape[0]
    assert n1 == 401
    assert list(b.outputs) == ref.names and len(ref.names) == 38
    for i, name in enumerate(ref.names):
        assert np.max(np.abs(b.outputs[name] - ref.data[:, i])) <= TOL, name
    assert b.state['names'] == ['platform_surge', 'platform_sway', 'platform_heave', 'platform_roll',
                                'platform_pitch', 'platform_yaw', 'tower_top_fore_aft', 'tower_top_side_side',
                                'rotor_azimuth']
    assert b.state['q'].shape == (n1, 9)
    for j, ch in enumerate(('surge', 'sway', 'heave', 'roll', 'pitch', 'yaw', 'tower_top', 'tower_top_ss',
                            'azimuth')):
        assert np.max(np.abs(b.state['q'][:, j] - ref[ch])) <= TOL, ch
    for j, ch in enumerate(('surge_velocity', 'sway_velocity', 'heave_velocity', 'roll_velocity',
                            'pitch_velocity', 'yaw_velocity', 'tower_top_velocity', 'tower_top_ss_velocity',
                            'rotor_speed')):
        assert np.max(np.abs(b.state['qd'][:, j] - ref[ch])) <= TOL, ch
    for topic in ('/fwt/measurement', '/fwt/command', '/fwt/state', '/fwt/outputs'):
        assert b.counts[topic] == n1, topic
    # the waves from 30 deg move every coordinate (not a trivially planar run)
    for ch in ('sway', 'roll', 'yaw', 'tower_top_ss', 'heave'):
        assert np.ptp(ref[ch]) > 0.0, ch
    assert np.ptp(ref['keel_fk_force']) > 1e4
    assert b.final_status['state'] == 'done'
    assert b.counts['/fwt/sea_state'] == 1 and b.counts['/fwt/wave_elevation'] == n1   # from the environment


def test_9dof_outputs_equal_the_measurement(graph9):
    """Issue 20.6: /fwt/outputs tower_top_abs and nacelle_velocity equal /fwt/measurement's nacelle
    displacement and velocity bit for bit (one kinematics computation for both; they were one float step
    apart); the run's scenario on /fwt/scenario has the 9-DOF model."""
    b = read_bag(graph9['bag'])
    assert np.array_equal(b['tower_top_abs'], b.measurement['nacelle_displacement'])
    assert np.array_equal(b['nacelle_velocity'], b.measurement['nacelle_velocity'])
    import json
    from fwt_ros import cdr
    from fwt_ros.bag import read_raw
    (raw,) = [r[3] for r in read_raw(graph9['bag'], {'/fwt/scenario'})]
    assert json.loads(cdr.read_string(raw))['scenario']['variant']['model'] == '9dof'


def test_9dof_bag_has_the_moving_scene(graph9):
    """The 3-D view of the 9-DOF run (every coordinate moves: sway, heave, roll, yaw, side-side too): /tf,
    /tf_static, /fwt/platform_pose and /fwt/markers place every frame and part where the model's kinematics put
    them at each recorded state, to 1e-9 m (test/scene_check.py)."""
    from scene_check import check_scene
    assert check_scene(graph9['bag'], graph9['scn']) == 401
