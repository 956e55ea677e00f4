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


def test_normalized_and_unnormalized_del_by_hand():
    """The load history 0, 8, 2, 6, 0 counted by hand after ASTM E1049: the inner excursion 2 -> 6 is
    one full cycle of range 4, the outer 0 -> 8 -> 0 two half cycles of range 8, so
    Σ n_i S_i^4 = 4⁴ + 2 · ½ · 8⁴ = 4352.  Unnormalized: 4352^(1/4); normalized over 10 s at 1 Hz
    (N_eq = 10): (4352/10)^(1/4).  Small integers: exact to the last bits, so 1e-12."""
    from fwt_studies.fatigue import both_dels, damage_sum, unnormalized_del
    x = [0.0, 8.0, 2.0, 6.0, 0.0]
    assert damage_sum(x, 4.0) == 4352.0
    assert unnormalized_del(x, 4.0) == pytest.approx(4352.0 ** 0.25, rel=1e-12)
    d = both_dels(x, duration=10.0, m=4.0, equivalent_frequency=1.0)
    assert d['del_unnormalized'] == pytest.approx(4352.0 ** 0.25, rel=1e-12)
    assert d['del'] == pytest.approx(435.2 ** 0.25, rel=1e-12)
    assert d['n_eq'] == 10.0 and d['m'] == 4.0
    assert damage_equivalent_load(x, 10.0, 4.0) == d['del']
    # the two differ by N_eq^(1/m) whatever the history: 1 h at 1 Hz is a factor 3600^(1/4) = 7.746
    # (why the paper's ~3e8 N m axis matches the unnormalized sum, docs/model.md §5)
    h = both_dels(np.sin(np.linspace(0, 40, 4001)) * 1e7, duration=3600.0, m=4.0)
    assert h['del_unnormalized'] / h['del'] == pytest.approx(3600.0 ** 0.25, rel=1e-12)
