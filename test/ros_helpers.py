"""Helpers of the ROS graph tests: private domain ids, scenarios, node processes, /dev/shm checks."""
from __future__ import annotations

import itertools
import os
import signal
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
_counter = itertools.count()


_BASE = int(os.environ.get('FWT_TEST_DOMAIN_BASE', '50'))
_SPAN = int(os.environ.get('FWT_TEST_DOMAIN_SPAN', '50'))


def domain_id() -> int:
    """A ROS_DOMAIN_ID private to this test: FWT_TEST_DOMAIN_BASE + [0, FWT_TEST_DOMAIN_SPAN) (default
    50..99), from the pid and a counter; test runs side by side on one machine get disjoint ranges."""
    return _BASE + (os.getpid() * 7 + next(_counter) * 13) % _SPAN


SCENARIO = """name: {name}
platform: spar1
controller: {{file: nrel5mw_oc3, kind: {kind}, dt: 0.05}}
wind: {wind}
duration: {duration}
substeps: 2
initial: steady
{extra}
"""


def write_scenario(path, name='short', duration=20.0, kind='baseline',
                   wind='{type: step, speed: 16.0, step: 1.5, time: 4.0}', extra: str = '') -> str:
    path = os.path.join(str(path), f'{name}.yaml')
    with open(path, 'w', encoding='utf-8') as fh:
        fh.write(SCENARIO.format(name=name, duration=duration, kind=kind, wind=wind, extra=extra))
    return path


def shm_of(pids) -> set:
    """The per-participant Fast DDS segments (fastrtps_<id>, fastrtps_<id>_el) that the processes
    ``pids`` have mapped now; shared port files and semaphores are left out."""
    out = set()
    for pid in pids:
        try:
            with open(f'/proc/{pid}/maps', encoding='utf-8', errors='replace') as fh:
                for line in fh:
                    if '/dev/shm/' in line:
                        f = line.rsplit('/dev/shm/', 1)[1].strip().replace(' (deleted)', '')
                        if f.startswith('fastrtps_') and 'port' not in f:
                            out.add(f)
        except OSError:
            continue
    return out


def remove_domain_port_files(domain: int) -> None:
    """Remove the Fast DDS port files of a test-private domain once all its processes have ended.

    Fast DDS names them after the port, 7400 + 250·domain + offset (offset < 250); a clean exit
    removes them, a SIGKILLed participant cannot.
    """
    base = 7400 + 250 * domain
    # 7000/7001 are shared by every domain: removed only if no live process maps them.
    ports = list(range(base, base + 250)) + [p for p in (7000, 7001) if not _mapped(f'fastrtps_port{p}')]
    for port in ports:
        for name in (f'fastrtps_port{port}', f'fastrtps_port{port}_el', f'sem.fastrtps_port{port}_mutex'):
            try:
                os.unlink(os.path.join('/dev/shm', name))
            except FileNotFoundError:
                pass


def _mapped(name: str) -> bool:
    """Whether any process has /dev/shm/<name> mapped."""
    for pid in os.listdir('/proc'):
        if pid.isdigit():
            try:
                with open(f'/proc/{pid}/maps', encoding='utf-8', errors='replace') as fh:
                    if any(f'/dev/shm/{name}' in line for line in fh):
                        return True
            except OSError:
                continue
    return False


def shm_existing(files) -> set:
    return {f for f in files if os.path.exists(os.path.join('/dev/shm', f))}


def start_node(exe, env, params: dict | None = None, tmp=None, log_name=None, extra=(), params_file=None):
    """Start one fwt node (the code behind lib/fwt/<exe>) with a params file; returns (Popen, log path)."""
    from fwt_studies.graph_spec import node_command, write_params
    pf = params_file
    if params:
        names = {'controller': 'controller', 'controller_nacelle_feedback': 'controller_nacelle_feedback'}
        pf = write_params(os.path.join(str(tmp), f'{log_name or exe}.params.yaml'),
                          {names.get(exe, exe): params})
    log = os.path.join(str(tmp), f'{log_name or exe}.log')
    fh = open(log, 'w', encoding='utf-8')
    p = subprocess.Popen(node_command(exe, pf, extra), env=env, stdout=fh, stderr=subprocess.STDOUT,
                         start_new_session=True)
    fh.close()
    return p, log


def read(path) -> str:
    with open(path, encoding='utf-8', errors='replace') as fh:
        return fh.read()


def stop_all(procs, timeout=10.0):
    """SIGTERM our own processes (by PID), SIGKILL any that do not end."""
    for p in procs:
        if p.poll() is None:
            p.send_signal(signal.SIGTERM)
    end = time.monotonic() + timeout
    for p in procs:
        try:
            p.wait(max(end - time.monotonic(), 0.1))
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait()


def rogue_cmd(mode: str, k: int) -> list:
    return [sys.executable, os.path.join(HERE, 'ros_rogue_controller.py'), mode, str(k)]
