"""One run of the gain sweep: the scenario of a (spar, kp, Ti, seed) task, its run in the compiled closed
loop (fwt_compose.closed_loop) and its CSV row; what a worker process executes.

A process builds each model, reads the controller file and solves each platform's steady state once and
keeps them (the caches below); the turbulence records are generated once per seed in the submitting
process (see sweep_winds) and shipped to the workers.
"""
from __future__ import annotations

import json
import os

from fwt_config.schema import resolve_named, validate

from .sweep_cost import run_stats


def cached_model(turbine: str, platform: str, added_mass: str = 'platform', model: str = '4dof'):
    """The Model of a turbine on a platform, built once per process (the grid's linearization uses it too)."""
    key = (turbine, platform, added_mass, model)
    m = _MODELS.get(key)
    if m is None:
        from fwt_sim.model import build_model
        from fwt_sim.platform import load_platform
        from fwt_sim.turbine import load_turbine
        t = load_turbine(turbine)
        m = build_model(t, load_platform(platform, t, added_mass), model=model)
        _MODELS[key] = m
    return m


_MODELS: dict = {}          # per process: {(turbine, platform, added_mass, model): Model}
_WINDS: dict = {}           # per process: {wind block as JSON: WindInput}


def _scenario(spar: str, kp: float, Ti: float, wind_block: dict, s: dict, duration: float):
    from fwt_compose.scenario import SCENARIO_SPEC, Scenario
    raw = {'name': f'optimize-{os.path.basename(spar)}', 'turbine': s['turbine'], 'platform': spar,
           'controller': {'file': s['controller'], 'kind': 'baseline',
                          'gains': {'kp': kp, 'Ti': Ti}, 'dt': s['dt']},
           'wind': wind_block, 'duration': duration, 'substeps': s['substeps'],
           'initial': 'steady', 'initial_wind': wind_block['mean'], 'output': os.devnull,
           'variant': {'model': s['model'], 'added_mass': s['added_mass']}}
    return Scenario(validate(raw, SCENARIO_SPEC, '<fwt optimize>', base_dir='.'),
                    '<fwt optimize>', '.')


def _wind_block(s: dict, seed: int) -> dict:
    return {'type': 'turbulent', 'mean': s['wind_mean'], 'class': s['wind_class'],
            'seed': int(seed), 'duration': s['duration'], 'dt': 0.05}


def _wind(wind_block: dict):
    """The WindInput of a wind block, cached per process."""
    from fwt_env.wind import wind_from_config
    wkey = json.dumps(wind_block, sort_keys=True)
    wind = _WINDS.get(wkey)
    if wind is None:
        if len(_WINDS) > 64:
            _WINDS.clear()
        wind = _WINDS[wkey] = wind_from_config(wind_block, '<fwt optimize>')
    return wind


def sweep_winds(tasks: list[dict]) -> dict:
    """{seed: WindInput} of the tasks' turbulence, generated in THIS process.

    The sweep ships these records to its workers instead of letting every worker generate them:
    the turbulence generator's rotor averaging goes through BLAS, whose last bits depend on its
    thread count (a Dask worker runs BLAS single-threaded), and the rows must not.
    """
    out = {}
    for t in tasks:
        if t['seed'] not in out:
            out[t['seed']] = _wind(_wind_block(t['settings'], t['seed']))
    return out


def _initial(s: dict, spar: str, controller, v0: float):
    """(x0, pitch0, torque0): the steady state of ``spar`` at v0 (m/s), solved once per process and setting.

    The steady state uses the controller's torque law, pitch limits and rated point, never its PI gains, so every
    gain pair of a platform shares it (fwt_sim.oppoint.operating_point)."""
    key = _initial_key(s, spar, v0)
    hit = _INITIAL.get(key)
    if hit is None:
        from fwt_compose.simulate import initial_state
        hit = _INITIAL[key] = initial_state(cached_model(s['turbine'], spar, s['added_mass'], s['model']), controller,
                                            v0, 'steady')
    return hit


_INITIAL: dict = {}


def _initial_key(s: dict, spar: str, v0: float) -> tuple:
    return (s['turbine'], spar, s['added_mass'], s['model'], s['controller'], s['dt'], float(v0))


def simulate(spar: str, kp: float, Ti: float, wind_block: dict, s: dict, duration: float,
              wind=None):
    """One run of ``spar`` with gains (kp, Ti), in the compiled closed loop. Per process, the model, the controller
    file, the steady state and the wind record are built once and shared by all runs."""
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_wind, run
    scn = _scenario(spar, kp, Ti, wind_block, s, duration)
    wind = wind if wind is not None else _wind(wind_block)
    controller = build_controller(scn)
    return run(scn, model=cached_model(s['turbine'], spar, s['added_mass'], s['model']), controller=controller,
               wind=wind, initial=_initial(s, spar, controller, initial_wind(scn, wind)))


def evaluate(task: dict, wind=None) -> dict:
    """Run one (spar, kp, Ti, seed) and return its CSV row (a dict over COLUMNS).

    wind: the seed's WindInput (see sweep_winds); generated here if not given."""
    s = task['settings']
    res = simulate(task['spar'], task['kp'], task['Ti'], _wind_block(s, task['seed']), s,
                    s['duration'], wind)
    from fwt_controller.baseline import load_controller_params
    p = load_controller_params(resolve_named(s['controller'], 'controller', 'controller'))
    stats = run_stats(res, s['transient'], p.rated_gen_speed / p.gearbox_ratio, s['k_phi'], s['k_xt'])
    from fwt_compose.motion_metrics import motion_array
    mo = motion_columns(motion_array(res.data, res.channels, s['transient'], p.max_pitch_rate, p.min_pitch))
    status = stats.pop('status')
    return {'spar': task['spar'], 'kp': float(task['kp']), 'Ti': float(task['Ti']),
            'seed': int(task['seed']), **stats, **mo, 'status': status}


def motion_columns(values) -> dict:
    """The sweep row's platform-motion and pitch-duty columns (sweep_file.MOTION_COLUMNS) of a MOTION array of
    fwt_compose.motion_metrics; limit_cycle as 0/1."""
    from fwt_compose.motion_metrics import as_dict
    d = as_dict(values)
    d['limit_cycle'] = int(d['limit_cycle'])
    return d


def evaluate_batch(tasks: list[dict], wind=None, model=None, initial=None) -> list[dict]:
    """The rows of several tasks of one spar and seed (one wind record, shipped once): what a worker gets per call.

    model, initial: the spar's Model and steady state from the submitting process (see batch_context); a worker
    that gets them builds no model and solves no steady state (nor imports scipy for it)."""
    if tasks:
        s, spar = tasks[0]['settings'], tasks[0]['spar']
        if model is not None:
            _MODELS.setdefault((s['turbine'], spar, s['added_mass'], s['model']), model)
        if initial is not None:
            _INITIAL.setdefault(_initial_key(s, spar, _wind_block(s, tasks[0]['seed'])['mean']), initial)
    return batch_rows(tasks, wind)


def batch_rows(tasks: list[dict], wind=None, threads: int = 1) -> list[dict]:
    """The rows of tasks of one sweep (one settings signature) through ONE call of fwt_compose.batch.run_batch
    (compiled runs, threads over the runs; 1 inside a pool worker, where the pool uses the cores): the same
    bits as evaluate() per task (test/test_batch.py), without a Python round trip per run."""
    import math

    from fwt_compose.batch import Record, run_batch
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_wind
    from fwt_controller.baseline import load_controller_params
    if not tasks:
        return []
    s = tasks[0]['settings']
    if any(t['settings'] != s for t in tasks):
        raise ValueError('batch_rows: the tasks of one call share their settings')
    records = []
    for t in tasks:
        wb = _wind_block(s, t['seed'])
        scn = _scenario(t['spar'], t['kp'], t['Ti'], wb, s, s['duration'])
        w = wind if wind is not None else _wind(wb)
        ctl = build_controller(scn)
        records.append(Record(scn, model=cached_model(s['turbine'], t['spar'], s['added_mass'], s['model']),
                              controller=ctl, wind=w, initial=_initial(s, t['spar'], ctl, initial_wind(scn, w))))
    # J = var(k_phi w) + var(k_xt x_t) as sweep_cost.cost computes it (the scale before the variance), then the
    # extras of sweep_cost.run_stats
    req = [('rotor_speed', s['k_phi']), ('tower_top', s['k_xt']), ('rotor_speed', 1.0), ('tower_top', 1.0),
           ('tower_base_moment', 1.0), ('gen_power', 1.0)]
    res = run_batch(records, req, s['transient'], threads=threads, motion=True)
    p = load_controller_params(resolve_named(s['controller'], 'controller', 'controller'))
    rated = p.rated_gen_speed / p.gearbox_ratio
    rows = []
    for t, st, mo, stopped in zip(tasks, res.stats, res.motion, res.stopped):
        J, status = st[0, 1] + st[1, 1], 'ok'
        if stopped:
            J = math.inf
            status = 'stopped: ' + ' '.join(str(stopped).replace(',', ';').split())
        wmax = st[2, 3]
        rows.append({'spar': t['spar'], 'kp': float(t['kp']), 'Ti': float(t['Ti']), 'seed': int(t['seed']),
                     'J': float(J), 'sigma_rotor_speed': math.sqrt(st[2, 1]), 'sigma_tower_top': math.sqrt(st[3, 1]),
                     'sigma_tower_base_moment': math.sqrt(st[4, 1]), 'overshoot': float(wmax / rated - 1.0),
                     'mean_power': float(st[5, 0]), 'max_rotor_speed': float(wmax), **motion_columns(mo),
                     'status': status})
    return rows


def batch_context(batch: list[dict], wind) -> tuple:
    """(model, initial) of a batch's spar, built or solved in this process (kept for the next batches)."""
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_wind
    t = batch[0]
    s = t['settings']
    wb = _wind_block(s, t['seed'])
    scn = _scenario(t['spar'], t['kp'], t['Ti'], wb, s, s['duration'])
    return (cached_model(s['turbine'], t['spar'], s['added_mass'], s['model']),
            _initial(s, t['spar'], build_controller(scn), initial_wind(scn, wind)))
