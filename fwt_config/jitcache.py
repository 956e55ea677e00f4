"""Where numba keeps the compiled kernels: one cache directory per content of the compiled sources.

numba keys the on-disk cache of a function on its own source file only. A cached function keeps the code of
every compiled function it calls from another file as it was when it was compiled: after a change to
``aero.py`` alone, the cached kernels of ``model.py`` ran the old rotor loads (measured: the thrust of a
changed ``aero.py`` kept appearing after the change was undone). Numbers from a stale kernel are wrong without
any sign, so the cache directory is named after the sha256 of every source file of the packages with
compiled code (fwt_sim, fwt_controller, fwt_compose): any change to any of them starts from an empty cache (compilation
costs about 10-45 s of CPU once), and identical sources share one.

The directory is ``$NUMBA_CACHE_DIR/<hash>`` if the user set NUMBA_CACHE_DIR, else
``$XDG_CACHE_HOME/fwt/numba/<hash>`` (``~/.cache/fwt/numba/<hash>``), else one under the temporary
directory when neither can be written. Child processes (sweep workers, nodes) inherit it. In fwt's own
folder, directories of other source versions not used for a day are removed, keeping the newest few.
"""
from __future__ import annotations

import hashlib
import os
import sys
import time

PACKAGES = ('fwt_sim', 'fwt_controller', 'fwt_compose')
KEEP = 4                    # directories of other source versions kept, newest first
STALE_AFTER = 86400.0       # s: others are removed once unused this long


def sources_digest(root: str | None = None, packages: tuple = PACKAGES) -> str:
    """sha256 (first 16 hex digits) over the names and contents of the .py files of ``packages``."""
    root = root or os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    h = hashlib.sha256()
    for pkg in packages:
        d = os.path.join(root, pkg)
        try:
            names = sorted(n for n in os.listdir(d) if n.endswith('.py'))
        except OSError:
            continue
        for n in names:
            h.update(f'{pkg}/{n}\0'.encode())
            with open(os.path.join(d, n), 'rb') as fh:
                h.update(fh.read())
    return h.hexdigest()[:16]


def _usable(path: str) -> bool:
    try:
        os.makedirs(path, exist_ok=True)
        return os.access(path, os.W_OK | os.X_OK)
    except OSError:
        return False


def _prune(base: str, current: str) -> None:
    try:
        others = [os.path.join(base, n) for n in os.listdir(base) if os.path.join(base, n) != current]
        others = sorted((p for p in others if os.path.isdir(p)), key=os.path.getmtime, reverse=True)
    except OSError:
        return
    now = time.time()
    for p in others[KEEP:]:
        try:
            if now - os.path.getmtime(p) > STALE_AFTER:
                import shutil               # here only: every fwt process imports this module
                shutil.rmtree(p, ignore_errors=True)
        except OSError:
            pass


class _LeanNumbaImport:
    """Import-system finder that keeps two optional imports out of numba's own import, when unused.

    * ``numba.misc.coverage_support`` imports ``coverage`` if it is installed (colcon-core requires it), about
      80 ms, to report lines of compiled code to a running coverage measurement. When the process is not
      measuring coverage (``coverage`` not yet imported), numba is told it is absent; a measured process
      (pytest --cov, COVERAGE_PROCESS_START) imports coverage before numba and is left alone.
    * ``numba.np.arraymath`` imports ``scipy.linalg`` (about 0.2 s, most of it scipy's array-API layer) at
      its import only to decide whether np.correlate/np.convolve may call BLAS. fwt's kernels use neither;
      every other linear-algebra function checks for scipy again when it is compiled, and finds it then.
    Only imports made while those two numba modules are being initialised are refused.
    """

    _GUARDS = {'numba.misc.coverage_support': ('coverage',),
               'numba.np.arraymath': ('scipy.linalg', 'scipy')}

    def find_spec(self, name, path=None, target=None):
        for mod, refused in self._GUARDS.items():
            if name in refused:
                m = sys.modules.get(mod)
                if m is not None and getattr(getattr(m, '__spec__', None), '_initializing', False):
                    raise ModuleNotFoundError(f'{name} (not imported by fwt for {mod})', name=name)
        return None


def _install_finder() -> None:
    if not any(isinstance(f, _LeanNumbaImport) for f in sys.meta_path):
        sys.meta_path.insert(0, _LeanNumbaImport())


_install_finder()


def configure() -> str:
    """Point numba's cache at the directory of the current sources (before or after numba is imported);
    returns it. Idempotent: a child process that inherited the directory keeps it."""
    digest = sources_digest()
    user = os.environ.get('NUMBA_CACHE_DIR', '').strip()
    if user and os.path.basename(os.path.normpath(user)) == digest:
        path = user                                   # inherited from the fwt process that started us
    else:
        xdg = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
        base = user or os.path.join(xdg, 'fwt', 'numba')
        path = os.path.join(base, digest)
        if not _usable(path):
            import tempfile
            base = os.path.join(tempfile.gettempdir(), f'fwt-numba-{os.getuid()}')
            path = os.path.join(base, digest)
            _usable(path)
        try:
            os.utime(path)                            # in use: keeps it out of _prune's reach
        except OSError:
            pass
        if not user:                                  # only fwt's own folder: the user's may hold other caches
            _prune(base, path)
    os.environ['NUMBA_CACHE_DIR'] = path
    config = sys.modules.get('numba.core.config')
    if config is not None:                            # numba read its configuration already
        config.CACHE_DIR = path
    return path
