"""Run-time parameter writes (issue 16.7): only the documented gains are writable. A SetParameters call
(what `ros2 param set` sends) on use_sim_time, on another declared parameter or on a name the node does not
have is refused on every node, with a reason that names the node, the parameter and the writable ones;
the gains are still set; the bag's time span stays the simulated duration (a use_sim_time switched to false
used to stamp /parameter_events with the wall clock: a 57-year bag). Real nodes in separate processes
(`fwt run`), a separate rclpy client process, the bag read back with rosbags."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time

import pytest

from ros_helpers import HERE, domain_id, write_scenario

DURATION = 40.0         # s simulated; real time x4: about 10 s of wall time for the client's calls
NS = 1_000_000_000

#: (node, parameter, value sent) that must be refused: use_sim_time everywhere, one declared
#: read-only parameter of each node, one name no node has (the scenario's dt is no node parameter)
REFUSED = [
    ('plant', 'use_sim_time', False), ('plant', 'scenario', 'default'), ('plant', 'real_time_factor', 1.0),
    ('plant', 'dt', 0.1),
    ('environment', 'use_sim_time', False), ('environment', 'lookahead', 1.0),
    ('recorder', 'use_sim_time', False), ('recorder', 'bag', '/tmp/elsewhere'),
    ('controller', 'use_sim_time', False), ('controller', 'duration', 5.0), ('controller', 'kind', 'nacelle_feedback'),
    ('controller', 'dt', 0.1),
]
ACCEPTED = [('controller', 'kp', 0.007), ('controller', 'Ti', 8.0)]


def test_only_the_gains_are_writable(tmp_path):
    """Every case of REFUSED is refused with the node, the parameter and the writable ones in the reason,
    and leaves the value as it was (use_sim_time still true); kp and Ti are set. The bag's messages lie in
    [0, 40 s] of simulated time (first at 0, last at the final step), its /parameter_events hold exactly the
    two gain changes at sim-time stamps, and a foreign node's wall-clock stamped event is written at the
    simulated time."""
    from rosbags.rosbag2 import Reader
    from fwt_ros.bag import deserialize, read_raw
    scn = write_scenario(tmp_path, duration=DURATION)
    dom = domain_id()
    p = subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', 'run', scn, '--bag', str(tmp_path / 'bag'),
                          '--domain-id', str(dom), '--quiet', '--real-time-factor', '4'],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(3.0)
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        args = [f'{n}:{k}={json.dumps(v)}' for n, k, v in REFUSED + ACCEPTED]
        c = subprocess.run([sys.executable, os.path.join(HERE, 'ros_param_set.py'), *args], env=env,
                           capture_output=True, text=True, timeout=90)
        assert c.returncode == 0, c.stdout + c.stderr
        lines = [json.loads(ln) for ln in c.stdout.splitlines()]
        res = {(d['node'], d['name']): d for d in lines if 'node' in d}
        got = next(d['get'] for d in lines if 'get' in d)
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, out + err
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    for node, name, _v in REFUSED:
        d = res[(node, name)]
        assert d['ok'] is False, d
        assert f"/{node}: parameter '{name}'" in d['reason'], d
        if node == 'controller':
            assert 'writable at run time: kp, Ti' in d['reason'], d
        else:
            assert 'no parameter writable at run time' in d['reason'], d
    assert 'always true' in res[('plant', 'use_sim_time')]['reason']
    for node, name, _v in ACCEPTED:
        assert res[(node, name)]['ok'] is True and res[(node, name)]['reason'] == ''
    for node in ('plant', 'environment', 'recorder', 'controller'):
        assert got[node]['use_sim_time'] is True, got
    assert got['plant']['scenario'].endswith('short.yaml') and got['plant']['real_time_factor'] == 4.0
    assert got['controller']['kp'] == pytest.approx(0.007) and got['controller']['Ti'] == pytest.approx(8.0)
    assert got['controller']['duration'] == DURATION and got['controller']['kind'] == 'baseline'

    with Reader(tmp_path / 'bag') as r:
        start, end = r.start_time, r.end_time
    # rosbags gives the end as one past the last stamp; the last stamp is the final step's (t = 40 s)
    assert start == 0 and end - 1 == int(DURATION * NS), (start, end)      # not 57 years
    ev = [(t, deserialize(raw, typ)) for _tp, typ, t, raw in read_raw(tmp_path / 'bag', {'/parameter_events'})]
    ours = [(t, e) for t, e in ev if e.node == '/fwt/controller']
    assert sorted(e.changed_parameters[0].name for _t, e in ours) == ['Ti', 'kp']
    assert all(0 < t < DURATION * NS for t, _e in ev)
    foreign = [(t, e) for t, e in ev if e.node == '/param_setter']
    assert len(foreign) == 1 and foreign[0][1].stamp.sec > 1_000_000_000    # wall clock, written at sim time
