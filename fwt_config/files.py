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
5. **A write the system refuses** (full disk, ``ulimit -f``, a name too long) is an :class:`OutputError`
   (a ConfigError: one line, exit status 2) naming the path and the reason; the earlier file stays and no
   temporary file is left.  Name and path lengths are checked in rule 1 already, with room for the names
   fwt derives (``<stem>.partial<ext>``, the recorder's ``<bag>.does-not-exist``).
"""
from __future__ import annotations

import contextlib
import errno
import os
import tempfile

from .schema import ConfigError

_BAG_MARKERS = ('metadata.yaml',)
_BAG_SUFFIXES = ('.mcap', '.db3')


def is_bag_dir(path: str) -> bool:
    """A rosbag2 bag directory: it holds metadata.yaml, or (a recording not closed yet, or killed) the storage
    file a recorder names after the directory: ``<dir>/<dir>.mcap`` (rosbags, fwt's recorder) or
    ``<dir>/<dir>_<n>.mcap`` (ros2 bag record), .db3 alike.  A folder that merely holds loose .mcap files
    is not a bag: new bags may go below it."""
    try:
        names = os.listdir(path)
    except OSError:
        return False
    if any(n in _BAG_MARKERS for n in names):
        return True
    base = os.path.basename(os.path.normpath(path))
    for n in names:
        stem, ext = os.path.splitext(n)
        if ext in _BAG_SUFFIXES and (stem == base or (stem.startswith(base + '_') and stem[len(base) + 1:].isdigit())):
            return True
    return False


def enclosing_bag(path: str) -> str | None:
    """The rosbag2 bag directory that ``path`` lies inside (any parent), or None."""
    d = os.path.dirname(os.path.abspath(path))
    while True:
        if os.path.isdir(d) and is_bag_dir(d):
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


def check_names(path: str, what: str, parent: str | None = None, suffix: str = '.partial',
                derived: str = 'the partial result <stem>.partial<ext>') -> None:
    """Every component of ``path`` fits the file system's name limit, with room for the longest name fwt
    derives from it (``suffix``: ``<stem>.partial<ext>`` by default), and the whole path fits the
    system's path limit (PATH_MAX, 4096 bytes on Linux, with its NUL)."""
    try:
        limit = os.pathconf(parent or os.path.dirname(path) or '.', 'PC_NAME_MAX')
    except (OSError, ValueError):
        limit = 255
    parts = [x for x in path.split(os.sep) if x]
    for i, part in enumerate(parts):
        extra = len(suffix) if i == len(parts) - 1 else 0     # derived names extend the last component only
        if len(os.fsencode(part)) + extra > limit:
            tail = f' per path component ({derived} adds {extra})' if extra else ' per path component'
            raise ConfigError(f'{what}: the name {part[:40]}... is {len(os.fsencode(part))} bytes long; expected '
                              f'at most {limit - extra} bytes{tail}')
    try:
        path_max = os.pathconf(parent or '/', 'PC_PATH_MAX')
    except (OSError, ValueError):
        path_max = 4096
    n = len(os.fsencode(os.path.abspath(path)))
    room = max(len(suffix), 24)         # also for the temporary name beside it, .tmp-XXXXXXXX<ext>
    if n + room >= path_max:
        raise ConfigError(f'{what}: the path {path[:40]}... is {n} bytes long; expected at most '
                          f'{path_max - 1 - room} bytes')


#: the longest name the recorder derives from a bag directory's: rosbags' probe ``<bag>.does-not-exist``
#: (fwt_ros/recorder_node.py open_writer); the storage file ``<bag>/<bag>.mcap`` and ``fwt recover-bag``'s
#: ``<bag>-recovered`` are shorter
BAG_NAME_SUFFIX = '.does-not-exist'


def check_bag_name(path: str, what: str = '--bag') -> None:
    """A new bag directory's path fits the file system's limits with the names the recorder derives from it
    (ConfigError naming ``what`` and the limit otherwise): checked before the graph starts, not by the
    recorder after it."""
    p = os.path.abspath(path)
    parent = os.path.dirname(p)
    while not os.path.isdir(parent) and os.path.dirname(parent) != parent:
        parent = os.path.dirname(parent)
    check_names(p, what, parent, suffix=BAG_NAME_SUFFIX, derived="the recorder's probe <bag>.does-not-exist")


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


class OutputError(ConfigError):
    """An output that the system refused to write (a full disk, ``ulimit -f``, a name too long, ...):
    ``<path>: cannot write: <reason> (errno N); the earlier file is unchanged`` (or: nothing written).
    ``path`` and ``detail`` (the text after the path) let the command line name the option instead."""

    def __init__(self, path: str, exc: OSError, earlier: bool, what: str = 'file', kept: str | None = None):
        self.path = os.path.abspath(path)
        reason = exc.strerror or str(exc)
        if exc.errno:
            reason += f' (errno {exc.errno})'
        if kept is None:
            kept = f'the earlier {what} is unchanged' if earlier else 'nothing written'
        self.detail = f'cannot write: {reason}; {kept}'
        super().__init__(f'{path}: {self.detail}')


def os_error_of(exc: BaseException) -> OSError | None:
    """The OSError that ``exc`` is or was raised from (libraries such as rosbags wrap it), else None."""
    seen = 0
    while exc is not None and seen < 20:
        if isinstance(exc, OSError):
            return exc
        exc = exc.__cause__ or exc.__context__
        seen += 1
    return None


def open_locked_append(path: str, flags: int, busy: str) -> int:
    """File descriptor of ``path`` opened for appending (``flags`` | O_APPEND | O_CREAT, mode 0644, the folder
    made) under an exclusive lock, for a results file that one process at a time extends; a ConfigError
    ``'<path>: <busy>'`` when another process holds it."""
    import fcntl
    os.makedirs(os.path.dirname(os.path.abspath(path)) or '.', exist_ok=True)
    fd = os.open(path, flags | os.O_APPEND | os.O_CREAT, 0o644)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        os.close(fd)
        raise ConfigError(f'{path}: {busy}') from None
    return fd


def append_all(fd: int, data: bytes, path: str, kept: str) -> None:
    """Write all of ``data`` to the append-only file ``fd`` (``path``), retrying a short write; an OSError (full
    disk, ``ulimit -f``) becomes an :class:`OutputError` that says what is ``kept`` (the lines before)."""
    view = memoryview(data)
    try:
        while view:                     # a short write (the disk or the size limit reached): the rest fails
            n = os.write(fd, view)
            if n <= 0:                  # pragma: no cover - the system reports no error and writes nothing
                raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
            view = view[n:]
    except OSError as exc:
        raise OutputError(path, exc, True, kept=kept) from None


def _exists(path: str) -> bool:
    try:
        return os.path.lexists(path)
    except (OSError, ValueError):
        return False


@contextlib.contextmanager
def atomic_output(path: str):
    """Yield a temporary path in ``path``'s directory; rename it onto ``path`` when the block ends
    without an exception, remove it otherwise (rule 2).  Creates the parent directories.  An OSError
    on the way (full disk, file too large, ...) becomes an :class:`OutputError` naming ``path``; the
    earlier file, if any, stays as it was and no temporary file is left."""
    d = os.path.dirname(os.path.abspath(path)) or '.'
    earlier = _exists(path)
    ext = os.path.splitext(path)[1]
    try:
        os.makedirs(d, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix='.tmp-', suffix=ext, dir=d)
        os.close(fd)
    except OSError as exc:
        raise OutputError(path, exc, earlier) from None
    try:
        yield tmp
        os.chmod(tmp, default_mode())     # mkstemp's 0600 would make every result private to its writer
        os.replace(tmp, path)
    except BaseException as exc:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        err = os_error_of(exc) if isinstance(exc, Exception) and not isinstance(exc, ConfigError) else None
        if err is not None:
            raise OutputError(path, err, earlier) from None
        raise
