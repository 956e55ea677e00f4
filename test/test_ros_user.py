"""The ROS user's view (issue 20, items 1-6, 9, 10): a controller from another venv under --controller-cmd, a
bumpless gain change, the standard pieces (/diagnostics, parameter ranges, integer gains, /rosout, /clock first,
ros_distro), two namespaced graphs side by side on one domain, node deaths named in the bag, recover-bag's QoS,
Fast DDS segments of killed nodes removed. Real nodes in separate processes (fwt run), real bags read back
with rosbags; each module fixture is one run shared by several tests."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import threading
import time

import numpy as np
import pytest
import yaml

from fwt_ros.bag import deserialize, read_bag, read_raw
from fwt_compose.scenario import load_scenario
from fwt_compose.simulate import run
from ros_helpers import HERE, domain_id, shm_existing, shm_of, write_scenario

ROOT = os.path.dirname(HERE)
NS = 1_000_000_000
KP0, TI0 = 0.006275604, 7.0            # the shipped OC3 gains (config/controller/nrel5mw_oc3.yaml)
KP1 = 0.0063                           # +0.39 %: the example


def fwt_cli(*args, **kw):
    return subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', *args], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, **kw)


def _level(status) -> int:
    """DiagnosticStatus.level (a byte: bytes in rclpy, int in rosbags)."""
    v = status.level
    return v[0] if isinstance(v, (bytes, bytearray)) else int(v)


def _meta(bag):
    with open(os.path.join(str(bag), 'metadata.yaml'), encoding='utf-8') as fh:
        return yaml.safe_load(fh)['rosbag2_bagfile_information']


# --- one run with a user's client: gain change, parameter ranges, integer gains, /clock first ---------------------
@pytest.fixture(scope='module')
def gain(tmp_path_factory):
    """`fwt run --model 4dof` (400 s simulated, lockstep) with ros_user_client.py beside it: at t >= 2 s it
    describes kp and Ti and sets Ti := 7 (an integer), at t >= 5 s kp := 0.0063."""
    d = tmp_path_factory.mktemp('gain')
    # 400 s (a few seconds of wall time in lockstep): the client's calls at t = 2 s and 5 s must be answered while
    # the graph still runs, also when the other pytest worker keeps a core busy (60 s was too short then: the client matched late and its calls queued behind
    # its measurement callbacks; measured: calls answered at t = 85-150 s with 200 s)
    scn = write_scenario(d, duration=400.0)
    dom = domain_id()
    env = dict(os.environ, ROS_DOMAIN_ID=str(dom), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    client = subprocess.Popen([sys.executable, os.path.join(HERE, 'ros_user_client.py'), '2.0', '7', '5.0',
                               repr(KP1)], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    p = fwt_cli('run', scn, '--bag', str(d / 'bag'), '--domain-id', str(dom), '--quiet', '--model', '4dof')
    try:
        out, err = p.communicate(timeout=180)
        cout, cerr = client.communicate(timeout=60)
    finally:
        for q in (p, client):
            if q.poll() is None:
                q.kill()
                q.wait()
    assert p.returncode == 0, out + err
    assert client.returncode == 0, cout + cerr
    return {'scn': scn, 'bag': d / 'bag', 'client': json.loads(cout.splitlines()[-1])}


def test_gain_change_is_bumpless(gain):
    """Issue 20.2: kp 0.006275604 -> 0.0063 s (+0.4 %) mid-run. The run equals the in-process run without the
    change bit for bit up to the change; the first step after it moves the blade pitch by less than 1e-4 rad
    (bumpless transfer: GK·[ΔK_P·Δe + ΔK_I·e·dt], about 1e-6 rad here; it was 0.02 rad), and the change is in
    the bag (/parameter_events, stamped mid-run). Ti := 7 (an integer, the same value) changes nothing."""
    b = read_bag(gain['bag'])
    ref = run(load_scenario(gain['scn']))
    pitch, t = b['blade_pitch'], b['time']
    assert np.array_equal(t, ref['time'])
    diff = np.flatnonzero(pitch != ref['blade_pitch'])
    assert diff.size > 0, 'the gain change had no effect'
    k = diff[0]
    assert 5.0 <= t[k] < 400.0
    assert abs(pitch[k] - ref['blade_pitch'][k]) < 1e-4, pitch[k] - ref['blade_pitch'][k]
    assert np.max(np.abs(np.diff(pitch[k - 1:k + 2]) - np.diff(ref['blade_pitch'][k - 1:k + 2]))) < 1e-4
    ev = [(tt, deserialize(raw, typ)) for _tp, typ, tt, raw in read_raw(gain['bag'], {'/parameter_events'})]
    ours = [(tt, e) for tt, e in ev if e.node == '/fwt/controller']
    changed = {e.changed_parameters[0].name: (tt, e.changed_parameters[0].value.double_value) for tt, e in ours}
    assert changed['kp'][1] == KP1 and 5.0 * NS <= changed['kp'][0] <= t[k] * NS
    assert changed['Ti'][1] == TI0 and changed['Ti'][0] <= changed['kp'][0]


def test_parameter_ranges_and_integer_gains(gain):
    """Issue 20.10: `ros2 param describe` shows the gains' limits (floating_point_range: kp [0, 10] s, Ti
    [0.1, 1000] s, the ranges of fwt_controller.baseline.GAIN_SPEC); an integer for a float gain is accepted."""
    from fwt_controller.baseline import GAIN_SPEC
    c = gain['client']
    assert c['describe'] == {'kp': [[GAIN_SPEC['kp'].lo, GAIN_SPEC['kp'].hi]],
                             'Ti': [[GAIN_SPEC['Ti'].lo, GAIN_SPEC['Ti'].hi]]}, c
    assert c['set_int'] == [True, ''] and c['set_kp'] == [True, '']


def test_clock_comes_before_the_measurement(gain):
    """Issue 20.10: /clock(t_k) is published before /fwt/measurement(t_k): a use_sim_time node (rclpy's own
    TimeSource) reads now() >= t_k in every measurement callback: every stamp it received, at least the half
    of 500 of the 8001 (the client is not part of the start-up barrier: on a loaded machine it may match the plant
    after the first steps, which a volatile topic does not replay). Tolerance: at most 1 % of the callbacks may
    see the clock one step behind: rclpy's /clock subscription is best effort (a sample may be lost under load)
    and DDS does not order the samples of two writers (ros2-wheels.md pitfall 8); seen: 0 or 1 of 1201 in a 60 s run."""
    c = gain['client']
    assert c['done'] and 500 <= c['measurements'] <= 8001, c
    assert c['clock_behind'] <= 0.01 * c['measurements'], c


def test_standard_topics_in_the_bag(gain):
    """Issue 20.10: /diagnostics holds the plant's status changes (starting, running, done: level OK, named
    '/fwt/plant: simulation', stamped in sim time); /rosout holds the controller's log of the gain change;
    metadata.yaml says ros_distro: jazzy and gives every topic its offered QoS."""
    rows = read_raw(gain['bag'], {'/diagnostics', '/rosout'})
    diag = [(t, deserialize(raw, typ)) for tp, typ, t, raw in rows if tp == '/diagnostics']
    states = [m.status[0].message for _t, m in diag]
    # /diagnostics is volatile (as in ROS's diagnostics convention): the plant's 'starting' can precede the
    # recorder's match (seen once in a CI run with the other pytest worker busy); running and done come
    # after the start-up barrier, so the bag always has them
    assert states in (['starting', 'running', 'done'], ['running', 'done']), states
    assert all(m.status[0].name == '/fwt/plant: simulation' and _level(m.status[0]) == 0 for _t, m in diag)
    assert diag[-1][0] == 400 * NS and dict((kv.key, kv.value) for kv in diag[-1][1].status[0].values)['k'] == '8000'
    logs = [deserialize(raw, typ) for tp, typ, t, raw in rows if tp == '/rosout']
    assert any(m.name == 'fwt.controller' and 'gains now' in m.msg and 'kp = 0.0063' in m.msg for m in logs)
    md = _meta(gain['bag'])
    assert md['ros_distro'] == 'jazzy'
    assert all(tm['topic_metadata']['offered_qos_profiles'] for tm in md['topics_with_message_count'])


def test_analyze_from_honours_t(gain, capsys):
    """Issue 20.6: `fwt analyze --from T` computes its statistics table from t >= T only (here the rotor-speed
    minimum and maximum equal numpy's over those samples exactly)."""
    from fwt_cli.main import main
    assert main(['analyze', str(gain['bag']), '--from', '30', '--json', '--no-plot']) == 0
    d = json.loads(capsys.readouterr().out)
    b = read_bag(gain['bag'])
    sel = b['time'] >= 30.0
    for ch in ('rotor_speed', 'tower_top'):
        assert d['statistics'][ch]['min'] == float(np.min(b[ch][sel]))
        assert d['statistics'][ch]['max'] == float(np.max(b[ch][sel]))


# --- two namespaced graphs on one domain, and a third that starts at the same instant ----------------------------
@pytest.fixture(scope='module')
def namespaces(tmp_path_factory):
    """Three `fwt run` on one domain started together: --namespace t1 (twice: one must win) and t2."""
    d = tmp_path_factory.mktemp('ns')
    scn = write_scenario(d, duration=10.0)
    dom = str(domain_id())
    runs = {name: fwt_cli('run', scn, '--bag', str(d / name), '--domain-id', dom, '--quiet', '--namespace', ns)
            for name, ns in (('t1a', 't1'), ('t1b', 't1'), ('t2', 't2'))}
    out = {}
    try:
        for name, p in runs.items():
            o, e = p.communicate(timeout=180)
            out[name] = (p.returncode, o + e)
    finally:
        for p in runs.values():
            if p.poll() is None:
                p.kill()
                p.wait()
    return {'dir': d, 'scn': scn, 'out': out, 'domain': dom}


def test_two_namespaces_side_by_side(namespaces):
    """Issue 20.9: graphs in namespaces t1 and t2 on one domain run side by side; each bag equals the in-process
    run bit for bit (every channel, 201 steps), its channels are /t1/... (/t1/clock) resp. /t2/..., and its
    /diagnostics and /rosout hold only its own graph's messages."""
    out = namespaces['out']
    winner = 't1a' if out['t1a'][0] == 0 else 't1b'
    ref = run(load_scenario(namespaces['scn']))
    for name, ns in ((winner, 't1'), ('t2', 't2')):
        assert out[name][0] == 0, out[name][1]
        bag = namespaces['dir'] / name
        b = read_bag(bag)
        for i, ch in enumerate(ref.names):
            assert np.array_equal(b[ch], ref.data[:, i]), (name, ch)
        assert b.counts['/fwt/measurement'] == b.counts['/clock'] == 201
        topics = {tm['topic_metadata']['name'] for tm in _meta(bag)['topics_with_message_count']}
        assert {f'/{ns}/measurement', f'/{ns}/clock', f'/{ns}/command', '/diagnostics', '/rosout'} <= topics
        assert not any(tp.startswith('/fwt/') for tp in topics) and '/clock' not in topics
        for tp, typ, _t, raw in read_raw(bag, {'/diagnostics', '/rosout'}):
            m = deserialize(raw, typ)
            who = m.status[0].name if tp == '/diagnostics' else m.name
            assert who.startswith(f'/{ns}/' if tp == '/diagnostics' else f'{ns}.'), (name, tp, who)


def test_two_runs_started_at_once_one_wins(namespaces):
    """Issue 20.6: of two runs started at the same instant on one domain and namespace, one wins and the other
    is refused (exit code 2) with a clear message naming the domain, and leaves no bag behind."""
    out = namespaces['out']
    codes = sorted((out['t1a'][0], out['t1b'][0]))
    assert codes == [0, 2], out
    loser = 't1a' if out['t1a'][0] == 2 else 't1b'
    text = out[loser][1]
    assert f'ROS_DOMAIN_ID {namespaces["domain"]}' in text and 'another fwt graph' in text, text
    assert not (namespaces['dir'] / loser).exists()


# --- node deaths: the bag names the node; recover-bag keeps the QoS; the killed node's segments go -------------
def _kill_mid_run(tmp, name, victim, dur=30.0):
    """run_graph in a thread (real time x10); SIGKILL node ``victim`` once the plant steps. Returns (RunResult,
    the victim's Fast DDS segments)."""
    from fwt_studies.launcher import run_graph
    scn = write_scenario(tmp, name=name, duration=dur)
    logs = tmp / f'{name}.logs'
    res = {}
    th = threading.Thread(target=lambda: res.update(r=run_graph(
        scn, bag=str(tmp / name), domain_id=domain_id(), progress=False, log_dir=str(logs), real_time_factor=10.0)))
    th.start()
    pid, segs = None, set()
    end = time.monotonic() + 90
    while time.monotonic() < end and th.is_alive():
        mcap = tmp / name / f'{name}.mcap'
        try:        # stepping, and step data flushed to the bag (the recorder flushes every 1 s)
            stepping = 'PROGRESS' in open(logs / 'plant.log', encoding='utf-8').read() and \
                mcap.stat().st_size > 60_000
        except OSError:
            stepping = False
        if stepping:
            for d in os.listdir('/proc'):
                if d.isdigit():
                    try:
                        cmd = open(f'/proc/{d}/cmdline', encoding='utf-8', errors='replace').read()
                    except OSError:
                        continue
                    if f'fwt_ros.{victim}_node' in cmd and str(logs) in cmd:
                        pid = int(d)
            if pid:
                segs = shm_of([pid])
                if segs:
                    os.kill(pid, 9)             # the node this test's run started
                    break
        time.sleep(0.1)
    th.join(120)
    assert pid and segs, f'{victim} not found stepping'
    return res['r'], segs


@pytest.fixture(scope='module')
def deaths(tmp_path_factory):
    d = tmp_path_factory.mktemp('deaths')
    out = {}
    ths = [threading.Thread(target=lambda v=v: out.update({v: _kill_mid_run(d, f'kill_{v}', v)}))
           for v in ('environment', 'recorder')]
    for th in ths:
        th.start()
    for th in ths:
        th.join(200)
    return {'dir': d, **out}


def test_dead_environment_is_an_error_in_the_bag(deaths):
    """Issue 20.5: the environment SIGKILLed mid-run: fwt run names it, and the bag's final /fwt/status (and
    /diagnostics) say 'error' naming it (it used to say 'stopped by SIGTERM'); issue 20.6: its Fast DDS segment
    is gone from /dev/shm after the run."""
    r, segs = deaths['environment']
    assert r.rc == 1 and 'environment killed by signal 9' in r.message, r.message
    b = read_bag(deaths['dir'] / 'kill_environment')
    st = b.final_status
    assert st['state'] == 'error' and 'environment killed by signal 9' in st['message'], st
    diag = [deserialize(raw, typ) for _tp, typ, _t, raw in read_raw(deaths['dir'] / 'kill_environment',
                                                                     {'/diagnostics'})]
    assert _level(diag[-1].status[0]) == 2 and 'environment' in diag[-1].status[0].message
    assert shm_existing(segs) == set(), segs


def test_dead_recorder_recovered_bag(deaths, tmp_path):
    """Issues 20.4-6: the recorder SIGKILLed mid-run: fwt run names it; `fwt recover-bag` rebuilds the bag with
    every channel's offered_qos_profiles (not []: the latched topics are transient local, the step topics
    KEEP_ALL volatile) and a final status 'error' naming the recorder; its segment is gone from /dev/shm."""
    from fwt_ros.bag import recover_bag
    r, segs = deaths['recorder']
    assert r.rc == 1 and 'recorder killed by signal 9' in r.message, r.message
    out, n = recover_bag(deaths['dir'] / 'kill_recorder', tmp_path / 'rec')
    assert n > 0
    qos = {tm['topic_metadata']['name']: tm['topic_metadata']['offered_qos_profiles']
           for tm in _meta(out)['topics_with_message_count']}
    assert qos and all(qos.values()), qos
    assert qos['/fwt/status'][0]['durability'] == 'transient_local', qos
    assert qos['/fwt/measurement'][0]['history'] == 'keep_all', qos
    st = read_bag(out).final_status
    assert st['state'] == 'error' and 'recorder' in st['message'] and st['by'] == 'fwt recover-bag', st
    assert _meta(out)['ros_distro'] == 'jazzy'
    assert shm_existing(segs) == set(), segs


# --- a controller from another venv ------------------------------------------------------------------------------
def _second_venv(path):
    """A venv of its own (python -m venv, no pip) holding the ROS wheels fwt's venv has, as links into it (no
    fwt, no numba: built in about a second), plus test_msgs, which fwt's venv lacks, installed into it by pip
    (its wheel from pip's cache or PyPI): with fwt's LD_LIBRARY_PATH a python of this venv cannot load the
    test_msgs type support, exactly the failure of issue 20.1."""
    import glob
    import shutil
    base = getattr(sys, '_base_executable', sys.executable)
    subprocess.run([base, '-m', 'venv', '--without-pip', str(path)], check=True, timeout=60)
    fwt_venv = sys.prefix
    site = glob.glob(os.path.join(fwt_venv, 'lib', 'python3*', 'site-packages'))[0]
    site2 = glob.glob(os.path.join(str(path), 'lib', 'python3*', 'site-packages'))[0]
    for e in os.listdir(site):
        if e.startswith(('fwt', '__editable__', 'a1_coverage', 'numba', 'llvmlite', 'matplotlib', 'rosbags')):
            continue
        if e.endswith('.pth'):
            shutil.copy(os.path.join(site, e), site2)     # the ROS wheels' bootstrap: its own copy
        else:
            os.symlink(os.path.join(site, e), os.path.join(site2, e))
    lib2 = os.path.join(str(path), 'lib')
    for e in os.listdir(os.path.join(fwt_venv, 'lib')):
        if not e.startswith('python'):
            os.symlink(os.path.join(fwt_venv, 'lib', e), os.path.join(lib2, e))
    r = subprocess.run([sys.executable, '-m', 'pip', '--python', os.path.join(str(path), 'bin', 'python'),
                        'install', '-q', '--no-deps', '--disable-pip-version-check', 'ros-test-msgs==2.0.3'],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    return os.path.join(str(path), 'bin', 'python')


@pytest.fixture(scope='module')
def foreign(tmp_path_factory):
    from fwt_studies.launcher import run_graph
    d = tmp_path_factory.mktemp('foreign')
    t0 = time.monotonic()
    py2 = _second_venv(d / 'venv2')
    built = time.monotonic() - t0
    scn = write_scenario(d, duration=2.0)
    report, envfile = d / 'report.json', d / 'env.txt'
    # sh writes the environment exactly as fwt run hands it over, then becomes the controller
    r = run_graph(scn, bag=str(d / 'bag'), domain_id=domain_id(), progress=False, log_dir=str(d / 'logs'),
                  controller_cmd=['sh', '-c', 'env > "$0"; exec "$@"', str(envfile), py2,
                                  os.path.join(HERE, 'ros_foreign_controller.py'), str(report),
                                  os.path.join(ROOT, 'examples', 'pi_controller.py')])
    env = dict(ln.split('=', 1) for ln in envfile.read_text().splitlines() if '=' in ln) if envfile.exists() else {}
    return {'r': r, 'report': json.loads(report.read_text()) if report.exists() else {}, 'venv2': d / 'venv2',
            'bag': d / 'bag', 'built': built, 'env': env}


def test_controller_from_another_venv(foreign):
    """Issue 20.1: a controller run by another venv's python through --controller-cmd sets up its own libraries
    (the ROS wheels' bootstrap re-execs it: its LD_LIBRARY_PATH names its venv, none of fwt's venv is in any
    path variable), publishes a test_msgs message (a package only its venv has) and finds test_msgs on its own
    AMENT_PREFIX_PATH; it keeps ROS_DOMAIN_ID and the loopback range; the run is done, every step answered."""
    r, rep, env = foreign['r'], foreign['report'], foreign['env']
    assert rep, r.message
    assert rep['test_msgs'] == 'ok', rep            # with fwt's env: UnsupportedTypeSupport for test_msgs
    assert '_ROS_WHEELS_BOOTSTRAP_COMPLETE' not in env and 'VIRTUAL_ENV' not in env, env
    for k in ('LD_LIBRARY_PATH', 'PYTHONPATH', 'AMENT_PREFIX_PATH', 'PATH'):
        assert sys.prefix not in env.get(k, ''), (k, env.get(k))
    v2 = str(foreign['venv2'])
    assert rep['prefix'] == v2 and any(e.startswith(v2) for e in rep['ld']), rep
    assert rep['ament_prefix'] == v2, rep
    assert rep['domain'] == str(r.domain_id) and rep['range'] == 'LOCALHOST'
    assert (r.rc, r.state) == (0, 'done'), r.message
    assert read_bag(foreign['bag']).counts['/fwt/command'] == 41
    print(f'second venv built in {foreign["built"]:.1f} s')
