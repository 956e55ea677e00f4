"""The optimal gains of a sweep: seed means per gain pair, the candidate sets, the minimum of J in a set, and the
three optima that fwt optimize reports (issue 19): unconstrained (the set 'all'), on the linear stability boundary
(the paper's candidates, 'boundary-<schedule>') and under the platform-motion limit ('motion-limit': the seed-mean
platform-pitch standard deviation at most the limit and, by default, no seed in a limit cycle; see
fwt_compose.motion_metrics and docs/results.md)."""
from __future__ import annotations

import math

import numpy as np

#: the seed-averaged platform-motion and pitch-duty figures of a point (fwt_studies.sweep_file.MOTION_COLUMNS
#: without the limit_cycle flag, which a point counts as 'limit_cycles': the seeds in a limit cycle)
MOTION_MEANS = ('platform_pitch_std', 'platform_pitch_max', 'limit_cycle_growth', 'limit_cycle_amplitude',
                'platform_pitch_kurtosis', 'pitch_travel_per_hour', 'pitch_rate_limit_fraction',
                'fine_pitch_fraction')
#: the candidate set of the platform-motion-limited optimum
MOTION_SET = 'motion-limit'


def summarize(rows: list[dict]) -> dict:
    """{spar: [point]} with one point per (kp, Ti): seed means of J and the extras, the seed
    spread of J and the number of seeds, J per seed ('J_seeds', {seed: J}, for paired differences), the seed
    means of the motion figures (MOTION_MEANS; platform_pitch_max also as its largest seed value,
    'platform_pitch_max_seeds') and the number of seeds in a limit cycle ('limit_cycles'); a point with a
    stopped run has J = inf."""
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
            p['J_seeds'] = {str(r['seed']): float(r['J']) for r in rs}
            if all('platform_pitch_std' in r for r in rs):
                for c in MOTION_MEANS:
                    p[c] = float(np.mean([r[c] for r in rs]))
                p['platform_pitch_max_seeds'] = float(np.max([r['platform_pitch_max'] for r in rs]))
                p['limit_cycles'] = int(sum(int(r['limit_cycle']) for r in rs))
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


def within_motion_limit(p: dict, limit: dict) -> bool:
    """Whether a point (summarize) meets the platform-motion limit ``limit`` (the sweep config's motion_limit:
    platform_pitch_std, rad, its seed mean at most this; no_limit_cycle: no seed in a limit cycle)."""
    if 'platform_pitch_std' not in p or not math.isfinite(p['platform_pitch_std']):
        return False
    if p['platform_pitch_std'] > limit['platform_pitch_std']:
        return False
    return not (limit['no_limit_cycle'] and p['limit_cycles'] > 0)


def three_optima(rows: list[dict], grids: dict, cfg: dict) -> dict:
    """{candidate set: {spar: point}} of every candidate set (candidate_sets) plus MOTION_SET, the optimum
    among all points within cfg['motion_limit']; a spar none of whose points meets it has no MOTION_SET entry."""
    sets = candidate_sets(grids, cfg)
    out = {name: optimal_gains(rows, cfg['spars'], among=among) for name, among in sets.items()}
    lim = cfg['motion_limit']
    out[MOTION_SET] = optimal_gains(rows, cfg['spars'], where=lambda p: within_motion_limit(p, lim))
    return out


def optimal_gains(rows: list[dict], spars=None, min_seeds: int | None = None,
                  among: dict | None = None, where=None) -> dict:
    """{spar: point} minimising the seed-averaged J over the points with the most seeds;
    among: optional {spar: set of (kp, Ti)} to restrict the candidates (see candidate_sets); where: optional
    predicate on a point (e.g. within_motion_limit)."""
    summ = summarize(rows)
    res = {}
    for spar in spars or summ:
        pts = summ.get(spar, [])
        if among is not None:
            pts = [p for p in pts if (p['kp'], p['Ti']) in among.get(spar, ())]
        if where is not None:
            pts = [p for p in pts if where(p)]
        if not pts:
            continue
        need = min_seeds or max(p['n_seeds'] for p in pts)
        cand = [p for p in pts if p['n_seeds'] >= need and math.isfinite(p['J'])]
        if cand:
            res[spar] = min(cand, key=lambda p: p['J'])
    return res
