"""The optimal gains of a sweep: seed means per gain pair, the candidate sets, the minimum of J in a set."""
from __future__ import annotations

import math

import numpy as np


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
