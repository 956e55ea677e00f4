"""A content-hashed on-disk cache of computed arrays (start-up of ``fwt simulate``).

Three results on the way to the first time step cost more to compute, or to import the code for, than
the 600 s simulation itself: the bicubic refinement of the rotor table (scipy.interpolate), the steady
initial state (scipy.optimize and five compiled kernels) and the rotor-coherence factor of the turbulence
spectrum (scipy.interpolate and a 60 ms quadrature table). Each depends only on its inputs and on the
code that computes it, so a file named after the sha256 of both holds it exactly: the arrays are stored
as raw float64 (.npy in an .npz), a hit returns the same floats as a recomputation, and any change to
an input or to the sources of the packages involved (``sources``) gives another name. A damaged or
unreadable file is a miss; a cache that cannot be written only costs the recomputation.

The directory is ``$FWT_CACHE_DIR`` if set, else ``$XDG_CACHE_HOME/fwt/results`` (``~/.cache/fwt/results``);
FWT_CACHE_DIR=off disables the cache. Files are written to a temporary name and renamed (no half-written
entry). Files unused for STALE_AFTER are removed when an entry is written.
"""
from __future__ import annotations

import hashlib
import os
import time

import numpy as np

from . import jitcache

STALE_AFTER = 7 * 86400.0       # s
_DIGESTS: dict = {}


def cache_dir() -> str | None:
    """The cache directory, or None when disabled (FWT_CACHE_DIR=off)."""
    d = os.environ.get('FWT_CACHE_DIR', '').strip()
    if d.lower() == 'off':
        return None
    if d:
        return d
    xdg = os.environ.get('XDG_CACHE_HOME') or os.path.join(os.path.expanduser('~'), '.cache')
    return os.path.join(xdg, 'fwt', 'results')


def _sources(packages: tuple) -> str:
    if packages not in _DIGESTS:
        _DIGESTS[packages] = jitcache.sources_digest(packages=packages)
    return _DIGESTS[packages]


def key(kind: str, packages: tuple, *parts) -> str:
    """sha256 of a kind, the sources of ``packages`` and the parts (arrays by dtype, shape and bytes;
    anything else by repr, which for floats is exact)."""
    h = hashlib.sha256(f'{kind}\0{_sources(packages)}\0'.encode())
    for p in parts:
        _feed(h, p)
    return f'{kind}-{h.hexdigest()[:32]}'


def _feed(h, p) -> None:
    """Hash one part: containers and dataclasses member by member (numpy's repr of a long array elides)."""
    import dataclasses
    if isinstance(p, np.ndarray):
        a = np.ascontiguousarray(p)
        h.update(f'a{a.dtype.str}{a.shape}\0'.encode())
        h.update(a.tobytes())
    elif isinstance(p, (tuple, list)):
        h.update(f'{type(p).__name__}{len(p)}\0'.encode())
        for e in p:
            _feed(h, e)
    elif isinstance(p, dict):
        h.update(f'dict{len(p)}\0'.encode())
        for k in sorted(p, key=repr):
            _feed(h, k)
            _feed(h, p[k])
    elif dataclasses.is_dataclass(p) and not isinstance(p, type):
        h.update(f'dc{type(p).__module__}.{type(p).__qualname__}\0'.encode())
        for fld in dataclasses.fields(p):
            h.update(f'{fld.name}='.encode())
            _feed(h, getattr(p, fld.name))
    elif p is None or isinstance(p, (bool, int, float, str, bytes, np.generic)):
        h.update(f'r{type(p).__name__}{p!r}\0'.encode())
    else:
        raise TypeError(f'diskcache.key: cannot hash a {type(p).__name__} exactly')


def load(name: str) -> dict | None:
    """The arrays stored under ``name`` (from :func:`key`), or None."""
    d = cache_dir()
    if d is None:
        return None
    path = os.path.join(d, name + '.npz')
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in z.files}
        os.utime(path)
        return out
    except Exception:       # absent, damaged or unreadable: a miss (the caller recomputes)
        return None


def store(name: str, arrays: dict) -> None:
    """Store float arrays under ``name``: temporary file, then rename; errors only cost the cache."""
    d = cache_dir()
    if d is None:
        return
    import io
    buf = io.BytesIO()
    np.savez(buf, **{k: np.asarray(v) for k, v in arrays.items()})
    if write_atomic(os.path.join(d, name + '.npz'), buf.getvalue()):
        _prune(d)


def write_atomic(path: str, blob: bytes) -> bool:
    """Write ``blob`` to ``path`` whole or not at all (a temporary file in its directory, then a rename: the
    processes of a sweep share the cache directories); False on an OSError, which only costs the cache."""
    import tempfile
    d = os.path.dirname(path)
    try:
        os.makedirs(d, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix='.tmp-', dir=d)
        try:
            with os.fdopen(fd, 'wb') as fh:
                fh.write(blob)
            os.replace(tmp, path)
        except BaseException:
            try:
                os.unlink(tmp)
            except OSError:
                pass
            raise
    except OSError:
        return False
    return True


def _prune(d: str) -> None:
    now = time.time()
    try:
        for n in os.listdir(d):
            p = os.path.join(d, n)
            if n.endswith(('.npz', '.marshal')) and now - os.path.getmtime(p) > STALE_AFTER:   # .marshal: schema.py
                os.unlink(p)
    except OSError:
        pass


def cached(name: str, compute) -> dict:
    """The arrays under ``name``, computed by ``compute()`` (a dict of arrays) and stored on a miss."""
    hit = load(name)
    if hit is not None:
        return hit
    out = compute()
    store(name, out)
    return out
