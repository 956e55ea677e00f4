"""Start-up of ``fwt simulate`` (issue 18): what it imports, and the caches that spare it the rest.

A ``fwt simulate --no-plot`` process needs numpy and numba, not scipy's modules (its section integrals use a numpy
Simpson rule, its steady state, turbulence coherence and rotor table come from fwt_config/diskcache.py
once computed), nor matplotlib (no plot), nor rclpy (no node), nor coverage (numba imports it only to
report to a running measurement), nor weio and pandas (only an OpenFAST .outb output needs them), nor
capytaine and xarray. The caches must give the floats a recomputation gives, bit for bit.
"""
from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from fwt_config import diskcache
from fwt_sim.quadrature import simpson

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

_PROBE = '''
import gc, sys
from fwt_cli.__main__ import main          # the fwt program (the console script)
rc = main(sys.argv[1:])
# a module registered for a lazy import (fwt_config/jitcache.py) but never used was not executed
lazy = sorted(m for m, v in list(sys.modules.items()) if type(v).__name__ == '_LazyModule')
print('MODULES', ' '.join(sorted(m for m in sys.modules if m not in lazy)))
print('GC', gc.isenabled(), gc.get_freeze_count(), gc.get_stats()[2]['collections'])
sys.exit(rc)
'''


def _simulate(tmp_path, cache, *extra):
    env = dict(os.environ, FWT_CACHE_DIR=str(cache), PYTHONPATH=ROOT)
    env.pop('COVERAGE_PROCESS_START', None)
    out = tmp_path / 'run.csv'
    r = subprocess.run([sys.executable, '-c', _PROBE, 'simulate', 'turbulent', '--duration', '20', '--no-plot',
                        '--quiet', '--output', str(out), *extra], env=env, capture_output=True, text=True,
                       timeout=900)
    assert r.returncode == 0, r.stderr
    mods, gc_line = r.stdout.split('MODULES', 1)[1].split('GC')
    return set(mods.split()), out.read_bytes(), gc_line.split()


def test_simulate_imports_no_scipy_matplotlib_rclpy(tmp_path):
    """The second run (caches filled by the first) imports none of them, and writes the same file bit for
    bit as the first, which computed everything (scipy.optimize for the steady state, scipy.interpolate
    for the coherence spline)."""
    cache = tmp_path / 'cache'
    first_mods, first, _ = _simulate(tmp_path, cache)
    assert 'scipy.integrate' not in first_mods           # the numpy Simpson rule, even on a cold cache
    mods, second, (enabled, frozen, full) = _simulate(tmp_path, cache)
    # the collector paused for the start-up (fwt_config/collector.py): no collection of the whole heap, the
    # start-up's objects frozen (tens of thousands: numba's types, the modules), the collector on again after it
    # (the first run may compile a kernel the result cache then spares, and resume the collector before that)
    assert (enabled, full) == ('True', '0') and int(frozen) > 20000, (enabled, frozen, full)
    # numba's own version check imports the bare scipy package (scipy/__init__.py, a few ms): allowed
    # nor the OpenFAST file libraries (weio and its pandas: only a .outb output imports them), nor Capytaine and
    # its xarray (fwt import-openfast's panel method, fwt_sim/potential_flow.py, imports them inside the call)
    # nor PyYAML (the shipped files' parses come from fwt_config/schema.py's cache; numba's import of it is lazy)
    heavy = sorted(m for m in mods if m.split('.')[0] in ('matplotlib', 'rclpy', 'coverage', 'weio', 'pandas',
                                                           'openfast_io', 'pCrunch', 'capytaine', 'xarray', 'yaml')
                   or m.split('.')[:2] in (['scipy', s] for s in ('integrate', 'optimize', 'interpolate', 'linalg',
                                                                    'special', 'sparse')))
    assert heavy == [], heavy
    # kernels loaded from numba's cache without numba's compiler set-up (its lowering and typing registries:
    # numba.np.linalg, the random-number implementations) or the entry-point search, no numpy.ma, and a
    # 4-DOF run does not execute the 9-DOF equations (fwt_config/jitcache.py)
    assert {'numba.np.linalg', 'numba.np.random.legacy', 'importlib.metadata', 'numpy.ma',
            'fwt_sim._eom9'} & mods == set()
    assert {'fwt_compose.closed_loop', 'fwt_sim._eom4', 'orjson'} <= mods      # the probe sees what ran
    assert second == first
    # with the cache disabled the same numbers again (the cache holds exactly what is computed)
    _, off, _ = _simulate(tmp_path, 'off')
    assert off == first


def test_simpson_is_scipys_arithmetic():
    """Same floats as scipy.integrate.simpson (odd sample counts: the only ones fwt uses), uniform or not."""
    from scipy.integrate import simpson as scipy_simpson
    rng = np.random.default_rng(7)
    for n in (3, 5, 2001, 4001):
        x = np.linspace(-30.0, 87.6, n)
        y = rng.standard_normal(n) * np.exp(x / 40.0)
        assert simpson(y, x) == scipy_simpson(y, x=x)
    x = np.sort(rng.uniform(0.0, 3.0, 101))
    assert simpson(np.sin(x), x) == scipy_simpson(np.sin(x), x=x)
    assert simpson(x**2, x) == pytest.approx((x[-1]**3 - x[0]**3) / 3, rel=1e-6)  # exact for a parabola but for rounding on a non-uniform grid
    with pytest.raises(ValueError, match='odd number'):
        simpson(np.ones(4), np.arange(4.0))


def test_diskcache_key_hit_and_damage(tmp_path, monkeypatch):
    monkeypatch.setenv('FWT_CACHE_DIR', str(tmp_path))
    a = np.linspace(0.0, 1.0, 2000)          # longer than numpy's repr shows: the key must see every entry
    b = a.copy()
    b[1000] = np.nextafter(a[1000], 2.0)
    k = diskcache.key('t', ('fwt_sim',), a, 1.0)
    assert k != diskcache.key('t', ('fwt_sim',), b, 1.0)
    assert k != diskcache.key('t', ('fwt_sim',), a, 1.0 + 2**-52)
    assert k != diskcache.key('u', ('fwt_sim',), a, 1.0)
    assert k == diskcache.key('t', ('fwt_sim',), a.copy(), 1.0)
    calls = []

    def compute():
        calls.append(1)
        return {'v': a * np.pi}
    first = diskcache.cached(k, compute)
    second = diskcache.cached(k, compute)
    assert len(calls) == 1 and np.array_equal(first['v'], second['v']) and second['v'].dtype == np.float64
    assert [n for n in os.listdir(tmp_path) if n.startswith('.tmp')] == []
    (tmp_path / f'{k}.npz').write_bytes(b'not a zip')          # damaged: a miss, recomputed and rewritten
    third = diskcache.cached(k, compute)
    assert len(calls) == 2 and np.array_equal(third['v'], first['v'])
    monkeypatch.setenv('FWT_CACHE_DIR', 'off')
    diskcache.cached(k, compute)
    assert len(calls) == 3


_LINK = '''
from fwt_config import jitcache                 # before numba: its loading shortcuts
jitcache.configure()
import numba
import numpy as np
from fwt_sim import _eom4
from fwt_sim.model import build_model
from fwt_sim.platform import load_platform
from fwt_sim.turbine import load_turbine
turbine = load_turbine('nrel5mw')
model = build_model(turbine, load_platform('spar1', turbine))   # calls _eom4.evaluate: loaded from numba's cache
(lib,) = [cres.library for cres in _eom4.evaluate.overloads.values()]
lazy = '_fwt_shared_bitcode' in lib.__dict__
evaluate = _eom4.evaluate

@numba.njit
def caller(q, u, p, M, f, k):         # a new compilation that links the loaded library in
    evaluate(q, u, p, M, f, k)

n = model.n_dof
rng = np.random.default_rng(3)
q, u = rng.normal(0, 0.1, n), rng.normal(0, 0.1, n)
out = []
for fn in (evaluate, caller):
    M, f, k = np.zeros((n, n)), np.zeros(n), np.zeros(_eom4.N_KIN)
    fn(q, u, model.p, M, f, k)
    out.append((M, f, k))
assert all(np.array_equal(a, b) for a, b in zip(*out))
assert '_fwt_shared_bitcode' not in lib.__dict__          # parsed for the link
print('LAZY' if lazy else 'PARSED')
'''


def test_compilation_links_a_kernel_loaded_lazily():
    """A kernel loaded from numba's cache has its LLVM bitcode parsed only when a compilation links it in
    (fwt_config/jitcache.py, _lean_codegen): a new function calling it compiles and gives the same numbers.
    The first process after a change to the sources may compile the kernel, the next one parses the bitcode to
    note its symbols: up to three processes until one loads it lazily."""
    env = dict(os.environ, PYTHONPATH=ROOT)
    env.pop('COVERAGE_PROCESS_START', None)
    seen = []
    for _ in range(3):
        r = subprocess.run([sys.executable, '-c', _LINK], env=env, capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, r.stderr
        seen.append(r.stdout.split()[-1])
        if seen[-1] == 'LAZY':
            break
    assert seen[-1] == 'LAZY', seen


def test_stable_step_limit_from_the_result_cache(tmp_path, monkeypatch):
    """The RK4 step limit of make_plant's check (fwt_sim/stepsize.py) is kept in fwt_config/diskcache.py: a later
    process (here a fresh model object, which keeps no limit of its own) takes the stored float64 and complex128,
    bit for bit the computed ones, without the Jacobian, and refuses a step above it all the same."""
    from fwt_compose.simulate import _model_key
    from fwt_config.schema import ConfigError
    from fwt_sim import stepsize
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    monkeypatch.setenv('FWT_CACHE_DIR', str(tmp_path))

    def fresh():
        turbine = load_turbine('nrel5mw')
        model = build_model(turbine, load_platform('spar1', turbine))
        return model, (*_model_key(model), model.still_water)
    model, parts = fresh()
    x0 = np.zeros(model.n_state)
    x0[model.n_dof + model.dof('rotor_azimuth')] = 1.2
    computed = stepsize.stable_step(model, x0, 11.0, 0.1, 4e4, disk_parts=parts)
    assert len([n for n in os.listdir(tmp_path) if n.startswith('max-stable-step')]) == 1
    model, parts = fresh()
    monkeypatch.setattr(stepsize, 'jacobian', None)          # a hit computes nothing
    hit = stepsize.stable_step(model, x0, 11.0, 0.1, 4e4, disk_parts=parts)
    assert hit == computed and type(hit[0]) is float and type(hit[1]) is complex
    stepsize.check_step(model, x0, 11.0, 0.1, 4e4, computed[0], 'x.yaml', disk_parts=parts)
    with pytest.raises(ConfigError, match=r'^x\.yaml: the RK4 step .* is unstable'):
        stepsize.check_step(model, x0, 11.0, 0.1, 4e4, 1.01 * computed[0], 'x.yaml', disk_parts=parts)


def test_program_leaves_without_teardown_but_with_its_exit_functions(tmp_path):
    """The fwt program (fwt_cli/__main__.py run) ends the process without the interpreter's teardown of its
    modules, after the atexit functions and with stdout flushed: the summary, an exit function's line after it,
    the exit status and a complete result file all arrive. An error in the arguments exits as argparse does."""
    env = dict(os.environ, PYTHONPATH=ROOT)
    env.pop('COVERAGE_PROCESS_START', None)
    out = tmp_path / 'run.csv'
    code = ('import atexit, sys; atexit.register(lambda: print("EXIT FUNCTION RAN")); '
            'from fwt_cli.__main__ import run; run()')
    r = subprocess.run([sys.executable, '-c', code, 'simulate', 'turbulent', '--duration', '1', '--no-plot', '--quiet',
                        '--output', str(out)], env=env, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, r.stderr
    assert r.stdout.endswith(f'output: {out}\nEXIT FUNCTION RAN\n'), r.stdout
    assert len(out.read_text().splitlines()) == 1 + 21              # header, t = 0 .. 1 s at dt = 0.05 s
    r = subprocess.run([sys.executable, '-c', code, 'simulate', '--duration', '-1'], env=env, capture_output=True,
                       text=True, timeout=900)
    assert r.returncode == 2 and 'EXIT FUNCTION RAN' in r.stdout, (r.returncode, r.stdout, r.stderr)


def test_parse_of_shipped_yaml_from_the_cache(tmp_path, monkeypatch):
    """A shipped config file's parse is kept in the result cache (fwt_config/schema.py _cached_parse): the same
    data as PyYAML's parse (floats bit for bit, key order), a damaged entry is parsed again, a file outside
    config/ is never cached, nor a parse that fails."""
    import marshal

    import yaml

    from fwt_config import schema
    monkeypatch.setenv('FWT_CACHE_DIR', str(tmp_path))
    path = schema.config_path('turbine', 'nrel5mw.yaml')
    text = open(path, encoding='utf-8').read()
    parsed = yaml.load(text, Loader=schema._UniqueKeyLoader)  # noqa: S506 - a SafeLoader subclass
    assert schema.parse_yaml(text, path) == parsed
    (entry,) = os.listdir(tmp_path)
    assert entry.startswith('yaml-') and entry.endswith('.marshal')
    assert marshal.dumps(schema.parse_yaml(text, path)) == marshal.dumps(parsed)      # the hit: same types, order
    (tmp_path / entry).write_bytes(b'\x00damaged')
    assert schema.parse_yaml(text, path) == parsed
    assert marshal.loads((tmp_path / entry).read_bytes()) == parsed                     # rewritten
    mine = tmp_path / 'mine.yaml'
    mine.write_text(text)
    assert schema.parse_yaml(text, str(mine)) == parsed and len(os.listdir(tmp_path)) == 2   # mine.yaml itself
    with pytest.raises(schema.ConfigError, match='appears twice'):
        schema.parse_yaml('a: 1\na: 2\n', path)
    assert len(os.listdir(tmp_path)) == 2
