"""The node graph of ``fwt run`` as data: which processes, with which command, parameters and environment.

:class:`RunOptions` is what was asked (``fwt run``'s options, or :func:`fwt_studies.launcher.run_graph`'s
keywords); :func:`resolve_inputs` checks it before anything starts; :func:`build_spec` turns it, with the
chosen domain and the run's log folder, into a :class:`GraphSpec`. Building a spec starts nothing and writes
nothing, so a test can look at it without ROS. launch/fwt.launch.py takes its node list and parameters from
:func:`launch_nodes` here.
"""
from __future__ import annotations

import os
import sys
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

#: node executable -> (module of fwt_ros, function)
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
STORAGES = ('mcap', 'sqlite3')
CONSOLE_FORMAT = '[{severity}] [{name}]: {message}'
#: a node-log line of this severity is a warning of the run (the console format above puts it first)
WARNING_PREFIX = '[WARN]'


@dataclass
class RunOptions:
    """What a run was asked to do (the options of ``fwt run``); SI units. None: the default."""
    scenario: str = 'default'
    bag: str | None = None                  # None: no recording
    controller: str = 'baseline'            # a key of CONTROLLERS
    real_time_factor: float = 0.0           # 0 = lockstep
    replay_wind: str | None = None          # bag whose /fwt/wind replaces the scenario's wind
    storage: str = 'mcap'
    domain_id: int | None = None            # None: an exported ROS_DOMAIN_ID, else a random free one
    duration: float | None = None           # s
    command_timeout: float = 10.0           # s of wall time
    startup_timeout: float = 30.0           # s of wall time
    controller_cmd: list | None = None      # argv of a controller process to host
    plant_params: dict | None = None        # extra ROS parameters per node (tests)
    recorder_params: dict | None = None
    controller_params: dict | None = None
    discon_lib: str | None = None
    discon_in: str | None = None
    namespace: str = 'fwt'                  # of the nodes and topics (/NS/...); see fwt_ros.topics.DEFAULT_NS
    model: str | None = None                # 4dof | 9dof: the scenario's variant.model overridden (fwt run --model)
    foxglove: int | None = None             # live view: Foxglove WebSocket port on loopback (0: any free), None: off


@dataclass
class Inputs:
    """What :func:`resolve_inputs` found: the loaded scenario, the DISCON files, the replayed bag."""
    scenario: object
    discon: tuple | None = None             # (library, parameter file), absolute
    replay_wind: str | None = None          # absolute


@dataclass
class NodeSpec:
    """One process of the graph."""
    name: str                               # its role and log name: recorder, environment, player, controller, plant
    command: list                           # argv
    log: str                                # file that gets its stdout and stderr
    executable: str | None = None           # the fwt node (lib/fwt/<executable>); None: the user's command
    env: dict = field(default_factory=dict)  # set on top of GraphSpec.env for this process
    reads_stdout: bool = False              # the plant: PROGRESS / RUNNING / RESULT lines on stdout
    foreign: bool = False                   # a hosted controller (--controller-cmd): gets foreign_env


@dataclass
class GraphSpec:
    """One run of the node graph, ready to start: every process, its command, parameters and environment."""
    scenario_name: str
    scenario_path: str
    duration: float                         # s
    dt: float                               # control step, s
    controller: str                         # the --controller choice
    controller_cmd: list | None
    discon: tuple | None
    mode: str                               # lockstep | real_time
    real_time_factor: float
    domain_id: int
    domain_how: str                         # given | from ROS_DOMAIN_ID | random, free
    bag: str | None                         # absolute; None: no recording
    storage: str
    replay_wind: str | None
    startup_timeout: float                  # s
    command_timeout: float                  # s
    log_dir: str
    params_file: str                        # the one --params-file of every process
    parameters: dict                        # section ('/**' or node name) -> ROS parameters
    env: dict                               # environment of every process
    nodes: list                             # NodeSpec, in start order (the plant last)
    namespace: str = 'fwt'                  # the nodes' namespace (fwt run --namespace)

    @property
    def external(self) -> bool:
        """No controller is started: the user starts one on the printed domain."""
        return self.controller == 'external' and not self.controller_cmd

    def node(self, name: str) -> NodeSpec | None:
        return next((n for n in self.nodes if n.name == name), None)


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


def graph_env(domain_id: int, log_dir: str, base=None) -> dict:
    """Environment of a graph process: loopback discovery, private domain, own log dir (nothing is written)."""
    env = dict(os.environ if base is None else base)
    env.update(ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', ROS_DOMAIN_ID=str(domain_id),
               ROS_LOG_DIR=os.path.join(log_dir, 'ros'),
               FASTRTPS_DEFAULT_PROFILES_FILE=os.path.join(log_dir, 'fast_discovery.xml'), PYTHONUNBUFFERED='1')
    env.setdefault('RCUTILS_CONSOLE_OUTPUT_FORMAT', CONSOLE_FORMAT)
    env.setdefault('RMW_FASTRTPS_PUBLICATION_MODE', 'SYNCHRONOUS')   # see fwt_ros/_node.py
    env.pop('ROS_LOCALHOST_ONLY', None)
    return env


#: variables that carry fwt's interpreter into a child; never given to a hosted controller
#: (_ROS_WHEELS_BOOTSTRAP_COMPLETE: the ROS wheels' re-exec guard, ros2-wheels.md pitfall 2: a python of
#: another venv that inherits it does not re-exec and loads fwt's librcl.so with fwt's LD_LIBRARY_PATH)
FOREIGN_DROP = ('_ROS_WHEELS_BOOTSTRAP_COMPLETE', 'PYTHONHOME', 'PYTHONEXECUTABLE', '__PYVENV_LAUNCHER__')
#: path lists whose fwt entries (under fwt's venv or source tree) are dropped for a hosted controller
FOREIGN_PATHS = ('LD_LIBRARY_PATH', 'PYTHONPATH', 'AMENT_PREFIX_PATH', 'PATH', 'CMAKE_PREFIX_PATH')


def fwt_prefixes() -> list[str]:
    """Directories that belong to fwt's interpreter: its venv (sys.prefix) and fwt's source tree."""
    here = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    out = {os.path.realpath(sys.prefix), os.path.realpath(here)}
    if os.environ.get('VIRTUAL_ENV'):
        out.add(os.path.realpath(os.environ['VIRTUAL_ENV']))
    return sorted(out)


def foreign_env(env: dict, prefixes=None) -> dict:
    """The environment of a hosted controller (--controller-cmd): the run's, less fwt's interpreter.

    Kept: ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE, RMW_*, ROS_LOG_DIR, the discovery profile, FWT_*, and
    every path entry that is not fwt's. Dropped: the ROS wheels' bootstrap guard, VIRTUAL_ENV (if it is fwt's
    venv) and every entry of LD_LIBRARY_PATH, PYTHONPATH, AMENT_PREFIX_PATH, PATH, CMAKE_PREFIX_PATH under fwt's
    venv or source tree (issue 20.1): a controller of another venv or a colcon workspace then sets up its own
    libraries, exactly as when it is started by hand."""
    prefixes = fwt_prefixes() if prefixes is None else prefixes

    def ours(entry: str) -> bool:
        if not entry:
            return True
        r = os.path.realpath(entry)
        return any(r == p or r.startswith(p + os.sep) for p in prefixes)
    out = {k: v for k, v in env.items() if k not in FOREIGN_DROP}
    if out.get('VIRTUAL_ENV') and ours(out['VIRTUAL_ENV']):
        del out['VIRTUAL_ENV']
    for key in FOREIGN_PATHS:
        if key in out:
            kept = [e for e in out[key].split(os.pathsep) if not ours(e)]
            if kept:
                out[key] = os.pathsep.join(kept)
            else:
                del out[key]
    if 'PATH' not in out:
        out['PATH'] = os.defpath
    return out


def write_discovery_profile(log_dir: str) -> str:
    """The fast-discovery Fast DDS profile that graph_env points at (ros2-wheels.md §6.6)."""
    os.makedirs(log_dir, exist_ok=True)
    xml = os.path.join(log_dir, 'fast_discovery.xml')
    if not os.path.exists(xml):
        with open(xml, 'w', encoding='utf-8') as fh:
            fh.write(FAST_DISCOVERY_XML)
    return xml


def ros_env(domain_id: int, log_dir: str, base=None) -> dict:
    """graph_env, with its log dir and discovery profile written (for nodes started one by one)."""
    write_discovery_profile(log_dir)
    return graph_env(domain_id, log_dir, base)


def namespace_args(namespace: str) -> list:
    """--ros-args rules that put a node into the graph namespace ``namespace``: ``-r __ns:=/NS``, and for a
    namespace other than the default, ``-r /clock:=/NS/clock`` (each graph has its own simulated time)."""
    from fwt_ros.topics import DEFAULT_NS
    if namespace == DEFAULT_NS:
        return []
    return ['-r', f'__ns:=/{namespace}', '-r', f'/clock:=/{namespace}/clock']


def write_params(path: str, per_node: dict) -> str:
    """--params-file with one section per node name, in any namespace (``/**/NAME``; ``/**``: every node)."""
    doc = {(name if name.startswith('/') else f'/**/{name}'): {'ros__parameters': p} for name, p in per_node.items()}
    with open(path, 'w', encoding='utf-8') as fh:
        yaml.safe_dump(doc, fh, sort_keys=True)
    return path


def check_options(o: RunOptions) -> None:
    """The choices and ranges of the options (ConfigError naming the option)."""
    if o.controller not in CONTROLLERS:
        raise ConfigError(f"--controller: '{o.controller}' is not accepted; expected one of "
                          f"{', '.join(CONTROLLERS)}")
    if o.controller_cmd is not None and not o.controller_cmd:
        raise ConfigError('--controller-cmd: empty command')
    if (o.discon_lib or o.discon_in) and o.controller != 'discon':
        raise ConfigError('--discon-lib/--discon-in need --controller discon')
    if o.storage not in STORAGES:
        raise ConfigError(f"--storage: '{o.storage}' is not accepted; expected mcap or sqlite3")
    from fwt_ros.topics import check_namespace
    check_namespace(o.namespace)
    if o.foxglove is not None:
        if o.bag is None:
            raise ConfigError('--foxglove: the live view is served by the recorder; it needs a bag '
                              '(drop --no-bag)')
        if not (isinstance(o.foxglove, int) and 0 <= o.foxglove <= 65535):
            raise ConfigError(f'--foxglove: port {o.foxglove!r} is out of range; expected [0, 65535] (0: any free)')
    if not (0.0 <= o.real_time_factor <= 1000.0):
        raise ConfigError(f'--real-time-factor: {o.real_time_factor:g} is out of range; expected [0, 1000] '
                          f'(0 = lockstep, as fast as possible)')


def resolve_inputs(o: RunOptions) -> Inputs:
    """Check the options and load what they name (scenario, DISCON files, the replayed bag) before anything
    starts; ConfigError naming the option, file or key."""
    from fwt_compose.scenario import load_scenario
    check_options(o)
    kind = o.controller if o.controller in ('baseline', 'nacelle_feedback') else None
    overrides = {'controller': {'kind': kind}} if kind else {}
    if o.duration:
        overrides['duration'] = o.duration
    if o.model:
        overrides['variant'] = {'model': o.model}
    scn = load_scenario(o.scenario, overrides, {'duration': '--duration', 'variant': '--model'})
    discon = None
    if o.controller == 'discon':
        from fwt_controller.discon import resolve_files
        discon = resolve_files(o.discon_lib, o.discon_in)   # ConfigError naming the missing/wrong file
    if o.bag is not None and o.bag == '':
        raise ConfigError("--bag: empty path")
    replay = None
    if o.replay_wind is not None:
        replay = _check_replay(o.replay_wind, scn.duration)
    return Inputs(scn, discon, replay)


def _check_replay(path: str, duration: float) -> str:
    """The replayed bag, absolute, if its /fwt/wind covers the run (ConfigError otherwise)."""
    from fwt_ros.bag import read_raw
    from fwt_ros import topics as T
    path = os.path.abspath(path)
    rows = read_raw(path, {T.WIND})     # BagError (a ConfigError) if unreadable
    if not rows:
        raise ConfigError(f'--replay-wind: {path} has no /fwt/wind messages')
    last = max(T.header_stamp_ns(r[3]) for r in rows) / T.NS
    if last < duration - 1e-6:
        raise ConfigError(f'--replay-wind: {path}: /fwt/wind ends at t = {last:g} s; the run needs '
                          f'{duration:g} s')
    return path


def node_parameters(o: RunOptions, inp: Inputs, bag: str | None, log_dir: str) -> dict:
    """ROS parameters of the run, by section: '/**' for every node (an external controller too), then each
    node by name."""
    scn = inp.scenario
    path = os.path.abspath(scn.source)
    common = {'scenario': path, 'duration': float(scn.duration), 'startup_timeout': float(o.startup_timeout)}
    per_node = {
        '/**': {'scenario': path, 'duration': float(scn.duration), 'use_sim_time': True,
                **({'model': o.model} if o.model else {})},
        'plant': {**common, 'real_time_factor': float(o.real_time_factor),
                  'command_timeout': float(o.command_timeout), 'wait_for_recorder': bag is not None,
                  'progress_period': 0.5, 'stop_reason_file': os.path.join(log_dir, 'stop_reason'),
                  **(o.plant_params or {})},
    }
    exe = controller_executable(o)
    if exe:
        per_node[exe] = {**common, 'min_command_subscribers': 2 if bag else 1, **(o.controller_params or {})}
        if o.controller == 'baseline':
            per_node[exe]['kind'] = 'baseline'
        if inp.discon:
            per_node[exe].update(discon_lib=inp.discon[0], discon_in=inp.discon[1],
                                 work_dir=os.path.join(log_dir, 'discon'))
    if inp.replay_wind:
        per_node['player'] = {'bag': inp.replay_wind, 'duration': float(scn.duration),
                              'startup_timeout': float(o.startup_timeout)}
    else:
        per_node['environment'] = dict(common)
    if bag:
        per_node['recorder'] = {'bag': bag, 'bag_reserved': True, 'storage': o.storage,
                                'plant_timeout': 3.0, **(o.recorder_params or {})}
        if o.foxglove is not None:
            per_node['recorder']['foxglove_port'] = int(o.foxglove)
    return per_node


def controller_executable(o: RunOptions) -> str | None:
    """The fwt controller node to start, or None (--controller external, or --controller-cmd)."""
    return None if o.controller_cmd else CONTROLLERS[o.controller]


def start_order(o: RunOptions, recording: bool, replay: bool) -> list:
    """(role, executable) in start order: recorder, input, controller, plant (the plant last: it waits for the
    others). The controller's executable is None for --controller-cmd; there is no controller role for
    --controller external."""
    order = [('recorder', 'recorder')] if recording else []
    order.append(('player', 'player') if replay else ('environment', 'environment'))
    if controller_executable(o) or o.controller_cmd:
        order.append(('controller', controller_executable(o)))
    return order + [('plant', 'plant')]


def build_spec(o: RunOptions, inp: Inputs, domain_id: int, domain_how: str, log_dir: str,
               bag: str | None = None, base_env=None) -> GraphSpec:
    """The graph of a checked request on a chosen domain, with its files under ``log_dir``; ``bag``: the
    reserved bag directory (absolute), or None for no recording."""
    scn = inp.scenario
    path = os.path.abspath(scn.source)
    params_file = os.path.join(log_dir, 'params.yaml')
    env = graph_env(domain_id, log_dir, base_env)
    env.update(FWT_SCENARIO=path, FWT_DURATION=repr(float(scn.duration)), FWT_DT=repr(float(scn.dt)))
    nodes = []
    for name, exe in start_order(o, bag is not None, inp.replay_wind is not None):
        ns_args = namespace_args(o.namespace)
        if exe is None:
            cmd = list(o.controller_cmd) + ['--ros-args', '--params-file', params_file, *ns_args]
        else:
            cmd = node_command(exe, params_file, ns_args)
        # a DISCON library runs inside the node's process: Python's fault handler writes the Python stack of a
        # crash in it to the log (the process still dies of the signal)
        extra = {'PYTHONFAULTHANDLER': '1'} if exe == 'controller_discon' else {}
        nodes.append(NodeSpec(name, cmd, os.path.join(log_dir, f'{name}.log'), exe, extra, name == 'plant',
                              foreign=exe is None))
    return GraphSpec(
        scenario_name=scn.name, scenario_path=path, duration=float(scn.duration), dt=float(scn.dt),
        controller=o.controller, controller_cmd=list(o.controller_cmd) if o.controller_cmd else None,
        discon=inp.discon, mode='real_time' if o.real_time_factor > 0 else 'lockstep',
        real_time_factor=float(o.real_time_factor), domain_id=domain_id, domain_how=domain_how, bag=bag,
        storage=o.storage, replay_wind=inp.replay_wind, startup_timeout=float(o.startup_timeout),
        command_timeout=float(o.command_timeout), log_dir=log_dir, params_file=params_file,
        parameters=node_parameters(o, inp, bag, log_dir), env=env, nodes=nodes, namespace=o.namespace)


def launch_nodes(controller: str, scenario: str, bag: str, storage: str, real_time_factor: float,
                 discon_lib: str = '', discon_in: str = '') -> list:
    """(executable, parameters) of launch/fwt.launch.py, in start order: the same nodes as ``fwt run``, with
    the parameters that a launch file sets on top of each node's config/ros/<executable>.yaml (the rest come
    from there: ``ros2 launch`` resolves no scenario and reserves no bag)."""
    if controller not in CONTROLLERS:
        raise ConfigError(f"controller: '{controller}' is not one of {', '.join(CONTROLLERS)}")
    o = RunOptions(scenario=scenario, controller=controller, storage=storage,
                   real_time_factor=float(real_time_factor))
    recording = bool(bag)
    common = {'scenario': scenario}
    params = {
        'recorder': {'bag': bag, 'storage': storage},
        'environment': common,
        'plant': {**common, 'wait_for_recorder': recording, 'real_time_factor': float(real_time_factor)},
    }
    exe = controller_executable(o)
    if exe:
        params[exe] = {**common, 'min_command_subscribers': 2 if recording else 1}
        if exe == 'controller':
            params[exe]['kind'] = controller
        if exe == 'controller_discon':
            params[exe].update(discon_lib=discon_lib, discon_in=discon_in)
    return [(exe, params[exe]) for _name, exe in start_order(o, recording, False)]


def plan(o: RunOptions, log_dir: str, domain_id: int | None = None) -> GraphSpec:
    """The spec ``fwt run`` would start for ``o`` on ``domain_id`` (default: o.domain_id, --domain-id), without
    side effects: the domain is not looked at and the bag not reserved (fwt_studies.launcher.prepare does both)."""
    if domain_id is None and o.domain_id is None:
        raise ValueError('plan: give a domain (--domain-id); choosing a free one needs a look at the domains')
    domain_id, how = (o.domain_id, 'given') if domain_id is None else (domain_id, 'given')
    return build_spec(o, resolve_inputs(o), domain_id, how, log_dir,
                      os.path.abspath(o.bag) if o.bag is not None else None)
