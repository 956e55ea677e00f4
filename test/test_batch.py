"""Many records in one compiled call (fwt_compose.batch.run_batch) against each record run alone.

Exact comparisons (np.array_equal): the batch runs the same kernels in the same order as the compiled loop of a
run alone, and its exactly rounded sums (CPython's fsum algorithm) have one correct result, so a differing bit
is a bug, not rounding.
"""
import math

import numpy as np

from fwt_compose.batch import Record, _fsum, channel_stats, run_batch
from fwt_compose.scenario import load_scenario
from fwt_compose.simulate import run

REQUESTS = [('rotor_speed', 10.0), ('tower_top', 1.0), ('rotor_speed', 1.0), ('tower_base_moment', 1.0),
            ('gen_power', 1.0)]


def _scenarios():
    out = []
    for seed in (1, 2):
        for kp, Ti in ((0.006, 20.0), (0.01, 8.0)):
            out.append(load_scenario('turbulent', {'duration': 30.0, 'wind': {'seed': seed},
                                                   'controller': {'gains': {'kp': kp, 'Ti': Ti}}}))
    out.append(load_scenario('turbulent', {'duration': 30.0, 'waves': None}))            # still water
    out.append(load_scenario('default', {'duration': 20.0}))                             # another duration
    out.append(load_scenario('turbulent', {'duration': 30.0, 'variant': {'model': '9dof'}}))   # another model
    return out


def test_batch_statistics_equal_the_runs_alone_bit_for_bit():
    scns = _scenarios()
    alone = []
    for s in scns:
        r = run(s)
        alone.append(channel_stats(r.data, r.channels, REQUESTS, 5.0))
    for threads in (2, 1):
        res = run_batch([Record(s) for s in scns], REQUESTS, transient=5.0, threads=threads)
        assert res.stopped == [''] * len(scns)
        for a, b in zip(alone, res.stats):
            assert np.array_equal(a, b)
    turbulent = [0, 1, 2, 3, 4, 6]                        # (the default scenario is steady before its step)
    assert np.all(np.isfinite(res.stats)) and np.all(res.stats[turbulent, :3, 1] > 0)


def test_a_record_that_leaves_its_range_reports_as_alone():
    """Started at rest in 30 m/s with almost no pitch action the rotor runs away (test_closed_loop): the batch
    gives the run alone's message and the statistics of the rows it computed; the other record is unaffected."""
    bad = load_scenario('default', {'duration': 200.0, 'initial': 'rest', 'wind': {'type': 'constant', 'speed': 30.0},
                                    'controller': {'gains': {'kp': 0.0001, 'Ti': 1000.0}}})
    good = load_scenario('default', {'duration': 200.0})
    res = run_batch([Record(bad), Record(good)], REQUESTS, transient=0.0, threads=2)
    ra, rb = run(bad), run(good)
    assert res.stopped == [ra.stopped_early, ''] and ra.stopped_early
    assert np.array_equal(res.stats[0], channel_stats(ra.data, ra.channels, REQUESTS, 0.0))
    assert np.array_equal(res.stats[1], channel_stats(rb.data, rb.channels, REQUESTS, 0.0))


def test_exactly_rounded_sum_is_math_fsum():
    """Cancellation, ties across partials and mixed magnitudes: the compiled sum is math.fsum's result."""
    rng = np.random.default_rng(3)
    cases = [np.array([1e-16, 1.0, 1e16]), np.array([1e100, 1.0, -1e100, 1e-100]), np.array([0.1] * 10),
             rng.normal(size=10001) * 10.0 ** rng.integers(-20, 20, 10001), np.array([]), np.array([5e-324, -0.0])]
    for x in cases:
        assert _fsum(x) == math.fsum(x.tolist())


def test_the_sweeps_batch_rows_equal_its_runs_one_at_a_time():
    """fwt_studies.sweep_task.batch_rows (what a sweep worker runs per batch) gives evaluate()'s rows bit for bit:
    J (eq. 15, the scale before the variance), the sigmas, the overshoot, the mean power."""
    from fwt_studies.sweep_config import load_config, settings_signature
    from fwt_studies.sweep_task import batch_rows, evaluate, sweep_winds
    cfg = load_config('optimize', {'duration': 120.0, 'transient': 30.0, 'seeds': 1})
    sig = settings_signature(cfg)
    tasks = [{'spar': 'spar1', 'kp': kp, 'Ti': Ti, 'seed': 1, 'settings': sig}
             for kp, Ti in ((0.006, 20.0), (0.012, 6.0), (0.02, 60.0))]
    wind = sweep_winds(tasks)[1]
    rows = batch_rows(tasks, wind, threads=2)
    assert rows == [evaluate(t, wind) for t in tasks]
    assert all(r['status'] == 'ok' and r['J'] > 0 for r in rows)


def test_two_threads_of_a_process_may_run_batches_at_once():
    """run_batch's threads (threads=2) take the records of all its groups from one queue; two callers in two
    threads of one process at once (as a Dask worker's threads may call it) each get the statistics of their
    records run alone, bit for bit: no record writes another's outputs, whichever thread runs it."""
    from concurrent.futures import ThreadPoolExecutor
    scns = [load_scenario('turbulent', {'duration': 10.0, 'waves': None, 'wind': {'seed': s}}) for s in (1, 2, 3)]
    scns.append(load_scenario('default', {'duration': 8.0}))                             # a second group
    alone = [channel_stats(r.data, r.channels, REQUESTS, 2.0) for r in (run(s) for s in scns)]
    with ThreadPoolExecutor(2) as ex:
        got = list(ex.map(lambda recs: run_batch(recs, REQUESTS, transient=2.0, threads=2),
                          [[Record(s) for s in scns], [Record(s) for s in scns[::-1]]]))
    for res, order in zip(got, (alone, alone[::-1])):
        assert res.stopped == [''] * len(scns)
        for a, b in zip(order, res.stats):
            assert np.array_equal(a, b)
