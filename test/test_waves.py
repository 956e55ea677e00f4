"""JONSWAP spectrum, dispersion, Airy kinematics and the `waves:` parser (fwt_env.waves)."""
import math

import numpy as np
import pytest
from scipy import integrate

from fwt_env import waves as W
from fwt_config.schema import ConfigError

G = W.G
SRC = 'scen.yaml'


def m0(Hs, Tp, gamma):
    wp = 2 * math.pi / Tp
    f = lambda w: float(W.jonswap(w, Hs, Tp, gamma))
    return (integrate.quad(f, 0, 10 * wp, points=[wp], limit=400, epsrel=1e-12)[0]
            + integrate.quad(f, 10 * wp, np.inf, limit=400)[0])


# ------------------------------------------------------------------ spectrum

def test_default_gamma_rule():
    # DNV-RP-C205 3.5.5.5, r = Tp / sqrt(Hs); hand values, 1e-12
    assert W.default_gamma(4.0, 3.0 * 2.0) == 5.0                      # r = 3.0
    assert W.default_gamma(4.0, 3.6 * 2.0) == 5.0                      # r = 3.6 boundary
    assert W.default_gamma(4.0, 4.0 * 2.0) == pytest.approx(math.exp(5.75 - 4.6), rel=1e-12)
    assert W.default_gamma(4.0, 5.0 * 2.0) == 1.0                      # r = 5 boundary
    assert W.default_gamma(4.3, 13.5) == 1.0                           # paper's 16 m/s sea, r = 6.5
    # the middle branch meets both neighbours (exp(1.61) = 5.003 at 3.6, exp(0) = 1 at 5): 1e-3
    assert math.exp(5.75 - 1.15 * 3.6) == pytest.approx(5.0, rel=1e-3)
    # gamma=None and 'default' select the rule; 1e-15 (same arithmetic)
    w = np.linspace(0.2, 2.0, 7)
    np.testing.assert_allclose(W.jonswap(w, 4.0, 8.0), W.jonswap(w, 4.0, 8.0, 'default'), rtol=1e-15)
    np.testing.assert_allclose(W.jonswap(w, 4.0, 8.0), W.jonswap(w, 4.0, 8.0, math.exp(1.15)),
                               rtol=1e-12)


@pytest.mark.parametrize('Hs, Tp, gamma, tol', [
    (4.3, 13.5, 1.0, 1e-9),     # Pierson-Moskowitz: (5/16) Hs^2 wp^4 int w^-5 e^.. = Hs^2/16 exactly
    (4.3, 13.5, None, 1e-9),    # default rule -> gamma = 1 for this sea
    (4.0, 8.0, 3.3, 1.5e-3),    # A_gamma = 1 - 0.287 ln(gamma) is DNV's fit: +0.12 % at 3.3
    (4.0, 7.0, 5.0, 1.5e-3),    # and < 0.13 % over 1 <= gamma <= 5 (the default rule's range)
])
def test_spectrum_hs(Hs, Tp, gamma, tol):
    assert 4 * math.sqrt(m0(Hs, Tp, gamma)) == pytest.approx(Hs, rel=tol)


@pytest.mark.parametrize('gamma', [1.0, 3.3, 5.0])
def test_spectrum_peak_at_wp(gamma):
    # d/dw [w^-5 exp(-5/4 (wp/w)^4)] = 0 at w = wp and the peak factor is largest there, so the
    # maximum is exactly wp: on a grid of step 1e-5 wp, assert the argmax within one step
    Tp = 10.0
    wp = 2 * math.pi / Tp
    w = wp * np.linspace(0.5, 2.0, 150001)
    s = W.jonswap(w, 3.0, Tp, gamma)
    assert abs(w[np.argmax(s)] - wp) <= 1e-5 * wp
    assert W.jonswap(0.0, 3.0, Tp, gamma) == 0.0


# ------------------------------------------------------------------ dispersion

def test_dispersion_solved_to_1e12():
    omega = np.geomspace(1e-3, 20.0, 400)
    for h in (0.5, 5.0, 20.0, 100.0, 320.0, 5000.0):
        k = W.wave_number(omega, h)
        res = np.abs(G * k * np.tanh(k * h) - omega**2) / omega**2
        assert res.max() < 1e-12, h
    # deep water and shallow-water limits (1e-12; kh = 1e-4 -> tanh x = x (1 - x^2/3) gives 3e-9)
    np.testing.assert_allclose(W.wave_number(omega, math.inf), omega**2 / G, rtol=1e-15)
    h = 10.0
    w_shallow = 1e-4 / h * math.sqrt(G * h)
    assert W.wave_number(w_shallow, h) * h == pytest.approx(1e-4, rel=1e-8)


# ------------------------------------------------------------------ kinematics

def airy(H, T, h, t, z, x=0.0):
    """Textbook Airy solution, written independently of fwt_env.waves."""
    w = 2 * math.pi / T
    if math.isinf(h):
        k = w**2 / G
        ch = sh = np.exp(k * z)
    else:
        k = float(W.wave_number(w, h))
        ch = np.cosh(k * (z + h)) / np.sinh(k * h)
        sh = np.sinh(k * (z + h)) / np.sinh(k * h)
    th = k * x - w * t
    a = H / 2
    return (a * np.cos(th), a * w * ch * np.cos(th), a * w * sh * np.sin(th),
            a * w**2 * ch * np.sin(th), -a * w**2 * sh * np.cos(th))


@pytest.mark.parametrize('h', [8.0, 30.0, 100.0, 320.0, math.inf])
def test_regular_wave_kinematics_equal_airy(h):
    H, T = 2.0, 10.0
    wave = W.RegularWave(H, T, h)
    t = np.linspace(0.0, 37.0, 53)
    depth = 320.0 if math.isinf(h) else h
    z = np.array([0.0, -0.5, -3.0, -0.5 * depth, -depth])
    for x in (0.0, 17.0):
        eta_ref, *kin_ref = airy(H, T, h, t[:, None], z[None, :], x)
        np.testing.assert_allclose(wave.elevation(t, x), eta_ref[:, 0], rtol=0, atol=1e-10)
        for got, ref in zip(wave.kinematics(t, z, x), kin_ref):
            assert got.shape == (t.size, z.size)
            # 1e-10 absolute on O(1) m/s and m/s^2 values
            np.testing.assert_allclose(got, ref, rtol=0, atol=1e-10)


def test_kinematics_zero_above_msl_and_below_seabed():
    wave = W.RegularWave(2.0, 8.0, 50.0)
    u, w, du, dw = wave.kinematics(np.array([1.0, 2.0]), np.array([0.5, 3.0, -60.0]))
    for a in (u, w, du, dw):
        assert np.all(a == 0.0)
    # shapes: scalar t -> shape(z); scalar z -> shape(t)
    assert wave.kinematics(1.0, np.zeros(4))[0].shape == (4,)
    assert wave.kinematics(np.zeros(3), -1.0)[0].shape == (3,)


def test_irregular_field_obeys_linear_theory():
    sea = W.IrregularSea(4.3, 13.5, 320.0, seed=3)
    t = np.linspace(100.0, 160.0, 31)
    z = np.array([-0.1, -10.0, -60.0])
    eps = 1e-3
    u, w, du, dw = sea.kinematics(t, z)
    # continuity du/dx + dw/dz = 0 and the definitions du/dt, dw/dt, checked with central
    # differences of step 1e-3 (truncation ~ (k eps)^2/6 ~ 1e-7 relative on O(1) values; 1e-6)
    up = sea.kinematics(t, z, x=eps)[0]
    um = sea.kinematics(t, z, x=-eps)[0]
    wzp = sea.kinematics(t, z + eps)[1]
    wzm = sea.kinematics(t, z - eps)[1]
    np.testing.assert_allclose((up - um) / (2 * eps) + (wzp - wzm) / (2 * eps), 0.0, atol=1e-6)
    ut = (sea.kinematics(t + eps, z)[0] - sea.kinematics(t - eps, z)[0]) / (2 * eps)
    np.testing.assert_allclose(ut, du, atol=1e-6)
    # kinematic free-surface condition w(0) = d(eta)/dt (linear theory, at z = 0); 1e-6
    w0 = sea.kinematics(t, 0.0)[1]
    eta_t = (sea.elevation(t + eps) - sea.elevation(t - eps)) / (2 * eps)
    np.testing.assert_allclose(w0, eta_t, atol=1e-6)


# ------------------------------------------------------------------ irregular sea

def test_irregular_sea_component_hs():
    # band [wp/2, 5 wp]: the cut tail holds 1.25 (1/5)^4 = 0.2 % of m0, below wp/2 < 1e-7,
    # so sum(a^2/2) should give Hs sqrt(0.998) = 0.999 Hs; random in-bin frequencies scatter
    # the Riemann sum by 3e-4 (1 sigma over 20 seeds); assert 1.5e-3 (5 sigma)
    expected = 4.3 * math.sqrt(1 - 1.25 / 5**4)
    for seed in (1, 2, 3):
        sea = W.IrregularSea(4.3, 13.5, 320.0, seed)
        assert sea.Hs == pytest.approx(expected, rel=1.5e-3)
        assert np.all((sea.omega >= sea.omega_min) & (sea.omega <= sea.omega_max))


def test_irregular_sea_time_series_hs():
    # 1-h record at 0.5 s: 4 std(eta) scatters by 1.2 % (1 sigma, 20 seeds) around Hs; assert 5 %
    t = np.arange(0.0, 3600.0, 0.5)
    for seed in (1, 2, 3):
        eta = W.IrregularSea(4.3, 13.5, 320.0, seed).elevation(t)
        assert 4 * eta.std() == pytest.approx(4.3, rel=0.05)
        assert abs(eta.mean()) < 0.05 * 4.3          # zero-mean process; 1-h mean << Hs


def test_irregular_sea_seeded_and_not_periodic():
    a = W.IrregularSea(4.3, 13.5, 320.0, seed=1)
    b = W.IrregularSea(4.3, 13.5, 320.0, seed=1)
    c = W.IrregularSea(4.3, 13.5, 320.0, seed=2)
    t = np.linspace(0, 600, 1201)
    assert np.array_equal(a.elevation(t), b.elevation(t))             # bit for bit
    assert np.abs(a.elevation(t) - c.elevation(t)).max() > 1.0
    # equal spacing would repeat after 2 pi / d_omega = 30 min; with random in-bin frequencies
    # the record 1800 s later is unrelated: correlation below 0.2 (independent: ~0 +- 0.05)
    dw = (a.omega_max - a.omega_min) / a.n_components
    T_rep = 2 * math.pi / dw
    assert 1500 < T_rep < 2000
    e0, e1 = a.elevation(t), a.elevation(t + T_rep)
    assert abs(np.corrcoef(e0, e1)[0, 1]) < 0.2


# ------------------------------------------------------------------ scenario block

def test_waves_from_config():
    assert isinstance(W.waves_from_config({'type': 'none'}, SRC), W.NoWaves)
    sea = W.waves_from_config({'type': 'jonswap', 'Hs': 4.3, 'Tp': 13.5, 'gamma': 'default',
                               'seed': 1, 'depth': 320}, SRC)
    assert isinstance(sea, W.IrregularSea) and sea.gamma == 1.0 and sea.depth == 320.0
    reg = W.waves_from_config({'type': 'regular', 'H': 2, 'T': 10, 'depth': 320}, SRC)
    assert isinstance(reg, W.RegularWave)
    # H/2 amplitude at t = 0, x = 0; exact
    assert reg.elevation(0.0) == pytest.approx(1.0, abs=1e-15)
    assert np.all(W.NoWaves().kinematics(np.zeros(2), np.zeros(3))[0] == 0)
    # the site's depth is the default; another depth is refused (one sea for waves and hull)
    assert W.waves_from_config({'type': 'regular', 'H': 2, 'T': 10}, SRC, site_depth=200.0).depth == 200.0
    with pytest.raises(ConfigError, match=r"key 'waves.depth': 100 m differs from the water depth 320 m of t.yaml"):
        W.waves_from_config({'type': 'regular', 'H': 2, 'T': 10, 'depth': 100}, SRC, site_depth=320.0,
                            site='t.yaml')
    with pytest.raises(ConfigError, match=r"key 'waves.depth': missing"):
        W.waves_from_config({'type': 'regular', 'H': 2, 'T': 10}, SRC)


@pytest.mark.parametrize('block, key, words', [
    ({'type': 'tsunami'}, 'waves.type', "'none', 'jonswap', 'regular'"),
    ({'type': 'jonswap', 'Hs': 0.0, 'Tp': 10.0}, 'waves.Hs', '(0, 30] m'),
    ({'type': 'jonswap', 'Hs': 4.0, 'Tp': 99.0}, 'waves.Tp', '[1, 40] s'),
    ({'type': 'jonswap', 'Hs': 4.0, 'Tp': 10.0, 'gamma': 9}, 'waves.gamma', '[1, 7]'),
    ({'type': 'jonswap', 'Hs': 4.0, 'Tp': 10.0, 'gamma': 'peaky'}, 'waves.gamma', "'default'"),
    ({'type': 'jonswap', 'Hs': 4.0, 'Tp': 10.0, 'depth': -5}, 'waves.depth', '[1, 10000] m'),
    ({'type': 'jonswap', 'Hs': 4.0, 'Tp': 10.0, 'omega_max': 0.2}, 'waves.omega_max', 'band start'),
    ({'type': 'regular', 'H': 30.0, 'T': 5.0}, 'waves.H', 'breaking limit'),
    ({'type': 'regular', 'H': 2.0}, 'waves.T', 'missing'),
])
def test_waves_config_errors(block, key, words):
    with pytest.raises(ConfigError) as e:
        W.waves_from_config(block, SRC, site_depth=320.0)
    msg = str(e.value)
    assert msg.startswith(f"{SRC}: key '{key}'") and words in msg, msg
