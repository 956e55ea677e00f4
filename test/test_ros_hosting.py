"""Hosting any controller (issue 10): the worked example through `fwt run --controller-cmd` and
`--controller external`, ROSCO's DISCON library as a node, parameter services, a vanished plant,
QoS mismatches, domains and bag paths shared by two runs (issue 11). Real nodes over DDS on loopback,
real bags read back with rosbags; short simulated durations."""
from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from fwt_ros.bag import read_bag
from ros_helpers import HERE, domain_id, read, rogue_cmd, write_scenario

ROOT = os.path.dirname(HERE)
EXAMPLE = os.path.join(ROOT, 'examples', 'pi_controller.py')
SPAR_IN = os.path.join(ROOT, 'config', 'discon', 'DISCON_spar_floating.IN')
RATED = 1.2671          # rotor speed at rated, rad/s (1173.7 rpm / 97 gearbox: 122.9096 rad/s generator)


def fwt(*args, env=None, timeout=240):
    return subprocess.run([sys.executable, '-m', 'fwt_cli.main', *args], capture_output=True, text=True,
                          timeout=timeout, env=env)


def _graph(tmp_path, **kw):
    from fwt_studies.launcher import run_graph
    return run_graph(kw.pop('scn'), bag=str(tmp_path / 'bag'), domain_id=domain_id(), progress=False,
                     log_dir=str(tmp_path / 'logs'), **kw)


def test_example_controller_hosted(tmp_path):
    """examples/pi_controller.py (plain rclpy, written from docs/interfaces.md) run by `fwt run
    --controller-cmd`: the run ends done, the example exits by itself (code 0, before the launcher's
    SIGTERM) on the final status, and it regulates like the baseline: it implements the same law (DISCON's
    filter, gain schedule, anti-windup and rate limit with the OC3 gains; constant torque above rated), so
    its rotor speed follows the in-process baseline run to 0.5 % of rated through the 1 m/s step at 4 s
    (the remaining difference: its torque region switch and its dt taken from the stamps)."""
    scn = write_scenario(tmp_path, duration=30.0)
    bag = tmp_path / 'bag'
    r = fwt('run', scn, '--bag', str(bag), '--domain-id', str(domain_id()), '--quiet',
            '--controller-cmd', f'{sys.executable} {EXAMPLE}')
    assert r.returncode == 0, r.stdout + r.stderr
    assert 'run: done' in r.stdout and 'ROS_DOMAIN_ID' in r.stdout
    b = read_bag(bag)
    assert b.counts['/fwt/outputs'] == 601 and b.counts['/fwt/command'] == 601
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    ref = run(load_scenario(scn))
    assert np.max(np.abs(b['rotor_speed'] - ref['rotor_speed'])) / RATED < 0.005
    assert 'Traceback' not in read(str(bag) + '.logs/controller.log') if os.path.exists(str(bag) + '.logs') else True


def test_external_controller(tmp_path):
    """--controller external starts everything but the controller, prints the domain and what to start,
    and waits; the example started by hand on that domain completes the run."""
    scn = write_scenario(tmp_path, duration=5.0)
    dom = domain_id()
    p = subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', 'run', scn, '--bag', str(tmp_path / 'bag'),
                          '--domain-id', str(dom), '--quiet', '--controller', 'external'],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    ctl = None
    try:
        line = ''
        end = time.monotonic() + 60
        while 'waiting up to' not in line and time.monotonic() < end:
            line += p.stderr.readline()
        assert f'ROS_DOMAIN_ID={dom}' in line, line
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        ctl = subprocess.Popen([sys.executable, EXAMPLE], env=env, stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, out + err
        assert 'run: done' in out and f'ROS_DOMAIN_ID {dom}' in out
        assert ctl.wait(20) == 0          # it left on the final /fwt/status
    finally:
        for q in (p, ctl):
            if q is not None and q.poll() is None:
                q.kill()
                q.wait()
    assert read_bag(tmp_path / 'bag').counts['/fwt/outputs'] == 101


@pytest.mark.parametrize('wind', ['{type: constant, speed: 16.0}',
                                  '{type: turbulent, mean: 16.0, class: A, seed: 3, duration: 70.0, dt: 0.05}'])
def test_rosco_regulates_spar1(tmp_path, wind):
    """ROSCO's libdiscon.so (rosco wheel) with the shipped spar file (floating feedback on) runs as the
    controller_discon node: 60 s on spar 1 at 16 m/s. Steady wind: the rotor speed ends within 0.5 % of
    rated, and the last 20 s mean pitch agrees with the baseline's steady pitch to 0.3 deg (both hold
    rated torque and speed on the same rotor table, so the same aerodynamic torque needs the same pitch;
    the rest is ROSCO's float32 swap array and its setpoint smoother). Turbulent wind (class A, TI 18 %):
    the rotor-speed excursion from rated stays within 1.5x the baseline's on the same wind (same gains
    in ROSCO's schedule, but ROSCO's own filters and floating feedback) and the platform pitch bounded
    (|pitch| < 8 deg)."""
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    scn = write_scenario(tmp_path, duration=60.0, wind=wind)
    r = _graph(tmp_path, scn=scn, controller='discon', discon_in=SPAR_IN)
    assert r.rc == 0, (r.message, {k: read(v)[-1500:] for k, v in r.logs.items()})
    b = read_bag(tmp_path / 'bag')
    assert b.counts['/fwt/command'] == 1201
    w = b['rotor_speed']
    late = b['time'] >= 40.0
    ref = run(load_scenario(scn))
    if 'constant' in wind:
        assert abs(np.mean(w[late]) / RATED - 1.0) < 0.005
        assert abs(np.mean(b['blade_pitch'][late]) - np.mean(ref['blade_pitch'][late])) < np.radians(0.3)
    else:
        base = np.max(np.abs(ref['rotor_speed'] / RATED - 1.0))
        assert np.max(np.abs(w / RATED - 1.0)) < 1.5 * base, (np.max(np.abs(w / RATED - 1.0)), base)
        assert np.max(np.abs(b['pitch'])) < np.radians(8.0)


def test_discon_errors(tmp_path):
    """A missing or non-library file is a one-line error before anything starts; a parameter file the
    library refuses (aviFAIL < 0) ends the run with the library's own message."""
    scn = write_scenario(tmp_path, duration=5.0)
    r = fwt('run', scn, '--no-bag', '--controller', 'discon', '--discon-lib', str(tmp_path / 'nope.so'))
    assert r.returncode == 2 and 'nope.so: no such file' in r.stderr and 'Traceback' not in r.stderr
    (tmp_path / 'text.so').write_text('not a library')
    r = fwt('run', scn, '--no-bag', '--controller', 'discon', '--discon-lib', str(tmp_path / 'text.so'))
    assert r.returncode == 2 and 'not a shared library' in r.stderr
    bad = tmp_path / 'bad.IN'
    text = open(SPAR_IN, encoding='utf-8').read().replace('../rotor/', os.path.join(ROOT, 'config', 'rotor') + '/')
    lines = [('3                   ! F_LPFType' + ln.split('! F_LPFType', 1)[1]) if '! F_LPFType' in ln else ln
             for ln in text.splitlines()]
    bad.write_text('\n'.join(lines) + '\n')
    r = _graph(tmp_path, scn=scn, controller='discon', discon_in=str(bad))
    assert r.rc == 1 and 'F_LPFType' in r.message, r.message
    assert r.message.startswith('controller exited with code 1')


def test_parameter_services_and_gain_change(tmp_path):
    """While the graph runs (real time, 4x), a separate rclpy process uses the controller's standard
    parameter services: get (kp, Ti, use_sim_time = true), a kp out of range is rejected with the range as
    the reason, kp = 0.007 s is accepted and logged to /rosout; the change lands in the bag
    (/parameter_events, stamped in sim time within the run)."""
    scn = write_scenario(tmp_path, duration=40.0)
    dom = domain_id()
    p = subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', 'run', scn, '--bag', str(tmp_path / 'bag'),
                          '--domain-id', str(dom), '--quiet', '--real-time-factor', '4'],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        time.sleep(4.0)
        env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
        c = subprocess.run([sys.executable, os.path.join(HERE, 'ros_param_client.py'), 'controller'], env=env,
                           capture_output=True, text=True, timeout=60)
        assert c.returncode == 0, c.stdout + c.stderr
        got = {k: v for ln in c.stdout.splitlines() for k, v in json.loads(ln).items()}
        assert got['get'][0] == pytest.approx(0.006275604) and got['get'][1] == pytest.approx(7.0)
        assert got['get'][2] is True
        assert got['reject'][0] is False and '50' in got['reject'][1] and '10' in got['reject'][1]
        assert got['accept'] == [True, ''] and got['after'] == pytest.approx(0.007)
        assert any('kp = 0.007' in m for m in got['rosout'])
        out, err = p.communicate(timeout=120)
        assert p.returncode == 0, out + err
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    from fwt_ros.bag import read_raw, deserialize
    ev = [(t, deserialize(raw, typ)) for _tp, typ, t, raw in read_raw(tmp_path / 'bag', {'/parameter_events'})]
    assert len(ev) == 1
    t, e = ev[0]
    assert e.node == '/fwt/controller' and e.changed_parameters[0].name == 'kp'
    assert e.changed_parameters[0].value.double_value == 0.007 and 0 < t < 40e9


def test_plant_killed(tmp_path):
    """SIGKILL the plant mid-run: fwt run names it ("plant killed by signal 9"), every other node notices
    within a few seconds and exits, and the bag is closed and readable up to the kill."""
    scn = write_scenario(tmp_path, duration=600.0)
    p = subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', 'run', scn, '--bag', str(tmp_path / 'bag'),
                          '--domain-id', str(domain_id()), '--quiet', '--real-time-factor', '10'],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        plant = None
        end = time.monotonic() + 60
        while plant is None and time.monotonic() < end:
            time.sleep(0.5)
            for pid in os.listdir('/proc'):
                if pid.isdigit():
                    try:
                        cmd = open(f'/proc/{pid}/cmdline').read()
                        ppid = int(open(f'/proc/{pid}/stat').read().rsplit(')', 1)[1].split()[1])
                    except (OSError, ValueError):
                        continue
                    if ppid == p.pid and 'plant_node' in cmd:
                        plant = int(pid)
        assert plant is not None
        # start-up (about 2-3 s on an idle machine, 10 s and more on a loaded one), then real-time steps at
        # 10x: kill once the recorder has flushed stepping data (the bag grows by about 25 kB per 1 s flush)
        mcap = tmp_path / 'bag' / 'bag.mcap'
        end = time.monotonic() + 90
        while time.monotonic() < end and not (mcap.exists() and mcap.stat().st_size > 60_000):
            time.sleep(0.2)
        t0 = time.monotonic()
        os.kill(plant, signal.SIGKILL)
        out, err = p.communicate(timeout=60)
        took = time.monotonic() - t0
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 1 and 'plant killed by signal 9 (SIGKILL)' in out, out + err
    assert took < 20.0, took
    b = read_bag(tmp_path / 'bag')
    n = b.counts['/fwt/outputs']
    assert n > 20 and np.array_equal(b['time'], np.arange(n) * 0.05)     # every step up to the kill
    # the recorder noticed the vanished plant: the bag's final status is its error, at the time the plant
    # reached (the last outputs row), not the environment's look-ahead (issue 20.6)
    st = b.final_status
    assert st['state'] == 'error' and st['by'] == 'recorder' and 'no message from the plant' in st['message'], st
    assert f'last at t = {b["time"][-1]:.3f} s' in st['message'] or \
        f'last at t = {b["time"][-1] + 0.05:.3f} s' in st['message'], (st, b['time'][-1])


def test_qos_mismatch_named(tmp_path):
    """A best-effort /fwt/command publisher: the plant says which QoS policy is incompatible instead of
    'no publisher'."""
    scn = write_scenario(tmp_path, duration=5.0)
    r = _graph(tmp_path, scn=scn, controller_cmd=rogue_cmd('besteffort', 0), startup_timeout=10.0)
    assert r.rc == 1 and 'RELIABILITY' in r.message and '/fwt/command' in r.message, r.message
    # a final status at start-up carries every field docs/interfaces.md promises for a final status
    final = read_bag(tmp_path / 'bag').final_status
    assert final['state'] == 'error' and 'RELIABILITY' in final['message']
    assert {'steps', 'n', 'wall', 'rtf', 'mode', 't_outputs'} <= set(final) and final['steps'] == 0, final
    assert final['t_outputs'] is None and final['n'] == 100                  # 5 s at 20 Hz


def test_two_runs_one_domain_and_one_bag(tmp_path):
    """A second run on the domain (explicit or exported ROS_DOMAIN_ID) of a running graph is refused with a
    clear message; a second run on the same --bag is refused at once and does not report the first run's
    bag as its own."""
    scn = write_scenario(tmp_path, duration=60.0)
    dom = domain_id()
    bag = tmp_path / 'bag'
    a = subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', 'run', scn, '--bag', str(bag), '--domain-id',
                          str(dom), '--quiet', '--real-time-factor', '5'], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    try:
        end = time.monotonic() + 60
        while not (bag / 'bag.mcap').exists() and time.monotonic() < end:
            time.sleep(0.2)
        time.sleep(2.0)
        # refused by fwt run's look at the domain (stderr) or, if discovery was slower than that look on a
        # loaded machine, by the plant, which sees a second publisher of /fwt/measurement (summary on stdout)
        r = fwt('run', scn, '--no-bag', '--domain-id', str(dom), '--quiet')
        text = r.stdout + r.stderr
        assert r.returncode == 2 and f'ROS_DOMAIN_ID {dom}' in text and 'another fwt graph' in text, text
        r = fwt('run', scn, '--no-bag', '--quiet', env=dict(os.environ, ROS_DOMAIN_ID=str(dom)))
        text = r.stdout + r.stderr
        assert r.returncode == 2 and 'another fwt graph' in text, text
        r = fwt('run', scn, '--bag', str(bag), '--quiet', '--domain-id', str(domain_id()))
        assert r.returncode == 2 and 'exists already' in r.stderr and 'messages' not in r.stdout
        a.send_signal(signal.SIGINT)
        a.communicate(timeout=60)
    finally:
        if a.poll() is None:
            a.kill()
            a.wait()
    assert read_bag(bag).counts['/fwt/outputs'] > 0


def test_user_error_inside_a_node(tmp_path):
    """A wind speed the environment node refuses reaches fwt run as the user's message (exit 2), naming
    the file and key, without a traceback."""
    csv = tmp_path / 'wind.csv'
    csv.write_text('time,speed\n0,16\n2,150\n5,16\n')
    scn = write_scenario(tmp_path, duration=5.0, wind=f'{{type: csv, file: {csv}}}')
    r = fwt('run', scn, '--bag', str(tmp_path / 'bag'), '--domain-id', str(domain_id()), '--quiet')
    assert r.returncode == 2, r.stdout + r.stderr
    assert 'environment:' in r.stdout and '150' in r.stdout and '[0, 70]' in r.stdout, r.stdout
    assert 'internal error' not in r.stdout + r.stderr and 'Traceback' not in r.stdout + r.stderr


def test_nodes_refuse_a_different_scenario(tmp_path):
    """Parameters that must agree come from one place: a plant run with another duration than the other
    nodes is refused by them, naming the key and both values (the plant publishes its effective scenario
    on /fwt/scenario)."""
    scn = write_scenario(tmp_path, duration=5.0)
    r = _graph(tmp_path, scn=scn, plant_params={'duration': 7.0})
    assert r.rc == 2 and "key 'duration' is 5.0 here and 7.0 in the plant's" in r.message, r.message


def test_bag_metadata_for_ros_tools(tmp_path):
    """metadata.yaml lists the offered QoS of every topic (latched ones transient local), and the bag
    times of the latched start-up topics are 0 in every run (deterministic)."""
    import yaml
    from fwt_ros.bag import read_raw
    scn = write_scenario(tmp_path, duration=1.0, extra='waves: {type: jonswap, Hs: 2.0, Tp: 10.0, depth: 320.0, seed: 1}')
    times = []
    for i in range(2):
        from fwt_studies.launcher import run_graph
        bag = tmp_path / f'bag{i}'
        r = run_graph(scn, bag=str(bag), domain_id=domain_id(), progress=False, log_dir=str(tmp_path / f'l{i}'))
        assert r.rc == 0, r.message
        md = yaml.safe_load(open(bag / 'metadata.yaml'))['rosbag2_bagfile_information']
        for t in md['topics_with_message_count']:
            q = t['topic_metadata']['offered_qos_profiles']
            assert q, t['topic_metadata']['name']
            latched = t['topic_metadata']['name'] in ('/fwt/sea_state', '/fwt/outputs/names', '/fwt/status',
                                                      '/fwt/scenario', '/tf_static')
            assert (q[0]['durability'] == 'transient_local') == (
                latched or t['topic_metadata']['name'] in ('/fwt/wind', '/fwt/wave_elevation', '/rosout'))
        times.append(sorted((tp, t) for tp, _typ, t, _raw in read_raw(bag, {'/fwt/sea_state', '/fwt/outputs/names',
                                                                            '/fwt/scenario', '/fwt/status',
                                                                            '/tf_static'})))
    assert times[0] == times[1]
    assert all(t == 0 for tp, t in times[0] if tp != '/fwt/status')
