"""Faults: a controller that dies or never answers, bad command values, bad parameters, signals,
a SIGKILLed recorder. In every case the bag reads back and holds everything up to the fault,
and that prefix equals the in-process run (1e-9, as in test_ros_graph)."""
from __future__ import annotations

import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from fwt_ros.bag import BagError, read_bag, recover_bag
from fwt_compose.scenario import load_scenario
from ros_helpers import (domain_id, read, remove_domain_port_files, rogue_cmd, shm_existing, shm_of, start_node,
                         stop_all, write_scenario)

TOL = 1e-9


def _graph(tmp_path, bag, **kw):
    from fwt_studies.launcher import run_graph
    return run_graph(kw.pop('scn'), bag=str(bag), domain_id=domain_id(), progress=False,
                     log_dir=str(tmp_path / 'logs'), **kw)


def test_controller_dies(tmp_path):
    """The controller answers 50 steps and exits: the plant stops after command_timeout (1.5 s) with an
    error naming /fwt/command and t = 2.5 s; the bag holds the 50 answered steps."""
    scn = write_scenario(tmp_path, duration=20.0)
    r = _graph(tmp_path, tmp_path / 'bag', scn=scn, controller_cmd=rogue_cmd('die', 50), command_timeout=1.5)
    assert r.rc == 1 and r.state == 'error', r.message
    assert '/fwt/command' in r.message and 't = 2.500 s' in r.message and '1.5 s' in r.message
    b = read_bag(tmp_path / 'bag')
    assert b.counts['/fwt/outputs'] == 50 and b.counts['/fwt/command'] == 50
    assert b.final_status['state'] == 'error' and '/fwt/command' in b.final_status['message']
    assert np.max(np.abs(b['blade_pitch'] - 0.2)) == 0.0      # the rogue's constant command was applied


def test_controller_never_answers(tmp_path):
    """A controller that subscribes but never publishes: the run stops at t = 0 naming /fwt/command."""
    scn = write_scenario(tmp_path, duration=5.0)
    r = _graph(tmp_path, tmp_path / 'bag', scn=scn, controller_cmd=rogue_cmd('silent', 0), command_timeout=1.0)
    assert r.rc == 1 and '/fwt/command' in r.message and 't = 0.000 s' in r.message
    b = read_bag(tmp_path / 'bag')
    assert b.counts['/fwt/outputs'] == 0 and b.counts['/fwt/measurement'] == 1
    assert b.final_status['state'] == 'error'


@pytest.mark.parametrize('mode, field, rng', [
    ('nan', 'position[blade_pitch] = nan rad', '[-1.5708, 1.5708] rad'),
    ('torque', 'effort[generator] = 1000000000.0 N m', '[-1e+06, 1e+06] N m')])
def test_bad_command_stops_the_run(tmp_path, mode, field, rng):
    """A NaN pitch or an out-of-range torque from step 30 on: a clear error naming the topic, the field,
    the value and the accepted range; the bag holds the 30 good steps (and the bad command itself)."""
    scn = write_scenario(tmp_path, duration=5.0)
    r = _graph(tmp_path, tmp_path / 'bag', scn=scn, controller_cmd=rogue_cmd(mode, 30))
    assert r.rc == 1, r.message
    assert '/fwt/command' in r.message and field in r.message and rng in r.message, r.message
    assert 't = 1.500 s' in r.message
    b = read_bag(tmp_path / 'bag')
    assert b.counts['/fwt/outputs'] == 30
    assert b.counts['/fwt/command'] == 31
    assert b.outputs['time'][-1] == pytest.approx(1.45, abs=1e-12)


def test_bad_parameters(tmp_path):
    """Bad parameters: exit code 2, one line naming the parameter and the accepted range, no traceback."""
    from fwt_studies.graph_spec import ros_env
    env = ros_env(domain_id(), str(tmp_path / 'log'))
    cases = [
        ('plant', {'real_time_factor': -1.0}, "parameter 'real_time_factor': -1.0 is out of range; expected [0, 1000]"),
        ('plant', {'scenario': 'no_such_scenario'}, "unknown scenario 'no_such_scenario'"),
        ('controller', {'kind': 'fuzzy'}, "parameter 'kind': 'fuzzy' is not accepted; expected one of baseline, "
                                          'nacelle_feedback'),
        ('recorder', {'bag': str(tmp_path)}, 'exists already'),
        ('recorder', {'bag': str(tmp_path / 'x'), 'storage': 'zip'}, "parameter 'storage'"),
        ('player', {'bag': str(tmp_path / 'missing')}, 'no such bag'),
        ('environment', {'lookahead': -3.0}, "parameter 'lookahead'"),
    ]
    procs = [(start_node(exe, env, p, tmp_path, f'{exe}{i}'), want) for i, (exe, p, want) in enumerate(cases)]
    # the same through --ros-args -p
    procs.append((start_node('plant', env, None, tmp_path, 'plant_p', extra=('-p', 'command_timeout:=0.0')),
                  "parameter 'command_timeout': 0.0 is out of range; expected [0.01, 3600] s"))
    for (p, log), want in procs:
        assert p.wait(60) == 2
        text = read(log)
        assert want in text, text
        assert 'Traceback' not in text
    assert not os.path.exists(tmp_path / 'x')      # nothing half-written


def test_cli_user_errors(tmp_path):
    """CLI user errors: status 2 and one line, no traceback."""
    def fwt(*a):
        return subprocess.run([sys.executable, '-m', 'fwt_cli.main', *a], capture_output=True, text=True,
                              timeout=120)
    r = fwt('run', '--real-time-factor', '-1')
    assert r.returncode == 2 and 'expected [0, 1000]' in r.stderr
    r = fwt('analyze', str(tmp_path / 'nothing'))
    assert r.returncode == 2 and 'no such bag' in r.stderr and 'Traceback' not in r.stderr
    os.makedirs(tmp_path / 'half')
    (tmp_path / 'half' / 'half_0.mcap').write_bytes(b'\x89MCAP0\r\n')
    r = fwt('analyze', str(tmp_path / 'half'))
    assert r.returncode == 2 and 'fwt recover-bag' in r.stderr
    r = fwt('run', str(write_scenario(tmp_path, duration=5.0)), '--replay-wind', str(tmp_path / 'half'))
    assert r.returncode == 2 and 'metadata.yaml' in r.stderr


def test_signals_clean_exit(tmp_path):
    """Every node exits 0 on SIGINT or SIGTERM, mid-run or while waiting, with no traceback and no
    leftover Fast DDS shared-memory segment (the segments each node had mapped while running are all
    gone after the exits); the recorder closes a readable bag of what it got."""
    from fwt_studies.graph_spec import ros_env
    scn = write_scenario(tmp_path, name='long', duration=600.0)
    dom = domain_id()
    env = ros_env(dom, str(tmp_path / 'log'))
    bag = tmp_path / 'bag'
    common = {'scenario': scn, 'startup_timeout': 60.0}
    rec, rec_log = start_node('recorder', env, {'bag': str(bag)}, tmp_path)
    envn, env_log = start_node('environment', env, common, tmp_path)
    ctl, ctl_log = start_node('controller', env, {**common, 'min_command_subscribers': 2}, tmp_path)
    plant, plant_log = start_node('plant', env, {**common, 'real_time_factor': 2.0, 'wait_for_recorder': True,
                                                 'command_timeout': 60.0, 'progress_period': 0.5}, tmp_path)
    procs = [rec, envn, ctl, plant]
    try:
        deadline = time.monotonic() + 60
        while 'PROGRESS' not in read(plant_log) and time.monotonic() < deadline:
            if any(p.poll() is not None for p in procs):
                break
            time.sleep(0.2)
        time.sleep(2.0)                    # a few seconds of real-time running
        assert all(p.poll() is None for p in procs), [read(x) for x in (rec_log, env_log, ctl_log, plant_log)]
        segments = shm_of([p.pid for p in procs])
        assert segments                     # each node maps its own Fast DDS segment while it runs
        envn.send_signal(signal.SIGTERM)
        ctl.send_signal(signal.SIGINT)
        assert envn.wait(20) == 0 and ctl.wait(20) == 0
        plant.send_signal(signal.SIGTERM)
        assert plant.wait(20) == 0
        rec.send_signal(signal.SIGINT)
        assert rec.wait(30) == 0
    finally:
        stop_all(procs)
    for log in (rec_log, env_log, ctl_log, plant_log):
        assert 'Traceback' not in read(log), read(log)
    b = read_bag(bag)
    n = b.counts['/fwt/outputs']
    assert n >= 10
    assert b.final_status['state'] == 'stopped' and 'SIGTERM' in b.final_status['message']
    time.sleep(0.5)
    assert shm_existing(segments) == set()     # all removed by the clean exits
    # idle nodes (waiting for peers) end cleanly too
    # (each alone on its own domain, so that they wait for peers that never come; with the shipped
    # parameter files config/ros/<node>.yaml)
    shipped = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), 'config', 'ros')
    idle = [start_node(exe, ros_env(domain_id(), str(tmp_path / f'log_{exe}')), None, tmp_path, f'idle_{exe}',
                       params_file=os.path.join(shipped, f'{exe}.yaml'))
            for exe in ('plant', 'controller_nacelle_feedback', 'environment', 'controller')]
    idle.append(start_node('player', ros_env(domain_id(), str(tmp_path / 'log_p')), {'bag': str(bag)}, tmp_path,
                           'idle_player'))
    time.sleep(4.0)
    segments = shm_of([p.pid for p, _ in idle])
    assert segments
    for i, (p, log) in enumerate(idle):
        assert p.poll() is None, read(log)
        p.send_signal(signal.SIGINT if i % 2 else signal.SIGTERM)
    for p, log in idle:
        assert p.wait(20) == 0, read(log)
        assert 'Traceback' not in read(log)
    time.sleep(0.5)
    assert shm_existing(segments) == set()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_sigkilled_recorder_recover(tmp_path, storage):
    """SIGKILL the recorder mid-run: the bag has no metadata and is refused with a hint; recover-bag
    rebuilds it; it holds every step up to the last flush/commit (0.2 s period) and they equal the
    in-process run to 1e-9."""
    from fwt_studies.graph_spec import ros_env
    from fwt_compose.simulate import run
    scn = write_scenario(tmp_path, name='long', duration=600.0)
    dom = domain_id()
    env = ros_env(dom, str(tmp_path / 'log'))
    bag = tmp_path / 'bag'
    common = {'scenario': scn}
    rec, _ = start_node('recorder', env, {'bag': str(bag), 'flush_period': 0.2, 'storage': storage}, tmp_path)
    data = bag / ('bag.mcap' if storage == 'mcap' else 'bag.db3')
    procs = [rec]
    try:
        procs.append(start_node('environment', env, common, tmp_path)[0])
        procs.append(start_node('controller', env, {**common, 'min_command_subscribers': 2}, tmp_path)[0])
        plant, plant_log = start_node('plant', env, {**common, 'wait_for_recorder': True, 'progress_period': 0.2},
                                      tmp_path)          # lockstep: 600 s take ~10 s, the kill lands mid-run
        procs.append(plant)
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and 'PROGRESS' not in read(plant_log):
            time.sleep(0.2)
        time.sleep(1.5)                    # about 1000 steps, several flushes
        assert data.exists()
        killed_segments = shm_of([rec.pid])
        rec.kill()
        rec.wait()
    finally:
        stop_all(procs)
    # a SIGKILLed process cannot remove its Fast DDS segment: remove the one of the recorder we killed,
    # and the port files of this test's private domain, which the killed participant held last
    for f in shm_existing(killed_segments):
        for name in (f, f + '_el'):
            try:
                os.unlink(os.path.join('/dev/shm', name))
            except FileNotFoundError:
                pass
    remove_domain_port_files(dom)
    assert not (bag / 'metadata.yaml').exists()
    with pytest.raises(BagError, match='fwt recover-bag'):
        read_bag(bag)
    out = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'recover-bag', str(bag)], capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    fixed = str(bag) + '-recovered'
    b = read_bag(fixed)
    n = b.counts['/fwt/outputs']
    assert n >= 20
    ref = run(load_scenario(scn, {'duration': 0.05 * (n - 1)}))
    assert np.array_equal(b.outputs['time'], ref['time'])
    assert max(np.max(np.abs(b.outputs[c] - ref[c])) for c in ref.names) <= TOL
    with pytest.raises(BagError, match='exists already'):
        recover_bag(bag)


def test_no_controller_at_start(tmp_path):
    """No controller process on the domain at all: after startup_timeout (3 s) the plant stops with an
    error naming /fwt/command; the bag still closes and reads back with the error status."""
    scn = write_scenario(tmp_path, duration=5.0)
    idle = [sys.executable, '-c', 'import signal, time; signal.signal(signal.SIGTERM, lambda *a: exit(0)); '
            'time.sleep(120)']
    r = _graph(tmp_path, tmp_path / 'bag', scn=scn, controller_cmd=idle, startup_timeout=3.0)
    assert r.rc == 1 and 'no publisher on /fwt/command' in r.message, r.message
    b = read_bag(tmp_path / 'bag')
    assert b.final_status['state'] == 'error' and b.counts['/fwt/outputs'] == 0


def test_node_leaves_when_closing_hangs():
    """A node whose ROS 2 shutdown never returns, with SIGTERM held (as run_node holds it while closing)
    and the GIL held (as the hang seen in rclpy/Fast DDS does), still ends by itself once the close
    timeout has passed, with exit code 1 and the tracebacks in its log, instead of waiting for the
    launcher's SIGKILL. The GIL-holding hang is a regular expression with exponential backtracking
    (about 2^40 steps: hours); 0.5 s stands in for the 5 s timeout, and 10 s bounds start-up plus the
    timer on a loaded 2-core machine."""
    code = ('import re, signal\n'
            'from fwt_ros._node import _exit_if_close_hangs\n'
            'signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})\n'
            '_exit_if_close_hangs(0.5)\n'
            "print('held', flush=True)\n"
            "re.match(r'(a+)+$', 'a' * 40 + 'b')\n")
    p = subprocess.Popen([sys.executable, '-c', code], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert p.stdout.readline().strip() == 'held'
        p.send_signal(signal.SIGTERM)              # held: the process must not die of it
        _out, err = p.communicate(timeout=10)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 1, err
    assert err.startswith('Timeout (0:00:00.500000)!') and 'in match' in err, err   # where it hung


def test_node_stopped_after_a_complete_run_is_a_warning(tmp_path):
    """A controller that finishes its work but does not leave when the run ends (the launcher stops it, and
    it exits 1, as a node ending by its close timeout does) leaves the run 'done' with exit code 0, a
    closed bag with every step, and a warning that names the node; the run is not reported failed."""
    scn = write_scenario(tmp_path, duration=1.0)
    r = _graph(tmp_path, tmp_path / 'bag', scn=scn, controller_cmd=rogue_cmd('stuck', 0))
    assert (r.rc, r.state) == (0, 'done'), r.message
    assert r.node_rc['controller'] == 1
    assert len(r.warnings) == 1 and r.warnings[0].startswith('controller did not exit after the end'), r.warnings
    assert r.bag_state == 'closed'
    # t = 0 ... 0.95 s: every command the integration used. The one stamped 1 s (answered after the last
    # step) reached the recorder in all but one of about 15 runs: the open defect of the closing note
    # (the last sample of a controller that is then stopped, as in the Fast DDS caveat of docs/interfaces.md)
    cmds = read_bag(str(tmp_path / 'bag')).command['t']
    assert len(cmds) in (20, 21) and np.allclose(np.asarray(cmds)[:20], np.arange(20) * 0.05, rtol=0, atol=1e-9)  # 1 ns stamps


def test_second_command_for_a_stamp_is_ignored(tmp_path):
    """A controller that answers every stamp twice with different pitches (0.2 then 0.25 rad): the plant
    applies the first one at every step, deterministically; the bag holds that same first command for every
    stamp, once; the plant's log warns once. (Before, the plant applied whichever it had taken last: a
    mixture that depended on timing, and the bag disagreed with what was applied.) The measured pitch is
    the commanded one held over the interval (docs/interfaces.md), so it must never be 0.25 rad."""
    scn = write_scenario(tmp_path, duration=3.0, wind='{type: constant, speed: 16.0}')
    r = _graph(tmp_path, tmp_path / 'bag', scn=scn, controller_cmd=rogue_cmd('twice', 0))
    assert (r.rc, r.state) == (0, 'done'), r.message
    b = read_bag(str(tmp_path / 'bag'))
    pitch = np.asarray(b['blade_pitch'])[1:]                 # row 0: the initial state, before any command
    assert np.all(pitch == 0.2), np.unique(pitch)
    assert b.counts['/fwt/command'] == 61 and np.all(np.asarray(b.command['pitch']) == 0.2)   # t = 0 ... 3 s
    with open(r.logs['plant'], encoding='utf-8') as fh:
        log = fh.read()
    assert log.count('a second, different command stamped') == 1, log
