"""The co-design problem (issue 19): its study file, one design's hull and controller, and its evaluation over
the load cases.

A design is x = (R, C55, k_p, T_i, k_nv) (m, N m/rad, s, s, rad/(m/s)); the variables whose range has
min = max are fixed.  Its hull is the straight spar of radius R whose draft gives the hydrostatic stiffness C55
(eq. 1, solved by fwt_studies.design_space.design_spar, the code of ``fwt design-space``), with the hull mass model
of config/design_space.yaml (ballast sized for buoyancy = weight) and the hydrodynamics and mooring of the
``hull_template`` platform file.  Its controller is the baseline PI pitch controller of the controller file with
gains (k_p, T_i) (eq. 14 notation) and, when k_nv is free or non-zero, nacelle-velocity feedback.

Every design runs every load case of Table 3 (16/18/20 m/s with their sea states) for every seed: the same wind
and wave records for every design (common random numbers).  Per record (after the transient):

    rotor-speed variance σ²(φ̇) [(rad/s)²], tower-base fore-aft DEL (Σ n_i S_i^m)^(1/m) [N m] (fwt_studies.fatigue),
    and the platform-motion and blade-pitch-duty figures of fwt_compose.motion_metrics (:func:`record_metrics`).

Objectives (minimised): the mean over all records of σ²(φ̇) and of the DEL, and the hull mass (steel + ballast,
kg, a cost proxy).  Their spread is the standard error over seeds: the records of one seed averaged over the cases,
then std(seed means, ddof=1)/√n_seeds.  Constraints g ≤ 0 (:data:`CONSTRAINTS`).
"""
from __future__ import annotations

import math
import os

import numpy as np

from fwt_config.schema import ConfigError, Field, check_named, load_mapping, resolve_named, validate

from .comparison import sea_states_spec

#: The design variables in vector order: (key, unit, what).
VARIABLES = (('radius', 'm', 'hull radius R'), ('C55', 'N m/rad', 'hydrostatic pitch stiffness C55'),
             ('kp', 's', 'PI proportional gain k_p'), ('Ti', 's', 'PI integral time T_i'),
             ('k_nv', 'rad/(m/s)', 'nacelle-velocity feedback gain'))
#: Objectives in vector order: (key, unit, what).
OBJECTIVES = (('rotor_speed_var', '(rad/s)^2', 'rotor-speed variance'),
              ('tower_base_del', 'N m', 'tower-base fore-aft DEL, unnormalized'),
              ('hull_mass', 'kg', 'hull mass, steel + ballast'))
#: Constraints g <= 0, in vector order: (key, the study-file key of its limit, what).
CONSTRAINTS = (('runs_complete', None, 'every record runs to its end (none leaves the physical range)'),
               ('static_pitch', 'constraints.static_pitch_max', 'static platform pitch at rated thrust'),
               ('pitch_std', 'constraints.pitch_std_max', 'platform-pitch std (worst case, seed mean)'),
               ('limit_cycle', 'constraints.limit_cycle_growth_max', 'no platform-pitch limit cycle (envelope '
                'growth, seed mean, worst case; no record flagged by fwt_compose.motion_metrics)'),
               ('draft', 'constraints.draft_margin', 'draft below the water depth minus the margin'),
               ('pitch_travel', 'constraints.pitch_travel_max', 'blade-pitch travel per hour (worst case)'),
               ('rate_limit', 'constraints.rate_limit_fraction_max', 'fraction of time at the pitch-rate limit '
                '(worst case)'))

# the widest ranges a study file may give (outside them the models or the controller are not meant to run)
_RANGES = {'radius': (1.0, 20.0), 'C55': (1e8, 1e11), 'kp': (1e-5, 1.0), 'Ti': (0.1, 1000.0), 'k_nv': (-1.0, 1.0)}


def _variables(value, source, key, base_dir):
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected a mapping of variables "
                          f"({', '.join(v[0] for v in VARIABLES)}) to {{min, max}}")
    unknown = sorted(set(value) - set(_RANGES))
    if unknown:
        raise ConfigError(f"{source}: key '{key}.{unknown[0]}': unknown variable; accepted: "
                          f"{', '.join(v[0] for v in VARIABLES)}")
    out = {}
    for name, unit, _ in VARIABLES:
        lo, hi = _RANGES[name]
        spec = {'min': Field('float', lo, hi, unit), 'max': Field('float', lo, hi, unit)}
        if name not in value:
            raise ConfigError(f"{source}: key '{key}.{name}': missing; expected {{min, max}} in [{lo:g}, {hi:g}] "
                              f"{unit} (min = max fixes it)")
        v = validate(value[name], spec, source, f'{key}.{name}.', base_dir)
        if v['max'] < v['min']:
            raise ConfigError(f"{source}: key '{key}.{name}.max': {v['max']:g} {unit} is below {key}.{name}.min "
                              f"{v['min']:g} {unit}: an inverted range; expected max >= min (max = min fixes it)")
        out[name] = v
    return out


def _seeds(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(
            isinstance(v, int) and not isinstance(v, bool) and 0 <= v < 2**31 for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a non-empty list of seeds (integers in [0, 2^31))")
    if len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': {value} names a seed twice")
    return value


def _spar_gains(value, source, key, base_dir):
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected {{spar: {{kp, Ti}}}}")
    spec = {'kp': Field('float', 1e-5, 1.0, 's'), 'Ti': Field('float', 0.1, 1000.0, 's')}
    return {k: validate(v, spec, source, f'{key}.{k}.', base_dir) for k, v in value.items()}


def _spars(value, source, key, base_dir):
    if value is None:
        return ['spar1', 'spar2', 'spar3']
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value) or len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': expected a list of distinct platform names ([] for none)")
    return value


CODESIGN_SPEC = {
    'name': Field('str', default='codesign'),
    'description': Field('str', default=''),
    'turbine': Field('str', default='nrel5mw'),
    'controller': Field('str', default='nrel5mw_oc3'),
    'hull_template': Field('str', default='spar1'),
    'design_space': Field('str', default='design_space'),
    'variables': _variables,
    'turbulence_class': Field('choice', choices=('A+', 'A', 'B', 'C'), default='A'),
    'sea_states': sea_states_spec,
    'seeds': _seeds,
    'duration': Field('float', 60.0, 1e5, 's'),
    'transient': Field('float', 0.0, 1e4, 's'),
    'wohler_exponent': Field('float', 1.0, 20.0, '-', default=4.0),
    'constraints': {
        'static_pitch_max': Field('float', 0.0, 0.5, 'rad', lo_open=True),
        'rated_wind': Field('float', 3.0, 25.0, 'm/s', default=11.4),
        'pitch_std_max': Field('float', 0.0, 0.5, 'rad', lo_open=True),
        'limit_cycle_growth_max': Field('float', 1.0, 100.0, '-'),
        'draft_margin': Field('float', 0.0, 1000.0, 'm'),
        'pitch_travel_max': Field('float', 0.0, 1e5, 'rad/h', lo_open=True),
        'rate_limit_fraction_max': Field('float', 0.0, 1.0, '-'),
    },
    'optimizer': {
        'population': Field('int', 1, 10000),
        'generations': Field('int', 1, 10000),
        'seed': Field('int', 0, 2**31 - 1, default=1),
    },
    'paper_spars': {
        'spars': _spars,
        'gains': _spar_gains,
    },
    'model': Field('choice', choices=('4dof', '9dof'), default='4dof'),
    'recheck_model': Field('choice', choices=('4dof', '9dof', 'none'), default='9dof'),
    'recheck_max': Field('int', 0, 10000, default=24),
    'output': Field('str', default='out/codesign'),
}

#: fewest designs per generation and evaluations in all for a front worth the name: NSGA-II's tournament needs
#: pairs, and 3 objectives need more than a handful of designs to show a surface
MIN_POPULATION = 4
MIN_EVALUATIONS = 8


def _opt(over: dict, key: str, cli: str, path: str) -> str:
    """The command-line option that set ``key`` (dotted) if it did, else the study file's key."""
    d = over or {}
    for part in key.split('.'):
        if not isinstance(d, dict) or part not in d:
            return f"{path}: key '{key}'"
        d = d[part]
    return cli


def load_codesign(path_or_name: str = 'codesign', overrides: dict | None = None) -> dict:
    """Load and validate a co-design study file (default: the shipped config/studies/codesign.yaml).

    overrides: nested dict merged into the file before validation (the CLI's --population, --seeds, ...)."""
    from .fatigue import check_record
    from fwt_sim.stepsize import check_whole_steps
    path = resolve_named(path_or_name, 'studies', 'co-design study')
    raw = load_mapping(path, overrides)
    cfg = validate(raw, CODESIGN_SPEC, path, base_dir=os.path.dirname(os.path.abspath(path)))
    over = overrides or {}
    check_record(path, overrides, cfg['transient'], cfg['duration'])
    from fwt_controller.baseline import load_controller_params
    check_named([cfg['hull_template']] + cfg['paper_spars']['spars'], 'platforms', 'platform', path, 'paper_spars')
    p = load_controller_params(resolve_named(cfg['controller'], 'controller', 'controller'))
    check_whole_steps(cfg['duration'], p.dt, _opt(over, 'duration', '--duration', path))
    missing = [s for s in cfg['paper_spars']['spars'] if s not in cfg['paper_spars']['gains']]
    if missing:
        raise ConfigError(f"{path}: key 'paper_spars.gains': no gains for {', '.join(missing)}; give "
                          f"{{kp, Ti}} for every spar of paper_spars.spars (or fwt codesign --gains FILE)")
    o = cfg['optimizer']
    if o['population'] < MIN_POPULATION:
        raise ConfigError(f"{_opt(over, 'optimizer.population', '--population', path)}: {o['population']} designs per "
                          f"generation are too few for NSGA-II; expected at least {MIN_POPULATION}")
    if o['population'] * o['generations'] < MIN_EVALUATIONS:
        raise ConfigError(f"{_opt(over, 'optimizer.generations', '--generations', path)}: a budget of "
                          f"{o['population']} x {o['generations']} = {o['population'] * o['generations']} "
                          f"evaluations is too small for a front; expected population x generations >= "
                          f"{MIN_EVALUATIONS}")
    if not free_variables(cfg):
        raise ConfigError(f"{path}: key 'variables': every range has min = max, nothing to optimize; give at least "
                          f"one variable a range with max > min")
    cfg['_source'] = path
    return cfg


def free_variables(cfg: dict) -> list[str]:
    """The searched variables (min < max), in vector order."""
    return [n for n, _, _ in VARIABLES if cfg['variables'][n]['max'] > cfg['variables'][n]['min']]


def design_dict(cfg: dict, xfree) -> dict:
    """{variable: value} of a design from the vector of its free variables (the fixed ones at their value)."""
    free = free_variables(cfg)
    d = {n: float(cfg['variables'][n]['min']) for n, _, _ in VARIABLES}
    for n, v in zip(free, xfree):
        d[n] = float(v)
    return d


def design_key(d: dict) -> str:
    """The identity of a design in the cache: its variables as exact reprs."""
    return ','.join(f'{n}={float(d[n])!r}' for n, _, _ in VARIABLES)


# ------------------------------------------------------------------------------------ settings and inputs

def settings(cfg: dict) -> dict:
    """What the worker needs to evaluate a design (picklable, JSON-able): the numbers of the study file that
    change a record's numbers."""
    c = cfg['constraints']
    return {'turbine': cfg['turbine'], 'controller': cfg['controller'], 'hull_template': cfg['hull_template'],
            'design_space': cfg['design_space'], 'turbulence_class': cfg['turbulence_class'],
            'sea_states': cfg['sea_states'], 'seeds': list(cfg['seeds']), 'duration': cfg['duration'],
            'transient': cfg['transient'], 'wohler_exponent': cfg['wohler_exponent'],
            'rated_wind': c['rated_wind'], 'nacelle_feedback': bool(cfg['variables']['k_nv']['max'] != 0.0
                                                                    or cfg['variables']['k_nv']['min'] != 0.0)}


def input_files(cfg: dict) -> dict:
    """{role: {path, sha256}} of every file that defines a design's numbers (provenance and the cache key)."""
    from .provenance import file_record, plant_files
    f = plant_files(cfg['turbine'], [cfg['hull_template']] + list(cfg['paper_spars']['spars']), cfg['controller'])
    f['design_space'] = file_record(resolve_named(cfg['design_space'], '', 'design space'))
    f['study'] = file_record(cfg['_source'])
    return f


# ------------------------------------------------------------------------------------ the hull

_HULLS: dict = {}            # per process: {(R, C55, settings of the hull, model): (SparDesign, Model, Platform)}


def hull(radius: float, c55: float, s: dict, model: str = '4dof'):
    """(SparDesign, Model) of the spar of radius R whose draft gives C55 (eq. 1): built once per process.

    The platform is the hull_template file with this radius and draft (its hydrodynamics and mooring); a temporary
    copy is loaded by fwt_sim.platform.load_platform, so every check of a platform file applies."""
    key = (repr(float(radius)), repr(float(c55)), s['turbine'], s['hull_template'], s['design_space'], model)
    hit = _HULLS.get(key)
    if hit is not None:
        return hit
    import tempfile

    import yaml

    from fwt_sim.hydrostatics import load_design_space
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    from fwt_config.schema import load_yaml
    from .design_space import design_spar
    turbine = load_turbine(s['turbine'])
    ds = load_design_space(resolve_named(s['design_space'], '', 'design space'))
    sd = design_spar(float(radius), float(c55), turbine, ds['hull_mass_model'], ds['top_z'],
                     ds['added_mass_coefficient'])
    tpl = load_yaml(resolve_named(s['hull_template'], 'platforms', 'platform'))
    tpl['name'] = f'codesign_R{radius:.4f}'
    tpl['description'] = f'co-design hull R = {radius:.6g} m, draft {sd.draft:.6g} m (C55 = {c55:.6g} N m/rad)'
    tpl['hull'] = {'radius': float(radius), 'draft': float(sd.draft), 'top_z': float(ds['top_z'])}
    tpl['mass_model'] = 'hull'
    with tempfile.TemporaryDirectory(prefix='fwt-codesign-') as d:
        p = os.path.join(d, 'hull.yaml')
        with open(p, 'w') as fh:
            yaml.safe_dump(tpl, fh)
        platform = load_platform(p, turbine)
    m = build_model(turbine, platform, model=model)
    if len(_HULLS) > 256:
        _HULLS.clear()
    _HULLS[key] = (sd, m)
    return sd, m


def paper_hull(spar: str, s: dict, model: str = '4dof'):
    """(SparDesign-like figures, Model) of a shipped platform (a paper spar) as its file gives it."""
    key = ('file', spar, s['turbine'], model)
    hit = _HULLS.get(key)
    if hit is not None:
        return hit
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    turbine = load_turbine(s['turbine'])
    platform = load_platform(spar, turbine)
    m = build_model(turbine, platform, model=model)
    _HULLS[key] = (platform, m)
    return platform, m


def hull_figures(radius: float, c55: float, s: dict) -> dict:
    """Draft (m), hull mass (steel + ballast, kg), system mass (kg), pitch eigenperiod T55 (s) of a design's hull:
    no simulation (the hull mass objective and the draft constraint need only this)."""
    sd, _ = hull(radius, c55, s)
    return {'draft': sd.draft, 'hull_mass': sd.platform_mass, 'system_mass': sd.system_mass, 'T55': sd.T55,
            'C55': sd.C55}


# ------------------------------------------------------------------------------------ the records

def wind_block(s: dict, case: dict, seed: int) -> dict:
    return {'type': 'turbulent', 'mean': case['wind'], 'class': s['turbulence_class'], 'seed': int(seed),
            'duration': s['duration'] + 60.0, 'dt': 0.05}


def winds(s: dict) -> dict:
    """{(wind speed, seed): WindInput} of every record, generated in THIS process (as fwt optimize does: the
    turbulence's rotor averaging goes through BLAS, whose last bits depend on its thread count; the workers get
    these records, so a design's numbers do not depend on where it ran)."""
    from fwt_env.wind import wind_from_config
    out = {}
    for case in s['sea_states']:
        for seed in s['seeds']:
            k = (float(case['wind']), int(seed))
            if k not in out:
                out[k] = wind_from_config(wind_block(s, case, seed), '<fwt codesign>')
    return out


def _scenario(s: dict, case: dict, seed: int, d: dict, model: str, platform_name: str):
    from fwt_compose.scenario import SCENARIO_SPEC, Scenario
    ctl = {'file': s['controller'], 'gains': {'kp': float(d['kp']), 'Ti': float(d['Ti'])}}
    if s['nacelle_feedback']:
        ctl.update(kind='nacelle_feedback', k_nv=float(d['k_nv']))
    raw = {'name': f'codesign_{case["wind"]:g}_{seed}', 'turbine': s['turbine'], 'platform': platform_name,
           'wind': wind_block(s, case, seed), 'duration': s['duration'], 'output': os.devnull, 'controller': ctl,
           'variant': {'model': model, 'added_mass': 'platform'}}
    if case['Hs'] > 0:
        raw['waves'] = {'type': 'jonswap', 'Hs': case['Hs'], 'Tp': case['Tp'], 'seed': int(seed)}
    return Scenario(validate(raw, SCENARIO_SPEC, '<fwt codesign>', base_dir='.'), '<fwt codesign>', '.')


def record_metrics(data, channels, transient: float, m: float, rate_limit: float, min_pitch: float) -> dict:
    """The figures of one record (SI) over the rows with time >= transient: rotor_speed_var, tower_base_del (the
    unnormalized DEL of the fore-aft tower-base moment, Wöhler exponent m), mean_power, and the platform-motion and
    blade-pitch-duty figures of fwt_compose.motion_metrics (platform_pitch_std, platform_pitch_max,
    limit_cycle_growth, limit_cycle_amplitude, platform_pitch_kurtosis, limit_cycle, pitch_travel_per_hour,
    pitch_rate_limit_fraction, fine_pitch_fraction)."""
    from fwt_compose.motion_metrics import as_dict, motion_array
    from .fatigue import unnormalized_del
    col = {c[0]: i for i, c in enumerate(channels)}
    keep = data[:, col['time']] >= transient - 1e-9
    x = data[keep]
    out = {'rotor_speed_var': float(np.var(x[:, col['rotor_speed']])),
           'tower_base_del': unnormalized_del(x[:, col['tower_base_moment']], m),
           'mean_power': float(np.mean(x[:, col['gen_power']]))}
    out.update(as_dict(motion_array(data, channels, transient, rate_limit, min_pitch)))
    return out


_WINDS: dict = {}            # per worker process: the study's wind records (set by init_worker)


def init_worker(wind_records: dict) -> None:
    """Pool initializer: one BLAS thread per worker (the pool uses the cores) and the study's wind records."""
    for v in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ.setdefault(v, '1')
    _WINDS.clear()
    _WINDS.update(wind_records)


def evaluate(d: dict, s: dict, model: str = '4dof', wind_records: dict | None = None,
             platform_file: str | None = None) -> dict:
    """Every record of one design: {'design': d, 'model', 'records': [...], 'hull': {...}, 'static_pitch'}.

    platform_file: run this shipped platform (a paper spar) instead of the hull of d's radius and C55."""
    from fwt_compose import closed_loop
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_state, initial_wind, make_plant, wind_samples
    from fwt_sim.oppoint import operating_point
    import time
    cpu0 = time.process_time()
    w = wind_records if wind_records is not None else (_WINDS or winds(s))
    if platform_file:
        plat, mdl = paper_hull(platform_file, s, model)
        hfig = {'draft': plat.draft, 'hull_mass': plat.mass, 'system_mass': mdl.system_mass,
                'radius': plat.sections[0][2] / 2}
        name = platform_file
    else:
        sd, mdl = hull(d['radius'], d['C55'], s, model)
        hfig = {'draft': sd.draft, 'hull_mass': sd.platform_mass, 'system_mass': sd.system_mass, 'T55': sd.T55,
                'radius': sd.radius}
        name = s['hull_template']
    recs = []
    static = math.nan
    for case in s['sea_states']:
        for seed in s['seeds']:
            scn = _scenario(s, case, seed, d, model, name)
            ctl = build_controller(scn)
            wind = w[(float(case['wind']), int(seed))]
            if math.isnan(static):
                op = operating_point(mdl, ctl, s['rated_wind'])
                static = abs(float(op.platform_pitch))
            try:
                init = initial_state(mdl, ctl, initial_wind(scn, wind), 'steady')
            except ConfigError as exc:
                recs.append({'wind': case['wind'], 'seed': int(seed), 'stopped': f'no steady state: {exc}'})
                continue
            _, ctl, _, plant = make_plant(scn, mdl, ctl, wind, initial=init)
            n = int(round(scn.duration / scn.dt))
            v = wind_samples(wind, plant.t0, scn.dt, n)
            data, stopped = closed_loop.simulate(plant, ctl, v, n)
            rec = {'wind': case['wind'], 'seed': int(seed), 'stopped': str(stopped or '')}
            if not stopped:
                p = ctl.params
                rec.update(record_metrics(data, mdl.channels, s['transient'], s['wohler_exponent'],
                                          p.max_pitch_rate, p.min_pitch))
            recs.append(rec)
    return {'design': d, 'model': model, 'records': recs, 'hull': hfig, 'static_pitch': static,
            'cpu_time': time.process_time() - cpu0}


# ------------------------------------------------------------------------------------ objectives, constraints

def summarize(ev: dict, cfg: dict) -> dict:
    """Objectives (mean and standard error over seeds), constraint values g (<= 0 feasible) and the figures behind
    them, of one evaluated design (see the module docstring)."""
    c = cfg['constraints']
    recs = ev['records']
    stopped = [r for r in recs if r.get('stopped')]
    ok = [r for r in recs if not r.get('stopped')]
    seeds = sorted({r['seed'] for r in recs})
    obj, se = {}, {}
    for k in ('rotor_speed_var', 'tower_base_del'):
        if stopped or not ok:
            obj[k], se[k] = math.inf, math.nan
            continue
        per_seed = [float(np.mean([r[k] for r in ok if r['seed'] == sd])) for sd in seeds]
        obj[k] = float(np.mean(per_seed))
        se[k] = float(np.std(per_seed, ddof=1) / math.sqrt(len(per_seed))) if len(per_seed) > 1 else math.nan
    obj['hull_mass'], se['hull_mass'] = float(ev['hull']['hull_mass']), 0.0

    def worst(key):
        """The largest over cases of the seed mean of a record figure."""
        if not ok:
            return math.inf
        cases = sorted({r['wind'] for r in ok})
        return max(float(np.mean([r[key] for r in ok if r['wind'] == w])) for w in cases)

    from fwt_sim.turbine import load_turbine
    depth = load_turbine(cfg['turbine']).env['water_depth']
    fig = {'static_pitch': ev['static_pitch'], 'pitch_std': worst('platform_pitch_std'),
           'pitch_max': max((r['platform_pitch_max'] for r in ok), default=math.inf),
           'limit_cycle_growth': worst('limit_cycle_growth'),
           'limit_cycle_amplitude': worst('limit_cycle_amplitude'),
           'platform_pitch_kurtosis': min((r['platform_pitch_kurtosis'] for r in ok), default=math.nan),
           'limit_cycle_records': sum(1 for r in ok if r.get('limit_cycle')),
           'pitch_travel_per_hour': worst('pitch_travel_per_hour'),
           'pitch_rate_limit_fraction': worst('pitch_rate_limit_fraction'),
           'fine_pitch_fraction': worst('fine_pitch_fraction'),
           'mean_power': float(np.mean([r['mean_power'] for r in ok])) if ok else math.nan,
           'draft': ev['hull']['draft'], 'stopped_runs': len(stopped)}
    g = {'runs_complete': float(len(stopped)),
         'static_pitch': fig['static_pitch'] - c['static_pitch_max'],
         'pitch_std': fig['pitch_std'] - c['pitch_std_max'],
         # growing (the envelope of the window rises) or established (a record flagged by motion_metrics'
         # limit_cycle: growth or kurtosis, decided in windows of at least 1800 s)
         'limit_cycle': max(fig['limit_cycle_growth'] - c['limit_cycle_growth_max'],
                            fig['limit_cycle_records'] - 0.5),
         'draft': fig['draft'] - (depth - c['draft_margin']),
         'pitch_travel': fig['pitch_travel_per_hour'] - c['pitch_travel_max'],
         'rate_limit': fig['pitch_rate_limit_fraction'] - c['rate_limit_fraction_max']}
    return {'objectives': obj, 'std_error': se, 'constraints': g, 'figures': fig,
            'feasible': all(v <= 0 for v in g.values()), 'n_seeds': len(seeds), 'n_records': len(recs)}


def pareto_mask(F: np.ndarray) -> np.ndarray:
    """Non-dominated rows of F (minimisation): row i is dominated if some row is <= in every column and < in one."""
    F = np.asarray(F, dtype=float)
    n = len(F)
    keep = np.ones(n, dtype=bool)
    for i in range(n):
        if not keep[i]:
            continue
        le = np.all(F <= F[i], axis=1) & np.any(F < F[i], axis=1)
        if np.any(le):
            keep[i] = False
    return keep
