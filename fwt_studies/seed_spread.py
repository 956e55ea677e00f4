"""Whether a difference between two designs counts: the paired difference over the same seeds (issue 19).

Two gain pairs (or two spars) run with the same turbulence and wave seeds see the same disturbance, so their
difference per seed d_i = a_i − b_i has far less spread than either; the difference counts only when its mean
exceeds twice its standard error,

    mean(d) = Σ d_i / n,   SE = s_d / √n  with s_d the sample standard deviation (n − 1),   |mean(d)| > 2 SE,

(about a 95 % two-sided test for a normal mean; with a handful of seeds a t-test would ask for more, the report
gives n beside every verdict). One pair (n = 1) has no spread: nothing counts.
"""
from __future__ import annotations

import math

#: a difference counts when |mean| exceeds this many standard errors
SIGMAS = 2.0


def paired(a: dict, b: dict) -> dict:
    """{n, mean, se, counts} of the paired difference a − b over the keys (seeds, or (case, seed)) both have
    with finite values. counts: n >= 2 and |mean| > SIGMAS · se (se = 0 with a nonzero mean counts)."""
    keys = [k for k in a if k in b and a[k] is not None and b[k] is not None
            and math.isfinite(a[k]) and math.isfinite(b[k])]
    d = [float(a[k]) - float(b[k]) for k in keys]
    n = len(d)
    if n == 0:
        return {'n': 0, 'mean': math.nan, 'se': math.nan, 'counts': False}
    mean = math.fsum(d) / n
    if n < 2:
        return {'n': n, 'mean': mean, 'se': math.nan, 'counts': False}
    s = math.sqrt(math.fsum((x - mean) ** 2 for x in d) / (n - 1))
    se = s / math.sqrt(n)
    return {'n': n, 'mean': mean, 'se': se, 'counts': abs(mean) > SIGMAS * se}


def lower(a: dict, b: dict) -> bool:
    """Whether a is lower than b by a difference that counts (paired, over the same seeds)."""
    p = paired(a, b)
    return p['counts'] and p['mean'] < 0


def text(p: dict, scale: float = 1.0, fmt: str = '.3g') -> str:
    """'−0.012 ± 0.004 (n = 3, counts)': the mean paired difference ± its standard error."""
    if p['n'] == 0:
        return 'no common seeds'
    se = '—' if not math.isfinite(p['se']) else f'{p["se"] * scale:{fmt}}'
    return (f'{p["mean"] * scale:+{fmt}} ± {se} (n = {p["n"]}, '
            + ('counts' if p['counts'] else 'within 2 SE' if p['n'] >= 2 else 'one seed: no spread') + ')')
