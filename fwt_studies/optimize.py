"""Nonlinear optimization of the PI pitch-controller gains (paper section "Optimization with
nonlinear model", eq. 15, Fig. 8; issue 5).  The extreme operating gust of Fig. 9 is fwt_studies.gust;
the optimal-gains results file that feeds the next studies is fwt_studies.gains_file.

For every spar the nonlinear 4-DOF model runs in rotor-effective IEC turbulence at 16 m/s, without
waves, over a grid of gains (kp, Ti) and several turbulence seeds.  Each run gives

    J = σ²(k_φ·φ̇) + σ²(k_xt·x_t)        (eq. 15, k_φ = 10, k_xt = 1)

with φ̇ the rotor speed (rad/s) and x_t the tower-top displacement in platform coordinates (m), both
after an initial transient is discarded; besides J each row records σ(φ̇), σ(x_t), σ of the tower-base
moment, the rotor-speed overshoot max φ̇/Ω_rated − 1 and the mean electrical power.

The grid covers the linear stability region (:func:`fwt_studies.linear.stability_boundary` at the mean
wind) plus a margin beyond its boundary.  The optimal gains of a spar minimise the seed-averaged J
within a candidate set: the rectangular grid, the gains ON the linear boundary of either schedule (the
paper's own candidates), or all points; ``optimum`` names the set the next studies use.

Execution
---------
* Every run goes through the compiled closed loop (fwt_compose.closed_loop).  A process builds each model,
  reads the controller file and solves each platform's steady state once and keeps them; the turbulence
  records are generated once per seed in the submitting process (see sweep_winds).
* Local: a process pool on all cores (``spawn`` start method; each worker loads the numba cache once).
  The runs go to the workers in batches of up to BATCH runs of one spar and seed, so that a seed's wind
  record crosses the process boundary once per batch.  ``workers=1`` runs in this process.
* Dask: the same batches on a ``dask.distributed`` cluster given its scheduler address.
* Both write to ONE CSV file, from the submitting process only, one ``os.write`` of a whole line per
  finished run (an O_APPEND write of a few hundred bytes: a killed sweep leaves whole lines, and a
  torn last line, if ever, is cut off on resume).  A rerun reads the file, skips every (spar, kp, Ti,
  seed) already present and computes the rest.  The file's first line records the settings that
  change the numbers; resuming with other settings is refused.  An exclusive lock (flock) keeps two
  sweeps from writing the same file.
* Every run is deterministic, so local-pool, serial and Dask rows are identical bit for bit (floats
  are written as ``repr``, which round-trips).
"""
from __future__ import annotations

import csv
import io
import json
import math
import os
import time as _time
from dataclasses import dataclass, field

import numpy as np

from fwt_config.schema import ConfigError, Field, check_named, load_mapping, resolve_named, validate
from fwt_sim.stepsize import check_whole_steps
from fwt_sim.variant import validate_variant
from fwt_studies.fatigue import check_record
from fwt_studies.progress import Progress

#: most gain values per axis of a sweep grid: 200 x 200 points per spar and seed already take hours
GRID_MAX = 200

__all__ = ['OPTIMIZE_SPEC', 'COLUMNS', 'KEY', 'load_config', 'cost', 'run_stats', 'build_grid',
           'make_tasks', 'evaluate', 'evaluate_batch', 'sweep', 'read_rows', 'summarize', 'optimal_gains',
           'candidate_sets', 'plot_cost_surface', 'rated_rotor_speed', 'reference_gains']


def _spar_list(value, source, key, base_dir):
    if value is None:
        return ['spar1', 'spar2', 'spar3']
    if isinstance(value, str):
        value = [v.strip() for v in value.split(',') if v.strip()]
    if not isinstance(value, (list, tuple)) or not value or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of platform names or YAML paths, "
                          f"e.g. [spar1, spar2, spar3]")
    if len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': {list(value)} names a platform twice")
    return list(value)


def _schedules(value, source, key, base_dir):
    if value is None:
        return ['paper', 'discon']
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, (list, tuple)) or any(v not in ('paper', 'discon') for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of schedules out of 'paper', "
                          f"'discon' (or [] for none), got {value!r}")
    return list(dict.fromkeys(value))


OPTIMIZE_SPEC = {
    'name': Field('str', default='optimize'),
    'description': Field('str', default=''),
    'turbine': Field('str', default='nrel5mw'),
    'controller': Field('str', default='nrel5mw_oc3'),
    'dt': Field('float', 0.001, 1.0, 's', default=0.05),
    'substeps': Field('int', 1, 1000, default=2),
    'spars': _spar_list,
    'wind': {
        'mean': Field('float', 3.0, 25.0, 'm/s', default=16.0),
        'class': Field('choice', choices=('A+', 'A', 'B', 'C'), default='A'),
    },
    'seeds': Field('int', 1, 1000, default=3),
    'first_seed': Field('int', 0, 2**62, default=1),
    'duration': Field('float', 1.0, 1e5, 's', default=600.0),
    'transient': Field('float', 0.0, 1e5, 's', default=60.0),
    'cost': {
        'k_phi': Field('float', 0.0, 1e6, '-', default=10.0),
        'k_xt': Field('float', 0.0, 1e6, '-', default=1.0),
    },
    'grid': {
        'n_kp': Field('int', 1, GRID_MAX, default=10),
        'kp_min_fraction': Field('float', 0.0, 10.0, '-', default=0.1, lo_open=True),
        'kp_max_fraction': Field('float', 0.0, 10.0, '-', default=1.3, lo_open=True),
        'n_Ti': Field('int', 1, GRID_MAX, default=10),
        'Ti_min': Field('float', 0.1, 1000.0, 's', default=5.0),
        'Ti_max': Field('float', 0.1, 1000.0, 's', default=100.0),
        'Ti_spacing': Field('choice', choices=('linear', 'log'), default='linear'),
        'schedule': Field('choice', choices=('discon', 'paper'), default='discon'),
        'include_reference': Field('bool', default=True),
        'boundary_points': _schedules,
    },
    'output': Field('str', default='out/optimize.csv'),
    'results': Field('str', default='out/optimal_gains.json'),
    'optimum': Field('choice', choices=('grid', 'boundary-paper', 'boundary-discon', 'all'),
                     default='boundary-discon'),
    'variant': validate_variant,
    'gust': {
        'mean': Field('float', 3.0, 25.0, 'm/s', default=16.0),
        'class': Field('choice', choices=('A+', 'A', 'B', 'C'), default='A'),
        'turbine_class': Field('choice', choices=('I', 'II', 'III'), default='I'),
        'start_time': Field('float', 0.0, 1e5, 's', default=60.0),
        'duration': Field('float', 1.0, 1e5, 's', default=200.0),
        'output': Field('str', default='out/gust.png'),
    },
}

#: CSV columns, in file order.  Units: kp s, Ti s, duration s, J -, sigma_rotor_speed rad/s,
#: sigma_tower_top m, sigma_tower_base_moment N m, overshoot -, mean_power W, max_rotor_speed rad/s.
COLUMNS = ('spar', 'kp', 'Ti', 'seed', 'J', 'sigma_rotor_speed', 'sigma_tower_top',
           'sigma_tower_base_moment', 'overshoot', 'mean_power', 'max_rotor_speed', 'status')
KEY = ('spar', 'kp', 'Ti', 'seed')
_FLOAT_COLS = ('kp', 'Ti', 'J', 'sigma_rotor_speed', 'sigma_tower_top', 'sigma_tower_base_moment',
               'overshoot', 'mean_power', 'max_rotor_speed')
_MAGIC = '# fwt optimize sweep; settings: '


# ------------------------------------------------------------------------------------ configuration

def load_config(path_or_name: str = 'optimize', overrides: dict | None = None) -> dict:
    """Load and validate a sweep file (default: the shipped config/studies/optimize.yaml).

    overrides: nested dict merged into the file before validation (the CLI's --seeds, --grid, ...).
    """
    path = resolve_named(path_or_name, 'studies', 'sweep file')
    raw = load_mapping(path, overrides)
    cfg = validate(raw, OPTIMIZE_SPEC, path, base_dir=os.path.dirname(os.path.abspath(path)))
    check_record(path, overrides, cfg['transient'], cfg['duration'])
    check_whole_steps(cfg['duration'], cfg['dt'],
                      '--duration' if 'duration' in (overrides or {}) else f"{path}: key 'duration'")
    g = cfg['grid']
    if g['Ti_max'] < g['Ti_min']:
        raise ConfigError(f"{path}: key 'grid.Ti_max': {g['Ti_max']:g} s is below grid.Ti_min "
                          f"{g['Ti_min']:g} s")
    if g['kp_max_fraction'] < g['kp_min_fraction']:
        raise ConfigError(f"{path}: key 'grid.kp_max_fraction': {g['kp_max_fraction']:g} is below "
                          f"grid.kp_min_fraction {g['kp_min_fraction']:g}")
    # equal bounds with several points would make identical grid points, which the sweep cannot tell apart
    if g['n_Ti'] > 1 and g['Ti_max'] == g['Ti_min']:
        raise ConfigError(f"{path}: key 'grid.n_Ti': {g['n_Ti']} values between equal bounds grid.Ti_min = "
                          f"grid.Ti_max = {g['Ti_min']:g} s; expected n_Ti = 1 or Ti_max > Ti_min")
    if g['n_kp'] > 1 and g['kp_max_fraction'] == g['kp_min_fraction']:
        raise ConfigError(f"{path}: key 'grid.n_kp': {g['n_kp']} values between equal bounds "
                          f"grid.kp_min_fraction = grid.kp_max_fraction = {g['kp_min_fraction']:g}; expected "
                          f"n_kp = 1 or kp_max_fraction > kp_min_fraction")
    if cfg['cost']['k_phi'] == 0 and cfg['cost']['k_xt'] == 0:
        raise ConfigError(f"{path}: key 'cost': k_phi = k_xt = 0 makes the cost J = 0 for every gain pair; "
                          f"expected at least one positive weight (paper eq. 15: k_phi = 10, k_xt = 1)")
    if cfg['optimum'].startswith('boundary-') and cfg['optimum'][9:] not in g['boundary_points']:
        raise ConfigError(f"{path}: key 'optimum': {cfg['optimum']!r} needs '{cfg['optimum'][9:]}' in "
                          f"grid.boundary_points (now {g['boundary_points']}); expected one of 'grid', 'all'"
                          + ''.join(f", 'boundary-{b}'" for b in g['boundary_points']))
    if cfg['gust']['start_time'] >= cfg['gust']['duration']:
        og = (overrides or {}).get('gust') or {}
        where = '--start-time' if 'start_time' in og else f"{path}: key 'gust.start_time'"
        raise ConfigError(f"{where}: {cfg['gust']['start_time']:g} s is not within the gust run of "
                          f"{cfg['gust']['duration']:g} s{' (--duration)' if 'duration' in og else ''}")
    where = '--spars' if 'spars' in (overrides or {}) else path
    check_named(cfg['spars'], 'platforms', 'platform', where, 'spars')
    cfg['_source'] = path
    return cfg


def settings_signature(cfg: dict) -> dict:
    """The settings that change a row's numbers (stored in the CSV's first line)."""
    return {'turbine': cfg['turbine'], 'controller': cfg['controller'], 'dt': cfg['dt'],
            'substeps': cfg['substeps'], 'wind_mean': cfg['wind']['mean'],
            'wind_class': cfg['wind']['class'], 'duration': cfg['duration'],
            'transient': cfg['transient'], 'k_phi': cfg['cost']['k_phi'],
            'k_xt': cfg['cost']['k_xt'], 'model': cfg['variant']['model'],
            'added_mass': cfg['variant']['added_mass']}


def _controller_path(cfg: dict) -> str:
    return resolve_named(cfg['controller'], 'controller', 'controller')


def reference_gains(cfg: dict) -> tuple[float, float]:
    """(kp, Ti) of the controller file (the OC3 gains for the shipped config)."""
    from fwt_controller.baseline import load_controller_params
    p = load_controller_params(_controller_path(cfg))
    return float(p.KP), float(p.KP / p.KI)


def rated_rotor_speed(cfg: dict) -> float:
    """Rated rotor speed Ω_ref = PC_RefSpd / N, rad/s."""
    from fwt_controller.baseline import load_controller_params
    p = load_controller_params(_controller_path(cfg))
    return p.rated_gen_speed / p.gearbox_ratio


# ------------------------------------------------------------------------------------ cost function

def _mean(x) -> float:
    """Exactly rounded mean (math.fsum): independent of memory alignment and SIMD summation order,
    so that every machine and process gives the same bits (numpy's pairwise sums do not)."""
    x = np.asarray(x, dtype=float)
    return math.fsum(x.tolist()) / x.size if x.size else math.nan


def _var(x) -> float:
    """Population variance, two-pass with exactly rounded sums (see _mean)."""
    x = np.asarray(x, dtype=float)
    if not x.size:
        return math.nan
    d = x - _mean(x)
    return math.fsum((d * d).tolist()) / x.size


def cost(rotor_speed, tower_top, k_phi: float = 10.0, k_xt: float = 1.0) -> float:
    """J = σ²(k_φ·φ̇) + σ²(k_xt·x_t), eq. 15 (population variance; φ̇ rad/s, x_t m)."""
    return (_var(k_phi * np.asarray(rotor_speed, dtype=float))
            + _var(k_xt * np.asarray(tower_top, dtype=float)))


def run_stats(result, transient: float, rated: float, k_phi: float = 10.0, k_xt: float = 1.0) -> dict:
    """J and the extras of one Result, over the samples with time >= transient.

    A run that stopped early (the plant left its physical range) gets J = inf and status
    'stopped: ...'; its other statistics cover what was computed.
    """
    t = result['time']
    sel = t >= transient - 1e-9
    if not np.any(sel):
        sel = np.ones_like(t, dtype=bool)
    w = result['rotor_speed'][sel]
    xt = result['tower_top'][sel]
    J = cost(w, xt, k_phi, k_xt)
    status = 'ok'
    if result.stopped_early:
        J = math.inf
        status = 'stopped: ' + ' '.join(str(result.stopped_early).replace(',', ';').split())
    wmax = float(np.max(w)) if w.size else math.nan
    return {'J': J, 'sigma_rotor_speed': math.sqrt(_var(w)), 'sigma_tower_top': math.sqrt(_var(xt)),
            'sigma_tower_base_moment': math.sqrt(_var(result['tower_base_moment'][sel])),
            'overshoot': wmax / rated - 1.0, 'mean_power': _mean(result['gen_power'][sel]),
            'max_rotor_speed': wmax, 'status': status}


# ------------------------------------------------------------------------------------ grid

def _round_sig(x: float, digits: int = 4) -> float:
    if x == 0 or not math.isfinite(x):
        return float(x)
    return float(f'{x:.{digits - 1}e}')


def _model(turbine: str, platform: str, added_mass: str = 'platform', model: str = '4dof'):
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


_MODELS: dict = {}
_WINDS: dict = {}


@dataclass
class Grid:
    """The gain grid of one spar and the linear stability boundary it was built on."""

    spar: str
    kp: list
    Ti: list
    boundary: list = field(default_factory=list)   # [(Ti, kp_crit)] at the Ti axis, config schedule
    kp_boundary_max: float = math.nan
    #: {schedule: [(kp, Ti)]}: gains ON the linear boundary (combi pole on the imaginary axis), the
    #: paper's own candidate set ("we decided ... to take all gains which yield poles on the
    #: imaginary axis as possible options"), kp rounded to 4 digits
    boundary_points: dict = field(default_factory=dict)

    @property
    def pairs(self) -> list:
        """The rectangular grid's (kp, Ti) pairs."""
        return [(kp, Ti) for Ti in self.Ti for kp in self.kp]


def boundary_curve(cfg: dict, spar: str, Ti_values, schedule: str | None = None):
    """[(Ti, kp_crit)] of the linearized closed loop of ``spar`` at the sweep's mean wind."""
    from fwt_controller.baseline import BaselineController, load_controller_params
    from .linear import linearize, stability_boundary
    params = load_controller_params(_controller_path(cfg), {'dt': cfg['dt']})
    ctl = BaselineController(params)
    lin = linearize(_model(cfg['turbine'], spar, cfg['variant']['added_mass'], cfg['variant']['model']), ctl,
                    cfg['wind']['mean'])
    return stability_boundary(lin, list(Ti_values), params.gain_corner_pitch,
                              schedule=schedule or cfg['grid']['schedule'])


def build_grid(cfg: dict, spar: str) -> Grid:
    """Gain grid of one spar: Ti axis from the config; kp axis from kp_min_fraction to
    kp_max_fraction times the largest boundary kp over the Ti axis (values rounded to 4 digits)."""
    g = cfg['grid']
    if g['Ti_spacing'] == 'log':
        Ti = np.geomspace(g['Ti_min'], g['Ti_max'], g['n_Ti'])
    else:
        Ti = np.linspace(g['Ti_min'], g['Ti_max'], g['n_Ti'])
    Ti = [_round_sig(x) for x in Ti]
    bnd = boundary_curve(cfg, spar, Ti)
    kps = [k for _, k in bnd if math.isfinite(k)]
    if not kps:
        raise ConfigError(f"{cfg['_source']}: the linear closed loop of {spar} has no stability "
                          f"boundary below kp = 0.2 s over Ti = {Ti[0]:g} .. {Ti[-1]:g} s; "
                          f"choose another grid.Ti range")
    kmax = max(kps)
    kp = np.linspace(g['kp_min_fraction'] * kmax, g['kp_max_fraction'] * kmax, g['n_kp'])
    kp = sorted({_round_sig(x) for x in kp})
    pts = {}
    for sched in g['boundary_points']:
        b = bnd if sched == g['schedule'] else boundary_curve(cfg, spar, Ti, sched)
        pts[sched] = [(_round_sig(k), t) for t, k in b if math.isfinite(k)]
    return Grid(spar, kp, Ti, bnd, kmax, pts)


def make_tasks(cfg: dict, grids: dict | None = None) -> list[dict]:
    """Every (spar, kp, Ti, seed) of the sweep, reference gains included if configured."""
    grids = grids or {s: build_grid(cfg, s) for s in cfg['spars']}
    ref = reference_gains(cfg) if cfg['grid']['include_reference'] else None
    sig = settings_signature(cfg)
    tasks = []
    seeds = range(cfg['first_seed'], cfg['first_seed'] + cfg['seeds'])
    for seed in seeds:                       # seed-major: every seed of a point is not last
        for spar in cfg['spars']:
            g = grids[spar]
            pairs = g.pairs
            for sched in g.boundary_points:
                pairs += [p for p in g.boundary_points[sched] if p not in pairs]
            if ref is not None and ref not in pairs:
                pairs.append(ref)
            for kp, Ti in pairs:
                tasks.append({'spar': spar, 'kp': kp, 'Ti': Ti, 'seed': seed, 'settings': sig})
    return tasks


def task_key(d: dict) -> tuple:
    return (d['spar'], repr(float(d['kp'])), repr(float(d['Ti'])), int(d['seed']))


# ------------------------------------------------------------------------------------ one run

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
        hit = _INITIAL[key] = initial_state(_model(s['turbine'], spar, s['added_mass'], s['model']), controller,
                                            v0, 'steady')
    return hit


_INITIAL: dict = {}


def _initial_key(s: dict, spar: str, v0: float) -> tuple:
    return (s['turbine'], spar, s['added_mass'], s['model'], s['controller'], s['dt'], float(v0))


def _simulate(spar: str, kp: float, Ti: float, wind_block: dict, s: dict, duration: float,
              wind=None):
    """One run of ``spar`` with gains (kp, Ti), in the compiled closed loop. Per process, the model, the controller
    file, the steady state and the wind record are built once and shared by all runs."""
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_wind, run
    scn = _scenario(spar, kp, Ti, wind_block, s, duration)
    wind = wind if wind is not None else _wind(wind_block)
    controller = build_controller(scn)
    return run(scn, model=_model(s['turbine'], spar, s['added_mass'], s['model']), controller=controller,
               wind=wind, initial=_initial(s, spar, controller, initial_wind(scn, wind)))


def evaluate(task: dict, wind=None) -> dict:
    """Run one (spar, kp, Ti, seed) and return its CSV row (a dict over COLUMNS).

    wind: the seed's WindInput (see sweep_winds); generated here if not given."""
    s = task['settings']
    res = _simulate(task['spar'], task['kp'], task['Ti'], _wind_block(s, task['seed']), s,
                    s['duration'], wind)
    from fwt_controller.baseline import load_controller_params
    p = load_controller_params(resolve_named(s['controller'], 'controller', 'controller'))
    stats = run_stats(res, s['transient'], p.rated_gen_speed / p.gearbox_ratio, s['k_phi'], s['k_xt'])
    return {'spar': task['spar'], 'kp': float(task['kp']), 'Ti': float(task['Ti']),
            'seed': int(task['seed']), **stats}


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
    """The rows of tasks of one sweep (one settings signature) through ONE compiled call of
    fwt_compose.batch.run_batch (numba threads over the runs; 1 inside a pool worker, where the pool uses the
    cores): the same bits as evaluate() per task (test/test_batch.py), without a Python round trip per run."""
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
        records.append(Record(scn, model=_model(s['turbine'], t['spar'], s['added_mass'], s['model']),
                              controller=ctl, wind=w, initial=_initial(s, t['spar'], ctl, initial_wind(scn, w))))
    # J = var(k_phi w) + var(k_xt x_t) as cost() computes it (the scale before the variance), then the extras
    req = [('rotor_speed', s['k_phi']), ('tower_top', s['k_xt']), ('rotor_speed', 1.0), ('tower_top', 1.0),
           ('tower_base_moment', 1.0), ('gen_power', 1.0)]
    res = run_batch(records, req, s['transient'], threads=threads)
    p = load_controller_params(resolve_named(s['controller'], 'controller', 'controller'))
    rated = p.rated_gen_speed / p.gearbox_ratio
    rows = []
    for t, st, stopped in zip(tasks, res.stats, res.stopped):
        J, status = st[0, 1] + st[1, 1], 'ok'
        if stopped:
            J = math.inf
            status = 'stopped: ' + ' '.join(str(stopped).replace(',', ';').split())
        wmax = st[2, 3]
        rows.append({'spar': t['spar'], 'kp': float(t['kp']), 'Ti': float(t['Ti']), 'seed': int(t['seed']),
                     'J': float(J), 'sigma_rotor_speed': math.sqrt(st[2, 1]), 'sigma_tower_top': math.sqrt(st[3, 1]),
                     'sigma_tower_base_moment': math.sqrt(st[4, 1]), 'overshoot': float(wmax / rated - 1.0),
                     'mean_power': float(st[5, 0]), 'max_rotor_speed': float(wmax), 'status': status})
    return rows


def batch_context(batch: list[dict], wind) -> tuple:
    """(model, initial) of a batch's spar, built or solved in this process (kept for the next batches)."""
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_wind
    t = batch[0]
    s = t['settings']
    wb = _wind_block(s, t['seed'])
    scn = _scenario(t['spar'], t['kp'], t['Ti'], wb, s, s['duration'])
    return (_model(s['turbine'], t['spar'], s['added_mass'], s['model']),
            _initial(s, t['spar'], build_controller(scn), initial_wind(scn, wind)))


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


# ------------------------------------------------------------------------------------ result file

def _format_row(row: dict) -> str:
    buf = io.StringIO()
    vals = []
    for c in COLUMNS:
        v = row[c]
        vals.append(repr(float(v)) if c in _FLOAT_COLS else str(v))
    csv.writer(buf, lineterminator='\n').writerow(vals)
    return buf.getvalue()


def _parse_row(fields: list) -> dict:
    if len(fields) != len(COLUMNS):
        raise ValueError('wrong number of fields')
    row = dict(zip(COLUMNS, fields))
    for c in _FLOAT_COLS:
        row[c] = float(row[c])
    row['seed'] = int(row['seed'])
    return row


def _read_file(path: str, repair: bool = False):
    """(settings, rows) of a sweep file; with repair, a torn last line is cut off the file."""
    with open(path, 'rb') as fh:
        data = fh.read()
    if data and not data.startswith(_MAGIC.encode()):
        raise ConfigError(f'{path}: not an fwt optimize sweep file (first line should start with '
                          f'{_MAGIC.strip()!r}); give another --out')
    if data and not data.endswith(b'\n'):
        cut = data.rfind(b'\n') + 1
        if repair:
            with open(path, 'r+b') as fh:
                fh.truncate(cut)
        data = data[:cut]
    text = data.decode('utf-8', errors='replace')
    lines = text.splitlines()
    if len(lines) < 2:                    # nothing but a (torn) header: start the file afresh
        if repair:
            with open(path, 'r+b') as fh:
                fh.truncate(0)
        return None, []
    if not lines[0].startswith(_MAGIC):
        raise ConfigError(f'{path}: not an fwt optimize sweep file (first line should start with '
                          f'{_MAGIC.strip()!r}); give another --out')
    try:
        settings = json.loads(lines[0][len(_MAGIC):])
    except json.JSONDecodeError:
        raise ConfigError(f'{path}: line 1: the settings record is not valid JSON') from None
    rows, seen = [], set()
    for fields in csv.reader(lines[2:]):
        try:
            row = _parse_row(fields)
        except (ValueError, KeyError):
            continue                      # a damaged line: recomputed on resume
        k = task_key(row)
        if k in seen:
            continue
        seen.add(k)
        rows.append(row)
    return settings, rows


def read_rows(path: str) -> list[dict]:
    """Every row of a sweep file (floats exactly as computed), duplicates dropped."""
    if not os.path.exists(path):
        raise ConfigError(f'{path}: sweep file not found; run `fwt optimize` first or give --gains')
    return _read_file(path)[1]


class _Writer:
    """Appends whole lines to the sweep file under an exclusive lock."""

    def __init__(self, path: str):
        import fcntl
        os.makedirs(os.path.dirname(os.path.abspath(path)) or '.', exist_ok=True)
        self.fd = os.open(path, os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(self.fd)
            raise ConfigError(f'{path}: another fwt optimize is writing this file; wait for it or '
                              f'give another --out') from None

    def header(self, settings: dict) -> None:
        """Write the settings and column lines if the file is empty."""
        if os.fstat(self.fd).st_size == 0:
            header = _MAGIC + json.dumps(settings, sort_keys=True) + '\n' + ','.join(COLUMNS) + '\n'
            os.write(self.fd, header.encode())

    def append(self, row: dict) -> None:
        data = _format_row(row).encode()
        n = os.write(self.fd, data)
        if n != len(data):              # pragma: no cover - disk full
            raise OSError(f'short write to the sweep file ({n} of {len(data)} bytes)')

    def close(self) -> None:
        os.close(self.fd)


# ------------------------------------------------------------------------------------ sweep

@dataclass
class SweepResult:
    path: str
    total: int
    skipped: int
    computed: int
    wall_time: float
    grids: dict
    rows: list


def default_workers() -> int:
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
    done = set()
    writer = _Writer(out)                 # the lock first: nobody else appends while we repair
    try:
        if os.path.getsize(out) > 0:
            old, rows = _read_file(out, repair=True)
            if old is not None and old != json.loads(json.dumps(sig)):
                diff = sorted(k for k in set(old) | set(sig) if old.get(k) != sig.get(k))
                raise ConfigError(f'{out}: was written with other settings ({", ".join(diff)}: '
                                  f'{", ".join(f"{old.get(k)!r} vs {sig.get(k)!r}" for k in diff)}); '
                                  f'give another --out or remove the file')
            done = {task_key(r) for r in rows}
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
        ex.shutdown(wait=False, cancel_futures=True)
        for p in list((getattr(ex, '_processes', None) or {}).values()):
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


# ------------------------------------------------------------------------------------ analysis

def summarize(rows: list[dict]) -> dict:
    """{spar: [point]} with one point per (kp, Ti): seed means of J and the extras, the seed
    spread of J and the number of seeds; a point with a stopped run has J = inf."""
    acc: dict = {}
    for r in rows:
        acc.setdefault(r['spar'], {}).setdefault((r['kp'], r['Ti']), []).append(r)
    out = {}
    for spar, pts in acc.items():
        lst = []
        for (kp, Ti), rs in sorted(pts.items(), key=lambda kv: (kv[0][1], kv[0][0])):
            Js = np.array([r['J'] for r in rs])
            p = {'kp': kp, 'Ti': Ti, 'n_seeds': len(rs), 'J': float(np.mean(Js)),
                 'J_std': float(np.std(Js)) if np.all(np.isfinite(Js)) else math.nan,
                 'stopped': sum(r['status'] != 'ok' for r in rs)}
            for c in ('sigma_rotor_speed', 'sigma_tower_top', 'sigma_tower_base_moment',
                      'overshoot', 'mean_power'):
                p[c] = float(np.mean([r[c] for r in rs]))
            p['max_overshoot'] = float(np.max([r['overshoot'] for r in rs]))
            lst.append(p)
        out[spar] = lst
    return out


def candidate_sets(grids: dict, cfg: dict) -> dict:
    """{set name: {spar: set of (kp, Ti)}}: 'all' (every point of the sweep), 'grid' (the rectangle),
    'boundary-<schedule>' (on the linear stability boundary, the paper's candidates)."""
    out = {'all': None, 'grid': {s: set(g.pairs) for s, g in grids.items()}}
    for s, g in grids.items():
        for sched, pts in g.boundary_points.items():
            out.setdefault(f'boundary-{sched}', {})[s] = set(pts)
    return out


def optimal_gains(rows: list[dict], spars=None, min_seeds: int | None = None,
                  among: dict | None = None) -> dict:
    """{spar: point} minimising the seed-averaged J over the points with the most seeds;
    among: optional {spar: set of (kp, Ti)} to restrict the candidates (see candidate_sets)."""
    summ = summarize(rows)
    res = {}
    for spar in spars or summ:
        pts = summ.get(spar, [])
        if among is not None:
            pts = [p for p in pts if (p['kp'], p['Ti']) in among.get(spar, ())]
        if not pts:
            continue
        need = min_seeds or max(p['n_seeds'] for p in pts)
        cand = [p for p in pts if p['n_seeds'] >= need and math.isfinite(p['J'])]
        if cand:
            res[spar] = min(cand, key=lambda p: p['J'])
    return res


def plot_cost_surface(rows: list[dict], path: str, cfg: dict, grids: dict | None = None) -> str:
    """Fig. 8.  Top: per spar the seed-averaged J over the (Ti, kp) grid with the linear stability
    boundaries ('discon' solid, 'paper' dashed), the grid optimum (star) and the OC3 gains (square).
    Middle and bottom: J along the boundary curves over Ti and over kp, as the paper plots it, with
    the optimum of each curve marked by a vertical line."""
    from .plots import _plt, save_figure
    plt = _plt()
    grids = grids or {s: build_grid(cfg, s) for s in cfg['spars']}
    summ = summarize(rows)
    spars = [s for s in cfg['spars'] if s in summ]
    sets = candidate_sets(grids, cfg)
    opt = optimal_gains(rows, spars, among=sets['all'])
    ref = reference_gains(cfg)
    ncol = max(1, len(spars))
    fig, axes = plt.subplots(3, ncol, figsize=(4.8 * ncol, 11.5), squeeze=False)
    colors = {'paper': 'tab:orange', 'discon': 'tab:blue'}
    for j, spar in enumerate(spars):
        g = grids[spar]
        byp = {(p['kp'], p['Ti']): p for p in summ[spar]}
        Z = np.full((len(g.Ti), len(g.kp)), np.nan)
        for i, Ti in enumerate(g.Ti):
            for k, kp in enumerate(g.kp):
                p = byp.get((kp, Ti))
                if p is not None and math.isfinite(p['J']):
                    Z[i, k] = p['J']
        ax = axes[0, j]
        finite = Z[np.isfinite(Z)]
        if len(g.kp) > 1 and len(g.Ti) > 1 and finite.size >= 4:
            hi = float(np.percentile(finite, 90))
            cs = ax.contourf(np.array(g.Ti), np.array(g.kp) * 1e3, np.clip(Z, None, hi).T, levels=20,
                             cmap='viridis')
            fig.colorbar(cs, ax=ax, label='J, seed mean (clipped at 90th pct.)')
        TT, KK = np.meshgrid(g.Ti, np.array(g.kp) * 1e3)
        ax.plot(TT.ravel(), KK.ravel(), 'k.', ms=2)
        Tf = np.linspace(min(g.Ti), max(g.Ti), 25)
        for sched, style in (('discon', '-'), ('paper', '--')):
            try:
                b = boundary_curve(cfg, spar, Tf, sched)
            except Exception:           # pragma: no cover - plot without it
                continue
            ax.plot([t for t, _ in b], [k * 1e3 for _, k in b], style, color='w', lw=2.2)
            ax.plot([t for t, _ in b], [k * 1e3 for _, k in b], style, color=colors[sched], lw=1.2,
                    label=f'linear boundary ({sched})')
        if spar in opt:
            o = opt[spar]
            ax.plot(o['Ti'], o['kp'] * 1e3, 'r*', ms=14, mec='w',
                    label=f"optimum kp={o['kp']:.4g} s, Ti={o['Ti']:.3g} s")
        ax.plot(ref[1], ref[0] * 1e3, 's', color='m', ms=7, mec='w', label='OC3 gains')
        ax.set_xlabel('Ti [s]')
        ax.set_ylabel(r'kp [$10^{-3}$ s]')
        ax.set_title(f'{spar}: J over the grid')
        ax.legend(fontsize=7, loc='lower right')
        for sched, pts in g.boundary_points.items():
            line = sorted((p[1], p[0], byp[p]['J']) for p in pts if p in byp)
            if not line:
                continue
            c = colors[sched]
            axes[1, j].plot([t for t, _, _ in line], [v for _, _, v in line], '.-', color=c,
                            label=f'on the {sched} boundary')
            axes[2, j].plot([k * 1e3 for _, k, _ in line], [v for _, _, v in line], '.-', color=c,
                            label=f'on the {sched} boundary')
            ob = optimal_gains(rows, [spar], among=sets.get(f'boundary-{sched}'))
            if spar in ob:
                axes[1, j].axvline(ob[spar]['Ti'], color=c, lw=0.8)
                axes[2, j].axvline(ob[spar]['kp'] * 1e3, color=c, lw=0.8)
        axes[1, j].set_xlabel('Ti [s]')
        axes[2, j].set_xlabel(r'kp [$10^{-3}$ s]')
        axes[1, j].set_title(f'{spar}: J along the stability boundary')
        for i in (1, 2):
            axes[i, j].set_ylabel('cost function J [-]')
            axes[i, j].grid(True, alpha=0.3)
            if axes[i, j].get_legend_handles_labels()[0]:
                axes[i, j].legend(fontsize=7)
    fig.suptitle(f"Cost J = σ²({cfg['cost']['k_phi']:g}·φ̇) + σ²({cfg['cost']['k_xt']:g}·x_t), "
                 f"turbulent {cfg['wind']['mean']:g} m/s class {cfg['wind']['class']}, "
                 f"{cfg['duration']:g} s runs (Fig. 8)")
    return save_figure(fig, path, 110)
