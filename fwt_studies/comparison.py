"""Comparison of the spars under turbulent wind and irregular waves (paper Fig. 10, Table 3).

For every model (``models``: the 4-DOF model today; the 9-DOF one of issue 9 is a config change), platform,
sea state of Table 3 (wind speed with its Hs and Tp) and seed, a nonlinear simulation with rotor-effective
IEC turbulence and a JONSWAP sea, each spar with its OWN gains: by default its optimal gains from the
results file of ``fwt optimize`` (fwt_studies.gains_file), checked against this study's variant and input
files.  Each run gives the rotor-speed variance σ²(φ̇) and, per load channel, the tower-base damage-
equivalent load both normalized (1 Hz, m = 4) and unnormalized (fwt_studies.fatigue); a platform's value
is the mean over all its runs, as the paper does.  Every platform sees the same wind and waves for a
given seed.

The runs are appended, one JSON line each, to a run log (``output``) whose first line records the
settings; each run is keyed by its model, spar, case, seed and gains.  A rerun with the same settings
computes only the runs not in the log (other gains are new runs), a rerun with other settings is refused.
"""
from __future__ import annotations

import json
import math
import os
import sys

import numpy as np

from fwt_config.schema import ConfigError, Field, check_named, load_mapping, resolve_named, validate
from fwt_sim.variant import MODELS, validate_variant

from .fatigue import both_dels, check_record

_LOG_MAGIC = 'fwt compare-spars runs'


def sea_states_spec(value, source, key, base_dir):
    """A study's ``sea_states``: a non-empty list of {wind m/s, Hs m, Tp s} (Table 3's load cases); the
    spar comparison and the co-design study share it."""
    if not isinstance(value, list) or not value:
        raise ConfigError(f"{source}: key '{key}': expected a non-empty list of {{wind, Hs, Tp}}")
    spec = {'wind': Field('float', 11.5, 25.0, 'm/s'), 'Hs': Field('float', 0.0, 20.0, 'm'),
            'Tp': Field('float', 2.0, 30.0, 's')}
    return [validate(v, spec, source, f'{key}[{i}].', base_dir) for i, v in enumerate(value)]


def _given(value, source, key, base_dir):
    if value in (None, {}):
        return {}
    if not isinstance(value, dict):
        raise ConfigError(f"{source}: key '{key}': expected {{spar: {{kp, Ti}}}}")
    spec = {'kp': Field('float', 1e-5, 1.0, 's'), 'Ti': Field('float', 0.1, 1000.0, 's')}
    return {k: validate(v, spec, source, f'{key}.{k}.', base_dir) for k, v in value.items()}


def _str_list(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of platform names")
    if len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': {value} names a platform twice")
    return value


def _int_list(value, source, key, base_dir):
    if not isinstance(value, list) or not value or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of seeds (integers >= 0)")
    if len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': {value} names a seed twice")
    return value


def _models(value, source, key, base_dir):
    if value is None:
        return None
    if isinstance(value, str):
        value = [value]
    if not isinstance(value, list) or not value or any(v not in MODELS for v in value) \
            or len(set(value)) != len(value):
        raise ConfigError(f"{source}: key '{key}': expected a list of distinct models out of "
                          f"{', '.join(MODELS)} (the models fwt has), got {value!r}")
    return value


def _channels(value, source, key, base_dir):
    from fwt_sim.model import MODEL_CHANNELS
    names = {c[0] for chans in MODEL_CHANNELS.values() for c in chans}
    if value is None:
        return ['tower_base_moment']
    if not isinstance(value, list) or not value or any(not isinstance(v, str) or v not in names for v in value):
        raise ConfigError(f"{source}: key '{key}': expected a list of load channels of the models "
                          f"(e.g. [tower_base_moment, tower_base_moment_ss]), got {value!r}")
    return value


COMPARISON_SPEC = {
    'name': Field('str', default='compare-spars'),
    'description': Field('str', default=''),
    'spars': _str_list,
    'turbulence_class': Field('choice', choices=('A+', 'A', 'B', 'C')),
    'sea_states': sea_states_spec,
    'duration': Field('float', 60.0, 1e5, 's'),
    'transient': Field('float', 0.0, 1e4, 's'),
    'seeds': _int_list,
    'wohler_exponent': Field('float', 1.0, 20.0, '-'),
    'equivalent_frequency': Field('float', 1e-3, 100.0, 'Hz', default=1.0),
    'del_channels': _channels,
    'models': _models,
    'gains': {
        'source': Field('choice', choices=('optimize', 'reference'), default='optimize'),
        'file': Field('str', default=None),
        'optimum': Field('choice', choices=('grid', 'boundary-paper', 'boundary-discon', 'all', 'motion-limit'),
                         default=None),
        'model': Field('choice', choices=MODELS, default='4dof'),
        'given': _given,
    },
    'variant': validate_variant,
    'output': Field('str', default='out/compare_spars.jsonl'),
    'plot': Field('str', default='out/fig10_spars.png'),
}


def load_comparison(path_or_name: str = 'fig10', overrides: dict | None = None) -> dict:
    """Load and validate a comparison study (default: the shipped config/studies/fig10.yaml).

    overrides: nested dict merged into the file before validation (the CLI's --duration, --models, ...).
    """
    path = resolve_named(path_or_name, 'studies', 'comparison')
    raw = load_mapping(path, overrides)
    cfg = validate(raw, COMPARISON_SPEC, path, base_dir=os.path.dirname(os.path.abspath(path)))
    check_named(cfg['spars'], 'platforms', 'platform', path, 'spars')
    check_record(path, overrides, cfg['transient'], cfg['duration'])
    from fwt_controller.baseline import load_controller_params
    from fwt_compose.scenario import SCENARIO_SPEC        # the runs use the scenarios' default controller file
    dt = load_controller_params(resolve_named(SCENARIO_SPEC['controller']['file'].default, 'controller',
                                              'controller')).dt
    from fwt_sim.stepsize import check_whole_steps
    check_whole_steps(cfg['duration'], dt, '--duration' if 'duration' in (overrides or {}) else f"{path}: key 'duration'")
    raw_model = (raw.get('variant') or {}).get('model') if isinstance(raw.get('variant'), dict) else None
    if cfg['models'] is None:
        cfg['models'] = [cfg['variant']['model']]
    elif raw_model is not None and raw_model not in cfg['models']:
        raise ConfigError(f"{path}: key 'variant.model': {raw_model!r} is not in models {cfg['models']}; "
                          f"give the models in one place (models: for several side by side)")
    unknown = [s for s in cfg['gains']['given'] if s not in cfg['spars']]
    if unknown:
        raise ConfigError(f"{path}: key 'gains.given': {', '.join(unknown)} not in spars {cfg['spars']}")
    cfg['source'] = path
    return cfg


# ------------------------------------------------------------------------------------ the gains

def resolve_gains(cfg: dict, spec: str | None = None, optimum: str | None = None) -> tuple[dict, str]:
    """({spar: (kp, Ti)}, where they come from) for this comparison.

    spec: 'reference', a results-file path, or None (the study's gains block: source optimize reads
    gains.file or the optimize study's default results file).  The results file must come from the
    study's added-mass variant and the same platform, turbine and controller files; its model must be
    gains.model (the paper optimizes with the 4-DOF model and compares with its 9-DOF model)."""
    from .gains_file import for_consumer
    g = cfg['gains']
    source = spec or ('reference' if g['source'] == 'reference' else g['file'])
    todo = [s for s in cfg['spars'] if s not in g['given']]
    out, label = {}, 'given in the study file'
    if todo:
        out, label, _ = for_consumer(source, spars=todo, added_mass=cfg['variant']['added_mass'],
                                     model=g['model'], what=f'fwt compare-spars ({cfg["source"]})',
                                     set_name=optimum or g['optimum'])
    out.update({s: (v['kp'], v['Ti']) for s, v in g['given'].items()})
    return {s: out[s] for s in cfg['spars']}, label


# ------------------------------------------------------------------------------------ one run

def _scenario(spar: str, sea: dict, seed: int, cfg: dict, model: str, gains: tuple):
    from fwt_compose.scenario import SCENARIO_SPEC, Scenario
    raw = {'name': f'{spar}_{sea["wind"]:g}_{seed}', 'platform': spar,
           'wind': {'type': 'turbulent', 'mean': sea['wind'], 'class': cfg['turbulence_class'],
                    'seed': int(seed), 'duration': cfg['duration'] + 60.0, 'dt': 0.05},
           'duration': cfg['duration'], 'output': os.devnull,
           'controller': {'gains': {'kp': float(gains[0]), 'Ti': float(gains[1])}},
           'variant': {'model': model, 'added_mass': cfg['variant']['added_mass']}}
    if sea['Hs'] > 0:
        raw['waves'] = {'type': 'jonswap', 'Hs': sea['Hs'], 'Tp': sea['Tp'], 'seed': int(seed)}   # site depth
    return Scenario(validate(raw, SCENARIO_SPEC, '<fwt compare-spars>', base_dir='.'),
                    '<fwt compare-spars>', '.')


def run_case(spar: str, sea: dict, seed: int, cfg: dict, model: str = '4dof',
             gains: tuple | None = None) -> dict:
    """One simulation: its record (SI): rotor_speed_var [(rad/s)²], per DEL channel the normalized
    and unnormalized DEL [N m], n_eq [-], mean_power [W], pitch_std [rad], motion (the platform-motion and
    pitch-duty figures of fwt_compose.motion_metrics).  gains: (kp, Ti), default the controller file's."""
    from fwt_compose.simulate import run
    from .gains_file import reference
    gains = gains or reference('nrel5mw_oc3')
    r = run(_scenario(spar, sea, seed, cfg, model, gains))
    if r.stopped_early:
        raise RuntimeError(f'{spar} ({model}) at {sea["wind"]:g} m/s, seed {seed}: {r.stopped_early}')
    return case_record(r, spar, sea, seed, cfg, model, gains)


def case_record(r, spar: str, sea: dict, seed: int, cfg: dict, model: str, gains: tuple) -> dict:
    """The record of :func:`run_case` from its simulation result ``r`` (fwt_compose.simulate.Result): the
    statistics of the channels after the study's transient."""
    keep = r['time'] >= cfg['transient']
    span = float(r['time'][keep][-1] - r['time'][keep][0])
    rec = {'model': model, 'spar': spar, 'wind': sea['wind'], 'Hs': sea['Hs'], 'Tp': sea['Tp'],
           'seed': int(seed), 'kp': float(gains[0]), 'Ti': float(gains[1]),
           'rotor_speed_var': float(np.var(r['rotor_speed'][keep])),
           'mean_power': float(np.mean(r['gen_power'][keep])), 'pitch_std': float(np.std(r['pitch'][keep])),
           'analysed_duration': span, 'dels': {}}
    from fwt_compose.motion_metrics import motion_metrics
    rec['motion'] = motion_metrics(r, cfg['transient'])      # platform motion, pitch duty (issue 19)
    for ch in cfg['del_channels']:
        if ch not in r.names:
            continue            # a channel of another model (the side-side moment of the 9-DOF model)
        d = both_dels(r[ch][keep], span, cfg['wohler_exponent'], cfg['equivalent_frequency'])
        rec['dels'][ch] = {'del': d['del'], 'del_unnormalized': d['del_unnormalized']}
        rec['n_eq'] = d['n_eq']
    main = rec['dels'][cfg['del_channels'][0]]
    rec['tower_base_del'], rec['tower_base_del_unnormalized'] = main['del'], main['del_unnormalized']
    return rec


def _case_key(model, spar, sea, seed, gains) -> str:
    return json.dumps([model, spar, repr(float(sea['wind'])), repr(float(sea['Hs'])), repr(float(sea['Tp'])),
                       int(seed), repr(float(gains[0])), repr(float(gains[1]))])


def _rec_key(rec: dict) -> str:
    return _case_key(rec['model'], rec['spar'], rec, rec['seed'], (rec['kp'], rec['Ti']))


def cases(cfg: dict) -> list[tuple]:
    """Every (model, spar, sea state, seed) of the study, seed-major (a partial log covers all spars)."""
    return [(m, s, sea, seed) for seed in cfg['seeds'] for m in cfg['models'] for sea in cfg['sea_states']
            for s in cfg['spars']]


#: study modules whose code changes a record (run_case, case_record and the fatigue they call)
_RECORD_MODULES = ('fwt_studies/comparison.py', 'fwt_studies/fatigue.py')


def settings_signature(cfg: dict) -> dict:
    """What changes a run's numbers besides its case and gains (which key each run): stored in the run
    log's first line. With the integration (controller dt, RK4 substeps: the scenario defaults _scenario
    leaves in place) and the hash of the code that computes a record, so a resumed log never mixes runs of
    two step sizes or code versions."""
    from .provenance import plant_files, records_code_hash
    files = plant_files('nrel5mw', cfg['spars'], 'nrel5mw_oc3', cfg['variant']['added_mass'])
    probe = _scenario(cfg['spars'][0], cfg['sea_states'][0], 1, cfg, cfg['models'][0], (0.01, 10.0))
    return {'integration': {'dt': probe.dt, 'substeps': probe.data['substeps']},
            'code_sha256': records_code_hash(_RECORD_MODULES),
            'turbulence_class': cfg['turbulence_class'], 'duration': cfg['duration'],
            'transient': cfg['transient'], 'wohler_exponent': cfg['wohler_exponent'],
            'equivalent_frequency': cfg['equivalent_frequency'], 'del_channels': cfg['del_channels'],
            'added_mass': cfg['variant']['added_mass'],
            'files': {k: ({p: r['sha256'] for p, r in v.items()} if k == 'platforms' else v['sha256'])
                      for k, v in files.items()}}


class RunLog:
    """The append-only run log: line 1 the settings, then one JSON record per finished run, each
    written by one O_APPEND write under an exclusive lock (a killed run leaves whole lines; a torn last
    line is cut on resume)."""

    def __init__(self, path: str, settings: dict):
        from fwt_config.files import open_locked_append
        self.path = os.path.abspath(path)
        self.fd = open_locked_append(path, os.O_RDWR, 'another fwt compare-spars is writing this file; wait for '
                                     'it or give another --out')
        try:
            self.records = self._load(settings)
        except BaseException:
            os.close(self.fd)
            raise

    def _load(self, settings: dict) -> dict:
        with open(self.path, 'rb') as fh:
            data = fh.read()
        if data and not data.endswith(b'\n'):
            data = data[:data.rfind(b'\n') + 1]
            os.ftruncate(self.fd, len(data))
        lines = data.decode('utf-8', errors='replace').splitlines()
        want = json.loads(json.dumps(settings))
        if not lines:
            os.write(self.fd, (json.dumps({_LOG_MAGIC: 1, 'settings': want}, sort_keys=True) + '\n').encode())
            return {}
        try:
            head = json.loads(lines[0])
            assert isinstance(head, dict) and _LOG_MAGIC in head
        except (ValueError, AssertionError, RecursionError):     # RecursionError: nested thousands deep
            raise ConfigError(f'{self.path}: not an fwt compare-spars run log; give another --out') from None
        have = head.get('settings', {})
        if have != want:
            diff = sorted(k for k in set(have) | set(want) if have.get(k) != want.get(k))
            raise ConfigError(f'{self.path}: holds runs made with other settings ({", ".join(diff)}); give '
                              f'another --out or remove the file')
        out = {}
        for line in lines[1:]:
            try:
                rec = json.loads(line)
                out[_rec_key(rec)] = rec
            except (ValueError, KeyError, TypeError, RecursionError):
                continue                # a damaged line: recomputed
        return out

    def append(self, rec: dict) -> None:
        from fwt_config.files import append_all     # full disk, ulimit -f: a torn line is cut on resume
        append_all(self.fd, (json.dumps(rec, sort_keys=True) + '\n').encode(), self.path,
                   'the runs already in the log are kept; the same command resumes')
        self.records[_rec_key(rec)] = rec

    def close(self) -> None:
        os.close(self.fd)


def _worker_init():
    for v in ('OMP_NUM_THREADS', 'OPENBLAS_NUM_THREADS', 'MKL_NUM_THREADS'):
        os.environ.setdefault(v, '1')


def compare(cfg: dict, gains: dict, out: str | None = None, workers: int | None = None,
            progress: bool = False) -> dict:
    """Run (or resume) every case of the study into the run log ``out`` (default: the study's output).
    Returns {'records': [...] in case order, 'computed': n, 'reused': n, 'log': path}."""
    from .progress import Progress
    log = RunLog(out or cfg['output'], settings_signature(cfg))
    todo_all = cases(cfg)
    todo = [c for c in todo_all if _case_key(*c, gains[c[1]]) not in log.records]
    reused = len(todo_all) - len(todo)
    prog = Progress('fwt compare-spars', len(todo_all), reused) if progress else None
    try:
        if workers is None:
            try:
                workers = len(os.sched_getaffinity(0))
            except AttributeError:      # pragma: no cover
                workers = os.cpu_count() or 1
        if workers <= 1 or len(todo) <= 1:
            for m, s, sea, seed in todo:
                log.append(run_case(s, sea, seed, cfg, m, gains[s]))
                if prog:
                    prog.update()
        elif todo:
            import multiprocessing as mp
            from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
            ex = ProcessPoolExecutor(max_workers=min(workers, len(todo)), mp_context=mp.get_context('spawn'),
                                     initializer=_worker_init)
            try:
                pending = {ex.submit(run_case, s, sea, seed, cfg, m, gains[s]) for m, s, sea, seed in todo}
                while pending:
                    done, pending = wait(pending, return_when=FIRST_COMPLETED)
                    for f in done:
                        log.append(f.result())
                        if prog:
                            prog.update()
            except BaseException:
                ex.shutdown(wait=False, cancel_futures=True)
                raise
            ex.shutdown(wait=True)
    finally:
        log.close()
        if prog:
            prog.close()
    recs = [log.records[_case_key(m, s, sea, seed, gains[s])] for m, s, sea, seed in todo_all]
    return {'records': recs, 'computed': len(todo), 'reused': reused, 'log': log.path}


def summarize(records: list[dict]) -> dict:
    """{model: {spar: means over all runs}}: σ²(φ̇) (and its spread over the runs), normalized and
    unnormalized DEL per channel, mean power, the gains and the number of runs (the Fig. 10 values)."""
    by: dict = {}
    for r in records:
        by.setdefault(r['model'], {}).setdefault(r['spar'], []).append(r)
    out = {}
    for model, spars in by.items():
        out[model] = {}
        for s, rs in spars.items():
            d = {'runs': len(rs), 'kp': rs[0]['kp'], 'Ti': rs[0]['Ti'],
                 'rotor_speed_var': float(np.mean([r['rotor_speed_var'] for r in rs])),
                 'rotor_speed_var_std': float(np.std([r['rotor_speed_var'] for r in rs])),
                 'tower_base_del': float(np.mean([r['tower_base_del'] for r in rs])),
                 'tower_base_del_unnormalized': float(np.mean([r['tower_base_del_unnormalized'] for r in rs])),
                 'mean_power': float(np.mean([r['mean_power'] for r in rs])),
                 'n_eq': float(np.mean([r['n_eq'] for r in rs])),
                 'dels': {ch: {k: float(np.mean([r['dels'][ch][k] for r in rs]))
                               for k in ('del', 'del_unnormalized')} for ch in rs[0]['dels']}}
            if all('motion' in r for r in rs):
                d['platform_pitch_std'] = float(np.mean([r['motion']['platform_pitch_std'] for r in rs]))
                d['platform_pitch_max'] = float(np.max([r['motion']['platform_pitch_max'] for r in rs]))
                d['limit_cycles'] = int(sum(r['motion']['limit_cycle'] for r in rs))
                d['pitch_travel_per_hour'] = float(np.mean([r['motion']['pitch_travel_per_hour'] for r in rs]))
            if 'tower_base_moment_ss' in d['dels']:
                d['tower_base_del_ss'] = d['dels']['tower_base_moment_ss']['del']
                d['tower_base_del_ss_unnormalized'] = d['dels']['tower_base_moment_ss']['del_unnormalized']
            out[model][s] = d
    return out


def paired_differences(records: list[dict], model: str, first: str) -> dict:
    """{quantity: {spar: paired difference}} of the spar ``first`` minus every other spar of ``model``'s records,
    over the (sea state, seed) cases both ran (the same wind and waves): σ²(φ̇) and the unnormalized tower-base DEL
    (fwt_studies.seed_spread.paired; mean < 0 and counts: ``first`` is lower by more than 2 standard errors)."""
    from .seed_spread import paired
    per: dict = {}
    for r in records:
        if r['model'] == model:
            per.setdefault(r['spar'], {})[(r['wind'], r['Hs'], r['Tp'], r['seed'])] = r
    out = {}
    for q in ('rotor_speed_var', 'tower_base_del_unnormalized'):
        a = {k: r[q] for k, r in per.get(first, {}).items()}
        out[q] = {s: paired(a, {k: r[q] for k, r in rs.items()}) for s, rs in per.items() if s != first}
    return out


def ranking(summary_model: dict) -> dict:
    """For one model: the spars ordered best-first by σ²(φ̇) and by tower-base DEL, and whether the
    first spar of the list is best in both (the paper's Fig. 10 claim for spar 1)."""
    names = list(summary_model)
    by_var = sorted(names, key=lambda s: summary_model[s]['rotor_speed_var'])
    by_del = sorted(names, key=lambda s: summary_model[s]['tower_base_del'])
    return {'by_rotor_speed_var': by_var, 'by_tower_base_del': by_del,
            'first_best_in_both': bool(names) and by_var[0] == names[0] and by_del[0] == names[0]}


def plot_comparison(summary: dict, path: str, paper_axes: dict | None = None) -> str:
    """Fig. 10: per spar, σ²(φ̇) and the tower-base DEL (unnormalized, the paper's axis, and the 1 Hz
    one), one bar per model side by side (4-DOF beside 9-DOF when both ran)."""
    from .plots import _plt, save_figure
    plt = _plt()
    models = list(summary)
    spars = list(dict.fromkeys(s for m in models for s in summary[m]))
    width = 0.8 / max(1, len(models))
    x = np.arange(len(spars))
    colors = ['tab:blue', 'tab:orange', 'tab:green']
    panels = [('rotor_speed_var', 1.0, r'$\sigma^2(\dot\varphi)$ [(rad/s)$^2$]'),
              ('tower_base_del_unnormalized', 1e-8, r'fore-aft DEL $(\sum n_i S_i^m)^{1/m}$ [$10^8$ N m]'),
              ('tower_base_del', 1e-6, 'fore-aft DEL, 1 Hz-normalized [MN m]')]
    if any('tower_base_del_ss_unnormalized' in summary[m].get(s, {}) for m in models for s in spars):
        panels.append(('tower_base_del_ss_unnormalized', 1e-8,
                       r'side-side DEL $(\sum n_i S_i^m)^{1/m}$ [$10^8$ N m]'))
    fig, axes = plt.subplots(1, len(panels), figsize=(4.4 * len(panels), 4))
    for ax, (key, f, label) in zip(axes, panels):
        for i, m in enumerate(models):
            vals = [summary[m].get(s, {}).get(key, math.nan) * f for s in spars]
            ax.bar(x + (i - (len(models) - 1) / 2) * width, vals, width, label=m, color=colors[i % 3])
        ax.set_xticks(x, spars)
        ax.set_ylabel(label)
        ax.grid(True, axis='y', alpha=0.3)
        if len(models) > 1:
            ax.legend(fontsize=8)
    if paper_axes:
        axes[0].axhline(paper_axes.get('rotor_speed_var', math.nan), color='0.5', ls=':', lw=1,
                        label='top of the paper\'s axis')
        axes[1].axhline(paper_axes.get('del', math.nan) * 1e-8, color='0.5', ls=':', lw=1,
                        label='top of the paper\'s axis')
        for ax in axes[:2]:
            ax.legend(fontsize=7)
    fig.suptitle('Spars under turbulent wind and irregular waves, each with its own gains (paper Fig. 10; '
                 + ', '.join(models) + ')')
    return save_figure(fig, path, 110)


def print_summary(summary: dict, gains_label: str, stream=None) -> None:
    stream = stream or sys.stdout
    for model, sm in summary.items():
        print(f'{model} model, mean over all runs of a spar (paper Fig. 10); gains: {gains_label}', file=stream)
        ss = any('tower_base_del_ss' in d for d in sm.values())
        print(f"  {'spar':8s} {'kp [s]':>9} {'Ti [s]':>7} {'σ²(φ̇) [(rad/s)²]':>18} "
              f"{'DEL 1 Hz [MN m]':>16} {'DEL unnorm. [1e8 N m]':>22}"
              + (f" {'side-side DEL 1 Hz / unnorm.':>29}" if ss else '')
              + f" {'power [MW]':>10} {'runs':>5}", file=stream)
        for s, d in sm.items():
            side = (f" {d['tower_base_del_ss'] / 1e6:15.2f} MN m / {d['tower_base_del_ss_unnormalized'] / 1e8:5.3f}"
                    if 'tower_base_del_ss' in d else (' ' * 30 if ss else ''))
            print(f"  {s:8s} {d['kp']:9.5g} {d['Ti']:7.4g} {d['rotor_speed_var']:18.4e} "
                  f"{d['tower_base_del'] / 1e6:16.2f} {d['tower_base_del_unnormalized'] / 1e8:22.3f}{side} "
                  f"{d['mean_power'] / 1e6:10.3f} {d['runs']:5d}", file=stream)
        rk = ranking(sm)
        print(f"  best first: σ²(φ̇) {', '.join(rk['by_rotor_speed_var'])}; DEL {', '.join(rk['by_tower_base_del'])}"
              f" (paper: spar 1 best in both)", file=stream)
