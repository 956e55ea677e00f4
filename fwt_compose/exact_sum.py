"""Exactly rounded sums in compiled code: the statistics of fwt_compose.batch and fwt_compose.motion_metrics
have one correct value whatever the summation order, so a batch and a run alone give the same bits."""
from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def fsum(x):
    """Exactly rounded sum of the finite floats x (CPython's math.fsum: Shewchuk's partials, then the
    half-even correction across partials), so the same bits as math.fsum(x.tolist()). A non-finite sum gives
    the plain sum (inf or nan), where math.fsum would raise or return it."""
    p = np.empty(64)        # non-overlapping partials of doubles: at most about 2098 / 53 + 1 = 41
    n = 0
    for t in range(x.shape[0]):
        v = x[t]
        if not math.isfinite(v):
            return np.sum(x)
        i = 0
        for j in range(n):
            y = p[j]
            if abs(v) < abs(y):
                v, y = y, v
            hi = v + y
            lo = y - (hi - v)
            if lo != 0.0:
                p[i] = lo
                i += 1
            v = hi
        n = i
        if v != 0.0:
            if not math.isfinite(v):
                return np.sum(x)            # intermediate overflow
            p[n] = v
            n += 1
    hi = 0.0
    if n > 0:
        n -= 1
        hi = p[n]
        lo = 0.0
        while n > 0:
            v = hi
            n -= 1
            y = p[n]
            hi = v + y
            lo = y - (hi - v)
            if lo != 0.0:
                break
        if n > 0 and ((lo < 0.0 and p[n - 1] < 0.0) or (lo > 0.0 and p[n - 1] > 0.0)):
            y = lo * 2.0
            v = hi + y
            if y == v - hi:
                hi = v
    return hi
