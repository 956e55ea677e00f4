"""The wave vectors by non-uniform FFT (fwt_compose.wave_kinematics, docs/model.md §2.1) against the direct sum
over the sea's components, their independence of the order in which steps are asked for, and the shared cache.

The bound is the one derived in docs/model.md §2.1 (StripKinematics.error_bound: the Gaussian's aliasing and
truncation, 5.6e-15 of a column's amplitude sum, the FFT's rounding amplified by the deconvolution, and the
rounding of the phase ω t, which the direct sum has as well); the headline figure is max |error| < 1e-10 of the
column's standard deviation (the std of a column is at least its amplitude sum / sqrt(2 N), N = 500 components).
"""
import numpy as np
import pytest

from fwt_compose.wave_kinematics import CHUNK, StripKinematics, WaveCache
from fwt_env.waves import IrregularSea, RegularWave

Z = np.linspace(-136.8, -1.7, 40)          # spar 1's strips
ZP = [-138.5, -60.0, 0.0]                  # a keel, a taper, the surface


def _kin(sea, chunk=CHUNK, t0=0.0):
    return StripKinematics(sea, Z, t0, 0.05, chunk=chunk, pressure_z=ZP, cache=WaveCache(0))


@pytest.mark.parametrize('k0', [0, CHUNK, 17 * CHUNK])    # t = 0, 205 s, 3482 s (the end of a 1 h record)
def test_nufft_equals_the_direct_sum_within_its_bound(k0):
    sk = _kin(IrregularSea(4.3, 13.5, 320.0, seed=1))       # the Table 3 sea
    w = sk.rows(k0)
    ref = sk.direct(k0, sk.chunk)
    err = np.max(np.abs(w[:, 2:] - ref[:, 2:]), axis=0)
    assert np.all(err <= sk.error_bound(k0, sk.chunk))
    assert np.max(err / np.std(ref[:, 2:], axis=0)) < 1e-10
    assert np.all(w[:, 0] == 1.0) and np.all(w[:, 1] == 0.0)


@pytest.mark.parametrize('chunk', [7, 50, 1200])
def test_short_and_odd_chunks_and_a_regular_wave(chunk):
    """A chunk shorter than the smallest transform (7, 50 steps: test_closed_loop's) is synthesised on 32 points
    and cut; a regular wave is one component; a record may start at t0 != 0 and the sea come from any heading."""
    for sea in (IrregularSea(2.0, 8.0, 200.0, seed=7, n_components=300), RegularWave(6.0, 10.0, 320.0, 0.3)):
        sea.heading = 0.7
        sk = _kin(sea, chunk, t0=12.5)
        for k in (0, 3 * chunk + 1):
            w = sk.rows(k)
            k0 = (k // chunk) * chunk
            ref = sk.direct(k0, chunk)[k - k0:]
            err = np.max(np.abs(w[:, 2:] - ref[:, 2:]), axis=0)
            assert np.all(err <= sk.error_bound(k0, chunk))
            assert (w[0, 0], w[0, 1]) == (np.cos(0.7), np.sin(0.7))


def test_a_row_does_not_depend_on_the_order_of_the_requests():
    """Chunk j always holds steps j·chunk .. (j+1)·chunk − 1: any access pattern gives the same bits (the plant
    node, the compiled loop and a benchmark that asks for rows at random all see one record)."""
    sea = IrregularSea(4.3, 13.5, 320.0, seed=2)
    a, b = _kin(sea, 300), _kin(sea, 300)
    ks = [0, 1, 299, 300, 301, 1000, 599, 5]
    seq = {k: a.at(k).copy() for k in sorted(ks)}
    for k in ks[::-1]:
        assert np.array_equal(b.at(k), seq[k])


def test_plants_with_the_same_sea_share_the_synthesis():
    """The cache key covers the sea's components, the depths, ρg, t0, dt and the chunk: the same sea state and
    seed at the same strips reuse the very arrays; another seed, other strips or another dt do not."""
    cache = WaveCache()
    mk = lambda seed, z=Z, dt=0.05: StripKinematics(IrregularSea(4.3, 13.5, 320.0, seed=seed), z, 0.0, dt,
                                                    pressure_z=ZP, cache=cache)
    a = mk(1).rows(0)
    assert np.shares_memory(mk(1).rows(0), a) and cache.hits == 1
    for other in (mk(2), mk(1, Z + 1.0), mk(1, dt=0.025)):
        assert not np.shares_memory(other.rows(0), a)
    assert cache.hits == 1 and cache.misses == 4
    small = WaveCache(max_bytes=int(1.5 * a.nbytes))     # room for one chunk: the least recently used goes
    s1 = StripKinematics(IrregularSea(4.3, 13.5, 320.0, seed=1), Z, 0.0, 0.05, pressure_z=ZP, cache=small)
    s1.rows(0)
    s1.rows(CHUNK)
    assert small.bytes <= small.max_bytes and len(small._d) == 1


def test_two_threads_synthesising_two_seas_at_once_get_their_own_rows():
    """The FFT buffers are per thread and the cache is locked: a multi-threaded worker (Dask) that synthesises two
    seas at once gets the rows a single thread gets."""
    from concurrent.futures import ThreadPoolExecutor
    seas = [IrregularSea(4.3, 13.5, 320.0, seed=s) for s in (5, 6)]
    ref = [[_kin(sea).rows(k * CHUNK).copy() for k in range(3)] for sea in seas]
    shared = WaveCache()

    def work(i):
        sk = StripKinematics(seas[i], Z, 0.0, 0.05, pressure_z=ZP, cache=shared)
        return [sk.rows(k * CHUNK).copy() for k in range(3)]
    with ThreadPoolExecutor(2) as ex:
        got = list(ex.map(work, [0, 1, 0, 1]))
    for i, rows in enumerate(got):
        assert all(np.array_equal(a, b) for a, b in zip(rows, ref[i % 2]))
