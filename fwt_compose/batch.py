"""Many records in one call: the compiled closed loop over a batch of runs, statistics only, on every core.

A study (a gain sweep: designs × seeds × cases) hands :func:`run_batch` its records and gets, per record, the
statistics of chosen output channels back: the records run in compiled calls without the GIL, one record per
call, on threads of all cores that take them from one queue (:func:`_run_groups`; no Python between the steps
of a run), each record exactly as :func:`fwt_compose.simulate.run` runs it alone (the same kernels in the same order:
:func:`fwt_compose.closed_loop.run_steps` over the whole record), and reduces its rows to

    mean, population variance, min, max of  scale · channel  over the rows with time >= transient − 1e-9

(every row when none is), with exactly rounded sums (:func:`_fsum`, CPython's ``math.fsum`` algorithm, whose
correctly rounded result is unique): the statistics are bit for bit those of :func:`channel_stats` on the rows
of the run alone (test/test_batch.py). The wave vectors of a record are its StripKinematics' chunks as a
whole-record table; records with the same sea state, seed and strips share one table (and one synthesis, see
fwt_compose.wave_kinematics.CACHE).

A record whose run leaves the physical range stops there; it is run again alone (fwt_compose.simulate.run) for
the PlantError message, and its statistics cover the rows computed, as for a run alone.

Memory: per thread one record's rows (steps × channels × 8 B: 3.8 MB for 600 s at 20 Hz), plus the wind samples
and the distinct wave tables of the batch.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Sequence

import numba
import numpy as np

from .closed_loop import OK, model_arrays, plant_checks, run_steps, supports
from .exact_sum import fsum as _fsum
from .motion_metrics import (LIMIT_CYCLE_GROWTH, LIMIT_CYCLE_KURTOSIS, LIMIT_CYCLE_MIN_WINDOW, MOTION,
                             channel_indices, motion_array, reduce_motion)
from .simulate import make_plant, wind_samples

#: Statistics per requested channel, in this order along the last axis of run_batch's array.
STATS = ('mean', 'var', 'min', 'max')


@numba.njit(cache=True)
def _stats(data, nrows, i_time, transient, req_ch, req_scale, out):
    """out[q] = (mean, var, min, max) of req_scale[q] · data[:nrows, req_ch[q]] over the rows with
    time >= transient − 1e-9 (all rows when none is); two-pass variance with exactly rounded sums."""
    sel = np.empty(nrows, np.int64)
    ns = 0
    for k in range(nrows):
        if data[k, i_time] >= transient - 1e-9:
            sel[ns] = k
            ns += 1
    if ns == 0:
        for k in range(nrows):
            sel[k] = k
        ns = nrows
    y = np.empty(ns)
    for q in range(req_ch.shape[0]):
        c = req_ch[q]
        s = req_scale[q]
        for i in range(ns):
            y[i] = s * data[sel[i], c]
        if ns == 0:
            out[q, 0] = out[q, 1] = out[q, 2] = out[q, 3] = math.nan
            continue
        mean = _fsum(y) / ns
        lo = y[0]
        hi = y[0]
        for i in range(ns):
            v = y[i]
            if v < lo:
                lo = v
            if v > hi:
                hi = v
            y[i] = (v - mean) * (v - mean)
        out[q, 0] = mean
        out[q, 1] = _fsum(y) / ns
        out[q, 2] = lo
        out[q, 3] = hi


@numba.njit(cache=True)
def _one_record(r, n, t0, dt, n_sub, X, ACT, CC, CS, V, vi, W, wi, still, p, ap, strips, nkin, nch, i_speed,
                check_idx, check_lim, i_time, transient, req_ch, req_scale, stats, status, k_end,
                mot_on, i_pitch, i_blade, max_rate, fine_pitch, growth_limit, kurt_limit, min_window, motion):
    """Record r: run_steps over its whole run (rows 0 .. n) from X[r], ACT[r] with the controller arrays CC[r],
    CS[r] (CS[r] updated at the end), the wind V[vi[r]] and the wave table W[wi[r]] (wi[r] < 0: still water), then its
    statistics into stats[r] and, with mot_on, its motion figures (fwt_compose.motion_metrics) into motion[r]
    (max_rate[r], fine_pitch[r]: its controller's PC_MaxRat, PC_MinPit); status[r], k_end[r]: run_steps' result."""
    x = X[r].copy()
    act = ACT[r].copy()
    cs = CS[r].copy()      # private while it runs: the rows of CS (32 B) of records running at once share a line
    data = np.empty((n + 1, nch))
    kin = np.empty(nkin)
    if wi[r] < 0:
        code, k = run_steps(0, n + 1, n, t0, dt, n_sub, x, act, CC[r], cs, V[vi[r]], still, -1, p, ap,
                            strips, data, kin, i_speed, check_idx, check_lim)
    else:
        code, k = run_steps(0, n + 1, n, t0, dt, n_sub, x, act, CC[r], cs, V[vi[r]], W[wi[r]], 0, p, ap,
                            strips, data, kin, i_speed, check_idx, check_lim)
    CS[r] = cs
    status[r] = code
    k_end[r] = k
    if code == OK:
        _stats(data, n + 1, i_time, transient, req_ch, req_scale, stats[r])
        if mot_on:
            reduce_motion(data, n + 1, i_time, i_pitch, i_blade, transient, max_rate[r], fine_pitch[r],
                          growth_limit, kurt_limit, min_window, motion[r])


@numba.njit(cache=True, nogil=True)
def _run_records(lo, hi, n, t0, dt, n_sub, X, ACT, CC, CS, V, vi, W, wi, still, p, ap, strips, nkin, nch, i_speed,
                 check_idx, check_lim, i_time, transient, req_ch, req_scale, stats, status, k_end,
                 mot_on, i_pitch, i_blade, max_rate, fine_pitch, growth_limit, kurt_limit, min_window, motion):
    """_one_record for the records lo .. hi-1, in the calling thread and without the GIL (run_batch's worker
    threads each call it for the records they take from the batch's queue)."""
    for r in range(lo, hi):
        _one_record(r, n, t0, dt, n_sub, X, ACT, CC, CS, V, vi, W, wi, still, p, ap, strips, nkin, nch, i_speed,
                    check_idx, check_lim, i_time, transient, req_ch, req_scale, stats, status, k_end,
                    mot_on, i_pitch, i_blade, max_rate, fine_pitch, growth_limit, kurt_limit, min_window, motion)


def channel_stats(data, channels, requests, transient: float) -> np.ndarray:
    """(len(requests), 4) array of STATS of scale · channel over the rows of ``data`` (a run's rows, columns
    named by ``channels``, Model.channels) with time >= transient − 1e-9, all rows when none is: the reference
    of the compiled reduction, in Python (math.fsum; the same bits)."""
    names = [c[0] for c in channels]
    t = data[:, names.index('time')]
    sel = t >= transient - 1e-9
    if not np.any(sel):
        sel = np.ones_like(t, dtype=bool)
    out = np.full((len(requests), 4), math.nan)
    for q, (name, scale) in enumerate(requests):
        y = float(scale) * data[sel, names.index(name)]
        if not y.size:
            continue
        mean = math.fsum(y.tolist()) / y.size
        d = y - mean
        out[q] = (mean, math.fsum((d * d).tolist()) / y.size, float(np.min(y)), float(np.max(y)))
    return out


@dataclass
class Record:
    """One run of a batch: a scenario and what make_plant may take ready-made (model, controller object, wind
    input, sea state, initial state), plus the wind samples v on the control grid if already computed."""

    scenario: object
    model: object = None
    controller: object = None
    wind: object = None
    sea: object = None
    initial: tuple | None = None
    v: np.ndarray | None = None


@dataclass
class BatchResult:
    """stats: (records, requests, 4) array of STATS; stopped: '' or why a record's run stopped early;
    motion: (records, len(MOTION)) array of fwt_compose.motion_metrics.MOTION (run_batch's motion=True), or None."""

    stats: np.ndarray
    stopped: list
    motion: np.ndarray | None = None


class _Shared:
    """What the records of one batch share, built once per batch instead of once per record (the serial part
    of run_batch, bench/bench_batch.py): the sea state of a ``waves:`` block, the wave vectors of a sea on a
    model's strips, the wind samples of a wind input. Each is what the record would build alone (the same
    deterministic functions of the same inputs); entries hold their inputs, so the ids in the keys stay theirs."""

    def __init__(self):
        self._seas, self._waves, self._v = {}, {}, {}

    def sea(self, rec: Record):
        if rec.sea is not None:
            return rec.sea
        from .scenario import build_waves
        scn = rec.scenario
        w = scn.data['waves']
        if w is None:
            return None
        key = (scn.data['turbine'], repr(w['_raw']), w['_source'], w['_key'], w['_base_dir'])
        if key not in self._seas:
            self._seas[key] = build_waves(scn)
        return self._seas[key]

    def waves(self, sea, model, dt: float):
        from .wave_kinematics import strip_kinematics
        key = (id(sea), id(model), dt)
        if key not in self._waves:
            self._waves[key] = (sea, model, strip_kinematics(sea, model, 0.0, dt))
        return self._waves[key][2]

    def samples(self, wind, t0: float, dt: float, n: int) -> np.ndarray:
        key = (id(wind), t0, dt, n)
        if key not in self._v:
            self._v[key] = (wind, np.ascontiguousarray(wind_samples(wind, t0, dt, n), dtype=float))
        return self._v[key][1]


def _prepare(rec: Record, shared: _Shared | None = None):
    """The plant, controller and arrays of one record at step 0, as closed_loop.simulate starts them."""
    from fwt_controller.baseline import Measurement
    from .scenario import build_model_for, build_wind
    shared = shared or _Shared()
    scn = rec.scenario
    model = rec.model or build_model_for(scn)
    wind = rec.wind or build_wind(scn)
    sea = shared.sea(rec)
    model, controller, wind, plant = make_plant(scn, model, rec.controller, wind, sea=sea, initial=rec.initial,
                                                waves=shared.waves(sea, model, scn.dt))
    if not supports(controller):
        raise ValueError(f'{scn.source}: the batch runs the baseline controllers only (the compiled loop)')
    n = int(round(scn.duration / scn.dt))
    v = rec.v if rec.v is not None else shared.samples(wind, plant.t0, scn.dt, n)
    v = np.ascontiguousarray(v, dtype=float)
    if v.shape != (n + 1,):
        raise ValueError(f'expected {n + 1} wind samples, got {v.shape}')
    m = plant.measure()
    controller.start(Measurement(m['time'], m['gen_speed'], m['pitch'], m['nacelle_velocity']))
    return model, controller, plant, n, v


def _wave_table(sk, n: int) -> np.ndarray:
    """Rows 0 .. n of a StripKinematics (its chunks as at() gives them) and one spare row."""
    w = np.empty((n + 2, sk.size))
    k = 0
    while k <= n:
        rows = sk.rows(k)
        m = min(rows.shape[0], n + 1 - k)
        w[k:k + m] = rows[:m]
        k += m
    w[n + 1] = w[n]
    return w


def run_batch(records: Sequence[Record], requests, transient: float = 0.0, threads: int | None = None,
              motion: bool = False) -> BatchResult:
    """The statistics of every record (see the module docstring).

    requests: [(channel name, scale)]: the statistics of scale · channel (a scale before the variance, as
    var(k·x) of a cost function, gives the bits of that, not of k²·var(x)); transient: s, rows before it are
    left out. motion: also the platform-motion and pitch-duty figures of every record (BatchResult.motion,
    fwt_compose.motion_metrics, the same bits as motion_metrics on the run alone). threads: how many threads run
    the records (default: every core numba sees, numba.config.NUMBA_NUM_THREADS, which also caps it; 1: in the
    calling thread). Records are grouped by model, step, duration and controller array sizes; see
    :func:`_run_groups` for how the threads share them. Any number of threads of a process (a Dask worker's, say)
    may call it at once.
    """
    requests = [(str(c), float(s)) for c, s in requests]
    out = np.full((len(records), len(requests), 4), math.nan)
    mot_out = np.full((len(records), len(MOTION)), math.nan)
    stopped = [''] * len(records)
    groups: dict = {}
    shared = _Shared()
    for i, rec in enumerate(records):
        model, controller, plant, n, v = _prepare(rec, shared)
        key = (id(model), n, plant.t0, plant.dt, plant.substeps, controller.kernel_constants.shape,
               controller.kernel_state.shape)
        groups.setdefault(key, []).append((i, model, controller, plant, v))
    batch = [_Group(key[1:5], members, requests, transient, motion, shared) for key, members in groups.items()]
    nt = numba.config.NUMBA_NUM_THREADS if threads is None else int(threads)
    _run_groups(batch, max(1, min(nt, numba.config.NUMBA_NUM_THREADS)))
    for g in batch:
        model = g.members[0][1]
        for j, m in enumerate(g.members):
            i = m[0]
            if g.status[j] == OK:
                out[i] = g.stats[j]
                mot_out[i] = g.mot[j]
                m[2].kernel_state[:] = g.CS[j]      # the controller object ends as after its run alone
            else:
                res = _run_alone(records[i], m[2])
                stopped[i] = res.stopped_early
                out[i] = channel_stats(res.data, model.channels, requests, transient)
                if motion:
                    mot_out[i] = motion_array(res.data, model.channels, transient, g.max_rate[j],
                                              g.fine_pitch[j])
    return BatchResult(out, stopped, mot_out if motion else None)


class _Group:
    """The arrays of one group of records (one model, step, duration, controller array sizes) as _run_records
    takes them (``args``, after lo, hi), and its outputs: stats, status, k_end, mot, CS (the controller states)."""

    def __init__(self, steps, members, requests, transient: float, motion: bool, shared: _Shared):
        """steps: (n, t0, dt, substeps) of its records; members: [(index, model, controller, plant, v)]."""
        model, plant0 = members[0][1], members[0][3]
        n, t0, dt, n_sub = steps
        self.members = members
        p, ap, strips = model_arrays(model)
        i_speed, check_idx, check_lim = plant_checks(plant0)
        names = [c[0] for c in model.channels]
        req_ch = np.array([names.index(c) for c, _ in requests], dtype=np.int64)
        req_scale = np.array([s for _, s in requests], dtype=float)
        R = self.size = len(members)
        X = np.array([m[3].x for m in members])
        ACT = np.array([[m[3].pitch, m[3].gen_torque] for m in members])
        CC = np.array([m[2].kernel_constants for m in members])
        self.CS = CS = np.array([m[2].kernel_state for m in members])
        winds, vi = {}, np.empty(R, np.int64)
        for j, m in enumerate(members):       # shared samples are one array: its id, else its bytes
            vkey = ('id', id(m[4])) if any(m[4] is e[1] for e in shared._v.values()) else m[4].tobytes()
            vi[j] = winds.setdefault(vkey, (len(winds), m[4]))[0]
        V = np.array([w for _, w in sorted(winds.values(), key=lambda e: e[0])])
        seas, wi = {}, np.full(R, -1, np.int64)
        for j, m in enumerate(members):
            sk = m[3].waves
            if sk is None:
                continue
            skey = (sk._key, sk.chunk) if sk._key is not None else ('own', j)
            if skey not in seas:
                seas[skey] = (len(seas), _wave_table(sk, n))
            wi[j] = seas[skey][0]
        W = (np.array([t for _, t in sorted(seas.values(), key=lambda e: e[0])]) if seas
             else np.zeros((1, 1, model.wave_size)))
        still = np.ascontiguousarray(model.still_water[None, :])
        self.stats = np.full((R, len(requests), 4), math.nan)
        self.status = np.empty(R, np.int64)
        k_end = np.empty(R, np.int64)
        _, i_pitch, i_blade = channel_indices(model.channels)
        self.max_rate = np.array([m[2].params.max_pitch_rate for m in members], dtype=float)
        self.fine_pitch = np.array([m[2].params.min_pitch for m in members], dtype=float)
        self.mot = np.full((R, len(MOTION)), math.nan)
        self.args = (n, t0, dt, n_sub, X, ACT, CC, CS, V, vi, W, wi, still, p, ap, strips,
                     plant0._kin.shape[0], len(model.channels), i_speed, check_idx, check_lim,
                     names.index('time'), float(transient), req_ch, req_scale, self.stats, self.status, k_end,
                     bool(motion), i_pitch, i_blade, self.max_rate, self.fine_pitch, LIMIT_CYCLE_GROWTH,
                     LIMIT_CYCLE_KURTOSIS, LIMIT_CYCLE_MIN_WINDOW, self.mot)
        #: the relative cost of one of its records: steps × state size (a 9-DOF step costs about twice a 4-DOF one)
        self.cost = n * X.shape[1]


def _run_groups(batch: list, threads: int) -> None:
    """Every record of every _Group of ``batch``. threads = 1: one compiled call per group in the calling thread.
    Otherwise the calling thread and threads − 1 others take the records ONE AT A TIME from one queue over all
    groups, the costliest groups' first, each running its record in a compiled call without the GIL: dynamic
    balancing, so records that stop early, groups of a few records or of different lengths leave no thread idle
    but at the very end (numba's prange split the records of a group statically, in equal shares). Which
    thread runs a record changes no bit of it (every record writes only its own rows of the outputs)."""
    if threads == 1 or sum(g.size for g in batch) <= 1:
        for g in batch:
            _run_records(0, g.size, *g.args)
        return
    from concurrent.futures import ThreadPoolExecutor
    import threading
    queue = [(g, j) for g in sorted(batch, key=lambda g: -g.cost) for j in range(g.size)]
    lock = threading.Lock()
    state = {'next': 0, 'stop': False}

    def work():
        while True:
            with lock:
                if state['stop'] or state['next'] >= len(queue):
                    return
                g, j = queue[state['next']]
                state['next'] += 1
            _run_records(j, j + 1, *g.args)

    extra = min(threads, len(queue)) - 1
    with ThreadPoolExecutor(extra, thread_name_prefix='fwt-batch') as pool:
        others = [pool.submit(work) for _ in range(extra)]
        try:
            work()
        finally:
            state['stop'] = True                  # an interrupt or error here: the others take no new record
        for f in others:
            f.result()


def _run_alone(rec: Record, controller):
    """A record alone through the compiled loop of fwt_compose.simulate (the controller object is reset)."""
    from . import closed_loop
    from .simulate import Result
    model, controller, wind, plant = make_plant(rec.scenario, rec.model, controller, rec.wind, sea=rec.sea,
                                                initial=rec.initial)
    n = int(round(rec.scenario.duration / rec.scenario.dt))
    v = rec.v if rec.v is not None else wind_samples(wind, plant.t0, rec.scenario.dt, n)
    data, stopped = closed_loop.simulate(plant, controller, v, n)
    return Result(data=data, scenario=rec.scenario, wall_time=0.0, stopped_early=stopped, channels=model.channels)
