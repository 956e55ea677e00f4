"""The co-design study (issue 19): NSGA-II over hull and controller, a resumable evaluation cache, the front, the
paper's spars on the same axes, the re-evaluation of the front with the second model, the results file.

* Optimizer: pymoo's NSGA-II (ask and tell: this module evaluates each generation itself, in parallel, through the
  cache), imported inside :func:`run` only.  With a fixed optimizer seed the algorithm is deterministic: a rerun
  asks for the same designs in the same order, so a rerun after an interrupt takes every design it has already
  evaluated from the cache and computes only the rest.
* Cache: ``<output>/evaluations.jsonl``, line 1 the settings that change a design's numbers (the study's load cases
  and record length, the input files by SHA-256, the code version), then one JSON line per evaluated design (its
  records), each one locked O_APPEND write (fwt_config.files: a killed run leaves whole lines).  A cache written with
  other settings is refused with the keys that differ.
* Parallel: one design (all its records) per task, on a local process pool (``spawn``; the wind records shipped
  once per worker) or on a Dask cluster (``scheduler``); in this process with workers = 1.
* The front: the non-dominated designs among the feasible ones evaluated with the search model (the whole archive,
  not only the last population).  The best compromise: the front design nearest the ideal point, every objective
  scaled to [0, 1] over the front.  Paired comparisons (a front design against a paper spar): per seed the
  difference of the case means, a difference counts when |mean| > 2 standard errors of the paired differences.
"""
from __future__ import annotations

import json
import math
import os
import time as _time

import numpy as np

from fwt_config.schema import ConfigError

from . import codesign_problem as cp

_MAGIC = 'fwt codesign evaluations'
CACHE_NAME = 'evaluations.jsonl'
RESULTS_NAME = 'codesign.json'


# ------------------------------------------------------------------------------------ the cache

#: the source that computes a design's records: the plant, inputs, controllers and composition packages and the
#: study modules that build a hull, run its records and reduce them (not the optimizer driver, the plots, the
#: report or the command line, which change no record)
_RECORD_MODULES = ('fwt_studies/codesign_problem.py', 'fwt_studies/design_space.py', 'fwt_studies/fatigue.py')


def records_code_hash() -> str:
    """SHA-256 over the sources that change a design's records (_RECORD_MODULES and the packages below
    fwt_studies) and the pinned requirements (fwt_studies.provenance.records_code_hash)."""
    from .provenance import records_code_hash as study_hash
    return study_hash(_RECORD_MODULES)


def signature(cfg: dict) -> dict:
    """What changes an evaluated design's records: stored in the cache's first line."""
    files = cp.input_files(cfg)
    files.pop('study', None)            # population, budget, constraints: they change which designs run, not their numbers
    return {'settings': cp.settings(cfg), 'files': {k: ({p: r['sha256'] for p, r in v.items()} if k == 'platforms'
                                                        else v['sha256']) for k, v in files.items()},
            'code_sha256': records_code_hash()}


def _entry_key(d: dict, model: str, platform_file: str | None) -> str:
    return f'{model}|{platform_file or "hull"}|{cp.design_key(d)}'


class Cache:
    """The evaluation cache (see the module docstring): ``entries`` {key: evaluation}."""

    def __init__(self, path: str, sig: dict):
        from fwt_config.files import open_locked_append
        self.path = os.path.abspath(path)
        self.fd = open_locked_append(self.path, os.O_RDWR, 'another fwt codesign is writing this cache; wait for '
                                     'it or give another --out')
        try:
            self.entries = self._load(json.loads(json.dumps(sig)))
        except BaseException:
            os.close(self.fd)
            raise

    def _load(self, want: dict) -> dict:
        with open(self.path, 'rb') as fh:
            data = fh.read()
        if data and not data.endswith(b'\n'):
            data = data[:data.rfind(b'\n') + 1]          # a torn last line (a kill mid-write): cut off
            os.ftruncate(self.fd, len(data))
        lines = data.decode('utf-8', errors='replace').splitlines()
        if not lines:
            os.write(self.fd, (json.dumps({_MAGIC: 1, 'signature': want}, sort_keys=True) + '\n').encode())
            return {}
        try:
            head = json.loads(lines[0])
            assert isinstance(head, dict) and _MAGIC in head
        except (ValueError, AssertionError, RecursionError):
            raise ConfigError(f'{self.path}: not an fwt codesign evaluation cache; give another --out') from None
        have = head.get('signature', {})
        if have != want:
            diff = []
            for part in ('settings', 'files'):
                a, b = have.get(part, {}) or {}, want.get(part, {})
                diff += [f'{part}.{k}' for k in sorted(set(a) | set(b)) if a.get(k) != b.get(k)]
            if have.get('code_sha256') != want.get('code_sha256'):
                diff.append('code_sha256 (another version of the code that computes the records)')
            raise ConfigError(f'{self.path}: a cache from other inputs ({", ".join(diff) or "signature"} differ); '
                              f'give another --out, or remove the file to start afresh (nothing is overwritten)')
        out = {}
        for line in lines[1:]:
            try:
                e = json.loads(line)
                out[e['key']] = e
            except (ValueError, KeyError, TypeError, RecursionError):
                continue                                  # a damaged line: that design is computed again
        return out

    def add(self, key: str, ev: dict) -> None:
        from fwt_config.files import append_all
        e = dict(ev, key=key)
        append_all(self.fd, (json.dumps(e, sort_keys=True) + '\n').encode(), self.path,
                   'the designs already in the cache are kept; the same command resumes')
        self.entries[key] = e

    def close(self) -> None:
        os.close(self.fd)


# ------------------------------------------------------------------------------------ parallel evaluation

class Evaluator:
    """Evaluates designs through the cache: in this process, on a local pool or on a Dask cluster."""

    def __init__(self, cache: Cache, s: dict, workers: int, scheduler: str | None = None, client=None):
        self.cache, self.s = cache, s
        self.workers = workers
        self.scheduler, self.client = scheduler, client
        self._pool = None
        self._own_client = False
        self._wind = None
        self.computed = 0
        self.reused = 0

    def _winds(self):
        if self._wind is None:
            self._wind = cp.winds(self.s)
        return self._wind

    def run(self, jobs: list, on_done=None) -> list:
        """jobs: [(design dict, model, platform_file)]: their evaluations in order (cached ones reused)."""
        keys = [_entry_key(d, m, pf) for d, m, pf in jobs]
        todo = {}
        for k, job in zip(keys, jobs):
            if k not in self.cache.entries and k not in todo:
                todo[k] = job
        self.reused += sum(1 for k in keys if k in self.cache.entries)
        if todo:
            self._compute(todo, on_done)
        return [self.cache.entries[k] for k in keys]

    def _store(self, k, ev, on_done):
        self.cache.add(k, ev)
        self.computed += 1
        if on_done:
            on_done()

    def _compute(self, todo: dict, on_done) -> None:
        if self.client is not None or self.scheduler:
            return self._dask(todo, on_done)
        if self.workers <= 1 or len(todo) == 1 and self._pool is None:
            w = self._winds()
            for k, (d, m, pf) in todo.items():
                self._store(k, cp.evaluate(d, self.s, m, w, pf), on_done)
            return
        from concurrent.futures import FIRST_COMPLETED, wait
        pool = self._get_pool()
        futs = {pool.submit(cp.evaluate, d, self.s, m, None, pf): k for k, (d, m, pf) in todo.items()}
        try:
            pending = set(futs)
            while pending:
                done, pending = wait(pending, return_when=FIRST_COMPLETED)
                for f in done:
                    self._store(futs[f], f.result(), on_done)
        except BaseException:
            for f in futs:
                f.cancel()
            self.close(kill=True)
            raise

    def _get_pool(self):
        if self._pool is None:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor
            self._pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=mp.get_context('spawn'),
                                             initializer=cp.init_worker, initargs=(self._winds(),))
        return self._pool

    def _dask(self, todo: dict, on_done) -> None:
        try:
            from distributed import Client, as_completed
        except ImportError:
            raise ConfigError('--scheduler needs dask.distributed: pip install dask==2026.11.0 '
                              'distributed==2026.11.0 (see requirements.txt)') from None
        if self.client is None:
            try:
                self.client = Client(self.scheduler, timeout=30)
                self._own_client = True
            except (OSError, TimeoutError) as exc:
                raise ConfigError(f'--scheduler {self.scheduler}: cannot reach the Dask scheduler ({exc})') from None
        wf = self.client.scatter(self._winds(), broadcast=True)
        futs = {self.client.submit(cp.evaluate, d, self.s, m, wf, pf, pure=False): k
                for k, (d, m, pf) in todo.items()}
        try:
            for f in as_completed(list(futs)):
                self._store(futs[f], f.result(), on_done)
        except BaseException:
            self.client.cancel(list(futs))
            raise

    def close(self, kill: bool = False) -> None:
        if self._pool is not None:
            if kill:
                # the worker processes first: shutdown() forgets them, and a worker left running keeps this
                # process from exiting (the executor's exit handler joins it)
                procs = list((getattr(self._pool, '_processes', None) or {}).values())
                for p in procs:
                    p.terminate()
                self._pool.shutdown(wait=False, cancel_futures=True)
                for p in procs:
                    p.join(5)
            else:
                self._pool.shutdown(wait=True)
            self._pool = None
        if self._own_client and self.client is not None:
            self.client.close()
            self.client = None


# ------------------------------------------------------------------------------------ the study

def _normalized_g(summary: dict, cfg: dict) -> np.ndarray:
    """Constraint values scaled by their limits (dimensionless, so that NSGA-II's summed violation weighs them
    alike); the order of codesign_problem.CONSTRAINTS."""
    c = cfg['constraints']
    from fwt_sim.turbine import load_turbine
    depth = load_turbine(cfg['turbine']).env['water_depth']
    scale = {'runs_complete': 1.0, 'static_pitch': c['static_pitch_max'], 'pitch_std': c['pitch_std_max'],
             'limit_cycle': c['limit_cycle_growth_max'], 'draft': depth - c['draft_margin'],
             'pitch_travel': c['pitch_travel_max'], 'rate_limit': max(c['rate_limit_fraction_max'], 1e-3)}
    g = summary['constraints']
    return np.array([min(g[k] / max(scale[k], 1e-12), 1e6) if math.isfinite(g[k]) else 1e6
                     for k, _, _ in cp.CONSTRAINTS])


def _objective_vector(summary: dict) -> np.ndarray:
    # NSGA-II needs finite numbers: a design whose runs stopped is infeasible anyway (runs_complete > 0)
    return np.array([v if math.isfinite(v) else 1e30 for v in (summary['objectives'][k] for k, _, _ in cp.OBJECTIVES)])


def paired(a: dict, b: dict, key: str) -> dict:
    """Paired seed comparison of objective ``key`` between evaluated designs a and b (summaries with seed_means, the
    same seeds): {'diff': mean(a - b), 'se': its standard error, 'significant': |diff| > 2 se}
    (fwt_studies.seed_spread.paired)."""
    from .seed_spread import paired as seed_paired
    xa, xb = a['seed_means'][key], b['seed_means'][key]
    if len(xa) != len(xb) or not xa:
        return {'diff': math.nan, 'se': math.nan, 'significant': False}
    p = seed_paired(dict(enumerate(xa)), dict(enumerate(xb)))
    return {'diff': p['mean'], 'se': p['se'], 'significant': bool(p['counts'])}


def summarize(ev: dict, cfg: dict) -> dict:
    """codesign_problem.summarize plus the seed means of the objectives (for paired comparisons)."""
    s = cp.summarize(ev, cfg)
    ok = [r for r in ev['records'] if not r.get('stopped')]
    seeds = sorted({r['seed'] for r in ev['records']})
    s['seed_means'] = {k: ([float(np.mean([r[k] for r in ok if r['seed'] == sd])) for sd in seeds]
                           if len(ok) == len(ev['records']) else [])
                       for k in ('rotor_speed_var', 'tower_base_del')}
    s['seed_means']['hull_mass'] = [s['objectives']['hull_mass']] * len(seeds)
    return s


def dominates(a: dict, b: dict) -> bool:
    fa = [a['objectives'][k] for k, _, _ in cp.OBJECTIVES]
    fb = [b['objectives'][k] for k, _, _ in cp.OBJECTIVES]
    return all(x <= y for x, y in zip(fa, fb)) and any(x < y for x, y in zip(fa, fb))


def significantly_dominates(a: dict, b: dict) -> bool:
    """a dominates b and is better by more than 2 paired standard errors in at least one objective, and not
    significantly worse in any (the hull mass is exact: no spread)."""
    if not dominates(a, b):
        return False
    better = False
    for k, _, _ in cp.OBJECTIVES:
        if k == 'hull_mass':
            better |= a['objectives'][k] < b['objectives'][k]
            continue
        p = paired(a, b, k)
        if p['significant'] and p['diff'] > 0:
            return False
        better |= p['significant'] and p['diff'] < 0
    return better


def best_compromise(front: list[dict]) -> int:
    """Index into front of the design nearest the ideal point, each objective scaled to [0, 1] over the front."""
    F = np.array([[e['objectives'][k] for k, _, _ in cp.OBJECTIVES] for e in front])
    lo, hi = F.min(axis=0), F.max(axis=0)
    Z = (F - lo) / np.where(hi > lo, hi - lo, 1.0)
    return int(np.argmin(np.sqrt((Z ** 2).sum(axis=1))))


def _spread_pick(front: list[dict], n: int) -> list[int]:
    """n indices spread evenly along the front ordered by hull mass (all if n >= len(front))."""
    order = sorted(range(len(front)), key=lambda i: front[i]['objectives']['hull_mass'])
    if n >= len(order):
        return order
    if n <= 0:
        return []
    return [order[int(round(j * (len(order) - 1) / max(n - 1, 1)))] for j in range(n)]


def run(cfg: dict, out_dir: str | None = None, workers: int | None = None, scheduler: str | None = None,
        client=None, progress: bool = False, recheck: bool = True) -> dict:
    """Run (or resume) the study; returns the result (also written to <out_dir>/codesign.json)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.core.evaluator import Evaluator as PymooEvaluator
    from pymoo.core.problem import Problem
    from pymoo.problems.static import StaticProblem

    from .progress import Progress
    from .provenance import code_record, write_json_atomic
    from .sweep_run import default_workers
    t_start = _time.perf_counter()
    out_dir = os.path.abspath(out_dir or cfg['output'])
    os.makedirs(out_dir, exist_ok=True)
    s = cp.settings(cfg)
    free = cp.free_variables(cfg)
    xl = np.array([cfg['variables'][n]['min'] for n in free])
    xu = np.array([cfg['variables'][n]['max'] for n in free])
    o = cfg['optimizer']
    cache = Cache(os.path.join(out_dir, CACHE_NAME), signature(cfg))
    ev = Evaluator(cache, s, workers or default_workers(), scheduler, client)
    total = o['population'] * o['generations']
    prog = Progress('fwt codesign', total, 0, unit='designs') if progress else None
    front_n = [0]
    archive: list = []            # (design, summary) of every search evaluation, in order
    cpu: list = []                # CPU seconds of each search evaluation (where it ran)
    timings = {}
    try:
        problem = Problem(n_var=len(free), n_obj=len(cp.OBJECTIVES), n_ieq_constr=len(cp.CONSTRAINTS), xl=xl, xu=xu)
        algo = NSGA2(pop_size=o['population'])
        algo.setup(problem, termination=('n_gen', o['generations']), seed=o['seed'], verbose=False)
        t0 = _time.perf_counter()
        while algo.has_next():
            pop = algo.ask()
            X = np.atleast_2d(pop.get('X'))
            designs = [cp.design_dict(cfg, x) for x in X]

            def tick():
                if prog:
                    prog.update()
            evs = ev.run([(d, cfg['model'], None) for d in designs], tick)
            sums = [summarize(e, cfg) for e in evs]
            for d, sm, e in zip(designs, sums, evs):
                archive.append((d, sm))
                cpu.append(e.get('cpu_time', math.nan))
            feas = [sm for _, sm in archive if sm['feasible']]
            front_n[0] = int(cp.pareto_mask(np.array([_objective_vector(x) for x in feas])).sum()) if feas else 0
            if prog:
                prog.label = f'fwt codesign (front {front_n[0]})'
                prog.update(0)
            F = np.array([_objective_vector(x) for x in sums])
            G = np.array([_normalized_g(x, cfg) for x in sums])
            PymooEvaluator().eval(StaticProblem(problem, F=F, G=G), pop)
            algo.tell(infills=pop)
        timings['search'] = _time.perf_counter() - t0
        # the front of the whole archive (unique designs)
        uniq: dict = {}
        for d, sm in archive:
            uniq.setdefault(cp.design_key(d), (d, sm))
        designs = list(uniq.values())
        feasible = [(d, sm) for d, sm in designs if sm['feasible']]
        if not feasible:
            raise ConfigError(infeasible_message(cfg, [sm for _, sm in designs]))
        mask = cp.pareto_mask(np.array([_objective_vector(sm) for _, sm in feasible]))
        front = [dict(design=d, **sm) for (d, sm), m in zip(feasible, mask) if m]
        front.sort(key=lambda e: e['objectives']['hull_mass'])
        # the paper's spars, each with its own gains, on the same load cases and model
        t0 = _time.perf_counter()
        spars = []
        for name in cfg['paper_spars']['spars']:
            g = cfg['paper_spars']['gains'][name]
            d = dict(radius=math.nan, C55=math.nan, kp=g['kp'], Ti=g['Ti'], k_nv=cfg['variables']['k_nv']['min'])
            spars.append((name, d))
        sp_evs = ev.run([(d, cfg['model'], name) for name, d in spars])
        paper = []
        for (name, d), e in zip(spars, sp_evs):
            sm = summarize(e, cfg)
            d = dict(d, radius=e['hull']['radius'])
            doms = [i for i, f in enumerate(front) if dominates(f, sm)]
            sig = [i for i in doms if significantly_dominates(front[i], sm)]
            paper.append(dict(spar=name, design=d, **sm, on_front=sm['feasible'] and not any(
                dominates(dict(objectives=x['objectives']), sm) for _, x in feasible),
                dominated_by=doms, significantly_dominated_by=sig))
        timings['paper_spars'] = _time.perf_counter() - t0
        # the second model: the front (spread along it) and the paper spars again
        recheck_res = None
        if recheck and cfg['recheck_model'] != 'none' and cfg['recheck_model'] != cfg['model'] and cfg['recheck_max'] > 0:
            t0 = _time.perf_counter()
            pick = _spread_pick(front, cfg['recheck_max'])
            rm = cfg['recheck_model']
            r_evs = ev.run([(front[i]['design'], rm, None) for i in pick] + [(p['design'], rm, p['spar']) for p in paper])
            r_front = [dict(index=i, design=front[i]['design'], **summarize(e, cfg)) for i, e in zip(pick, r_evs)]
            r_paper = [dict(spar=p['spar'], design=p['design'], **summarize(e, cfg))
                       for p, e in zip(paper, r_evs[len(pick):])]
            rf_feas = [x for x in r_front if x['feasible']]
            for p in r_paper:
                p['dominated_by'] = [x['index'] for x in rf_feas if dominates(x, p)]
                p['significantly_dominated_by'] = [x['index'] for x in rf_feas if significantly_dominates(x, p)]
            fm = cp.pareto_mask(np.array([_objective_vector(x) for x in rf_feas])) if rf_feas else np.zeros(0, bool)
            recheck_res = {'model': rm, 'front': r_front, 'paper_spars': r_paper,
                           'still_non_dominated': int(fm.sum()), 'still_feasible': len(rf_feas)}
            timings['recheck'] = _time.perf_counter() - t0
    except KeyboardInterrupt:
        ev.close(kill=True)
        cache.close()
        if prog:
            prog.close()
        raise
    ev.close()
    cache.close()
    if prog:
        prog.close()
    best = best_compromise(front)
    timings['total'] = _time.perf_counter() - t_start
    files = cp.input_files(cfg)
    result = {
        'fwt codesign': 1, 'study': cfg['name'], 'source': cfg['_source'],
        'provenance': {'inputs': files, 'variant': {'model': cfg['model'], 'added_mass': 'platform',
                                                    'recheck_model': cfg['recheck_model']},
                       **code_record()},
        'settings': {**s, 'variables': cfg['variables'], 'constraints': cfg['constraints'],
                     'optimizer': {**o, 'algorithm': 'NSGA-II (pymoo 0.6.2)'}, 'free_variables': free},
        'evaluations': {'designs': len(designs), 'computed': ev.computed, 'reused': ev.reused,
                        'feasible': len(feasible), 'records_per_design': len(s['sea_states']) * len(s['seeds']),
                        'cpu_per_design': float(np.nanmean(cpu)) if np.isfinite(cpu).any() else None},
        'designs': [dict(design=d, **sm, on_front=any(cp.design_key(d) == cp.design_key(f['design']) for f in front))
                    for d, sm in designs],
        'front': front, 'best_compromise': best, 'paper_spars': paper, 'recheck': recheck_res,
        'timings': timings, 'cache': cache.path, 'results': os.path.join(out_dir, RESULTS_NAME),
    }
    write_json_atomic(result['results'], _json_safe(result))
    return result


def stage_data(res: dict, plots: list, rel=lambda p: p) -> dict:
    """What the `fwt paper` stage keeps of a result (the front, the spars, the re-evaluation, the settings the chapter
    names; codesign.json keeps the rest); plots: (objectives, variables) PNG paths; rel: path -> shown path."""
    keep = ('evaluations', 'front', 'best_compromise', 'paper_spars', 'recheck', 'timings')
    out = _json_safe({k: res[k] for k in keep})
    out['settings'] = _json_safe({k: res['settings'][k] for k in (
        'free_variables', 'variables', 'constraints', 'optimizer', 'seeds', 'sea_states', 'duration', 'transient')})
    out['model'] = res['provenance']['variant']['model']
    out['results_file'] = rel(res['results'])
    out['figures'] = {'objectives': rel(plots[0]), 'variables': rel(plots[1])} if plots else {}
    return out


def _json_safe(obj):
    """NaN and inf as null (JSON has neither)."""
    if isinstance(obj, float):
        return obj if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, (np.floating, np.integer)):
        return _json_safe(obj.item())
    return obj


def infeasible_message(cfg: dict, sums: list[dict]) -> str:
    """Which constraint removes every design (the one that alone rejects the most), with the range it saw."""
    names = [k for k, _, _ in cp.CONSTRAINTS]
    viol = {k: sum(1 for sm in sums if sm['constraints'][k] > 0) for k in names}
    alone = {k: sum(1 for sm in sums if sm['constraints'][k] > 0 and
                    all(sm['constraints'][j] <= 0 for j in names if j != k)) for k in names}
    worst = max(names, key=lambda k: (viol[k], alone[k]))
    key = dict((k, lim) for k, lim, _ in cp.CONSTRAINTS)[worst]
    figure = {'static_pitch': 'static_pitch', 'pitch_std': 'pitch_std', 'limit_cycle': 'limit_cycle_growth',
              'draft': 'draft', 'pitch_travel': 'pitch_travel_per_hour', 'rate_limit': 'pitch_rate_limit_fraction',
              'runs_complete': 'stopped_runs'}[worst]
    vals = [sm['figures'][figure] for sm in sums if math.isfinite(sm['figures'][figure])]
    seen = f'; the designs gave {min(vals):.4g} .. {max(vals):.4g}' if vals else ''
    where = f"{cfg['_source']}: key '{key}'" if key else 'the records'
    return (f'no feasible design among the {len(sums)} evaluated: {where} ({dict((k, w) for k, _, w in cp.CONSTRAINTS)[worst]}) '
            f'rejects {viol[worst]} of them{seen}'
            + (f" (limit {cfg['constraints'][key.split('.')[-1]]:g})" if key else '')
            + '; relax that limit or widen the design ranges (the evaluations are kept in the cache)')


# ------------------------------------------------------------------------------------ the CI baseline

#: relative tolerance of the paper spars' objectives in the baseline check: the records are deterministic (the same
#: bits on every run of one machine); 1e-6 leaves room for roundoff of reordered float operations on another machine
#: or numpy build (measured moves of fixed-gain runs under 1e-12, test/baselines/paper_quick.yaml) and catches any
#: physical change (>= 1e-4)
BASELINE_REL = 1e-6


def baseline_numbers(res: dict) -> dict:
    """The numbers the --quick baseline pins: front size, evaluated and feasible designs, the paper spars'
    objectives."""
    out = {'front_size': len(res['front']), 'designs': res['evaluations']['designs'],
           'feasible': res['evaluations']['feasible'], 'paper_spars': {}}
    for p in res['paper_spars']:
        out['paper_spars'][p['spar']] = {k: float(p['objectives'][k]) for k, _, _ in cp.OBJECTIVES}
    return out


def write_baseline(res: dict, path: str) -> str:
    import yaml
    from .provenance import write_atomic
    doc = {'written_by': {k: res['provenance'][k] for k in ('fwt_version', 'code_sha256')},
           'tolerances': {'counts': 'exact: NSGA-II with a fixed seed and deterministic records',
                          'paper_spars_rel': BASELINE_REL},
           **baseline_numbers(res)}
    head = ('# Regression baseline of `fwt codesign --quick` (issue 19): test/test_codesign.py runs the quick study and\n'
            '# compares. A change that moves a number fails CI unless the same commit updates this file with\n'
            '#     fwt codesign --quick --update-baseline test/baselines/codesign_quick.yaml\n'
            '# and says why in its message.\n')
    return write_atomic(path, head + yaml.safe_dump(doc, sort_keys=False))


def read_baseline(path: str) -> dict:
    """A stored baseline of write_baseline (ConfigError naming --baseline if it is unreadable or not one): the
    command reads it before the study runs, so a bad file fails at once, not after the run."""
    from fwt_config.schema import load_yaml
    try:
        base = load_yaml(path)
    except OSError as exc:
        raise ConfigError(f'--baseline {path}: cannot read it ({exc.strerror or exc})') from None
    if not isinstance(base, dict) or 'paper_spars' not in base:
        raise ConfigError(f'--baseline {path}: not a baseline of fwt codesign (no paper_spars)')
    return base


def check_baseline(res: dict, path: str) -> list[str]:
    """Differences between this run and a stored baseline (empty: it matches)."""
    base = read_baseline(path)
    now = baseline_numbers(res)
    rel = float((base.get('tolerances') or {}).get('paper_spars_rel', BASELINE_REL))
    bad = []
    for k in ('front_size', 'designs', 'feasible'):
        if base.get(k) != now[k]:
            bad.append(f'{k}: {now[k]} (baseline {base.get(k)})')
    for spar, objs in (base.get('paper_spars') or {}).items():
        have = now['paper_spars'].get(spar)
        if have is None:
            bad.append(f'paper spar {spar}: not evaluated')
            continue
        for k, v in objs.items():
            if not math.isclose(have[k], float(v), rel_tol=rel):
                bad.append(f'{spar} {k}: {have[k]:.10g} (baseline {float(v):.10g}, rel. tolerance {rel:g})')
    return bad
