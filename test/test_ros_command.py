"""The /fwt/command shape rule (issue 16.9, docs/interfaces.md): `name` lists blade_pitch and generator once
each, `position` and `effort` have one entry per name, `velocity` one per name or none, every entry is finite.
A command that breaks it stops the run like a NaN pitch does: the plant's final status is `error`, naming
/fwt/command, the stamp and the field. Before, the plant applied such commands (the entries it reads were
there) and the run went on to `done`. A real rogue rclpy controller (test/ros_rogue_controller.py, written
from docs/interfaces.md alone), the bag read back with rosbags."""
from __future__ import annotations

import pytest

from fwt_ros.bag import read_bag
from ros_helpers import domain_id, rogue_cmd, write_scenario

K_BAD = 30          # the first malformed command answers step 30 (t = 1.5 s)


@pytest.mark.parametrize('mode, field', [
    ('short', "field position has 1 entries for 2 names ['blade_pitch', 'generator']"),
    ('noeffort', "field effort has 1 entries for 2 names ['generator', 'blade_pitch']"),
    ('dup', "field name must list 'blade_pitch' and 'generator' once each; got ['blade_pitch', 'generator', "
            "'blade_pitch']"),
    ('nanother', 'field position[generator] = nan is not a finite number'),
    ('velnan', 'field velocity[blade_pitch] = nan is not a finite number'),
    ('vellen', 'field velocity has 1 entries for 2 names'),
])
def test_malformed_command_stops_the_run(tmp_path, mode, field):
    """Each malformed shape from step 30 on: fwt run fails (exit 1) with the plant's error naming /fwt/command,
    the stamp t = 1.500 s and the field; the bag's final status says the same; the 30 good steps are
    recorded and applied (pitch 0.2 rad exactly: nothing of the bad command reached the plant)."""
    import numpy as np
    from fwt_studies.launcher import run_graph
    scn = write_scenario(tmp_path, duration=5.0)
    r = run_graph(scn, bag=str(tmp_path / 'bag'), domain_id=domain_id(), progress=False,
                  log_dir=str(tmp_path / 'logs'), controller_cmd=rogue_cmd(mode, K_BAD))
    assert r.rc == 1 and r.state == 'error', r.message
    assert '/fwt/command stamped t = 1.500 s: ' + field in r.message, r.message
    b = read_bag(tmp_path / 'bag')
    assert b.final_status['state'] == 'error' and field in b.final_status['message']
    assert b.counts['/fwt/outputs'] == K_BAD
    assert b.outputs['time'][-1] == pytest.approx((K_BAD - 1) * 0.05, abs=1e-12)
    assert np.max(np.abs(b['blade_pitch'][1:] - 0.2)) == 0.0
