"""The settings of the nonlinear PI-gain optimization (paper section "Optimization with nonlinear model",
eq. 15, Fig. 8; issue 5): the sweep file's schema, its loader and the controller's reference point.

For every spar the nonlinear 4-DOF model runs in rotor-effective IEC turbulence at 16 m/s, without
waves, over a grid of gains (kp, Ti) and several turbulence seeds; each run gives the cost J of eq. 15
(fwt_studies.sweep_cost).  The grid covers the linear stability region plus a margin beyond its boundary
(fwt_studies.sweep_grid); the optimal gains of a spar minimise the seed-averaged J within a candidate set
(fwt_studies.optimum); ``optimum`` names the set the next studies use.  The runs themselves:
fwt_studies.sweep_task (one run), fwt_studies.sweep_run (local pool or Dask), fwt_studies.sweep_file (the
resumable CSV); Fig. 8: fwt_studies.sweep_plots.  The extreme operating gust of Fig. 9 is fwt_studies.gust;
the optimal-gains results file that feeds the next studies is fwt_studies.gains_file.
"""
from __future__ import annotations

import os

from fwt_config.schema import ConfigError, Field, check_named, load_mapping, resolve_named, validate
from fwt_sim.stepsize import check_whole_steps
from fwt_sim.variant import validate_variant
from fwt_studies.fatigue import check_record

#: most gain values per axis of a sweep grid: 200 x 200 points per spar and seed already take hours
GRID_MAX = 200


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
    'optimum': Field('choice', choices=('grid', 'boundary-paper', 'boundary-discon', 'all', 'motion-limit'),
                     default='boundary-discon'),
    # the third optimum of fwt optimize (fwt_studies.optimum.MOTION_SET): the least J among the points whose
    # seed-mean platform-pitch standard deviation is at most platform_pitch_std and, with no_limit_cycle, no seed
    # of which is in a limit cycle (fwt_compose.motion_metrics)
    'motion_limit': {
        'platform_pitch_std': Field('float', 0.0, 0.5, 'rad', default=0.03490659, lo_open=True),
        'no_limit_cycle': Field('bool', default=True),
    },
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


def controller_path(cfg: dict) -> str:
    """The controller file of the sweep (a shipped name or a path), resolved."""
    return resolve_named(cfg['controller'], 'controller', 'controller')


def reference_gains(cfg: dict) -> tuple[float, float]:
    """(kp, Ti) of the controller file (the OC3 gains for the shipped config)."""
    from fwt_controller.baseline import load_controller_params
    p = load_controller_params(controller_path(cfg))
    return float(p.KP), float(p.KP / p.KI)


def rated_rotor_speed(cfg: dict) -> float:
    """Rated rotor speed Ω_ref = PC_RefSpd / N, rad/s."""
    from fwt_controller.baseline import load_controller_params
    p = load_controller_params(controller_path(cfg))
    return p.rated_gen_speed / p.gearbox_ratio
