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


#: The numba release the loading shortcuts below were written for (requirements.txt pins it): with any other,
#: numba is left as it is (only the two refused imports remain).
NUMBA_VERSION = '0.68.1'


class _LeanNumbaImport:
    """Import-system finder that keeps what fwt does not use out of numba's import, and loads cached kernels
    without numba's compiler set-up.

    Refused imports (only those made while the named numba module is being initialised):

    * ``numba.misc.coverage_support`` imports ``coverage`` if it is installed (colcon-core requires it), about
      80 ms, to report lines of compiled code to a running coverage measurement. When the process is not
      measuring coverage (``coverage`` not yet imported), numba is told it is absent; a measured process
      (pytest --cov, COVERAGE_PROCESS_START) imports coverage before numba and is left alone.
    * ``numba.np.arraymath`` imports ``scipy.linalg`` (about 0.2 s, most of it scipy's array-API layer) at
      its import only to decide whether np.correlate/np.convolve may call BLAS. fwt's kernels use neither;
      every other linear-algebra function checks for scipy again when it is compiled, and finds it then.
    * ``numba`` itself imports the bare ``scipy`` package (about 30 ms) only to check that it is not older
      than 1.0 (requirements.txt pins 1.17).

    Deferred (numba NUMBA_VERSION only; :func:`_lean_cache_loading`, :func:`_lean_typeof`):

    * loading a kernel from the cache refreshed numba's whole target first: it imports and registers every
      typing and lowering implementation numba has (about 0.2 s), which only a compilation uses. A cache hit
      now initialises just the NRT (the memory-management functions loaded code links against); a miss
      (a compilation follows) does the full refresh, as before.
    * the search of every installed distribution for numba extension entry points (``importlib.metadata``,
      imported lazily) runs before the first compilation instead of before the first call.
    * typing an array argument imported ``numpy.ma`` (10 ms) to rule out a masked array: while numpy.ma is not
      imported, no masked array exists.
    * numba's configuration imports PyYAML (15-25 ms) to read a ``.numba_config.yaml`` in the working directory if
      there is one: it is imported lazily (executed when that file is read, or when fwt parses a YAML text that
      fwt_config/schema.py's parse cache does not hold).
    * a loaded kernel's LLVM bitcode is parsed when a compilation links it, its symbols read from the cache
      directory (:func:`_lean_codegen`); the NRT's LLVM functions are compiled when a compilation needs them
      (:func:`_lean_nrt`).
    """

    _GUARDS = {'numba.misc.coverage_support': ('coverage',),
               'numba.np.arraymath': ('scipy.linalg', 'scipy'),
               'numba': ('scipy',)}

    def find_spec(self, name, path=None, target=None):
        for mod, refused in self._GUARDS.items():
            if name in refused and _initializing(mod):
                raise ModuleNotFoundError(f'{name} (not imported by fwt for {mod})', name=name)
        patch = _PATCHES.get(name)
        lazy = ((name == 'importlib.metadata' and _initializing('numba.core.entrypoints'))
                or (name == 'yaml' and _initializing('numba.core.config')) or name in _DEFERRED)
        if patch is not None or lazy:
            numba = sys.modules.get('numba')
            if getattr(numba, '__version__', None) != NUMBA_VERSION:
                return None
            import importlib.machinery
            spec = importlib.machinery.PathFinder.find_spec(name, path, target)
            if spec is None or not hasattr(spec.loader, 'exec_module'):
                return spec
            if patch is None:                 # executed at its first use (or before numba's next refresh)
                import importlib.util
                spec.loader = importlib.util.LazyLoader(spec.loader)
            else:
                exec_module = spec.loader.exec_module

                def exec_and_patch(module):
                    exec_module(module)
                    patch(module)
                spec.loader.exec_module = exec_and_patch
            return spec
        return None


def _initializing(mod: str) -> bool:
    m = sys.modules.get(mod)
    return m is not None and getattr(getattr(m, '__spec__', None), '_initializing', False)


def _lean_cache_loading(caching) -> None:
    """numba.core.caching: a cache hit initialises the NRT only; a miss (or a function without a cache) runs
    the extension entry points and the full refresh before it compiles (numba's compiler refreshes too)."""
    def load_overload(self, sig, target_context):
        from numba.core import entrypoints
        from numba.core.runtime import rtsys
        rtsys.initialize(target_context)
        data = None
        with self._guard_against_spurious_io_errors():
            data = self._load_overload(sig, target_context)
        if data is None:
            from fwt_config import collector
            collector.resume()                # a compilation follows: its garbage is collected (collector.py)
            entrypoints.init_all()
            target_context.refresh()
        return data

    def no_cache(self, sig, target_context):
        from fwt_config import collector
        from numba.core import entrypoints
        collector.resume()
        entrypoints.init_all()

    caching.Cache.load_overload = load_overload
    caching.NullCache.load_overload = no_cache


def _lean_dispatcher(dispatcher) -> None:
    """numba.core.dispatcher: the extension entry points ran before every first call, hit or miss; now in
    load_overload (above), before a compilation."""
    dispatcher._DispatcherBase._compilation_chain_init_hook = lambda self: None


def _lean_typeof(typeof) -> None:
    """numba.core.typing.typeof: an ndarray argument is typed without importing numpy.ma."""
    import numpy as np
    from numba.core import types
    from numba.np import numpy_support
    numba_typeof = typeof.typeof_impl.dispatch(np.ndarray)

    @typeof.typeof_impl.register(np.ndarray)
    def _typeof_ndarray(val, c):
        if type(val) is not np.ndarray or 'numpy.ma' in sys.modules:
            return numba_typeof(val, c)
        try:      # numba's own function from here, without the masked-array check
            dtype = numpy_support.from_dtype(val.dtype)
        except Exception:
            return numba_typeof(val, c)       # numba's error message
        return types.Array(dtype, val.ndim, numpy_support.map_layout(val), readonly=not val.flags.writeable)


def _lean_environment(environment) -> None:
    """numba.core.environment: a loaded kernel brings the environment (the module namespace) of every compiled
    function it contains, and numba imported each such module. A module of fwt's that is not imported yet is now
    imported lazily (importlib.util.LazyLoader): the environment holds its namespace, which its first use
    fills. The 4-DOF kernels contain the 9-DOF code (a branch on the state size that a 4-DOF run never takes):
    loading them no longer executes fwt_sim/_eom9.py."""
    import importlib.util
    rebuild = environment._rebuild_env

    def _rebuild_env(modname, consts, env_name):
        if environment.lookup_environment(env_name) is None and str(modname).startswith(_LAZY_ENV_PREFIXES):
            module = sys.modules.get(modname) or _lazy_module(modname)
            if isinstance(module, importlib.util._LazyModule):
                env = environment.Environment(object.__getattribute__(module, '__dict__'))   # not loading it
                env.consts[:] = consts
                env.env_name = env_name
                environment.Environment._memo[env_name] = env
                return env
        return rebuild(modname, consts, env_name)

    # pickled (numba's cache files: an Environment reduces to this function) by reference as numba's own, never by
    # value: the files stay those of numba
    _rebuild_env.__module__, _rebuild_env.__qualname__ = environment.__name__, '_rebuild_env'
    environment._rebuild_env = _rebuild_env


def _lazy_module(modname: str):
    """The module ``modname``, registered but not executed (executed at its first use), or None."""
    import importlib
    import importlib.util
    parent, _, child = modname.rpartition('.')
    try:
        if parent:
            importlib.import_module(parent)
        spec = importlib.util.find_spec(modname)
    except (ImportError, ValueError):
        return None
    if spec is None or not hasattr(spec.loader, 'exec_module'):
        return None
    spec.loader = importlib.util.LazyLoader(spec.loader)
    module = importlib.util.module_from_spec(spec)
    sys.modules[modname] = module
    spec.loader.exec_module(module)
    if parent:
        setattr(sys.modules[parent], child, module)
    return module


def _lean_refresh(base) -> None:
    """numba.core.base and numba.core.typing.context: the deferred modules (_DEFERRED, registering typing and
    lowering implementations when executed) are executed before numba reads its registries."""
    refresh = base.BaseContext.refresh

    def refresh_after_deferred(self):
        for name, m in list(sys.modules.items()):
            if name.startswith('numba.') and type(m).__name__ == '_LazyModule':
                getattr(m, '__name__')          # any attribute: executes the module
        return refresh(self)

    base.BaseContext.refresh = refresh_after_deferred


def _lean_codegen(codegen) -> None:
    """numba.core.codegen: a library loaded from the cache (its object code, and the LLVM bitcode numba keeps
    beside it to link it into a later compilation) parsed that bitcode at once, only to list the symbols it
    defines: about half of the loading of a cached kernel (5-15 ms each, 6 kernels in a run). The list is now
    kept in a file of the cache directory named after the sha256 of the bitcode (_symbols_of: written by
    the first process that parses it, so always the names numba's own parse gives), and the bitcode is parsed
    when a compilation links the library (_get_module_for_linking), the only reader of the parsed module."""
    import llvmlite.binding as ll
    library = codegen.CPUCodeLibrary
    unserialize = library._unserialize.__func__
    for_linking = library._get_module_for_linking

    def _unserialize(cls, codegen_, state):
        name, kind, data = state
        if kind != 'object':
            return unserialize(cls, codegen_, state)
        object_code, shared_bitcode = data          # numba's steps for 'object', with the parse put off
        self = codegen_.create_library(name)
        assert isinstance(self, cls)
        self.enable_object_caching()
        self._set_compiled_object(object_code)
        names = _symbols_of(shared_bitcode)
        if names is None:
            self._shared_module = ll.parse_bitcode(shared_bitcode)
            names = _symbols_of(shared_bitcode, self._shared_module)
        else:
            self._fwt_shared_bitcode = shared_bitcode
        self._finalize_final_module()
        codegen_._engine._defined_symbols |= names  # JitEngine._load_defined_symbols of the parsed module
        return self

    def _get_module_for_linking(self):
        bitcode = self.__dict__.pop('_fwt_shared_bitcode', None)
        if bitcode is not None:
            self._shared_module = ll.parse_bitcode(bitcode)
        return for_linking(self)

    library._unserialize = classmethod(_unserialize)
    library._get_module_for_linking = _get_module_for_linking


def _lean_nrt(nrt) -> None:
    """numba.core.runtime.nrt: initialising the NRT (before the first kernel is loaded) compiled its LLVM
    functions (reference counts, atomics, the abort of an unresolved call) with LLVM in every process: about
    20 ms. Every compilation links them into the kernel it compiles (CPUContext.post_lowering), so a kernel
    loaded from the cache carries its own copy: they are now compiled on the first request for them
    (``rtsys.library``: a compilation, or numba's linker of unresolved recursive calls). The C functions of the
    NRT are registered at once, as numba's initialize does."""
    runtime = type(nrt.rtsys)                  # the module deletes the name _Runtime

    @nrt.global_compiler_lock
    def initialize(self, ctx):
        if self._init:
            return
        if nrt.config.NRT_STATS:
            nrt._nrt.memsys_enable_stats()
        for py_name, c_address in nrt._nrt.c_helpers.items():
            nrt.ll.add_symbol(py_name if py_name.startswith('_') else 'NRT_' + py_name, c_address)
        self._fwt_context, self._library = ctx, None
        self._init = True

    def library(self):
        """The Library object containing the various NRT functions (compiled now if not yet)."""
        self._init_guard()
        if self._library is None:
            with nrt.global_compiler_lock:
                if self._library is None:
                    self._library = nrt.nrtdynmod.compile_nrt_functions(self._fwt_context)
        return self._library

    runtime.initialize = initialize
    runtime.library = property(library)


def _symbols_of(bitcode: bytes, module=None) -> set | None:
    """The names of the functions and global variables ``bitcode`` defines (numba's
    JitEngine._load_defined_symbols): read from the cache directory, or (``module``: the parsed bitcode) listed
    and written there; None when not known yet."""
    import json
    from numba.core import config
    path = None
    if config.CACHE_DIR:
        path = os.path.join(config.CACHE_DIR, 'fwt-symbols', hashlib.sha256(bitcode).hexdigest()[:40] + '.json')
    if module is None:
        if path is None:
            return None
        try:
            with open(path, 'rb') as fh:
                names = json.loads(fh.read())
        except (OSError, ValueError):
            return None
        return set(names) if isinstance(names, list) and all(isinstance(n, str) for n in names) else None
    names = {gv.name for gsets in (module.functions, module.global_variables) for gv in gsets
             if not gv.is_declaration}
    if path is not None:
        from fwt_config.diskcache import write_atomic
        write_atomic(path, json.dumps(sorted(names)).encode())
    return names


#: numba modules imported with numba but only executed before a compilation (_lean_refresh):
#: the jitclass overloads (22 ms of own import time; fwt has no jitclass)
_DEFERRED = ('numba.experimental.jitclass.overloads',)

#: modules whose import the loading of a kernel defers (_lean_environment): fwt's, and numba's own (the
#: implementations of numpy functions a kernel calls, e.g. numba.np.arrayobj, and what they import: 20-50 ms),
#: whose registrations a compilation needs: _lean_refresh executes them before numba reads its registries
_LAZY_ENV_PREFIXES = ('fwt_', 'numba.')

#: numba modules patched right after their import (numba NUMBA_VERSION only)
_PATCHES = {'numba.core.caching': _lean_cache_loading, 'numba.core.dispatcher': _lean_dispatcher,
            'numba.core.codegen': _lean_codegen, 'numba.core.runtime.nrt': _lean_nrt,
            'numba.core.typing.typeof': _lean_typeof, 'numba.core.environment': _lean_environment,
            'numba.core.base': _lean_refresh, 'numba.core.typing.context': _lean_refresh}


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
