"""Real-time mode: wall-clock pacing with a zero-order hold of the latest command."""
from __future__ import annotations


from fwt_ros.bag import read_bag
from ros_helpers import domain_id, write_scenario


def test_real_time_pacing_and_zero_order_hold(tmp_path):
    """10 s at real_time_factor 5 must take 2 s of wall time: not less (step k is released at
    k*dt/5 after the start, never earlier) and at most 30 % more (start of the last step late by
    scheduling on a loaded 2-core machine). The reported mean pacing error stays below half a
    period (10 ms). Every applied (pitch, torque) pair is a command the controller sent for a
    stamp <= t_k, or the initial actuator state (zero-order hold, never a value from the future)."""
    from fwt_studies.launcher import run_graph
    scn = write_scenario(tmp_path, duration=10.0)
    r = run_graph(scn, bag=str(tmp_path / 'bag'), domain_id=domain_id(), real_time_factor=5.0, progress=False,
                  log_dir=str(tmp_path / 'logs'))
    assert r.rc == 0, r.message
    res = r.result
    assert res['mode'] == 'real_time' and res['steps'] == 200
    assert 2.0 <= res['wall'] <= 2.6, res
    assert res['pacing']['mean_abs_s'] < 0.010, res['pacing']
    b = read_bag(tmp_path / 'bag')
    assert b.counts['/fwt/outputs'] == 201
    cmd_t, cmd_p, cmd_q = b.command['t'], b.command['pitch'], b.command['gen_torque']
    t, p, q = b['time'], b['blade_pitch'], b['gen_torque']
    held_initial = 0
    for k in range(t.size):
        ok = (cmd_t <= t[k] + 1e-9) & (cmd_p == p[k]) & (cmd_q == q[k])
        if not ok.any():
            assert p[k] == p[0] and q[k] == q[0], k     # still the initial actuator state
            held_initial += 1
    assert held_initial < t.size // 2
