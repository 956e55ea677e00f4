"""Regression baselines of ``fwt paper --quick``, as OpenFAST's r-tests: the key numbers of the quick chain
(Table 1, the modes, the boundaries, the optimal gains, the overshoots, the DELs) stored with their
tolerances in test/baselines/paper_quick.yaml.  test/test_paper.py compares a fresh quick run against
them; ``fwt paper --quick --update-baseline`` rewrites the file, and the commit that does so must say in
its message why the numbers moved (docs/results.md).

Every number belongs to a group, and every group has one relative tolerance with its justification in
TOLERANCES below (written into the file beside the numbers).
"""
from __future__ import annotations

import math
import os

import yaml

from fwt_config.schema import ConfigError

_ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BASELINE = os.path.join(_ROOT, 'test', 'baselines', 'paper_quick.yaml')

#: group -> (relative tolerance, why)
TOLERANCES = {
    'table1': (1e-8, 'drafts by brentq with xtol 1e-9 m on ~100 m (1e-11) and closed-form sums: only '
                     'summation order can move them'),
    'modes': (1e-6, 'eigenvalues of central differences with fixed steps h = 1e-6 ... 1e-3: roundoff (1e-16) '
                    'is amplified by at most 1/h = 1e6, i.e. <= 1e-10; 1e-6 leaves 1e4 of margin and catches '
                    'any model change (the effects discussed are >= 0.1 %)'),
    'boundary': (1e-6, 'k_p on the imaginary axis by brentq with xtol 1e-9 s on ~1e-2 s (1e-7); same central '
                       'differences as the modes'),
    'reference_runs': (1e-6, 'statistics of deterministic 300-600 s runs with FIXED gains (the OC3 ones): '
                             'perturbing the wind by 1e-13 moves J, sigmas and the overshoot by <= 5e-13 '
                             '(measured, spar 1), so roundoff from reordered float operations stays below '
                             '1e-9; 1e-6 catches any physical change'),
    'reference_dels': (1e-5, 'rainflow DELs of the fixed-gain runs: as reference_runs, plus the rare split of a '
                             'cycle at a roundoff-level turning point, whose m = 4 weight is negligible'),
    'optimum': (1e-3, 'the optimal gains are points of the grid or of the linear boundary, rounded to 4 '
                      'significant digits: a 1e-10 change of the boundary can flip that rounding by one unit '
                      'of the 4th digit (<= 1e-3 relative); another optimum moves k_p by a grid step (>= 10 %) '
                      'or T_i by >= 30 %, and fails'),
    'optimum_runs': (1e-3, 'J, the overshoot, the drivetrain pole, the variance and the DELs of the optimal '
                           'gains inherit the optimum tolerance (a 1e-3 change of k_p moves them by less)'),
}


#: the platform-motion and pitch-duty figures of an optimum kept in the baseline (fwt_studies.optimum.summarize)
_MOTION_KEYS = ('platform_pitch_std', 'platform_pitch_max_seeds', 'limit_cycles', 'pitch_travel_per_hour')


def key_numbers(chain: dict) -> dict:
    """{group: {key: value}} of a chain run (SI)."""
    st = chain['stages']
    out = {g: {} for g in TOLERANCES}
    d = st['design']['spars']
    for s, x in d.items():
        out['table1'][f'{s}.draft'] = x['draft_hull_model']
        out['table1'][f'{s}.system_mass'] = x['system_mass']
        out['table1'][f'{s}.T55'] = x['T55']
        for v, a in x['added_mass'].items():
            out['table1'][f'{s}.{v}.A11'] = a['A11']
            out['table1'][f'{s}.{v}.A55_cm'] = a['A55_cm']
    for v in chain['variants']:
        for s, x in st[f'linear-{v}']['spars'].items():
            for m in ('surge', 'combi', 'tower'):
                out['modes'][f'{v}.{s}.{m}.omega'] = x['modes'][m]['omega']
                out['modes'][f'{v}.{s}.{m}.zeta'] = x['modes'][m]['zeta']
            z = max((c for c in x['rhp_zeros'] if c[1] > 0), key=lambda c: c[1], default=None)
            if z:
                out['modes'][f'{v}.{s}.rhp_zero.re'], out['modes'][f'{v}.{s}.rhp_zero.im'] = z
            for k, z in (x.get('surge_pole') or {}).items():
                out['modes'][f'{v}.{s}.surge_pole.{k}.re'] = z[0]
            for sched, pts in x['boundary'].items():
                for Ti, kp in pts:
                    if Ti in (pts[0][0], pts[len(pts) // 2][0], pts[-1][0]):
                        out['boundary'][f'{v}.{s}.{sched}.Ti={Ti:g}'] = kp
        doc = st[f'optimize-{v}']['doc']
        for s, sets in doc['optimal'].items():
            for name, p in sets.items():
                out['optimum'][f'{v}.{s}.{name}.kp'] = p['kp']
                out['optimum'][f'{v}.{s}.{name}.Ti'] = p['Ti']
                out['optimum_runs'][f'{v}.{s}.{name}.J'] = p['J']
                for k in _MOTION_KEYS:          # the platform motion and pitch duty of the optima (issue 19)
                    if k in p:
                        out['optimum_runs'][f'{v}.{s}.{name}.{k}'] = p[k]
            r = doc['reference']['per_spar'].get(s)
            if r:
                out['reference_runs'][f'{v}.{s}.oc3.J'] = r['J']
                for k in _MOTION_KEYS:
                    if k in r:
                        out['reference_runs'][f'{v}.{s}.oc3.{k}'] = r[k]
        for s, g in st[f'gust-{v}']['spars'].items():
            out['reference_runs'][f'{v}.{s}.eog.oc3.overshoot'] = g['reference']['overshoot']
            out['optimum_runs'][f'{v}.{s}.eog.optimal.overshoot'] = g['optimal']['overshoot']
        for s, t in st[f'table2-{v}']['spars'].items():
            e = t['sets'][doc['use']]['drivetrain_discon']
            out['optimum_runs'][f'{v}.{s}.drivetrain.omega'] = e['omega']
            out['optimum_runs'][f'{v}.{s}.drivetrain.zeta'] = e['zeta']
    for v in chain['variants']:
        c = st.get(f'compare-{v}')
        if not c:
            continue
        for which, runs in c['runs'].items():
            for m, sm in runs['summary'].items():
                for s, x in sm.items():
                    gv, gd = (('optimum_runs', 'optimum_runs') if which == 'own' else
                              ('reference_runs', 'reference_dels'))
                    k = f'{v}.{m}.{s}.{which}'
                    out[gv][f'{k}.rotor_speed_var'] = x['rotor_speed_var']
                    out[gd][f'{k}.del'] = x['tower_base_del']
                    out[gd][f'{k}.del_unnormalized'] = x['tower_base_del_unnormalized']
                    for ch, dd in x.get('dels', {}).items():
                        if ch != 'tower_base_moment':
                            out[gd][f'{k}.{ch}.del'] = dd['del']
                            out[gd][f'{k}.{ch}.del_unnormalized'] = dd['del_unnormalized']
    return {g: {k: float(v) for k, v in sorted(vals.items())} for g, vals in out.items()}


def read_baseline(path: str = BASELINE) -> dict:
    if not os.path.exists(path):
        raise ConfigError(f'{path}: no baseline; make it with `fwt paper --quick --update-baseline`')
    from fwt_config.schema import load_yaml
    doc = load_yaml(path)               # one-line ConfigError for a binary, directory or broken file
    if not isinstance(doc, dict) or 'values' not in doc or 'tolerances' not in doc:
        raise ConfigError(f'{path}: not a paper baseline (needs tolerances and values)')
    check_baseline(doc, path)
    return doc


#: accepted range of a group's relative tolerance: 0 (exact) to 1 (100 %, beyond which a sign flip passes)
REL_RANGE = (0.0, 1.0)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def check_baseline(doc: dict, path: str) -> None:
    """ConfigError naming the file and key unless every group of ``values`` has a tolerance
    ``tolerances.<group>.rel``, a number in REL_RANGE, and every value is a number (NaN and inf allowed:
    compare() requires them equal)."""
    tol, values = doc.get('tolerances'), doc.get('values')
    for key, v in (('tolerances', tol), ('values', values)):
        if not isinstance(v, dict):
            raise ConfigError(f"{path}: key '{key}': expected a mapping of groups, got {type(v).__name__}")
    lo, hi = REL_RANGE
    for g in sorted(set(values) | set(tol), key=str):
        vals = values.get(g, {})
        if not isinstance(vals, dict):
            raise ConfigError(f"{path}: key 'values.{g}': expected a mapping of key: number, got "
                              f'{type(vals).__name__}')
        for k, v in vals.items():
            if not _is_number(v):
                raise ConfigError(f"{path}: key 'values.{g}.{k}': expected a number, got {v!r}")
        t = tol.get(g)
        if t is None:
            raise ConfigError(f"{path}: key 'tolerances.{g}': missing; every group of values needs a relative "
                              f'tolerance rel in [{lo:g}, {hi:g}] (and why)')
        if not isinstance(t, dict) or 'rel' not in t:
            raise ConfigError(f"{path}: key 'tolerances.{g}.rel': missing; expected a relative tolerance in "
                              f'[{lo:g}, {hi:g}]')
        r = t['rel']
        if not _is_number(r) or not (lo <= r <= hi):      # NaN fails the comparison too
            raise ConfigError(f"{path}: key 'tolerances.{g}.rel': {r!r}; expected a relative tolerance in "
                              f'[{lo:g}, {hi:g}]')


def compare(numbers: dict, baseline: dict) -> list[str]:
    """Every number outside its tolerance, every number missing on either side, as one line each."""
    bad = []
    check_baseline(baseline, 'the paper baseline')     # a missing tolerance is an error, never 0
    tol = baseline['tolerances']
    for g in sorted(set(numbers) | set(baseline['values'])):
        have, want = numbers.get(g, {}), baseline['values'].get(g, {})
        rel = float(tol[g]['rel']) if g in tol else 0.0     # a group only computed: all its keys are reported
        for k in sorted(set(have) | set(want)):
            if k not in have:
                bad.append(f'{g}: {k}: in the baseline ({want[k]!r}) but not computed')
            elif k not in want:
                bad.append(f'{g}: {k}: computed ({have[k]!r}) but not in the baseline')
            else:
                a, b = have[k], float(want[k])
                if not (math.isfinite(a) and math.isfinite(b)):
                    if not (a == b or (math.isnan(a) and math.isnan(b))):
                        bad.append(f'{g}: {k}: {a!r} vs baseline {b!r}')
                    continue
                err = abs(a - b) / max(abs(b), 1e-300)
                if err > rel:
                    bad.append(f'{g}: {k}: {a!r} vs baseline {b!r} (relative {err:.2e} > {rel:g})')
    return bad


def write_baseline(numbers: dict, chain: dict, path: str = BASELINE) -> str:
    from .provenance import write_atomic
    head = ('# Regression baseline of `fwt paper --quick` (issue 8): its key numbers, SI units, each group with\n'
            '# its relative tolerance and why. test/test_paper.py runs the quick chain and compares. A change that\n'
            '# moves a number fails CI unless the same commit updates this file with\n'
            '#     fwt paper --quick --update-baseline\n'
            '# and its commit message says why the numbers moved (docs/results.md).\n')
    doc = {'written_by': chain['written_by'], 'profile': 'quick', 'config': chain['config'],
           'tolerances': {g: {'rel': r, 'why': w} for g, (r, w) in TOLERANCES.items()},
           'values': numbers}
    return write_atomic(path, head + yaml.safe_dump(doc, sort_keys=False, width=110, allow_unicode=True))
