"""Damage-equivalent loads."""
import numpy as np
import pytest

from fwt_studies.fatigue import damage_equivalent_load


def test_del_of_a_sine_is_its_range():
    """n full cycles of range 2A give DEL = 2A (n/N_eq)^(1/m); with N_eq = n exactly 2A.
    Rainflow counts the sampled sine's cycles exactly (samples at the peaks), so 1e-12."""
    A, n, fs = 3.0, 50, 40
    t = np.arange(n * fs + 1) / fs
    x = A * np.sin(2 * np.pi * t + np.pi / 2)   # starts and ends on a peak
    assert damage_equivalent_load(x, duration=n, m=4.0) == pytest.approx(2 * A, rel=1e-12)
    # Twice the equivalent cycles: DEL scales with (1/2)^(1/m).
    assert damage_equivalent_load(x, duration=2 * n, m=4.0) == pytest.approx(2 * A * 0.5**0.25,
                                                                             rel=1e-12)


def test_del_weights_large_cycles_with_the_woehler_exponent():
    """One cycle of range 10 and 10 000 of range 1 at m = 4: the big cycle dominates,
    DEL⁴ N = 10⁴ + 10⁴, so DEL = (2·10⁴/N)^(1/4)."""
    small = np.tile([0.0, 1.0], 10000)
    x = np.concatenate([[0.0, 10.0], small, [0.0]])
    N = 20000.0
    assert damage_equivalent_load(x, duration=N, m=4.0) == pytest.approx((2e4 / N) ** 0.25,
                                                                         rel=1e-3)
