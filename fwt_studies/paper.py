"""``fwt paper``: the paper's method as one chain, each stage feeding the next (issue 8).

design space (Table 1, Fig. 1) -> linear analysis of the three spars (Fig. 4, 6, 7, Table 2 open loop,
the stability boundary) -> nonlinear optimal gains (Fig. 8) -> Table 2 closed loop and the gust (Fig. 9)
with those gains -> Table 3 / Fig. 10 with each spar's own optimal gains; for each added-mass variant of
config/studies/paper.yaml.  fwt_studies.paper_report writes the report beside the paper's numbers.

Every stage writes its result to ``<out>/stages/<stage>/stage.json`` (atomically, last) together with
the SHA-256 of its inputs: fwt's source and pinned requirements, the platform, turbine, rotor-table,
hull-mass-model, added-mass-set and controller files, the stage's settings and the hashes of the
stages it reads.  A second call reuses every stage whose inputs hash is unchanged and says so; a stage
whose inputs changed is redone from scratch (its folder is emptied first); an interrupted stage resumes
where its own run log stopped (the sweep CSV, the comparison run log).
"""
from __future__ import annotations

import copy
import json
import math
import os
import shutil
import sys
import time

import numpy as np

from fwt_config.schema import ConfigError, Field, load_json, load_mapping, resolve_named, validate

from . import provenance

TURBINE = 'nrel5mw'
CONTROLLER = 'nrel5mw_oc3'


def _variants(value, source, key, base_dir):
    from fwt_sim.variant import check_added_mass
    if value is None:
        return ['platform', 'table1']
    if not isinstance(value, list) or not value or len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': expected a list of distinct added-mass variants, e.g. "
                          f"[platform, table1]")
    return [check_added_mass(v, source, f'{key}[{i}]') for i, v in enumerate(value)]


def _floats(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of positive numbers")
    return [float(v) for v in value]


def _mapping(value, source, key, base_dir):
    if value is None:
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected a mapping of study keys")
    return value


def _spars(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value) \
            or len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': expected a list of distinct platform names")
    return value


PAPER_SPEC = {
    'name': Field('str', default='paper'),
    'description': Field('str', default=''),
    'spars': _spars,
    'variants': _variants,
    'wind': Field('float', 12.0, 25.0, 'm/s (above rated)', default=16.0),
    'linear': {
        'Ti': _floats,
        'fig6_Ti': Field('float', 0.1, 1000.0, 's', default=10.0),
        'fig6_kp': Field('list_float', 1e-5, 1.0, 's', length=2, default=[0.004, 0.05]),
        'fig6_count': Field('int', 2, 1000, default=24),
    },
    'optimize': {'study': Field('str', default='optimize'), 'overrides': _mapping},
    'compare': {'study': Field('str', default='fig10'), 'overrides': _mapping,
                'variants': _variants, 'reference_gains': Field('bool', default=True)},
    'quick': {'optimize': _mapping, 'compare': _mapping, 'gust': _mapping,
              'reference_gains': Field('bool', default=False),
              'codesign': Field('bool', default=False)},
    # beyond the paper (issue 19): hull and controller optimized together (fwt_studies.codesign)
    'codesign': {'study': Field('str', default='codesign'), 'overrides': _mapping,
                 'enabled': Field('bool', default=True)},
}


def load_paper_study(path_or_name: str = 'paper') -> dict:
    path = resolve_named(path_or_name, 'studies', 'paper study')
    cfg = validate(load_mapping(path), PAPER_SPEC, path, base_dir=os.path.dirname(os.path.abspath(path)))
    from fwt_config.schema import check_named
    check_named(cfg.get('spars'), 'platforms', 'platform', path, 'spars')
    lo, hi = cfg['linear']['fig6_kp'] if 'linear' in cfg else (0.0, 1.0)
    if not lo < hi:
        raise ConfigError(f"{path}: key 'linear.fig6_kp': [{lo:g}, {hi:g}] s is not an increasing range; expected "
                          f'[smallest, largest] k_p')
    for key in ('optimize', 'compare'):
        for block, name in ((cfg[key]['overrides'], f'{key}.overrides'), (cfg['quick'][key], f'quick.{key}')):
            ignored = sorted(set(block) & {'output', 'results', 'plot'})
            if ignored:        # the chain writes every file into its own stage folders
                raise ConfigError(f"{path}: key '{name}.{ignored[0]}': fwt paper writes its files into the stage "
                                  f'folders of --out; output paths cannot be overridden here')
    bad = [v for v in cfg['compare']['variants'] if v not in cfg['variants']]
    if bad:
        raise ConfigError(f"{path}: key 'compare.variants': {bad} not in variants {cfg['variants']}")
    cfg['_source'] = path
    _check_studies(cfg)
    return cfg


def _check_studies(cfg: dict) -> None:
    """Validate the studies with the paper's overrides (full and quick) before any work: a bad key of
    paper.yaml is named there, not later in the middle of the chain."""
    from .comparison import load_comparison
    from .sweep_config import load_config
    path = cfg['_source']
    for quick in (False, True):
        for key, study, loader, extra in (
                ('optimize', cfg['optimize']['study'], load_config,
                 {'gust': cfg['quick']['gust']} if quick else {}),
                ('compare', cfg['compare']['study'], load_comparison, {})):
            over = _merge(cfg[key]['overrides'], cfg['quick'][key] if quick else {})
            over = _merge(_merge(over, extra), {'spars': cfg['spars']})
            try:
                loader(study, over)
            except ConfigError as exc:
                where = f"quick.{key}' or '{key}.overrides" if quick else f'{key}.overrides'
                raise ConfigError(f"{path}: key '{where}' (merged into the {key} study {study}): {exc}") from None
    c = cfg.get('codesign') or {}
    if c.get('enabled'):
        from .codesign_problem import load_codesign
        try:
            load_codesign(c['study'], c['overrides'])
        except ConfigError as exc:
            raise ConfigError(f"{path}: key 'codesign.overrides' (merged into the co-design study {c['study']}): "
                              f"{exc}") from None


def _merge(a: dict, b: dict) -> dict:
    from fwt_config.schema import merge_overrides
    return merge_overrides(copy.deepcopy(a), copy.deepcopy(b))


# ------------------------------------------------------------------------------------ stage machinery

class Chain:
    """Runs stages, reusing those whose inputs hash is unchanged."""

    def __init__(self, cfg: dict, out_dir: str, quick: bool = False, workers: int | None = None,
                 progress: bool = True, force: bool = False, stream=None):
        self.cfg, self.quick, self.workers, self.progress, self.force = cfg, quick, workers, progress, force
        self.out = os.path.abspath(out_dir)
        self.stream = stream or sys.stderr
        self.log: list[dict] = []
        self.hashes: dict = {}
        self.n_stages = 0
        self.i_stage = 0

    def say(self, text: str) -> None:
        if self.progress:
            self.stream.write(text + '\n')
            self.stream.flush()

    def stage_dir(self, name: str) -> str:
        return os.path.join(self.out, 'stages', name)

    def run(self, name: str, inputs: dict, fn):
        """The data of stage ``name``: reused from its stage.json if its inputs hash matches, else
        computed by ``fn(stage_dir)`` and stored."""
        self.i_stage += 1
        d = self.stage_dir(name)
        full = {'stage': name, 'code': provenance.code_hash(), 'inputs': inputs}
        h = provenance.sha256_json(full)
        self.hashes[name] = h
        done = os.path.join(d, 'stage.json')
        tag = f'fwt paper [{self.i_stage}/{self.n_stages}] {name}'
        if not self.force and os.path.lexists(done):
            st, why = read_stage(done, name, h)
            if st is not None:
                self.say(f'{tag}: reused (inputs unchanged, sha256 {h[:12]}; computed in '
                         f'{st["wall_time"]:.1f} s)')
                self.log.append({'stage': name, 'reused': True, 'sha256': h,
                                 'wall_time': st['wall_time'], 'this_run': 0.0})
                return st['data']
            if why and os.path.isdir(done):
                raise ConfigError(f'{done}: a directory where the result of stage {name} goes; remove it')
            if why:     # damaged: said even without progress output; replaced only by a complete result
                self.stream.write(f'{tag}: warning: {done} is not a valid stage result ({why}); '
                                  'recomputing the stage\n')
                self.stream.flush()
        marker = os.path.join(d, 'inputs.json')
        if os.path.isdir(d):
            try:
                same = load_json(marker, 'a stage marker (JSON)').get('inputs_sha256') == h and not self.force
            except (OSError, ValueError, AttributeError):
                same = False
            if not same:            # other inputs: nothing of the old stage may be resumed
                shutil.rmtree(d)
        os.makedirs(d, exist_ok=True)
        provenance.write_json_atomic(marker, {'inputs_sha256': h, **full})
        self.say(f'{tag}: running')
        t0 = time.perf_counter()
        data = fn(d)
        wall = time.perf_counter() - t0
        data = json.loads(json.dumps(data))     # the same (JSON) shape as a reused stage
        provenance.write_json_atomic(done, {'stage': name, 'inputs_sha256': h, 'wall_time': wall,
                                            'written_by': provenance.code_record(),
                                            'data_sha256': provenance.sha256_json(data), 'data': data})
        self.say(f'{tag}: done in {wall:.1f} s')
        self.log.append({'stage': name, 'reused': False, 'sha256': h, 'wall_time': wall, 'this_run': wall})
        return data


#: keys of a stage.json (written by Chain.run) and what each must be
_STAGE_KEYS = ('stage', 'inputs_sha256', 'wall_time', 'written_by', 'data_sha256', 'data')


def read_stage(path: str, name: str, inputs_sha256: str):
    """(stage document, '') if ``path`` is a complete, undamaged result of stage ``name`` with these inputs;
    (None, '') if it is one of other inputs (recomputed without a word); (None, why) if it is damaged: not
    a regular file, unreadable, not JSON, keys missing or of the wrong type, or data that do not match the
    SHA-256 written beside them (truncated, edited, bit rot)."""
    if not os.path.isfile(path):
        return None, 'not a regular file'
    try:
        with open(path, 'rb') as fh:
            st = json.loads(fh.read().decode('utf-8'))
    except OSError as exc:
        return None, f'unreadable: {exc.strerror or exc}'
    except ValueError as exc:   # JSONDecodeError, UnicodeDecodeError
        return None, f'not JSON: {exc}'
    except RecursionError:      # "[" * 100000: the json module's recursion, not a usable stage
        return None, 'not JSON: nested thousands of levels deep'
    if not isinstance(st, dict):
        return None, f'a JSON {type(st).__name__}, expected an object with {", ".join(_STAGE_KEYS)}'
    missing = [k for k in _STAGE_KEYS if k not in st]
    if missing:
        return None, f'no {", ".join(missing)}' + (' (written by an older fwt without a checksum)'
                                                   if missing == ['data_sha256'] else '')
    if st['stage'] != name:
        return None, f'stage {st["stage"]!r}, expected {name!r}'
    if not isinstance(st['inputs_sha256'], str):
        return None, 'inputs_sha256 is not a string'
    if st['inputs_sha256'] != inputs_sha256:
        return None, ''
    w = st['wall_time']
    if not (isinstance(w, (int, float)) and not isinstance(w, bool) and math.isfinite(w) and w >= 0):
        return None, f'wall_time {w!r}, expected a number >= 0 s'
    if st['data_sha256'] != provenance.sha256_json(st['data']):
        return None, 'its data do not match their SHA-256 (truncated, edited or damaged)'
    return st, ''


def _files(spars, added_mass=None) -> dict:
    return provenance.plant_files(TURBINE, spars, CONTROLLER, added_mass)


def _rel(chain: Chain, path: str) -> str:
    return os.path.relpath(path, chain.out)


def _c(z) -> list:
    return [float(np.real(z)), float(np.imag(z))]


# ------------------------------------------------------------------------------------ stages

def stage_design(chain: Chain) -> dict:
    """Table 1 and Fig. 1: the design space of equal C55 and the three spars as shipped."""
    from fwt_sim.hydrostatics import load_design_space, turbine_parts
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    from .design_space import design_space, design_spar
    from .plots import plot_design_space
    ds = load_design_space()
    spars = chain.cfg['spars']
    variants = chain.cfg['variants']

    def fn(d):
        turbine = load_turbine(ds['turbine'])
        designs = design_space(ds, turbine)
        payload = sum(x.mass for x in turbine_parts(turbine))
        out = {'C55': ds['target_C55'], 'added_mass_coefficient': ds['added_mass_coefficient'],
               'curve': [{'radius': x.radius, 'draft': x.draft, 'system_mass': x.system_mass,
                          'I22_total': x.I22 + x.I22a, 'T55': x.T55} for x in designs], 'spars': {}}
        marks = []
        for s in spars:
            p = load_platform(s, turbine)
            R = p.sections[0][2] / 2
            dsg = design_spar(R, ds['target_C55'], turbine, ds['hull_mass_model'], ds['top_z'],
                              ds['added_mass_coefficient'])
            rec = {'radius': R, 'draft_file': p.draft, 'draft_hull_model': dsg.draft,
                   'system_mass': p.mass + payload, 'mooring_c11': p.mooring_stiffness,
                   'drag_coefficient': p.drag_coefficient, 'T55': dsg.T55, 'I22_total': dsg.I22 + dsg.I22a,
                   'platform_cm_z': p.cm_z, 'added_mass': {}}
            for v in variants:
                q = load_platform(s, turbine, v)
                a11, a15, a55 = q.added_mass            # about MSL
                z = q.cm_z
                rec['added_mass'][v] = {'model': q.added_mass_model, 'A11': a11, 'A15_cm': a15 - z * a11,
                                        'A55_cm': a55 - 2 * z * a15 + z * z * a11, 'A15_msl': a15,
                                        'A55_msl': a55}
            out['spars'][s] = rec
            marks.append((s, R, p.draft, p.mass + payload))
        png = plot_design_space(designs, os.path.join(d, 'fig1_design_space.png'), marks, ds['target_C55'])
        out['figures'] = {'fig1': _rel(chain, png)}
        return out
    inputs = {'files': _files(spars), 'variants': variants,
              'added_mass_sets': {v: _files([], v).get('added_mass_set') for v in variants}}
    return chain.run('design', inputs, fn)


def _linear_model(spar: str, wind: float, added_mass: str):
    from fwt_controller.baseline import BaselineController, load_controller_params
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_sim.turbine import load_turbine
    from .linear import linearize
    t = load_turbine(TURBINE)
    model = build_model(t, load_platform(spar, t, added_mass))
    ctl = BaselineController(load_controller_params(resolve_named(CONTROLLER, 'controller', 'controller')))
    return model, ctl, linearize(model, ctl, wind)


def stage_linear(chain: Chain, variant: str) -> dict:
    """Fig. 4, 6, 7, Table 2 (open loop), RHP zeros and the stability boundary of both schedules."""
    import control
    from .freqplot import bode_wind_to_tower_top, combi_poles, pole_zero_map
    from .linear import closed_loop, combi_track, lin_modes, stability_boundary, surge_pole
    from .plots import plot_boundaries
    c = chain.cfg
    lc = c['linear']

    def fn(d):
        out = {'wind': c['wind'], 'spars': {}}
        systems, bounds = [], {}
        for s in c['spars']:
            model, ctl, lin = _linear_model(s, c['wind'], variant)
            tk = ctl.params.gain_corner_pitch
            modes = {m.name: {'omega': m.omega, 'zeta': m.zeta, 'eigenvalue': _c(m.eigenvalue)}
                     for m in reversed(lin_modes(lin))}        # the lowest of a name wins
            loop = control.zeros(lin.ss(['blade_pitch'], ['rotor_speed']))
            gz = control.zeros(lin.ss(['wind'], ['tower_top_abs']))
            rec = {'variant': model.variant, 'pitch0': lin.op.blade_pitch, 'rotor_speed0': lin.op.rotor_speed,
                   'modes': modes, 'tower_fixed_base_omega': model.tower_fixed_base_omega,
                   'loop_zeros': [_c(z) for z in loop if abs(z) < 1e3],
                   'rhp_zeros': [_c(z) for z in loop if z.real > 1e-9 and abs(z) < 1e3],
                   'wind_zeros': [_c(z) for z in gz if abs(z) < 1e3],
                   'wind_rhp_zeros': [_c(z) for z in gz if z.real > 1e-9 and abs(z) < 1e3],
                   'dP_dtheta': lin.op.rotor_speed * model.param('J_r') * lin.B[lin.rotor_speed_index, 1],
                   'theta_K': tk, 'boundary': {}}
            for sched in ('paper', 'discon'):
                rec['boundary'][sched] = [[t, k] for t, k in stability_boundary(lin, lc['Ti'], tk,
                                                                                 schedule=sched)]
            # the surge pole (issue 8 §2): open loop and with the controller file's (OC3) gains closed
            ref = (ctl.params.KP, ctl.params.KP / ctl.params.KI)
            rec['surge_pole'] = {'open_loop': _c(surge_pole(lin))}
            for sched in ('paper', 'discon'):
                rec['surge_pole'][f'oc3_{sched}'] = _c(surge_pole(lin, closed_loop(lin, *ref, tk, sched)[0]))
            bounds[s] = rec['boundary']
            # Fig. 6: closed-loop poles over k_p at T_i = 10 s (eq. 14 schedule, as the paper)
            kps = np.linspace(lc['fig6_kp'][0], lc['fig6_kp'][1], lc['fig6_count'])
            track = {'kp': kps.tolist(), 'surge': [], 'combi': [], 'tower': [], 'rotor_slow': [],
                     'rotor_fast': []}
            pz = {}
            combi = combi_track(lin, kps, lc['fig6_Ti'], tk, 'paper')
            for kp, lam_c in zip(kps, combi):
                A, _, _ = closed_loop(lin, kp, lc['fig6_Ti'], tk, 'paper')
                pz[float(kp)] = np.linalg.eigvals(A)
                ms = lin_modes(lin, A)
                byname = {}
                for m in ms:
                    byname.setdefault(m.name, []).append(m.eigenvalue)
                track['surge'].append(_c(byname['surge'][0]))
                track['tower'].append(_c(byname['tower'][0]))
                track['combi'].append(_c(lam_c))
                reals = sorted((e.real for n in ('rotor', 'real', 'integrator') for e in byname.get(n, [])
                                if abs(e.imag) < 1e-9), reverse=True)
                track['rotor_slow'].append(reals[0] if reals else math.nan)
                track['rotor_fast'].append(reals[-1] if reals else math.nan)
            rec['fig6'] = track
            # Fig. 7: the combi pole near the imaginary axis, k_p from 0.8 to 1.2 x the boundary
            curves, f7 = [], {}
            for Ti, kc in rec['boundary']['paper']:
                if not math.isfinite(kc):
                    continue
                ks = np.linspace(0.8 * kc, 1.2 * kc, 9)
                poles = list(combi_track(lin, ks, Ti, tk, 'paper'))
                curves.append((Ti, poles))
                f7[repr(Ti)] = {'kp': ks.tolist(), 'poles': [_c(p) for p in poles]}
            rec['fig7'] = f7
            out['spars'][s] = rec
            systems.append((s, lin.ss(['wind'], ['tower_top_abs'])))
            if s == c['spars'][0]:
                zeros = control.zeros(lin.ss(['blade_pitch'], ['rotor_speed']))
                f6 = pole_zero_map(pz, zeros, os.path.join(d, f'fig6_pzmap_{s}.png'),
                                   f'{s} ({variant}): closed-loop poles, $k_p$ = {kps[0]:g}...{kps[-1]:g} s, '
                                   f'$T_i$ = {lc["fig6_Ti"]:g} s (Fig. 6)')
                f7p = combi_poles(curves, os.path.join(d, f'fig7_combi_{s}.png'),
                                  f'{s} ({variant}): combi pole over $k_p$ = 0.8...1.2 x boundary (Fig. 7)')
        if variant == 'platform':
            # OC3-Hywind, for which the OC3 gains were made (its own WAMIT added mass: a reference, not one
            # of the compared spars, so it keeps its file's variant)
            _, _, lo = _linear_model('oc3_hywind', c['wind'], 'platform')
            cm = [m for m in lin_modes(lo) if m.name == 'combi'][0]
            out['oc3'] = {'combi': {'omega': cm.omega, 'zeta': cm.zeta}}
        f4 = bode_wind_to_tower_top(systems, os.path.join(d, 'fig4_bode.png'))
        label = {'platform': 'strip theory', 'strip_theory': 'strip theory', 'table1': 'Table 1 added mass'}
        fb = plot_boundaries(bounds, os.path.join(d, 'stability_boundary.png'),
                             f'Linear stability boundary at {c["wind"]:g} m/s ({label.get(variant, variant)})')
        out['figures'] = {'fig4': _rel(chain, f4), 'fig6': _rel(chain, f6), 'fig7': _rel(chain, f7p),
                          'boundary': _rel(chain, fb)}
        return out
    files = _files(c['spars'] + (['oc3_hywind'] if variant == 'platform' else []), variant)
    inputs = {'files': files, 'variant': variant, 'wind': c['wind'], 'linear': lc}
    return chain.run(f'linear-{variant}', inputs, fn)


def optimize_config(chain: Chain, variant: str, d: str | None = None) -> dict:
    """The validated sweep config of the optimize stage (the study file with the paper's and, for
    --quick, the quick overrides, the variant and the stage's own output paths)."""
    from .sweep_config import load_config
    c = chain.cfg
    over = _merge(c['optimize']['overrides'], c['quick']['optimize'] if chain.quick else {})
    over = _merge(over, {'spars': c['spars'], 'variant': {'added_mass': variant},
                         'gust': c['quick']['gust'] if chain.quick else {}})
    if d is not None:
        over = _merge(over, {'output': os.path.join(d, 'optimize.csv'),
                             'results': os.path.join(d, 'optimal_gains.json')})
    return load_config(c['optimize']['study'], over)


def _sweep_inputs(cfg: dict) -> dict:
    return {k: v for k, v in cfg.items() if k not in ('output', 'results', '_source', 'gust', 'description')}


def stage_optimize(chain: Chain, variant: str) -> dict:
    """Fig. 8: the gain sweep, its results file and the optima of every candidate set."""
    from . import gains_file
    from . import optimum, seed_spread, sweep_file, sweep_plots, sweep_run

    def fn(d):
        cfg = optimize_config(chain, variant, d)
        res = sweep_run.sweep(cfg, cfg['output'], workers=chain.workers, progress=chain.progress)
        rows = [r for r in res.rows if r['spar'] in cfg['spars']]
        if res.total - len({sweep_file.task_key(r) for r in rows}) > 0:
            raise RuntimeError('the sweep is incomplete')
        path = gains_file.write_from_sweep(cfg, res, cfg['results'])
        with open(path) as fh:
            doc = json.load(fh)
        png = sweep_plots.plot_cost_surface(rows, os.path.join(d, 'fig8_cost.png'), cfg, res.grids)
        summ = optimum.summarize(rows)
        ref_gains = (doc['reference']['kp'], doc['reference']['Ti'])
        beyond = {}
        for s, g in res.grids.items():
            crit = {t: k for t, k in g.boundary}            # the sweep's schedule (discon) at the Ti axis
            pts = [p for p in summ[s] if p['Ti'] in crit and p['kp'] > crit[p['Ti']] * (1 + 1e-6)]
            best = min((p for p in pts if math.isfinite(p['J'])), key=lambda p: p['J'], default=None)
            ref = next((p for p in summ[s] if (p['kp'], p['Ti']) == ref_gains), None)
            beyond[s] = {'schedule': cfg['grid']['schedule'], 'points': len(pts),
                         'stopped': sum(p['stopped'] for p in pts),
                         'J_min': min((p['J'] for p in pts), default=None),
                         'J_max': max((p['J'] for p in pts if math.isfinite(p['J'])), default=None),
                         # the platform motion past the boundary (fwt_compose.motion_metrics): runs in a limit
                         # cycle of all runs there, the largest seed-mean pitch std and oscillation half-amplitude
                         'runs': sum(p['n_seeds'] for p in pts),
                         'limit_cycles': sum(p.get('limit_cycles', 0) for p in pts),
                         'pitch_std_max': max((p['platform_pitch_std'] for p in pts), default=None),
                         'amplitude_max': max((p['limit_cycle_amplitude'] for p in pts), default=None),
                         'best': None if best is None else {k: best[k] for k in (
                             'kp', 'Ti', 'J', 'limit_cycles', 'n_seeds', 'platform_pitch_std')},
                         # the best point past the boundary against the OC3 gains, paired over the same seeds
                         'best_vs_reference': (None if best is None or ref is None else
                                               seed_spread.paired(best['J_seeds'], ref['J_seeds']))}
        return {'results_file': _rel(chain, path), 'doc': doc, 'runs': res.total, 'sweep_wall_time': res.wall_time,
                'computed': res.computed, 'beyond_boundary': beyond, 'figures': {'fig8': _rel(chain, png)}}
    cfg = optimize_config(chain, variant)
    inputs = {'files': _files(cfg['spars'], variant), 'sweep': _sweep_inputs(cfg),
              'study_file': provenance.file_record(cfg['_source'])['sha256']}
    return chain.run(f'optimize-{variant}', inputs, fn)


def stage_table2(chain: Chain, variant: str, optimized: dict) -> dict:
    """Table 2: open-loop combi mode beside the closed-loop drivetrain of each optimum; and the gains that
    the paper's Table 2 implies on fwt's linear model."""
    from fwt_controller.gains import pole_placement_gains
    from .gains_file import SETS
    from .linear import closed_loop, lin_modes, schedule_factor, surge_pole
    from .paper_data import value
    from .table2 import drivetrain
    c = chain.cfg
    doc = optimized['doc']

    def fn(d):
        out = {'spars': {}}
        for s in c['spars']:
            model, ctl, lin = _linear_model(s, c['wind'], variant)
            tk = ctl.params.gain_corner_pitch
            rec = {'sets': {}}
            for name in SETS:
                p = doc['optimal'][s].get(name)
                if p is None:
                    continue
                e = {'kp': p['kp'], 'Ti': p['Ti']}
                for sched in ('paper', 'discon'):
                    e[f'drivetrain_{sched}'] = drivetrain(lin, p['kp'], p['Ti'], tk, sched)
                    A, _, _ = closed_loop(lin, p['kp'], p['Ti'], tk, sched)
                    cm = [m for m in lin_modes(lin, A) if m.name == 'combi']
                    e[f'combi_{sched}'] = {'omega': cm[0].omega, 'zeta': cm[0].zeta} if cm else None
                    e[f'surge_{sched}'] = _c(surge_pole(lin, A))
                rec['sets'][name] = e
            # the paper's Table 2 drivetrain (omega, zeta) inverted on fwt's dP/dtheta (eq. 14 schedule)
            w, z = value('table2', 'drivetrain_omega', s), value('table2', 'drivetrain_zeta', s)
            if w is not None:
                b = float(lin.B[lin.rotor_speed_index, 1])
                om = lin.op.rotor_speed
                KP, KI = pole_placement_gains(w, z, b * om, 1.0, om, lin.gearbox_ratio)
                g = schedule_factor(lin.op.blade_pitch, tk, 'paper')
                rec['implied_by_paper'] = {'kp': KP / g, 'Ti': KP / KI, 'zeta_omega': z * w}
            out['spars'][s] = rec
        return out
    inputs = {'files': _files(c['spars'], variant), 'wind': c['wind'], 'optimize': chain.hashes[f'optimize-{variant}'],
              'paper_table2': {k: value('table2', k) for k in ('drivetrain_omega', 'drivetrain_zeta')}}
    return chain.run(f'table2-{variant}', inputs, fn)


def stage_gust(chain: Chain, variant: str, optimized: dict) -> dict:
    """Fig. 9: the EOG with the OC3 gains and with each spar's optimal gains."""
    from .gust import gust_metrics, plot_gust, run_gust
    from .sweep_config import reference_gains

    def fn(d):
        cfg = optimize_config(chain, variant)
        doc = optimized['doc']
        use = doc['use']
        ref = reference_gains(cfg)
        out, runs = {'use': use, 'gust': cfg['gust'], 'spars': {}}, []
        for s in cfg['spars']:
            p = doc['optimal'][s][use]
            rec = {}
            for label, (kp, Ti), is_ref in (('reference', ref, True), ('optimal', (p['kp'], p['Ti']), False)):
                res, over = run_gust(cfg, s, kp, Ti)
                rec[label] = {'kp': kp, 'Ti': Ti, **gust_metrics(res, cfg)}
                runs.append((s, f'{"OC3" if is_ref else "optimal"} kp={kp:.4g}, Ti={Ti:.3g}', res, over, is_ref))
            out['spars'][s] = rec
        png = plot_gust(runs, os.path.join(d, 'fig9_gust.png'), cfg)
        out['figures'] = {'fig9': _rel(chain, png)}
        return out
    cfg = optimize_config(chain, variant)
    inputs = {'files': _files(cfg['spars'], variant), 'gust': cfg['gust'], 'settings': _sweep_inputs(cfg),
              'optimize': chain.hashes[f'optimize-{variant}']}
    return chain.run(f'gust-{variant}', inputs, fn)


def compare_config(chain: Chain, variant: str, d: str | None = None) -> dict:
    from .comparison import load_comparison
    c = chain.cfg
    over = _merge(c['compare']['overrides'], c['quick']['compare'] if chain.quick else {})
    over = _merge(over, {'spars': c['spars'], 'variant': {'added_mass': variant}})
    if d is not None:
        over = _merge(over, {'output': os.path.join(d, 'runs.jsonl'), 'plot': os.path.join(d, 'fig10.png')})
    return load_comparison(c['compare']['study'], over)


def _reference_gains(chain: Chain) -> bool:
    return chain.cfg['quick']['reference_gains'] if chain.quick else chain.cfg['compare']['reference_gains']


def stage_compare(chain: Chain, variant: str, optimized: dict) -> dict:
    """Table 3 / Fig. 10: each spar with its own optimal gains (and, for contrast, the OC3 gains)."""
    from .comparison import compare, paired_differences, plot_comparison, ranking, resolve_gains, summarize
    from .paper_data import value

    def fn(d):
        cfg = compare_config(chain, variant, d)
        path = os.path.join(chain.out, optimized['results_file'])
        own, label = resolve_gains(cfg, path)
        # the report names files relative to the output folder (which may be moved or shared)
        label = label.replace(path, optimized['results_file'])
        out = {'gains_source': label, 'models': cfg['models'], 'seeds': cfg['seeds'],
               'duration': cfg['duration'], 'sea_states': cfg['sea_states'], 'runs': {}}
        sets = {'own': own}
        if _reference_gains(chain):
            sets['reference'] = resolve_gains(cfg, 'reference')[0]
        for name, gains in sets.items():
            # the contrast with the OC3 gains runs the primary model only (the costly 1-h runs)
            c = cfg if name == 'own' else {**cfg, 'models': cfg['models'][:1]}
            res = compare(c, gains, cfg['output'], workers=chain.workers, progress=chain.progress)
            summ = summarize(res['records'])
            out['runs'][name] = {'summary': summ, 'ranking': {m: ranking(sm) for m, sm in summ.items()},
                                 'gains': {s: list(g) for s, g in gains.items()}, 'count': len(res['records']),
                                 # the first spar against each other, paired over the same cases and seeds
                                 'paired': {m: paired_differences(res['records'], m, cfg['spars'][0])
                                            for m in summ}}
        png = plot_comparison(out['runs']['own']['summary'], cfg['plot'],
                              {'rotor_speed_var': value('fig10', 'rotor_speed_var_axis')[1],
                               'del': value('fig10', 'del_axis')[1]})
        out['figures'] = {'fig10': _rel(chain, png)}
        out['equivalent_frequency'] = cfg['equivalent_frequency']
        out['wohler_exponent'] = cfg['wohler_exponent']
        return out
    cfg = compare_config(chain, variant)
    inputs = {'files': _files(cfg['spars'], variant),
              'study': {k: v for k, v in cfg.items() if k not in ('output', 'plot', 'source', 'description')},
              'reference_gains': _reference_gains(chain),
              'optimize': chain.hashes[f'optimize-{variant}']}
    return chain.run(f'compare-{variant}', inputs, fn)


def _codesign_on(chain: Chain) -> bool:
    """The co-design stage runs in the full chain (if enabled) and in the quick one only if quick.codesign."""
    c = chain.cfg.get('codesign') or {}
    return bool(c.get('enabled', False)) and (not chain.quick or chain.cfg['quick'].get('codesign', False))


def codesign_config(chain: Chain) -> dict:
    from .codesign_problem import load_codesign
    c = chain.cfg['codesign']
    return load_codesign(c['study'], c['overrides'])


def stage_codesign(chain: Chain) -> dict:
    """Beyond the paper (issue 19): the co-design front, the paper's spars on it, the re-evaluation with the second
    model (fwt_studies.codesign); the stage keeps the front, the spars and the figures, codesign.json the rest."""
    from . import codesign
    from .codesign_plots import plot_front
    from .codesign_problem import input_files

    def fn(d):
        cfg = codesign_config(chain)
        res = codesign.run(cfg, d, workers=chain.workers, progress=chain.progress)
        return codesign.stage_data(res, plot_front(res, d), lambda p: _rel(chain, p))
    cfg = codesign_config(chain)
    files = input_files(cfg)
    files.pop('study', None)
    inputs = {'files': files, 'study': {k: v for k, v in cfg.items() if k not in ('output', '_source', 'description')}}
    return chain.run('codesign', inputs, fn)


# ------------------------------------------------------------------------------------ the chain

def run_chain(cfg: dict, out_dir: str, quick: bool = False, workers: int | None = None,
              progress: bool = True, force: bool = False) -> dict:
    """Every stage of the chain; returns {'stages': {name: data}, 'log': [...], 'wall_time': s, ...}."""
    chain = Chain(cfg, out_dir, quick, workers, progress, force)
    vs = cfg['variants']
    codesign_on = _codesign_on(chain)
    chain.n_stages = 1 + 4 * len(vs) + len(cfg['compare']['variants']) + int(codesign_on)
    t0 = time.perf_counter()
    st = {'design': stage_design(chain)}
    for v in vs:
        st[f'linear-{v}'] = stage_linear(chain, v)
    for v in vs:
        st[f'optimize-{v}'] = stage_optimize(chain, v)
        st[f'table2-{v}'] = stage_table2(chain, v, st[f'optimize-{v}'])
        st[f'gust-{v}'] = stage_gust(chain, v, st[f'optimize-{v}'])
    for v in cfg['compare']['variants']:
        st[f'compare-{v}'] = stage_compare(chain, v, st[f'optimize-{v}'])
    if codesign_on:
        st['codesign'] = stage_codesign(chain)
    return {'stages': st, 'log': chain.log, 'hashes': chain.hashes, 'wall_time': time.perf_counter() - t0,
            'quick': quick, 'variants': vs, 'spars': cfg['spars'], 'out': chain.out,
            'config': provenance.file_record(cfg['_source']), 'written_by': provenance.code_record()}
