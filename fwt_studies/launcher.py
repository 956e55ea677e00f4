"""``fwt run``: start the node graph as separate processes, as a launch file would.

Every process gets ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, the same private
ROS_DOMAIN_ID, its own ROS_LOG_DIR and the fast-discovery Fast DDS profile (ros2-wheels.md
§6.6); parameters go through one generated ``--params-file``. The launcher waits for the
plant to finish, lets the other nodes end on the plant's final /fwt/status, stops any
left by PID (SIGTERM, SIGKILL only as the last resort) and returns a summary.
"""
from __future__ import annotations

import json
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field

import yaml

from fwt_config.schema import ConfigError

FAST_DISCOVERY_XML = """<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="fast_discovery" is_default_profile="true">
    <rtps><builtin><discovery_config>
      <leaseDuration><sec>10</sec></leaseDuration>
      <leaseAnnouncement><sec>0</sec><nanosec>500000000</nanosec></leaseAnnouncement>
      <initialAnnouncements><count>10</count><period><nanosec>100000000</nanosec></period></initialAnnouncements>
    </discovery_config></builtin></rtps>
  </participant>
  <data_writer profile_name="fwt_writer" is_default_profile="true">
    <times><heartbeatPeriod><sec>0</sec><nanosec>100000000</nanosec></heartbeatPeriod></times>
  </data_writer>
</profiles>
"""

#: node name -> (module, function)
NODES = {
    'environment': ('environment_node', 'main'),
    'plant': ('plant_node', 'main'),
    'controller': ('controller_node', 'main'),
    'controller_nacelle_feedback': ('controller_node', 'main_nacelle_feedback'),
    'controller_discon': ('discon_node', 'main'),
    'recorder': ('recorder_node', 'main'),
    'player': ('player_node', 'main'),
}
#: --controller choice -> controller executable (None: started by the user, or by --controller-cmd)
CONTROLLERS = {'baseline': 'controller', 'nacelle_feedback': 'controller_nacelle_feedback',
               'discon': 'controller_discon', 'external': None}
#: nodes whose presence on a domain means another fwt graph uses it
GRAPH_NODES = ('plant', 'environment', 'recorder', 'player')
CONSOLE_FORMAT = '[{severity}] [{name}]: {message}'


def node_command(exe: str, params_file: str | None = None, extra=()) -> list[str]:
    """argv that runs node ``exe`` with this interpreter (same as lib/fwt/<exe>)."""
    mod, fn = NODES[exe]
    cmd = [sys.executable, '-c', f'import sys; from fwt_ros.{mod} import {fn}; sys.exit({fn}())']
    ros = []
    if params_file:
        ros += ['--params-file', params_file]
    ros += list(extra)
    if ros:
        cmd += ['--ros-args', *ros]
    return cmd


def ros_env(domain_id: int, log_dir: str, base=None) -> dict:
    """Environment of a graph process: loopback discovery, private domain, own log dir."""
    env = dict(os.environ if base is None else base)
    os.makedirs(log_dir, exist_ok=True)
    xml = os.path.join(log_dir, 'fast_discovery.xml')
    if not os.path.exists(xml):
        with open(xml, 'w', encoding='utf-8') as fh:
            fh.write(FAST_DISCOVERY_XML)
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain_id),
               ROS_LOG_DIR=os.path.join(log_dir, 'ros'), FASTRTPS_DEFAULT_PROFILES_FILE=xml,
               PYTHONUNBUFFERED='1')
    env.setdefault('RCUTILS_CONSOLE_OUTPUT_FORMAT', CONSOLE_FORMAT)
    env.setdefault('RMW_FASTRTPS_PUBLICATION_MODE', 'SYNCHRONOUS')   # see fwt_ros/_node.py
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


def write_params(path: str, per_node: dict) -> str:
    """--params-file with one section per node name."""
    doc = {name: {'ros__parameters': p} for name, p in per_node.items()}
    with open(path, 'w', encoding='utf-8') as fh:
        yaml.safe_dump(doc, fh, sort_keys=True)
    return path


@dataclass
class RunResult:
    rc: int
    state: str                      # done | error | stopped | failed
    message: str
    result: dict = field(default_factory=dict)      # the plant's RESULT line
    bag: str | None = None
    wall: float = 0.0
    node_rc: dict = field(default_factory=dict)
    log_dir: str = ''
    logs: dict = field(default_factory=dict)       # node -> log file
    node_cpu: dict = field(default_factory=dict)   # node -> CPU seconds (user + system), last sample
    domain_id: int = -1
    domain_how: str = ''
    bag_state: str = 'none'         # none | closed | unclosed (storage file without metadata.yaml)
    user_error: bool = False        # the run failed on a user error inside a node (exit code 2)
    warnings: list = field(default_factory=list)   # e.g. a node that had to be stopped after a complete run


def _tail(path: str, n: int = 5) -> str:
    try:
        with open(path, encoding='utf-8', errors='replace') as fh:
            lines = [ln.rstrip() for ln in fh.readlines() if ln.strip()]
        return '\n'.join(lines[-n:])
    except OSError:
        return ''


def _error_line(path: str) -> str:
    """The node's last error line, without the logger's ``[ERROR] [name]: `` prefix."""
    try:
        with open(path, encoding='utf-8', errors='replace') as fh:
            lines = [ln.strip() for ln in fh if '[ERROR]' in ln or ': error:' in ln]
    except OSError:
        return ''
    if not lines:
        return _tail(path, 1)
    line = lines[-1]
    if line.startswith('[ERROR]') and ']: ' in line:
        line = line.split(']: ', 1)[1]
    return line


def _ended(name: str, rc: int) -> str:
    """'plant killed by signal 9 (SIGKILL)' or 'recorder exited with code 2'."""
    if rc < 0:
        try:
            sig = signal.Signals(-rc).name
        except ValueError:
            sig = '?'
        return f'{name} killed by signal {-rc} ({sig})'
    return f'{name} exited with code {rc}'


def choose_domain(domain_id: int | None, stream=None) -> tuple[int, str]:
    """(domain, how): the explicit ``--domain-id``, else an exported ROS_DOMAIN_ID, else a random free
    one. An explicit or exported domain that another fwt graph uses is refused (ConfigError)."""
    how = 'given'
    if domain_id is None and os.environ.get('ROS_DOMAIN_ID', '').strip():
        raw = os.environ['ROS_DOMAIN_ID'].strip()
        try:
            domain_id = int(raw)
        except ValueError:
            raise ConfigError(f"ROS_DOMAIN_ID: '{raw}' is not an integer; expected [0, 101]") from None
        how = 'from ROS_DOMAIN_ID'
    if domain_id is not None:
        if not (0 <= domain_id <= 101):
            raise ConfigError(f'--domain-id: {domain_id} is out of range; expected [0, 101]')
        from fwt_ros.domain import probe_domain
        seen = probe_domain(domain_id, wait=1.0)
        if seen['graph']:
            who = (f'nodes {", ".join(seen["nodes"])}' if seen['nodes'] else 'a publisher on /fwt/measurement')
            raise ConfigError(f'ROS_DOMAIN_ID {domain_id} ({how}): another fwt graph is running there ({who}); '
                              f'choose another --domain-id, or leave it unset for a free one')
        return domain_id, how
    from fwt_ros.domain import probe_domain
    rng = random.Random()
    tried = set()
    while len(tried) < 101:
        d = rng.randint(1, 101)
        if d in tried:
            continue
        tried.add(d)
        if not probe_domain(d, wait=0.4)['nodes']:
            return d, 'random, free'
    raise ConfigError('no free ROS domain in 1..101 (every one has ROS nodes on it); give --domain-id')


def reserve_bag(bag: str) -> str:
    """Create the bag directory now (atomically, mkdir): a second run on the same path fails here."""
    from fwt_config.files import check_bag_name, enclosing_bag
    bag = os.path.abspath(bag)
    parent = os.path.dirname(bag)
    check_bag_name(bag, '--bag')                   # with the recorder's longest derived name, before it starts
    inside = enclosing_bag(bag)
    if inside:
        raise ConfigError(f'--bag: {bag} lies inside the bag directory {inside}; give a path outside it')
    try:
        os.makedirs(parent, exist_ok=True)
    except OSError as exc:
        raise ConfigError(f'--bag: cannot create the directory {parent}: {exc.strerror}') from None
    try:
        os.mkdir(bag)
    except FileExistsError:
        raise ConfigError(f'--bag: {bag} exists already; give a new path') from None
    except OSError as exc:
        raise ConfigError(f'--bag: cannot create {bag}: {exc.strerror}') from None
    return bag


def _cpu_seconds(pid: int) -> float | None:
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
            f = fh.read().rsplit(')', 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return None


def _stop(procs: dict, names, sig=signal.SIGTERM, timeout: float = 10.0) -> None:
    """Send ``sig`` to the named processes (by PID) and wait; SIGKILL after ``timeout``."""
    alive = [(n, procs[n]) for n in names if n in procs and procs[n].poll() is None]
    for _n, p in alive:
        try:
            p.send_signal(sig)
        except ProcessLookupError:
            pass
    end = time.monotonic() + timeout
    for _n, p in alive:
        try:
            p.wait(max(end - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def run_graph(scenario: str = 'default', bag: str | None = None, controller: str = 'baseline',
              real_time_factor: float = 0.0, replay_wind: str | None = None, storage: str = 'mcap',
              domain_id: int | None = None, duration: float | None = None, progress: bool = True,
              log_dir: str | None = None, command_timeout: float = 10.0, startup_timeout: float = 30.0,
              controller_cmd: list | None = None, stream=None, keep_logs: bool = False,
              plant_params: dict | None = None, recorder_params: dict | None = None,
              discon_lib: str | None = None, discon_in: str | None = None,
              controller_params: dict | None = None) -> RunResult:
    """Run the node graph for a scenario and return a :class:`RunResult`.

    controller: 'baseline', 'nacelle_feedback' or 'discon' (the executables controller,
    controller_nacelle_feedback, controller_discon), or 'external' (no controller is started: the
    user starts one on the printed domain); controller_cmd: argv of any other controller process
    (it gets the run's environment and ``--ros-args --params-file PARAMS``).
    domain_id: None = an exported ROS_DOMAIN_ID, else a random free domain.
    """
    from fwt_compose.scenario import load_scenario
    stream = stream or sys.stderr
    if controller not in CONTROLLERS:
        raise ConfigError(f"--controller: '{controller}' is not accepted; expected one of "
                          f"{', '.join(CONTROLLERS)}")
    if controller_cmd is not None and not controller_cmd:
        raise ConfigError('--controller-cmd: empty command')
    if (discon_lib or discon_in) and controller != 'discon':
        raise ConfigError('--discon-lib/--discon-in need --controller discon')
    if storage not in ('mcap', 'sqlite3'):
        raise ConfigError(f"--storage: '{storage}' is not accepted; expected mcap or sqlite3")
    if not (0.0 <= real_time_factor <= 1000.0):
        raise ConfigError(f'--real-time-factor: {real_time_factor:g} is out of range; expected [0, 1000] '
                          f'(0 = lockstep, as fast as possible)')
    kind = controller if controller in ('baseline', 'nacelle_feedback') else None
    overrides = {'controller': {'kind': kind}} if kind else {}
    if duration:
        overrides['duration'] = duration
    scn = load_scenario(scenario, overrides, {'duration': '--duration'})   # validates before anything starts
    scn_path = os.path.abspath(scn.source)
    discon = None
    if controller == 'discon':
        from fwt_controller.discon import resolve_files
        discon = resolve_files(discon_lib, discon_in)   # ConfigError naming the missing/wrong file
    if bag is not None and bag == '':
        raise ConfigError("--bag: empty path")
    if replay_wind is not None:
        from fwt_ros.bag import read_raw
        from fwt_ros import topics as T
        replay_wind = os.path.abspath(replay_wind)
        rows = read_raw(replay_wind, {T.WIND})     # BagError (a ConfigError) if unreadable
        if not rows:
            raise ConfigError(f'--replay-wind: {replay_wind} has no /fwt/wind messages')
        last = max(T.header_stamp_ns(r[3]) for r in rows) / T.NS
        if last < scn.duration - 1e-6:
            raise ConfigError(f'--replay-wind: {replay_wind}: /fwt/wind ends at t = {last:g} s; the run needs '
                              f'{scn.duration:g} s')
    domain_id, domain_how = choose_domain(domain_id)
    if bag is not None:
        bag = reserve_bag(bag)                     # from here on the path is ours

    own_logs = log_dir is None
    log_dir = log_dir or tempfile.mkdtemp(prefix='fwt-run-')
    os.makedirs(log_dir, exist_ok=True)
    env = ros_env(domain_id, log_dir)
    env.update(FWT_SCENARIO=scn_path, FWT_DURATION=repr(float(scn.duration)), FWT_DT=repr(float(scn.dt)))
    common = {'scenario': scn_path, 'duration': float(scn.duration), 'startup_timeout': float(startup_timeout)}
    ctl_exe = CONTROLLERS[controller]
    if controller_cmd:
        ctl_exe = None
    per_node = {
        # parameters every node of the run may read (an external controller too)
        '/**': {'scenario': scn_path, 'duration': float(scn.duration), 'use_sim_time': True},
        'plant': {**common, 'real_time_factor': float(real_time_factor),
                  'command_timeout': float(command_timeout), 'wait_for_recorder': bag is not None,
                  'progress_period': 0.5, **(plant_params or {})},
    }
    if ctl_exe:
        per_node[ctl_exe] = {**common, 'min_command_subscribers': 2 if bag else 1, **(controller_params or {})}
        if controller == 'baseline':
            per_node[ctl_exe]['kind'] = 'baseline'
        if discon:
            per_node[ctl_exe].update(discon_lib=discon[0], discon_in=discon[1],
                                     work_dir=os.path.join(log_dir, 'discon'))
    if replay_wind:
        per_node['player'] = {'bag': replay_wind, 'duration': float(scn.duration),
                              'startup_timeout': float(startup_timeout)}
        inp = 'player'
    else:
        per_node['environment'] = dict(common)
        inp = 'environment'
    if bag:
        per_node['recorder'] = {'bag': bag, 'bag_reserved': True, 'storage': storage,
                                'plant_timeout': 3.0, **(recorder_params or {})}
    params = write_params(os.path.join(log_dir, 'params.yaml'), per_node)

    hosted = bool(ctl_exe or controller_cmd)
    order = (['recorder'] if bag else []) + [inp] + (['controller'] if hosted else []) + ['plant']
    if controller == 'external' and not controller_cmd:
        stream.write(f'{scn.name}: external controller: start it on ROS_DOMAIN_ID={domain_id} '
                     f'(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), for example\n'
                     f'    ROS_DOMAIN_ID={domain_id} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST '
                     f'python examples/pi_controller.py --ros-args --params-file {params}\n'
                     f'  it must answer each /fwt/measurement with one /fwt/command of the same stamp '
                     f'(docs/interfaces.md); waiting up to {startup_timeout:g} s for it\n')
        stream.flush()
    procs: dict[str, subprocess.Popen] = {}
    logs: dict[str, str] = {}
    files = []
    result: dict = {}
    t_wall = time.monotonic()
    interrupted = False
    failed = ''
    user_error = False
    late, warnings = [], []          # nodes stopped after the plant ended; what to tell the user

    def reader(pipe, fh):
        for line in pipe:
            fh.write(line)
            fh.flush()
            if line.startswith('PROGRESS '):
                d = json.loads(line[9:])
                result['_progress'] = d
                if progress:
                    rtf = d['t'] / d['wall'] if d['wall'] > 0 else 0.0
                    pct = 100.0 * d['k'] / d['n'] if d['n'] else 100.0
                    stream.write(f'\r{scn.name}: t = {d["t"]:8.1f} / {scn.duration:.0f} s ({pct:5.1f} %), '
                                 f'{rtf:7.1f}x real time')
                    stream.flush()
            elif line.startswith('RESULT '):
                result.update(json.loads(line[7:]))
                if progress and result.get('wall'):
                    pct = 100.0 * result['steps'] / result['n'] if result.get('n') else 100.0
                    stream.write(f'\r{scn.name}: t = {result["t"]:8.1f} / {scn.duration:.0f} s ({pct:5.1f} %), '
                                 f'{result["rtf"]:7.1f}x real time')
                    stream.flush()

    threads = []
    cpu: dict = {}
    old_term = None
    if threading.current_thread() is threading.main_thread():
        def _term(_s, _f):
            raise KeyboardInterrupt
        old_term = signal.signal(signal.SIGTERM, _term)     # SIGTERM to fwt run: stop the graph cleanly
    try:
        for name in order:
            logs[name] = os.path.join(log_dir, f'{name}.log')
            fh = open(logs[name], 'w', encoding='utf-8')
            files.append(fh)
            if name == 'controller' and controller_cmd:
                cmd = list(controller_cmd) + ['--ros-args', '--params-file', params]
            else:
                cmd = node_command(ctl_exe if name == 'controller' else name, params)
            try:
                if name == 'plant':
                    p = subprocess.Popen(cmd, env=env, stdout=subprocess.PIPE, stderr=fh, text=True,
                                         start_new_session=True)
                    th = threading.Thread(target=reader, args=(p.stdout, fh), daemon=True)
                    th.start()
                    threads.append(th)
                else:
                    p = subprocess.Popen(cmd, env=env, stdout=fh, stderr=subprocess.STDOUT,
                                         start_new_session=True)
            except OSError as exc:
                raise ConfigError(f'--controller-cmd: cannot start {cmd[0]}: {exc.strerror}') from None
            procs[name] = p
        plant = procs['plant']

        def sample():
            for nm, pr in procs.items():
                c = _cpu_seconds(pr.pid) if pr.poll() is None else None
                if c is not None:
                    cpu[nm] = c
        last_sample = 0.0
        while plant.poll() is None:
            if time.monotonic() - last_sample > 0.25:
                sample()
                last_sample = time.monotonic()
            for name, p in procs.items():
                if name == 'plant' or p.poll() is None:
                    continue
                rc = p.returncode
                if rc == 2:
                    failed = f'{name}: {_error_line(logs[name])}'
                    user_error = True
                elif rc != 0:
                    line = _error_line(logs[name]) if rc > 0 else ''
                    failed = _ended(name, rc) + (f': {line}' if line else
                                                 (' (no output in its log)' if rc > 0 else ''))
                if failed:
                    break
            if failed:
                _stop(procs, ['plant'])
                break
            time.sleep(0.05)
        for th in threads:
            th.join(5.0)
        if not failed and plant.returncode is not None and plant.returncode < 0:
            failed = _ended('plant', plant.returncode)
            pg = result.get('_progress')
            if pg:
                failed += f' (last progress: t = {pg["t"]:.1f} s)'
        # the others end on the plant's final /fwt/status (or notice a vanished plant within 3 s);
        # the recorder may still drain its backlog
        deadline = time.monotonic() + (6.0 if failed else 3.0)
        for name in order:
            if name == 'plant':
                continue
            p = procs[name]
            # the recorder may drain a backlog after a complete run; after a failure it is stopped sooner
            # (SIGTERM: it writes what it holds and closes the bag), not after the whole drain window
            extra = 0.0 if name != 'recorder' else (3.0 if failed else max(30.0, 0.5 * (time.monotonic() - t_wall)))
            try:
                p.wait(max(deadline + extra - time.monotonic(), 0.1))
            except subprocess.TimeoutExpired:
                late.append(name)
                _stop(procs, [name], signal.SIGTERM, 15.0)
    except KeyboardInterrupt:
        interrupted = True
        _stop(procs, ['plant'], signal.SIGTERM, 10.0)
        _stop(procs, [n for n in order if n not in ('plant', 'recorder')], signal.SIGTERM, 10.0)
        _stop(procs, ['recorder'], signal.SIGTERM, 30.0)
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        _stop(procs, [n for n in order if n != 'recorder'], signal.SIGTERM, 10.0)
        _stop(procs, ['recorder'], signal.SIGTERM, 30.0)
        for fh in files:
            fh.close()
        if progress and result:
            stream.write('\n')
            stream.flush()
    result.pop('_progress', None)
    wall = time.monotonic() - t_wall
    node_rc = {n: p.returncode for n, p in procs.items()}
    state = result.get('state', 'failed')
    message = result.get('message', '')
    if interrupted:
        state, message, rc = 'stopped', 'interrupted (SIGINT/SIGTERM to fwt run)', 130
    elif failed:
        state, message, rc = 'failed', failed, (2 if user_error else 1)
    elif state == 'done':
        rc = 0
        bad = {n: c for n, c in node_rc.items() if c != 0}
        # A node that had to be stopped after the plant finished did its part: its messages are in the plant's
        # result and the bag. Only a hang on the way out (rclpy/DDS shutdown, see fwt_ros._node.CLOSE_TIMEOUT)
        # is left, so it is a warning unless the bag was not closed.
        settled = {n: c for n, c in bad.items() if n in late and (n != 'recorder' or not bag or
                                                                  os.path.exists(os.path.join(bag, 'metadata.yaml')))}
        for n, c in settled.items():
            warnings.append(f'{n} did not exit after the end of a complete run and was stopped ({_ended(n, c)}); '
                            f'its work was complete (log: {logs.get(n, "?")})')
            del bad[n]
        if bad:
            state, rc = 'failed', 1
            message = '; '.join(_ended(n, c) + (f': {_error_line(logs[n])}' if c > 0 else '')
                                for n, c in bad.items())
    else:
        rc = 2 if node_rc.get('plant') == 2 else 1        # 2: a user error the plant refused
        user_error = rc == 2
        if not message:
            message = _error_line(logs.get('plant', '')) or 'the plant ended without a result'
    bag_state = 'none'
    if bag:
        if os.path.exists(os.path.join(bag, 'metadata.yaml')):
            bag_state = 'closed'
        elif os.path.isdir(bag) and any(f.endswith(('.mcap', '.db3')) for f in os.listdir(bag)):
            bag_state = 'unclosed'
        else:
            try:
                os.rmdir(bag)              # reserved but never written: leave nothing behind
            except OSError:
                pass
    res = RunResult(rc=rc, state=state, message=message, result=result, bag=bag, wall=wall, node_rc=node_rc,
                    log_dir=log_dir, logs=logs, node_cpu=dict(cpu), domain_id=domain_id, domain_how=domain_how,
                    bag_state=bag_state, user_error=user_error, warnings=warnings)
    if own_logs and rc == 0 and not keep_logs and not warnings:
        shutil.rmtree(log_dir, ignore_errors=True)
        res.log_dir, res.logs = '', {}
    return res
