"""``fwt run``: start the node graph as separate processes, as a launch file would.

Every process gets ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST, the same private
ROS_DOMAIN_ID, its own ROS_LOG_DIR and the fast-discovery Fast DDS profile (ros2-wheels.md
§6.6); parameters go through one generated ``--params-file``. The launcher waits for the
plant to finish, lets the other nodes end on the plant's final /fwt/status, stops any
left by process group (SIGTERM, SIGKILL only as the last resort) and returns a summary.

The graph itself is data (fwt_studies/graph_spec.py: :class:`GraphSpec`); starting, watching and
stopping its processes is fwt_studies/graph_process.py; reading the node logs fwt_studies/node_logs.py.
"""
from __future__ import annotations

import os
import random
import shutil
import signal
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field

from fwt_config.schema import ConfigError

from . import graph_process as gp
from .graph_spec import GraphSpec, RunOptions, build_spec, namespace_args, resolve_inputs
from .node_logs import ended, error_line, log_warnings

#: nodes whose presence on a domain means another fwt graph uses it
GRAPH_NODES = ('plant', 'environment', 'recorder', 'player')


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
    warnings: list = field(default_factory=list)   # a node stopped after a complete run, a node's logged warning


def lock_domain(domain_id: int, namespace: str):
    """Hold the machine-wide lock of (domain, namespace) for this run: an open file with an exclusive flock,
    or None if another fwt run holds it. Two runs started at the same instant both find the domain empty
    (discovery takes time); the lock lets exactly one of them have it (issue 20.6). The kernel drops the lock
    when the holder exits, also on SIGKILL: no stale locks."""
    import fcntl
    path = os.path.join(tempfile.gettempdir(), f'fwt-domain-{int(domain_id)}-{namespace}.lock')
    try:
        fh = open(path, 'a+', encoding='ascii')
    except OSError:
        return False                     # cannot lock (read-only /tmp): fall back to the discovery check
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.close()
        return None
    fh.seek(0)
    fh.truncate()
    fh.write(f'{os.getpid()}\n')
    fh.flush()
    return fh


def _lock_holder(domain_id: int, namespace: str) -> str:
    path = os.path.join(tempfile.gettempdir(), f'fwt-domain-{int(domain_id)}-{namespace}.lock')
    try:
        with open(path, encoding='ascii') as fh:
            pid = fh.read().strip()
        return f' (PID {pid})' if pid.isdigit() else ''
    except OSError:
        return ''


_LOCKS: dict = {}       # (domain, namespace) -> the lock file this process holds


def release_domain(domain_id: int, namespace: str) -> None:
    fh = _LOCKS.pop((domain_id, namespace), None)
    if fh:
        fh.close()


def choose_domain(domain_id: int | None, stream=None, namespace: str = 'fwt') -> tuple[int, str]:
    """(domain, how): the explicit ``--domain-id``, else an exported ROS_DOMAIN_ID, else a random free
    one. An explicit or exported domain that another fwt graph uses in ``namespace`` is refused
    (ConfigError). The chosen (domain, namespace) is locked for this process (lock_domain) until
    release_domain."""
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
        seen = probe_domain(domain_id, wait=1.0, namespace=namespace)
        ns_text = '' if namespace == 'fwt' else f' in namespace /{namespace}'
        if seen['graph']:
            who = (f'nodes {", ".join(seen["nodes"])}' if seen['nodes'] else
                   f'a publisher on /{namespace}/measurement')
            raise ConfigError(f'ROS_DOMAIN_ID {domain_id} ({how}): another fwt graph is running there{ns_text} '
                              f'({who}); choose another --domain-id or --namespace, or leave the domain unset for '
                              f'a free one')
        fh = lock_domain(domain_id, namespace)
        if fh is None:
            raise ConfigError(f'ROS_DOMAIN_ID {domain_id} ({how}): another fwt graph is starting there{ns_text} '
                              f'at the same time (fwt run{_lock_holder(domain_id, namespace)} holds it); choose '
                              f'another --domain-id or --namespace, or leave the domain unset for a free one')
        if fh:
            _LOCKS[(domain_id, namespace)] = fh
        return domain_id, how
    from fwt_ros.domain import probe_domain
    rng = random.Random()
    tried = set()
    while len(tried) < 101:
        d = rng.randint(1, 101)
        if d in tried:
            continue
        tried.add(d)
        if not probe_domain(d, wait=0.4, namespace=namespace)['nodes']:
            fh = lock_domain(d, namespace)
            if fh is None:
                continue                     # another run took it just now
            if fh:
                _LOCKS[(d, namespace)] = fh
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


def run_graph(scenario: str = 'default', *, progress: bool = True, stream=None, log_dir: str | None = None,
              keep_logs: bool = False, **options) -> RunResult:
    """Run the node graph for a scenario and return a :class:`RunResult`.

    ``options`` are the fields of :class:`~fwt_studies.graph_spec.RunOptions`: controller 'baseline',
    'nacelle_feedback' or 'discon' (the executables controller, controller_nacelle_feedback,
    controller_discon), or 'external' (no controller is started: the user starts one on the printed domain);
    controller_cmd: argv of any other controller process (it gets the run's environment and
    ``--ros-args --params-file PARAMS``); domain_id: None = an exported ROS_DOMAIN_ID, else a random free
    domain. progress: a progress line on ``stream`` (default stderr); log_dir: where the node logs go (default
    a temporary folder, removed after a run that is done without warnings unless keep_logs).
    """
    return run(RunOptions(scenario=scenario, **options), progress=progress, stream=stream, log_dir=log_dir,
               keep_logs=keep_logs)


def prepare(options: RunOptions, log_dir: str | None) -> tuple[GraphSpec, bool]:
    """Check the options, choose the domain, reserve the bag, make the log folder: (spec, log folder is ours).
    Every check comes before the bag is reserved and the folder made, so a refused run leaves nothing."""
    inputs = resolve_inputs(options)
    domain_id, domain_how = choose_domain(options.domain_id, namespace=options.namespace)
    try:
        bag = reserve_bag(options.bag) if options.bag is not None else None     # from here on the path is ours
    except ConfigError:
        release_domain(domain_id, options.namespace)
        raise
    own_logs = log_dir is None
    log_dir = log_dir or tempfile.mkdtemp(prefix='fwt-run-')
    os.makedirs(log_dir, exist_ok=True)
    return build_spec(options, inputs, domain_id, domain_how, log_dir, bag), own_logs


def run(options: RunOptions, progress: bool = True, stream=None, log_dir: str | None = None,
        keep_logs: bool = False) -> RunResult:
    """Prepare, start, watch and stop the graph of ``options``; see :func:`run_graph`."""
    stream = stream or sys.stderr
    spec, own_logs = prepare(options, log_dir)
    try:
        return _run(options, spec, own_logs, stream, progress, keep_logs)
    finally:
        release_domain(spec.domain_id, spec.namespace)


def _run(options: RunOptions, spec: GraphSpec, own_logs: bool, stream, progress: bool, keep_logs: bool) -> RunResult:
    if spec.external:
        tell_external(spec, stream)
    if options.foxglove is not None:
        where = f'ws://127.0.0.1:{options.foxglove}' if options.foxglove else 'ws://127.0.0.1 (any free port: the recorder log names it)'
        stream.write(f'{spec.scenario_name}: live view on {where}: in Foxglove, Open connection, Foxglove WebSocket '
                     f'(layout config/foxglove/fwt_layout.json)\n')
        stream.flush()
    g = gp.Graph(spec)
    try:
        failure, interrupted, late = execute(g, progress_printer(spec, stream) if progress else (lambda d: None))
    except ConfigError:                 # a --controller-cmd that cannot be started: leave no empty bag behind
        bag_state(spec.bag)
        raise
    if progress and (g.result or g.progress):
        stream.write('\n')
        stream.flush()
    res = summarize(g, failure, interrupted, late)
    lib_dir = os.path.join(spec.log_dir, 'discon')     # a DISCON library's own files (ROSCO's .RO.dbg*): asked for, kept
    lib_files = os.path.isdir(lib_dir) and bool(os.listdir(lib_dir))
    if own_logs and res.rc == 0 and not keep_logs and not res.warnings and not lib_files:
        shutil.rmtree(spec.log_dir, ignore_errors=True)
        res.log_dir, res.logs = '', {}
    return res


def tell_external(spec: GraphSpec, stream) -> None:
    """What to start for --controller external, and where."""
    d = spec.domain_id
    stream.write(f'{spec.scenario_name}: external controller: start it on ROS_DOMAIN_ID={d} '
                 f'(ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST), for example\n'
                 f'    ROS_DOMAIN_ID={d} ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST '
                 f'python examples/pi_controller.py --ros-args --params-file {spec.params_file}'
                 f'{"".join(" " + a for a in namespace_args(spec.namespace))}\n'
                 f'  it must answer each /fwt/measurement with one /fwt/command of the same stamp '
                 f'(docs/interfaces.md); waiting up to {spec.startup_timeout:g} s for it\n')
    stream.flush()


def progress_printer(spec: GraphSpec, stream):
    """show(d) for the plant's PROGRESS lines and its RESULT: one line, rewritten in place."""
    def show(d):
        if 'steps' in d:                      # the RESULT
            pct = 100.0 * d['steps'] / d['n'] if d.get('n') else 100.0
            rtf = d['rtf']
        else:
            pct = 100.0 * d['k'] / d['n'] if d['n'] else 100.0
            rtf = d['t'] / d['wall'] if d['wall'] > 0 else 0.0
        stream.write(f'\r{spec.scenario_name}: t = {d["t"]:8.1f} / {spec.duration:.0f} s ({pct:5.1f} %), '
                     f'{rtf:7.1f}x real time')
        stream.flush()
    return show


def execute(g: gp.Graph, show) -> tuple:
    """Start the graph, watch it, let it wind down and stop what is left: (failure or None, interrupted,
    nodes stopped after the plant ended). SIGTERM to fwt run stops the graph as SIGINT does."""
    failure, interrupted, late = None, False, []
    old_term = None
    if threading.current_thread() is threading.main_thread():
        def _term(_s, _f):
            raise KeyboardInterrupt
        old_term = signal.signal(signal.SIGTERM, _term)
    try:
        gp.start(g, show)
        failure = gp.watch(g)
        gp.join_readers(g)
        failure = failure or plant_killed(g)
        late = gp.wind_down(g, failure is not None)
    except KeyboardInterrupt:
        interrupted = True
        gp.stop_everything(g, interrupted=True)
    finally:
        if old_term is not None:
            signal.signal(signal.SIGTERM, old_term)
        gp.stop_everything(g)
        gp.close(g)
    return failure, interrupted, late


def plant_killed(g: gp.Graph):
    """A plant that died of a signal, with its last progress."""
    rc = g.procs['plant'].returncode
    if rc is None or rc >= 0:
        return None
    text = ended('plant', rc)
    if g.progress:
        text += f' (last progress: t = {g.progress["t"]:.1f} s)'
    return gp.Failure(text)


def summarize(g: gp.Graph, failure, interrupted: bool, late: list) -> RunResult:
    """The RunResult of a finished graph: state, message and exit code, bag state, warnings."""
    spec = g.spec
    node_rc = {n: p.returncode for n, p in g.procs.items()}
    result = dict(g.result)
    state, message = result.get('state', 'failed'), result.get('message', '')
    user_error, warnings = False, []
    if interrupted:
        state, message, rc = 'stopped', 'interrupted (SIGINT/SIGTERM to fwt run)', 130
    elif failure:
        state, message, rc, user_error = 'failed', failure.message, (2 if failure.user_error else 1), failure.user_error
    elif state == 'done':
        state, message, rc, warnings = done_outcome(g, node_rc, late)
    else:
        rc = 2 if node_rc.get('plant') == 2 else 1        # 2: a user error the plant refused
        user_error = rc == 2
        if not message:
            message = error_line(g.logs.get('plant', '')) or 'the plant ended without a result'
    warnings += leftover_warnings(g) + log_warnings(g.logs)
    return RunResult(rc=rc, state=state, message=message, result=result, bag=spec.bag,
                     wall=time.monotonic() - g.t_start, node_rc=node_rc, log_dir=spec.log_dir, logs=dict(g.logs),
                     node_cpu=dict(g.cpu), domain_id=spec.domain_id, domain_how=spec.domain_how,
                     bag_state=bag_state(spec.bag), user_error=user_error, warnings=warnings)


def done_outcome(g: gp.Graph, node_rc: dict, late: list) -> tuple:
    """(state, message, rc, warnings) of a run the plant finished: a node that failed fails the run.

    A node that had to be stopped after the plant finished did its part: its messages are in the plant's
    result and the bag. Only a hang on the way out (rclpy/DDS shutdown, see fwt_ros._node.CLOSE_TIMEOUT)
    is left, so it is a warning unless the bag was not closed."""
    bag = g.spec.bag
    bad = {n: c for n, c in node_rc.items() if c != 0}
    closed = not bag or os.path.exists(os.path.join(bag, 'metadata.yaml'))
    settled = {n: c for n, c in bad.items() if n in late and (n != 'recorder' or closed)}
    warnings = [f'{n} did not exit after the end of a complete run and was stopped ({ended(n, c)}); '
                f'its work was complete (log: {g.logs.get(n, "?")})' for n, c in settled.items()]
    for n in settled:
        del bad[n]
    if bad:
        return 'failed', '; '.join(ended(n, c) + (f': {error_line(g.logs[n])}' if c > 0 else '')
                                   for n, c in bad.items()), 1, warnings
    return 'done', g.result.get('message', ''), 0, warnings


def leftover_warnings(g: gp.Graph) -> list:
    """Processes of a node's group still alive after the node itself had exited (stopped with the group)."""
    return [f'{n}: {len(pids)} process(es) it started (PID {", ".join(map(str, pids))}) were still running after '
            f'it exited and were stopped with its process group' for n, pids in g.leftovers.items()]


def bag_state(bag: str | None) -> str:
    """none | closed | unclosed (a storage file without metadata.yaml); a reserved bag never written is removed."""
    if not bag:
        return 'none'
    if os.path.exists(os.path.join(bag, 'metadata.yaml')):
        return 'closed'
    if os.path.isdir(bag) and any(f.endswith(('.mcap', '.db3')) for f in os.listdir(bag)):
        return 'unclosed'
    try:
        os.rmdir(bag)              # reserved but never written: leave nothing behind
    except OSError:
        pass
    return 'none'
