"""Composite Simpson's rule on sampled data (numpy only).

The tower and hull section integrals (fwt_sim/tower.py, fwt_sim/platform.py) need nothing more, and
``scipy.integrate`` costs 0.3-0.5 s to import (it pulls scipy.special, optimize and sparse) in every
``fwt simulate``. The arithmetic is that of ``scipy.integrate.simpson`` (scipy 1.11-1.16,
``_basic_simpson`` with sample points) for an odd number of samples, operation for operation, so the
results are the same floats (test/test_quadrature.py compares them).
"""
from __future__ import annotations

import numpy as np


def simpson(y, x) -> float:
    """∫ y dx over the samples (x_i, y_i), i = 0 .. N − 1, N odd (an even number of intervals, any
    spacing); units: those of y times those of x."""
    y = np.asarray(y, dtype=float)
    x = np.asarray(x, dtype=float)
    if y.ndim != 1 or x.shape != y.shape or y.size < 3 or y.size % 2 == 0:
        raise ValueError(f'simpson needs an odd number (>= 3) of 1-D samples, got y {y.shape}, x {x.shape}')
    h = np.diff(x)
    h0 = h[0::2]
    h1 = h[1::2]
    hsum = h0 + h1
    hprod = h0 * h1
    h0divh1 = np.true_divide(h0, h1, out=np.zeros_like(h0), where=h1 != 0)
    tmp = hsum / 6.0 * (y[0:-2:2] * (2.0 - np.true_divide(1.0, h0divh1, out=np.zeros_like(h0divh1),
                                                          where=h0divh1 != 0))
                        + y[1:-1:2] * (hsum * np.true_divide(hsum, hprod, out=np.zeros_like(hsum),
                                                             where=hprod != 0))
                        + y[2::2] * (2.0 - h0divh1))
    return float(np.sum(tmp))
