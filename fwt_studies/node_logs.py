"""What the launcher reads back from the node logs (each node's stdout and stderr, one file per node): the
last error line, the warnings, and how a process ended."""
from __future__ import annotations

import signal

from .graph_spec import WARNING_PREFIX

#: warnings shown per node log; the rest are counted
MAX_WARNINGS = 5


def tail(path: str, n: int = 5) -> str:
    try:
        with open(path, encoding='utf-8', errors='replace') as fh:
            lines = [ln.rstrip() for ln in fh.readlines() if ln.strip()]
        return '\n'.join(lines[-n:])
    except OSError:
        return ''


def _message(line: str) -> str:
    """A log line without the logger's ``[SEVERITY] [name]: `` prefix."""
    if line.startswith('[') and ']: ' in line:
        return line.split(']: ', 1)[1]
    return line


def error_line(path: str) -> str:
    """The node's last error line, without the logger's ``[ERROR] [name]: `` prefix."""
    try:
        with open(path, encoding='utf-8', errors='replace') as fh:
            lines = [ln.strip() for ln in fh if '[ERROR]' in ln or ': error:' in ln]
    except OSError:
        return ''
    if not lines:
        return tail(path, 1)
    line = lines[-1]
    return _message(line) if line.startswith('[ERROR]') else line


def log_warnings(logs: dict) -> list[str]:
    """The warnings logged by the nodes (``[WARN]`` lines of the console format), once each:
    'plant: /fwt/command: a second, different command ...'; at most MAX_WARNINGS a node, then a count."""
    out = []
    for name, path in logs.items():
        try:
            with open(path, encoding='utf-8', errors='replace') as fh:
                found = list(dict.fromkeys(_message(ln.strip()) for ln in fh if ln.startswith(WARNING_PREFIX)))
        except OSError:
            continue
        out += [f'{name}: {w}' for w in found[:MAX_WARNINGS]]
        if len(found) > MAX_WARNINGS:
            out.append(f'{name}: {len(found) - MAX_WARNINGS} more warnings in {path}')
    return out


def ended(name: str, rc: int) -> str:
    """'plant killed by signal 9 (SIGKILL)' or 'recorder exited with code 2'."""
    if rc < 0:
        try:
            sig = signal.Signals(-rc).name
        except ValueError:
            sig = '?'
        return f'{name} killed by signal {-rc} ({sig})'
    return f'{name} exited with code {rc}'
