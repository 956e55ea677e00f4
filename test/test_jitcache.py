"""numba's cache directory follows the content of every compiled source (fwt_config/jitcache.py).

numba keys a cached function on its own file only, so a kernel of model.py kept the old code of aero.py
after aero.py changed. These tests check the key: any byte of any compiled package changes the directory,
identical sources share one, and every way a process starts (fresh, inherited, user NUMBA_CACHE_DIR)
ends in the directory of its sources."""
from __future__ import annotations

import os
import shutil
import subprocess
import sys

from fwt_config import jitcache

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _copy(dst):
    for pkg in jitcache.PACKAGES:
        shutil.copytree(os.path.join(ROOT, pkg), os.path.join(dst, pkg),
                        ignore=shutil.ignore_patterns('__pycache__'))
    return str(dst)


def test_digest_follows_every_source(tmp_path):
    a, b = _copy(tmp_path / 'a'), _copy(tmp_path / 'b')
    assert jitcache.sources_digest(a) == jitcache.sources_digest(b) == jitcache.sources_digest()
    for rel in ('fwt_sim/aero.py', 'fwt_sim/_eom9.py', 'fwt_controller/baseline.py'):
        path = os.path.join(b, rel)
        with open(path, 'a', encoding='utf-8') as fh:
            fh.write('\n')                       # one byte, not even code
        assert jitcache.sources_digest(b) != jitcache.sources_digest(a), rel
        shutil.copy(os.path.join(a, rel), path)
    assert jitcache.sources_digest(b) == jitcache.sources_digest(a)


def _cache_dir(env):
    code = 'import fwt_controller, numba; print(numba.config.CACHE_DIR)'
    out = subprocess.run([sys.executable, '-c', code], env=env, capture_output=True, text=True, check=True)
    return out.stdout.strip()


def test_every_process_uses_the_directory_of_its_sources(tmp_path):
    digest = jitcache.sources_digest()
    env = {k: v for k, v in os.environ.items() if k != 'NUMBA_CACHE_DIR'}
    env['XDG_CACHE_HOME'] = str(tmp_path / 'xdg')
    fresh = _cache_dir(env)
    assert fresh == os.path.join(str(tmp_path / 'xdg'), 'fwt', 'numba', digest) and os.path.isdir(fresh)
    assert _cache_dir({**env, 'NUMBA_CACHE_DIR': fresh}) == fresh                 # a child inherits it
    user = str(tmp_path / 'mine')
    assert _cache_dir({**env, 'NUMBA_CACHE_DIR': user}) == os.path.join(user, digest)   # the user's, keyed


def test_old_versions_are_pruned_only_in_fwts_folder(tmp_path):
    base = tmp_path / 'fwt'
    old = [base / f'old{i}' for i in range(jitcache.KEEP + 2)]
    for i, p in enumerate(old):
        p.mkdir(parents=True)
        t = 1e9 + i                               # 2001: far beyond STALE_AFTER
        os.utime(p, (t, t))
    current = base / 'current'
    current.mkdir()
    jitcache._prune(str(base), str(current))
    left = sorted(p.name for p in base.iterdir())
    # the KEEP newest others stay, the two oldest go, the current one is never touched
    assert left == sorted(['current'] + [p.name for p in old[2:]])
