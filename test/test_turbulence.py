"""IEC NTM / Kaimal / rotor-averaged turbulence (fwt_env.turbulence)."""
import numpy as np
import pytest
from scipy import integrate, signal

from fwt_env import turbulence as T
from fwt_env.wind import TurbulentWind

V, CLS, DT, DUR = 16.0, 'A', 0.05, 3600.0
R = 63.0


def exact_gamma(c, radius=R):
    """Independent form of the disc double integral: int exp(-c r) p(r) dr with p the exact
    distance distribution of two uniform points in a disc (Solomon, Geometric Probability)."""
    def p(r):
        u = r / (2 * radius)
        return 4 * r / (np.pi * radius**2) * (np.arccos(u) - u * np.sqrt(1 - u * u))
    pts = [min(2 * radius, k / c) for k in (1, 5, 20, 100)] if c > 0 else None
    return integrate.quad(lambda r: np.exp(-c * r) * p(r), 0, 2 * radius, points=pts,
                          limit=800, epsabs=1e-18, epsrel=1e-13)[0]


def test_ntm_sigma_hand_values():
    # sigma_1 = I_ref (0.75 V + 5.6): 0.16 * 17.6 = 2.816 m/s; exact decimal arithmetic up to rounding
    assert T.ntm_sigma(16.0, 'A') == pytest.approx(2.816, rel=1e-12)
    assert T.ntm_sigma(16.0, 'A+') == pytest.approx(0.18 * 17.6, rel=1e-12)
    assert T.ntm_sigma(10.0, 'C') == pytest.approx(0.12 * 13.1, rel=1e-12)
    assert T.turbulence_scale(90.0) == 42.0 and T.turbulence_scale(50.0) == pytest.approx(35.0)
    with pytest.raises(ValueError, match='A\\+, A, B, C'):
        T.ntm_sigma(16.0, 'D')


def test_kaimal_integrates_to_variance():
    # int_0^inf S_k df = sigma^2 analytically; quad to 1e-10 relative
    sigma, L = 2.816, 8.1 * 42.0
    val = integrate.quad(lambda f: T.kaimal_spectrum(f, V, sigma, L), 0, np.inf,
                         limit=400, epsrel=1e-12)[0]
    assert val == pytest.approx(sigma**2, rel=1e-10)


def test_disc_quadrature_matches_exact_distance_form():
    # Polar-grid quadrature vs the independent 1-D distance-distribution integral over
    # c R = 0 .. 25000 (beyond 10 Hz at 3 m/s).  Convergence study: < 2e-7; assert 1e-6.
    cs = np.array([0.0, 1e-4, 4.23e-3, 1e-2, 5e-2, 0.2, 1.0, 5.0, 20.0, 100.0, 400.0])
    got = T.disc_coherence_factor(cs, R)
    ref = np.array([exact_gamma(c) for c in cs])
    np.testing.assert_allclose(got, ref, rtol=1e-6, atol=0)
    assert got[0] == pytest.approx(1.0, abs=1e-14)   # full coherence: the average is the point value


def test_coherence_factor_limits():
    # gamma decreases monotonically from gamma(0) < 1 (the IEC 0.12 r / L_c term keeps the
    # coherence below 1 even at f = 0) towards the small-eddy limit 2 / (c R)^2.
    f = np.geomspace(1e-4, 10.0, 200)
    g = T.rotor_coherence_factor(f, V, R)
    assert np.all(np.diff(g) < 0)
    c = T.coherence_decay(f[-1], V, 8.1 * 42.0)
    # small-r distance density p(r) = 2 r/R^2 - 4 r^2/(pi R^3) + O(r^4) gives
    # gamma = 2/(cR)^2 - 8/(pi (cR)^3) + O((cR)^-5); at c R = 472 the remainder is ~1e-5 relative
    x = c * R
    assert x == pytest.approx(472.5, abs=0.1)
    assert g[-1] == pytest.approx(2.0 / x**2 - 8.0 / (np.pi * x**3), rel=1e-4)


def test_fast_table_matches_direct_quadrature():
    # spline in log-log over 256 exact points; assert 1e-6 relative (S_eff is used to 1e-3 at best)
    f = np.sort(np.random.default_rng(0).uniform(1 / 3600, 10.0, 1000))
    fast = T._fast_coherence_factor(f, V, R, 90.0)
    direct = T.rotor_coherence_factor(f, V, R)
    np.testing.assert_allclose(fast, direct, rtol=1e-6)


def test_rotor_averaging_factor_16ms_class_A():
    fac = T.rotor_averaging_factor(16.0)
    # sigma_eff^2 by adaptive quad instead of the log-grid trapezoid; 1e-6 relative agreement
    sigma = T.ntm_sigma(V, CLS)
    var = integrate.quad(lambda f: T.rotor_effective_spectrum(f, V, CLS), 0, np.inf,
                         limit=500, epsrel=1e-10)[0]
    assert fac == pytest.approx(np.sqrt(var) / sigma, rel=1e-6)
    # rotor averaging reduces sigma: 0.679 for R = 63 m, Lambda_1 = 42 m (regression value, 1e-4)
    assert fac < 1.0
    assert fac == pytest.approx(0.6791, abs=1e-4)
    # in s = 6 f L / V both Kaimal and IEC coherence are V-free, so the factor is the same at all
    # mean speeds (to rounding, 1e-12)
    assert T.rotor_averaging_factor(8.0) == pytest.approx(fac, rel=1e-12)
    assert T.rotor_averaging_factor(25.0) == pytest.approx(fac, rel=1e-12)
    # a larger rotor averages more
    assert T.rotor_averaging_factor(16.0, rotor_radius=120.0) < fac


@pytest.fixture(scope='module')
def records():
    return {seed: T.generate(V, CLS, DUR, DT, seed) for seed in (1, 2, 3, 4, 5)}


def test_record_mean(records):
    # A Gaussian process would have a 1-h sample-mean std of sqrt(S_eff(0) / (2 T)) = 0.27 m/s;
    # the generator omits the k = 0 bin, so the record mean is exact: assert 1e-9 m/s, the
    # rounding of a 72000-term sum of O(1) values.
    s0 = float(T.rotor_effective_spectrum(0.0, V, CLS))
    assert np.sqrt(s0 / (2 * DUR)) == pytest.approx(0.272, abs=1e-3)
    for t, u in records.values():
        assert t.size == 72000 and t[1] - t[0] == pytest.approx(DT)
        assert abs(u.mean() - V) < 1e-9


def test_record_sigma(records):
    n = 72000
    df = 1.0 / (n * DT)
    f = np.arange(1, n // 2) * df
    s_sum = np.sum(T.rotor_effective_spectrum(f, V, CLS)) * df
    var_eff = T.effective_variance(V, CLS)
    s0 = float(T.rotor_effective_spectrum(0.0, V, CLS))
    for t, u in records.values():
        # Parseval: deterministic amplitudes -> record variance = sum S df; 1e-9 (float sums)
        assert u.var() == pytest.approx(s_sum, rel=1e-9)
        # The record misses the band below df/2 (periods longer than the record): predicted
        # variance deficit S_eff(0) df / 2 = 2.0 % -> sigma 1.0 % low.  With that correction the
        # midpoint rule leaves < 2e-4; assert 1e-3.  Without it, sigma is within 1.5 % of
        # sqrt(int S_eff df).
        assert u.std() == pytest.approx(np.sqrt(var_eff - s0 * df / 2), rel=1e-3)
        assert u.std() == pytest.approx(np.sqrt(var_eff), rel=0.015)
        assert u.std() < T.ntm_sigma(V, CLS)


def test_periodogram_follows_spectrum(records):
    n = 72000
    df = 1.0 / (n * DT)
    t, u = records[1]
    X = np.fft.rfft(u - V)
    pgram = 2.0 * np.abs(X[1:n // 2]) ** 2 * DT / n      # one-sided, (m/s)^2/Hz
    f = np.arange(1, n // 2) * df
    s = T.rotor_effective_spectrum(f, V, CLS)
    # every bin of the raw periodogram carries exactly the design spectrum (1e-8: FFT rounding
    # relative to the smallest bins, which are 1e-9 of the largest)
    np.testing.assert_allclose(pgram, s, rtol=1e-8)
    # Welch (Hann, 205 s segments) is an independent estimator; band ratios per seed within 12 %:
    # Hann leakage on the f^-5/3 slope biases the lowest band by about +7 %, and scatter is
    # 1/sqrt(bins x segments) < 4 % there.
    for seed, (t, u) in records.items():
        fw, P = signal.welch(u - V, fs=1 / DT, nperseg=4096)
        S = T.rotor_effective_spectrum(fw, V, CLS)
        for lo, hi in [(0.01, 0.05), (0.05, 0.2), (0.2, 1.0), (1.0, 5.0)]:
            m = (fw >= lo) & (fw < hi)
            assert P[m].mean() / S[m].mean() == pytest.approx(1.0, abs=0.12), (seed, lo)


def test_seed_reproducibility(records):
    t, u = T.generate(V, CLS, DUR, DT, 1)
    assert np.array_equal(u, records[1][1])                 # bit for bit
    diff = np.abs(records[1][1] - records[2][1]).max()
    assert diff > 1.0                                       # independent records differ by ~sigma
    # any duration and dt, odd sample counts included (no Nyquist bin to drop)
    for dur, dt in [(10.05, 0.05), (123.4, 0.07), (600.0, 0.0125)]:
        t1, u1 = T.generate(V, CLS, dur, dt, 7)
        t2, u2 = T.generate(V, CLS, dur, dt, 7)
        assert np.array_equal(u1, u2)
        assert t1.size == max(2, round(dur / dt)) and abs(u1.mean() - V) < 1e-9


def test_turbulent_wind_input_is_periodic_and_interpolates():
    w = TurbulentWind(16.0, 'A', seed=3, duration=600.0, dt=0.05)
    t, v = T.generate(16.0, 'A', 600.0, 0.05, 3)
    assert np.array_equal(w.speed(t), v)                    # samples reproduced exactly
    period = t.size * 0.05
    # wraps continuously: speed(t + P) = speed(t) (1e-9 for the float modulo of t)
    tq = np.linspace(-50, 650, 777)
    np.testing.assert_allclose(w.speed(tq + period), w.speed(tq), atol=1e-9)
    assert w.speed(period) == pytest.approx(v[0], abs=1e-12)
    assert w.mean == 16.0 and w.speed(np.array([1.0, 2.0])).dtype == np.float64
