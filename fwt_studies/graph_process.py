"""Start, watch and stop the processes of a :class:`~fwt_studies.graph_spec.GraphSpec`.

Each process is started in its own session, so its own process group (``start_new_session``): a controller
command's children (a shell script's background job, a ``subprocess`` of a Python controller) are in its
group, and stopping a node stops the group: SIGTERM, then SIGKILL after a grace period. Only the groups that
the launcher started are signalled, each by its id (the leader's PID); Linux keeps that id from being reused
while any member of the group is alive.
"""
from __future__ import annotations

import json
import os
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field

from fwt_config.schema import ConfigError

from .graph_spec import GraphSpec, NodeSpec, write_discovery_profile, write_params
from .node_logs import ended, error_line

#: s after a hosted controller ended during the plant's start-up that the launcher waits for the plant's
#: RUNNING or RESULT line before it reports that the controller ended before the run started: a controller
#: leaves by itself on the final /fwt/status of a plant whose start-up failed, and that plant prints its
#: RESULT after up to 1 s of flushing (fwt_ros/plant_node.py); its message is the better one
RUNNING_GRACE = 2.0
#: s between looks at /proc for the members of a process group whose leader has exited
GROUP_POLL = 0.25


@dataclass
class Graph:
    """The running processes of one spec, and what the plant said on stdout."""
    spec: GraphSpec
    procs: dict = field(default_factory=dict)       # role -> Popen (each the leader of its own group)
    logs: dict = field(default_factory=dict)        # role -> log file
    files: list = field(default_factory=list)
    threads: list = field(default_factory=list)
    result: dict = field(default_factory=dict)      # the plant's RESULT line
    progress: dict | None = None                    # the plant's last PROGRESS line
    running: bool = False                           # the plant's RUNNING line came: its start-up is over
    cpu: dict = field(default_factory=dict)         # role -> CPU seconds (user + system), last sample
    leftovers: dict = field(default_factory=dict)   # role -> PIDs of its group still alive after its leader
    shm: dict = field(default_factory=dict)         # role -> Fast DDS segments (/dev/shm names) its process mapped
    shm_removed: list = field(default_factory=list)  # segments of killed nodes that close() removed
    t_start: float = field(default_factory=time.monotonic)


def group_members(pgid: int) -> list[int]:
    """Live (not zombie) processes of process group ``pgid``, from /proc."""
    out = []
    for d in os.listdir('/proc'):
        if not d.isdigit():
            continue
        try:
            with open(f'/proc/{d}/stat', encoding='ascii', errors='replace') as fh:
                f = fh.read().rsplit(')', 1)[1].split()
        except (OSError, IndexError):
            continue
        if len(f) > 2 and f[2] == str(pgid) and f[0] not in ('Z', 'X'):
            out.append(int(d))
    return out


def cpu_seconds(pid: int) -> float | None:
    try:
        with open(f'/proc/{pid}/stat', encoding='ascii') as fh:
            f = fh.read().rsplit(')', 1)[1].split()
        return (int(f[11]) + int(f[12])) / os.sysconf('SC_CLK_TCK')
    except (OSError, IndexError, ValueError):
        return None


def _signal_group(p: subprocess.Popen, sig) -> None:
    try:
        os.killpg(p.pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def stop(g: Graph, names, sig=signal.SIGTERM, timeout: float = 10.0) -> None:
    """Stop the named nodes' process groups: ``sig`` to each group with a live member, then SIGKILL to any
    group not empty after ``timeout`` s. Members left after their leader exited are noted in g.leftovers."""
    groups = []
    for n in names:
        p = g.procs.get(n)
        if p is None:
            continue
        left = group_members(p.pid) if p.poll() is not None else []
        if p.poll() is None or left:
            if left:
                g.leftovers[n] = sorted(set(g.leftovers.get(n, [])) | set(left))
            groups.append((n, p))
    for _n, p in groups:
        _signal_group(p, sig)
    end = time.monotonic() + timeout
    for _n, p in groups:
        try:
            p.wait(max(end - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            pass
        while group_members(p.pid) and time.monotonic() < end:
            time.sleep(0.05)
        if p.poll() is None or group_members(p.pid):
            _signal_group(p, signal.SIGKILL)
            p.wait()


def _on_plant_line(g: Graph, line: str, show) -> None:
    if line.startswith('PROGRESS '):
        g.progress = json.loads(line[9:])
        show(g.progress)
    elif line.startswith('RUNNING '):
        g.running = True
    elif line.startswith('RESULT '):
        g.result.update(json.loads(line[7:]))
        g.running = True
        if g.result.get('wall'):
            show(g.result)


def _read_plant(g: Graph, pipe, fh, show) -> None:
    for line in pipe:
        fh.write(line)
        fh.flush()
        _on_plant_line(g, line, show)


def start(g: Graph, show=lambda d: None) -> None:
    """Write the run's files (discovery profile, params file) and start every node of the spec, in order.
    ``show(d)`` gets each PROGRESS line of the plant (and its RESULT), parsed. The caller stops what was
    started if this raises (stop_everything)."""
    write_discovery_profile(g.spec.log_dir)
    write_params(g.spec.params_file, g.spec.parameters)
    for node in g.spec.nodes:
        _start_node(g, node, show)


def _start_node(g: Graph, node: NodeSpec, show) -> None:
    g.logs[node.name] = node.log
    fh = open(node.log, 'w', encoding='utf-8')
    g.files.append(fh)
    env = {**g.spec.env, **node.env}
    if node.foreign:
        from .graph_spec import foreign_env
        env = foreign_env(env)
    try:
        if node.reads_stdout:
            p = subprocess.Popen(node.command, env=env, stdout=subprocess.PIPE, stderr=fh, text=True,
                                 start_new_session=True)
            th = threading.Thread(target=_read_plant, args=(g, p.stdout, fh, show), daemon=True)
            th.start()
            g.threads.append(th)
        else:
            p = subprocess.Popen(node.command, env=env, stdout=fh, stderr=subprocess.STDOUT,
                                 start_new_session=True)
    except OSError as exc:
        raise ConfigError(f'--controller-cmd: cannot start {node.command[0]}: {exc.strerror}') from None
    g.procs[node.name] = p


def join_readers(g: Graph, timeout: float = 5.0) -> None:
    """Wait for the reader of the plant's stdout to take its last lines (the RESULT)."""
    for th in g.threads:
        th.join(timeout)


def close(g: Graph) -> None:
    join_readers(g)
    clean_shm(g)
    for fh in g.files:
        fh.close()
    g.files.clear()


def sample_cpu(g: Graph) -> None:
    for name, p in g.procs.items():
        c = cpu_seconds(p.pid) if p.poll() is None else None
        if c is not None:
            g.cpu[name] = c
            if name not in g.shm or not g.shm[name]:
                g.shm[name] = shm_segments(p.pid)


def shm_segments(pid: int) -> set:
    """The per-participant Fast DDS segments (/dev/shm/fastrtps_<id> and its _el) that process ``pid`` has
    mapped; the port files shared by every participant of a domain are left out."""
    out = set()
    try:
        with open(f'/proc/{pid}/maps', encoding='utf-8', errors='replace') as fh:
            for line in fh:
                if '/dev/shm/fastrtps_' in line:
                    f = line.rsplit('/dev/shm/', 1)[1].strip().replace(' (deleted)', '')
                    if 'port' not in f:
                        out.add(f)
    except OSError:
        pass
    return out


def _mapped_anywhere(names: set) -> set:
    """The subset of /dev/shm ``names`` that some live process still maps."""
    found = set()
    for d in os.listdir('/proc'):
        if d.isdigit() and names - found:
            found |= shm_segments(int(d)) & names
    return found


def clean_shm(g: Graph) -> None:
    """Remove the Fast DDS segments of the graph's nodes that died of a signal (SIGKILL: no clean exit removes
    them; ros2-wheels.md §6.4), only those that the node's own process had mapped (known by its PID) and that
    no live process maps any more (issue 20.6). A clean exit removes its own."""
    dead = set()
    for name, p in g.procs.items():
        if p.returncode is not None and p.returncode < 0:
            dead |= g.shm.get(name, set())
    if not dead:
        return
    for f in sorted(dead - _mapped_anywhere(dead)):
        try:
            os.unlink(os.path.join('/dev/shm', f))
            g.shm_removed.append(f)
        except OSError:
            pass


@dataclass
class Failure:
    message: str
    user_error: bool = False


def watch(g: Graph) -> Failure | None:
    """Wait for the plant to end; stop it at once when another node fails (returns what failed)."""
    plant = g.procs['plant']
    last_sample = 0.0
    pending: dict = {}           # what controller_failure saw so far: when the controller ended, its group's last look
    while plant.poll() is None:
        if time.monotonic() - last_sample > 0.25:
            sample_cpu(g)
            last_sample = time.monotonic()
        failed = next((f for f in (node_failure(g, n, pending) for n in g.procs if n != 'plant') if f), None)
        if failed:
            tell_plant(g, failed.message)
            stop(g, ['plant'])
            return failed
        time.sleep(0.05)
    return None


def tell_plant(g: Graph, why: str) -> None:
    """Write why the plant is being stopped where it reads it (its parameter stop_reason_file) before the
    SIGTERM: its final /fwt/status, and so the bag, then says 'error' with the dead node's name instead of
    'stopped by SIGTERM' (issue 20.5). Written to a temporary name and renamed: the plant reads all or nothing."""
    path = stop_reason_path(g.spec)
    tmp = path + '.tmp'
    try:
        with open(tmp, 'w', encoding='utf-8') as fh:
            fh.write(why.replace('\n', ' ') + '\n')
        os.replace(tmp, path)
    except OSError:
        pass


def stop_reason_path(spec: GraphSpec) -> str:
    return os.path.join(spec.log_dir, 'stop_reason')


def node_failure(g: Graph, name: str, pending: dict) -> Failure | None:
    """Failure of a node that has ended while the plant runs, or None (still running, or ended well)."""
    p = g.procs[name]
    if p.poll() is None:
        return None
    rc = p.returncode
    if rc == 2:
        return Failure(f'{name}: {error_line(g.logs[name])}', True)
    if name == 'controller':
        return controller_failure(g, rc, pending)
    if rc != 0:
        return Failure(_with_log_line(ended(name, rc), g.logs[name], rc))
    return None


def _with_log_line(text: str, log: str, rc: int) -> str:
    line = error_line(log) if rc > 0 else ''
    return text + (f': {line}' if line else (' (no output in its log)' if rc > 0 else ''))


def controller_failure(g: Graph, rc: int, pending: dict) -> Failure | None:
    """A hosted controller's end while the plant runs. Before the plant's start-up is over (no RUNNING line:
    no measurement was sent, so no command could answer one) any end is reported at once, with the exit code;
    a leader that exits 0 leaving its group running (a backgrounded controller) counts when the group is
    empty. After start-up, a non-zero code fails the run at once and code 0 is left to the plant (it names
    /fwt/command on its timeout, or the run ended)."""
    p = g.procs['controller']
    now = time.monotonic()
    if rc == 0:
        if g.running:
            return None
        if now - pending.get('group_look', 0.0) < GROUP_POLL:
            return None
        pending['group_look'] = now
        if group_members(p.pid):
            return None
    seen = pending.setdefault('ended', now)
    if not g.running and now - seen < RUNNING_GRACE:
        return None                      # the plant's RUNNING line may still be in the pipe
    log = g.logs['controller']
    text = ended('controller', rc)
    if not g.running:
        text += ' before publishing on /fwt/command (the run had not started: no measurement was sent yet)'
    if rc < 0 and g.spec.discon:
        return Failure(text + discon_crash(g.spec.discon[0], log))
    return Failure(_with_log_line(text, log, rc))


def discon_crash(lib: str, log: str) -> str:
    """What to add to 'controller killed by signal N' of the controller_discon node: the library it runs."""
    try:
        with open(log, encoding='utf-8', errors='replace') as fh:
            text = fh.read()
    except OSError:
        text = ''
    # Python's fault handler (PYTHONFAULTHANDLER, set for this node) printed the Python stack of the crash
    inside = 'Fatal Python error' in text and 'fwt_controller/discon.py' in text
    how = 'crashed in a DISCON call' if inside else 'may have crashed'
    return f': the DISCON library {lib} (--discon-lib) {how} (log: {log})'


def wind_down(g: Graph, failed: bool) -> list:
    """After the plant: the other nodes end on its final /fwt/status (or notice a vanished plant within 3 s);
    the recorder may still drain its backlog. Nodes that have not left by then are stopped; returns them."""
    late = []
    deadline = time.monotonic() + (6.0 if failed else 3.0)
    for node in g.spec.nodes:
        name = node.name
        if name == 'plant' or name not in g.procs:
            continue
        # the recorder may drain a backlog after a complete run; after a failure it is stopped sooner
        # (SIGTERM: it writes what it holds and closes the bag), not after the whole drain window
        extra = 0.0 if name != 'recorder' else (3.0 if failed else max(30.0, 0.5 * (time.monotonic() - g.t_start)))
        try:
            g.procs[name].wait(max(deadline + extra - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            late.append(name)
            stop(g, [name], signal.SIGTERM, 15.0)
    return late


def stop_everything(g: Graph, interrupted: bool = False) -> None:
    """Stop every group still alive: the plant first (after an interrupt), the recorder last (it closes the bag)."""
    order = [n.name for n in g.spec.nodes]
    if interrupted:
        stop(g, ['plant'], signal.SIGTERM, 10.0)
        stop(g, [n for n in order if n not in ('plant', 'recorder')], signal.SIGTERM, 10.0)
        stop(g, ['recorder'], signal.SIGTERM, 30.0)
    stop(g, [n for n in order if n != 'recorder'], signal.SIGTERM, 10.0)
    stop(g, ['recorder'], signal.SIGTERM, 30.0)
