"""The optimal-gains results file: what ``fwt optimize`` hands to ``fwt gust``, ``fwt compare-spars``,
``fwt stability`` (Table 2 view) and ``fwt paper``.  The format is documented in docs/results.md.

One JSON object (written atomically: temporary file, then rename) with

* ``format`` / ``format_version``: 'fwt optimal gains' / 1;
* ``written_by``: fwt version and the SHA-256 of fwt's source (:func:`provenance.code_record`);
* ``study``: the sweep file (path, SHA-256), ``sweep_file``: the CSV of the runs;
* ``settings``: the sweep settings that change a run's numbers (fwt_studies.sweep_config.settings_signature);
* ``variant``: the resolved model variant, one for every spar ({'model', 'added_mass'});
* ``interpolation``: the rotor-table interpolation;
* ``files``: turbine, rotor table, hull mass model, controller, added-mass set and platform files with
  their SHA-256 (:func:`provenance.plant_files`);
* ``seeds``, ``grid`` (axes, linear boundaries per spar), ``reference`` (the controller file's gains
  and their results);
* ``optimal``: {spar: {candidate set: point}} for the sets 'grid' (the rectangular grid), 'boundary-paper'
  (on the eq. 14 boundary), 'boundary-discon' (on the DISCON-schedule boundary) and 'all' (overall);
  a point is {kp [s], Ti [s], J, J_std, n_seeds, sigma_rotor_speed [rad/s], sigma_tower_top [m],
  sigma_tower_base_moment [N m], overshoot [-], max_overshoot [-], mean_power [W], stopped, J_seeds {seed: J},
  the seed means of the platform-motion and pitch-duty figures (fwt_studies.optimum.MOTION_MEANS; rad, rad/h, -),
  platform_pitch_max_seeds [rad] and limit_cycles (seeds in a limit cycle)}; and 'motion-limit' (the least J
  within ``motion_limit``, absent for a spar none of whose points meets it);
* ``motion_limit``: {platform_pitch_std [rad], no_limit_cycle} of the sweep config;
* ``use``: the candidate set the next studies take by default.

A consumer checks that the file was made with its variant, its platform, turbine and controller files
(by content) and its rotor interpolation, and refuses it otherwise with a message naming what differs.
"""
from __future__ import annotations

import math
import os

from fwt_config.schema import ConfigError

FORMAT = 'fwt optimal gains'
FORMAT_VERSION = 1
SETS = ('grid', 'boundary-paper', 'boundary-discon', 'all', 'motion-limit')
SET_LABELS = {'grid': 'best on the grid', 'boundary-paper': 'on the eq. 14 boundary',
              'boundary-discon': 'on the DISCON boundary', 'all': 'overall',
              'motion-limit': 'under the platform-motion limit'}
MAKE_HINT = '`fwt optimize` makes it'


def default_path() -> str:
    """The results file of the shipped sweep (``results`` of config/studies/optimize.yaml)."""
    from .sweep_config import load_config
    return load_config('optimize')['results']


def resolved_variant(turbine: str, spars, added_mass: str | None, model: str = '4dof',
                     what: str = 'the study') -> dict:
    """The resolved variant ({'model', 'added_mass'}) that the platforms ``spars`` get with the variant
    block's ``added_mass``; one for all of them (fwt_sim.variant.require_one_variant)."""
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    from fwt_sim.variant import require_one_variant
    t = load_turbine(turbine)
    plats = {s: load_platform(s, t, added_mass) for s in spars}
    return require_one_variant({s: {'model': model, 'added_mass': pl.added_mass_model,
                                    **({'mooring': pl.mooring_model} if pl.mooring_model != 'linear' else {})}
                                for s, pl in plats.items()}, what)   # the same keys as fwt_sim.model.Model.variant


def _clean(p: dict) -> dict:
    """JSON has no inf or nan: undefined figures (also inside a mapping such as J_seeds) are null."""
    return {k: (_clean(v) if isinstance(v, dict) else None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in p.items()}


def build(cfg: dict, grids: dict, rows: list, sweep_path: str, variant: dict) -> dict:
    """The results document of a finished sweep (see the module docstring)."""
    from . import optimum, sweep_config
    from .provenance import code_record, display_path, file_record, plant_files
    optima = optimum.three_optima(rows, grids, cfg)
    ref = sweep_config.reference_gains(cfg)
    summ = optimum.summarize(rows)
    ref_pts = {s: p for s in summ for p in summ[s] if (p['kp'], p['Ti']) == ref}
    from fwt_sim.turbine import load_turbine
    g = cfg['grid']
    return {
        'format': FORMAT, 'format_version': FORMAT_VERSION,
        'written_by': code_record(),
        'study': file_record(cfg['_source']),
        'sweep_file': {'path': display_path(sweep_path), 'rows': len(rows)},
        'settings': sweep_config.settings_signature(cfg),
        'variant': variant,
        'interpolation': load_turbine(cfg['turbine']).rotor['interpolation'],
        'files': plant_files(cfg['turbine'], cfg['spars'], cfg['controller'], cfg['variant']['added_mass']),
        'spars': list(cfg['spars']),
        'seeds': list(range(cfg['first_seed'], cfg['first_seed'] + cfg['seeds'])),
        'grid': {'n_kp': g['n_kp'], 'n_Ti': g['n_Ti'], 'kp_min_fraction': g['kp_min_fraction'],
                 'kp_max_fraction': g['kp_max_fraction'], 'Ti_min': g['Ti_min'], 'Ti_max': g['Ti_max'],
                 'Ti_spacing': g['Ti_spacing'], 'schedule': g['schedule'],
                 'boundary_points': list(g['boundary_points']),
                 'per_spar': {s: {'kp': gr.kp, 'Ti': gr.Ti,
                                  'boundary': {sch: [[t, k] for k, t in pts]
                                               for sch, pts in gr.boundary_points.items()}}
                              for s, gr in grids.items()}},
        'reference': {'kp': ref[0], 'Ti': ref[1], 'per_spar': {s: _clean(p) for s, p in ref_pts.items()}},
        'optimal': {s: {name: _clean(optima[name][s]) for name in SETS if s in optima.get(name, {})}
                    for s in cfg['spars']},
        'motion_limit': dict(cfg['motion_limit']),
        'use': cfg['optimum'],
    }


def write(doc: dict, path: str) -> str:
    from .provenance import write_json_atomic
    return write_json_atomic(path, doc)


def read(path: str, consumer: str = 'this command') -> dict:
    """The results document at ``path``; a missing or foreign file is a ConfigError that names the
    command making it."""
    if not os.path.exists(path):
        raise ConfigError(f'{path}: no optimal-gains results file for {consumer}; run `fwt optimize` to make '
                          f'it (its --results names another path), or give --gains reference to use the '
                          f'controller file\'s gains')
    from fwt_config.schema import load_json
    try:        # a device, FIFO, directory, oversized or too deeply nested file: refused before or while reading
        doc = load_json(path, 'an optimal-gains results file (JSON)')
    except ConfigError as exc:
        raise ConfigError(f'{exc}; {MAKE_HINT}') from None
    if not isinstance(doc, dict) or doc.get('format') != FORMAT:
        raise ConfigError(f'{path}: not an fwt optimal-gains results file (no "format": "{FORMAT}"); '
                          f'{MAKE_HINT}')
    if doc.get('format_version') != FORMAT_VERSION:
        raise ConfigError(f'{path}: format version {doc.get("format_version")!r}, this fwt reads '
                          f'{FORMAT_VERSION}; rerun `fwt optimize` to rewrite it')
    opt = doc.get('optimal')
    if not isinstance(opt, dict) or not all(isinstance(v, dict) and all(isinstance(c, dict) for c in v.values())
                                            for v in opt.values()):
        raise ConfigError(f"{path}: key 'optimal': expected platform -> candidate set -> {{kp, Ti, ...}}; "
                          f'{MAKE_HINT}')
    for key, kind in (('variant', dict), ('files', dict), ('settings', dict)):
        if key in doc and not isinstance(doc[key], kind):
            raise ConfigError(f"{path}: key '{key}': expected a mapping; {MAKE_HINT}")
    return doc


def check(doc: dict, path: str, *, spars, variant: dict, files: dict, interpolation: str | None = None,
          settings: dict | None = None, what: str = 'this command', model_of_gains: str | None = None) -> None:
    """Refuse (ConfigError) a results file made with another variant, other platform/turbine/controller
    files, another rotor interpolation or other ``settings`` (a dict of settings keys that must match);
    the message names every difference.

    model_of_gains: the model the consumer expects the gains to come from when it runs another one
    (the paper optimizes with the 4-DOF model and compares with the 9-DOF); the added-mass variant must
    still match.
    """
    from .provenance import diff_files
    diffs = []
    have_v = doc.get('variant', {})
    want_v = dict(variant)
    if model_of_gains is not None:
        want_v['model'] = model_of_gains
    for k in sorted(set(have_v) | set(want_v)):
        if have_v.get(k) != want_v.get(k):
            diffs.append(f'variant.{k}: the file has {have_v.get(k)!r}, {what} uses {want_v.get(k)!r}')
    if interpolation is not None and doc.get('interpolation') != interpolation:
        diffs.append(f"rotor interpolation: the file has {doc.get('interpolation')!r}, {what} uses "
                     f'{interpolation!r}')
    diffs += diff_files(doc.get('files', {}), files, list(spars))
    for k, v in (settings or {}).items():
        hv = doc.get('settings', {}).get(k)
        if hv != v:
            diffs.append(f'setting {k}: the file has {hv!r}, {what} uses {v!r}')
    missing = [s for s in spars if s not in doc.get('optimal', {})]
    if missing and not any(d.startswith('platform ') for d in diffs):
        diffs.append(f'platforms {", ".join(missing)}: not in the file (it has {", ".join(doc.get("optimal", {}))})')
    if diffs:
        raise ConfigError(f'{path}: made from other inputs than {what}: ' + '; '.join(diffs)
                          + '. Rerun `fwt optimize` with these inputs (--results FILE for a second file) '
                          'or give --gains reference')


def gains(doc: dict, spars, set_name: str | None = None, path: str = '') -> dict:
    """{spar: (kp, Ti)} of the candidate set ``set_name`` (default: the file's ``use``)."""
    name = set_name or doc.get('use', 'all')
    out = {}
    for s in spars:
        p = doc['optimal'].get(s, {}).get(name)
        if p is None:
            have = ', '.join(doc['optimal'].get(s, {})) or 'none'
            raise ConfigError(f'{path}: no optimum of {s} in candidate set {name!r} (the file has: {have}); '
                              f'check grid.boundary_points of the sweep or choose another --optimum')
        try:
            kp, Ti = float(p['kp']), float(p['Ti'])
        except (KeyError, TypeError, ValueError):
            kp = Ti = math.nan
            p = {'kp': p.get('kp'), 'Ti': p.get('Ti')}
        if not (valid_kp(kp) and valid_Ti(Ti)):
            raise ConfigError(f"{path}: key 'optimal.{s}.{name}': kp = {p.get('kp')!r}, Ti = {p.get('Ti')!r}; "
                              f'expected numbers with kp in (0, {KP_MAX:g}] s and Ti in [{TI_MIN:g}, {TI_MAX:g}] s. '
                              f'{MAKE_HINT}')
        out[s] = (kp, Ti)
    return out


#: accepted PI gains wherever a user or a file gives them (results files, --gains SPAR=KP,TI)
KP_MAX, TI_MIN, TI_MAX = 10.0, 0.1, 1000.0


def valid_kp(kp: float) -> bool:
    return isinstance(kp, float) and 0.0 < kp <= KP_MAX


def valid_Ti(Ti: float) -> bool:
    return isinstance(Ti, float) and TI_MIN <= Ti <= TI_MAX


def reference(controller: str) -> tuple[float, float]:
    """(kp, Ti) of a controller file (the OC3 gains of the shipped nrel5mw_oc3)."""
    from fwt_controller.baseline import load_controller_params
    from fwt_config.schema import resolve_named
    p = load_controller_params(resolve_named(controller, 'controller', 'controller'))
    return float(p.KP), float(p.KP / p.KI)


def for_consumer(spec: str | None, *, spars, turbine: str = 'nrel5mw', controller: str = 'nrel5mw_oc3',
                 added_mass: str | None = None, model: str = '4dof', interpolation: str | None = None,
                 what: str = 'this command', set_name: str | None = None, settings: dict | None = None,
                 model_of_gains: str | None = None):
    """The gains a consumer runs: ``spec`` 'reference' (the controller file's, for every spar), a results
    file path, or None (the default results file).  Returns ({spar: (kp, Ti)}, label, doc or None); a
    missing or mismatched file is a ConfigError (see :func:`read`, :func:`check`)."""
    from .provenance import plant_files
    if spec == 'reference':
        ref = reference(controller)
        return {s: ref for s in spars}, f'reference: the gains of the controller file {controller}', None
    path = spec or default_path()
    doc = read(path, what)
    if interpolation is None:
        from fwt_sim.turbine import load_turbine
        interpolation = load_turbine(turbine).rotor['interpolation']
    check(doc, path, spars=spars, variant=resolved_variant(turbine, spars, added_mass, model, what),
          files=plant_files(turbine, spars, controller, added_mass), interpolation=interpolation,
          settings=settings, what=what, model_of_gains=model_of_gains)
    name = set_name or doc.get('use', 'all')
    return gains(doc, spars, name, path), f'{path} ({SET_LABELS.get(name, name)})', doc


def write_from_sweep(cfg: dict, res, path: str) -> str:
    """Build and write the results file of a finished sweep (``res``: fwt_studies.sweep_run.SweepResult)."""
    variant = resolved_variant(cfg['turbine'], cfg['spars'], cfg['variant']['added_mass'],
                               cfg['variant']['model'], f"{cfg['_source']}")
    rows = [r for r in res.rows if r['spar'] in cfg['spars']]
    return write(build(cfg, res.grids, rows, res.path, variant), path)
