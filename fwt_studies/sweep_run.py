"""The runner of the gain sweep: runs (or resumes) every task of a sweep file into its CSV file, in this
process, on a local process pool or on a Dask cluster.

* Local: a process pool on all cores (``spawn`` start method; each worker loads the numba cache once).
  The runs go to the workers in batches of up to BATCH runs of one spar and seed, so that a seed's wind
  record crosses the process boundary once per batch.  ``workers=1`` runs in this process.
* Dask: the same batches on a ``dask.distributed`` cluster given its scheduler address.
* Both write to ONE CSV file (fwt_studies.sweep_file), from the submitting process only, one whole line
  per finished run.  A rerun reads the file, skips every (spar, kp, Ti, seed) already present and
  computes the rest.
* Every run is deterministic, so local-pool, serial and Dask rows are identical bit for bit (floats
  are written as ``repr``, which round-trips).
"""
from __future__ import annotations

import json
import os
import time as _time
from dataclasses import dataclass

from fwt_config.schema import ConfigError

from .progress import Progress
from .sweep_config import settings_signature
from .sweep_file import SweepWriter, read_rows, read_sweep_file, task_key
from .sweep_grid import build_grid, make_tasks
from .sweep_task import batch_context, evaluate, evaluate_batch, sweep_winds


#: Runs per worker call: a few seconds of work, so that the pool or cluster stays busy and an interrupt loses
#: little, while the wind record crosses the process boundary once per batch instead of once per run.
BATCH = 12


def batches(todo: list[dict], size: int = BATCH) -> list[list[dict]]:
    """Consecutive tasks of the same (spar, seed), at most ``size`` per batch, in the order of ``todo``."""
    out: list[list[dict]] = []
    for t in todo:
        last = out[-1] if out else None
        if last and len(last) < size and (last[0]['spar'], last[0]['seed']) == (t['spar'], t['seed']):
            last.append(t)
        else:
            out.append([t])
    return out


def warm_up() -> None:
    """Compile (or load from numba's cache) the closed loop in this process, before workers start: on a fresh
    install the workers then load the compiled code instead of each compiling it."""
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    run(load_scenario('default', {'duration': 0.1}))


def _worker_init():
    # One BLAS thread per worker: the pool already uses every core.
    for v in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ.setdefault(v, '1')


@dataclass
class SweepResult:
    """What a sweep call did: its file, tasks in all, already there, computed now, wall time (s), grids, rows."""

    path: str
    total: int
    skipped: int
    computed: int
    wall_time: float
    grids: dict
    rows: list


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:              # pragma: no cover
        return os.cpu_count() or 1


def sweep(cfg: dict, out: str | None = None, workers: int | None = None,
          scheduler: str | None = None, client=None, progress: bool = False,
          limit: int | None = None) -> SweepResult:
    """Run (or resume) the sweep of ``cfg`` into the CSV file ``out``.

    workers: local processes (default: all cores; 1 = in this process).  scheduler: a dask.distributed
    scheduler address (``tcp://host:8786``), or client: an existing ``distributed.Client``; either
    replaces the local pool.  limit: stop after that many new runs (for tests and benchmarks).
    """
    out = os.path.abspath(out or cfg['output'])
    sig = settings_signature(cfg)
    grids = {s: build_grid(cfg, s) for s in cfg['spars']}
    tasks = make_tasks(cfg, grids)
    writer = SweepWriter(out)                 # the lock first: nobody else appends while we repair
    try:
        done = _resume(out, sig)
        writer.header(sig)
    except BaseException:
        writer.close()
        raise
    todo = [t for t in tasks if task_key(t) not in done]
    skipped = len(tasks) - len(todo)
    if limit is not None:
        todo = todo[:limit]
    prog = Progress('fwt optimize', len(tasks), skipped) if progress else None
    t0 = _time.perf_counter()
    try:
        winds = sweep_winds(todo)
        if not todo:
            pass
        elif client is not None or scheduler:
            warm_up()
            _run_dask(batches(todo), winds, writer, prog, client, scheduler)
        elif (workers or default_workers()) <= 1 or len(todo) == 1:
            for t in todo:
                writer.append(evaluate(t, winds[t['seed']]))
                if prog:
                    prog.update()
        else:
            warm_up()
            _run_pool(batches(todo), winds, writer, prog, workers or default_workers())
    finally:
        writer.close()
        if prog:
            prog.close()
    wall = _time.perf_counter() - t0
    return SweepResult(out, len(tasks), skipped, len(todo), wall, grids, read_rows(out))


def _resume(out: str, sig: dict) -> set:
    """The task keys already in the sweep file ``out`` (a torn last line cut off); refused if the file was
    written with other settings than ``sig``."""
    if os.path.getsize(out) == 0:
        return set()
    old, rows = read_sweep_file(out, repair=True)
    if old is not None and old != json.loads(json.dumps(sig)):
        diff = sorted(k for k in set(old) | set(sig) if old.get(k) != sig.get(k))
        raise ConfigError(f'{out}: was written with other settings ({", ".join(diff)}: '
                          f'{", ".join(f"{old.get(k)!r} vs {sig.get(k)!r}" for k in diff)}); '
                          f'give another --out or remove the file')
    return {task_key(r) for r in rows}


def _run_pool(todo, winds, writer, prog, workers: int) -> None:
    """todo: batches of tasks (see batches); rows are written as each batch finishes."""
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    ctx = mp.get_context('spawn')
    ex = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=ctx,
                             initializer=_worker_init)
    try:
        # Keep a bounded number of batches in flight so that an interrupt loses little work.
        it = iter(todo)
        pending = set()
        def submit(b):
            w = winds[b[0]['seed']]
            return ex.submit(evaluate_batch, b, w, *batch_context(b, w))
        for b in it:
            pending.add(submit(b))
            if len(pending) >= 2 * workers:
                break
        while pending:
            finished, pending = wait(pending, return_when=FIRST_COMPLETED)
            for f in finished:
                for row in f.result():
                    writer.append(row)
                    if prog:
                        prog.update()
                nxt = next(it, None)
                if nxt is not None:
                    pending.add(submit(nxt))
    except BaseException:
        # the worker processes are read before shutdown(), which forgets them (sets _processes to None):
        # a Ctrl-C must not wait for the batches still running
        procs = list((getattr(ex, '_processes', None) or {}).values())
        ex.shutdown(wait=False, cancel_futures=True)
        for p in procs:
            p.terminate()
        raise
    ex.shutdown(wait=True)


def _run_dask(todo, winds, writer, prog, client, scheduler) -> None:
    """todo: batches of tasks (see batches); each seed's wind record is scattered once to every worker."""
    try:
        from distributed import Client, as_completed
    except ImportError:
        raise ConfigError('--scheduler needs dask.distributed: pip install dask==2026.11.0 '
                          'distributed==2026.11.0 (see requirements.txt)') from None
    own = client is None
    if own:
        try:
            client = Client(scheduler, timeout=30)
        except (OSError, TimeoutError) as exc:
            raise ConfigError(f'--scheduler {scheduler}: cannot reach the Dask scheduler ({exc})') from None
    try:
        wf = {seed: client.scatter(w, broadcast=True) for seed, w in winds.items()}
        ctx = [batch_context(b, winds[b[0]['seed']]) for b in todo]
        futs = client.map(evaluate_batch, todo, [wf[b[0]['seed']] for b in todo], [c[0] for c in ctx],
                          [c[1] for c in ctx], pure=False)
        try:
            for f in as_completed(futs):
                for row in f.result():
                    writer.append(row)
                    if prog:
                        prog.update()
        except BaseException:
            client.cancel(futs)
            raise
    finally:
        if own:
            client.close()
