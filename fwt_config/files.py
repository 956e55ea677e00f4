"""Output files: the one rule every fwt command follows when it writes (README, "Output files").

1. **Checked before any work starts.** An output path must be non-empty, must not be an existing
   directory, must not lie under a regular file or inside a rosbag2 bag directory, must be writable
   (the nearest existing parent directory), must not be one of the run's own input files (scenario,
   turbine, platform, controller, rotor table, wind file, replayed bag), and the outputs of one command
   must differ from each other (a CSV and its PNG, say).  Any failure is a ConfigError naming the
   option and the path.
2. **Written to a temporary name in the same directory and renamed when complete**, so a reader
   never sees a half-written file and a crash leaves the old file as it was.
3. **A complete result replaces an earlier one at the same path; a partial one never does.**  A run
   that stops early (instability, Ctrl-C) writes what it computed to ``<stem>.partial<ext>`` beside it
   and says so; the complete file, if any, stays untouched.
4. **Bags are never replaced**: ``fwt run --bag`` and ``fwt recover-bag -o`` need a path that does
   not exist yet (fwt_studies/launcher.py, fwt_ros/bag.py).
"""
from __future__ import annotations

import contextlib
import os
import tempfile

from .schema import ConfigError

_BAG_MARKERS = ('metadata.yaml',)
_BAG_SUFFIXES = ('.mcap', '.db3')


def _is_bag_dir(path: str) -> bool:
    try:
        names = os.listdir(path)
    except OSError:
        return False
    return any(n in _BAG_MARKERS for n in names) or any(n.endswith(_BAG_SUFFIXES) for n in names)


def enclosing_bag(path: str) -> str | None:
    """The rosbag2 bag directory that ``path`` lies inside (any parent), or None."""
    d = os.path.dirname(os.path.abspath(path))
    while True:
        if os.path.isdir(d) and _is_bag_dir(d):
            return d
        up = os.path.dirname(d)
        if up == d:
            return None
        d = up


def _same_file(a: str, b: str) -> bool:
    try:
        return os.path.samefile(a, b)
    except OSError:
        return os.path.realpath(a) == os.path.realpath(b)


def check_output(path, what: str, inputs=(), suffixes: tuple | None = None, others=()) -> str:
    """The absolute path of an output file after the checks of rule 1 (ConfigError otherwise).

    what: the option or key that named it ('--output', "scenario key 'output'", ...);
    inputs: the run's input files; suffixes: accepted extensions (e.g. ('.csv', '.npz'));
    others: the command's other output paths, which must differ.
    """
    if not isinstance(path, str) or not path.strip():
        raise ConfigError(f'{what}: {path!r} is an empty path; expected a file path')
    if '\0' in path:
        raise ConfigError(f'{what}: {path!r} contains a NUL byte; expected a file path')
    p = os.path.abspath(os.path.expanduser(path))
    if suffixes is not None and os.path.splitext(p)[1].lower() not in suffixes:
        raise ConfigError(f"{what}: {path}: expected a file ending in {' or '.join(suffixes)}")
    if os.path.isdir(p):
        raise ConfigError(f'{what}: {p} is a directory; expected a file path')
    if os.path.exists(p) and not os.path.isfile(p):
        raise ConfigError(f'{what}: {p} exists and is not a regular file')
    for inp in inputs:
        if inp and os.path.exists(inp) and os.path.exists(p) and _same_file(p, inp):
            raise ConfigError(f'{what}: {p} is an input of this run ({inp}); give another output path')
        if inp and os.path.realpath(p) == os.path.realpath(inp):
            raise ConfigError(f'{what}: {p} is an input of this run; give another output path')
    for o in others:
        if o and os.path.realpath(o) == os.path.realpath(p):
            raise ConfigError(f'{what}: {p} is also another output of this command; give another path')
    parent = os.path.dirname(p)
    while not os.path.exists(parent):
        up = os.path.dirname(parent)
        if up == parent:
            break
        parent = up
    if not os.path.isdir(parent):
        raise ConfigError(f'{what}: {p} lies under {parent}, which is a regular file, not a directory')
    bag = enclosing_bag(p)
    if bag:
        raise ConfigError(f'{what}: {p} lies inside the bag directory {bag}; give a path outside it')
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ConfigError(f'{what}: cannot write under {parent} (permission denied)')
    if os.path.exists(p) and not os.access(p, os.W_OK) and not os.access(os.path.dirname(p), os.W_OK):
        raise ConfigError(f'{what}: {p} is not writable')
    check_names(p, what, parent)
    probe_directory(parent, what)
    return p


def check_names(path: str, what: str, parent: str | None = None) -> None:
    """Every component of ``path`` fits the file system's name limit, with room for the longest name fwt
    derives from it (``<stem>.partial<ext>``)."""
    try:
        limit = os.pathconf(parent or os.path.dirname(path) or '.', 'PC_NAME_MAX')
    except (OSError, ValueError):
        limit = 255
    for part in path.split(os.sep):
        if len(os.fsencode(part)) + len('.partial') > limit:
            raise ConfigError(f'{what}: the name {part[:40]}... is {len(os.fsencode(part))} bytes long; expected '
                              f'at most {limit - len(".partial")} bytes per path component')


def probe_directory(directory: str, what: str) -> None:
    """Create and remove a file in ``directory``: permission bits do not tell (root passes os.access on
    /proc, a read-only mount, a full disk)."""
    try:
        fd, tmp = tempfile.mkstemp(prefix='.fwt-probe-', dir=directory)
    except OSError as exc:
        raise ConfigError(f'{what}: cannot create files under {directory} ({exc.strerror})') from None
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(tmp)


def default_mode(directory: bool = False) -> int:
    """The permission bits a plain open() or mkdir() would give under the process's umask."""
    mask = os.umask(0)
    os.umask(mask)
    return (0o777 if directory else 0o666) & ~mask


def partial_path(path: str) -> str:
    """Where a stopped run puts its partial result: ``<stem>.partial<ext>`` beside ``path``."""
    stem, ext = os.path.splitext(path)
    return f'{stem}.partial{ext}'


@contextlib.contextmanager
def atomic_output(path: str):
    """Yield a temporary path in ``path``'s directory; rename it onto ``path`` when the block ends
    without an exception, remove it otherwise (rule 2).  Creates the parent directories."""
    d = os.path.dirname(os.path.abspath(path)) or '.'
    os.makedirs(d, exist_ok=True)
    ext = os.path.splitext(path)[1]
    fd, tmp = tempfile.mkstemp(prefix='.tmp-', suffix=ext, dir=d)
    os.close(fd)
    try:
        yield tmp
        os.chmod(tmp, default_mode())     # mkstemp's 0600 would make every result private to its writer
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
