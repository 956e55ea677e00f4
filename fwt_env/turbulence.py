"""Rotor-effective turbulent wind speed: IEC 61400-1 ed. 3 NTM, Kaimal spectrum, rotor averaging.

The reduced-order model sees one wind speed for the whole rotor.  A point
(hub) wind series would overstate the fluctuations the rotor feels, because
eddies smaller than the rotor partly cancel over the disc.  This module gives
the spectrum of the disc-averaged longitudinal wind

    S_eff(f) = S_k(f) * gamma(f),
    gamma(f) = (1/A^2) * integral_disc integral_disc Coh(|x - x'|, f) dA dA'

with the Kaimal spectrum S_k and the IEC exponential coherence
Coh(r, f) = exp(-12 sqrt((f r / V)^2 + (0.12 r / L_c)^2)), and draws time
series from it by inverse FFT with seeded random phases.

Sources (see docs/inputs.md): IEC 61400-1 ed. 3 NTM and Kaimal model as
collected in /work/shared/reference/model_data.md section 5.1.

Units: m/s, m, s, Hz.  Spectra are one-sided, in (m/s)^2/Hz.
"""
from __future__ import annotations

import functools

import numpy as np

#: IEC 61400-1 ed. 3 turbulence reference intensity I_ref per turbulence class.
I_REF = {'A+': 0.18, 'A': 0.16, 'B': 0.14, 'C': 0.12}
#: NTM offset b in sigma_1 = I_ref (0.75 V_hub + b), m/s.
NTM_B = 5.6

DEFAULT_HUB_HEIGHT = 90.0     # m, NREL 5-MW
DEFAULT_ROTOR_RADIUS = 63.0   # m, NREL 5-MW

# Quadrature of the disc integral.  Convergence study against the exact one-dimensional
# form (distance distribution of two points in a disc): < 2e-7 relative error for
# 0 <= c R <= 25000, i.e. every frequency up to 10 Hz at V >= 3 m/s (test_turbulence).
N_R = 48
N_PHI = 96


def i_ref(turbulence_class: str) -> float:
    """Turbulence reference intensity I_ref (-) of an IEC class 'A+', 'A', 'B' or 'C'."""
    try:
        return I_REF[turbulence_class]
    except KeyError:
        raise ValueError(f'unknown turbulence class {turbulence_class!r}; '
                         f'accepted: {", ".join(I_REF)}') from None


def ntm_sigma(mean: float, turbulence_class: str) -> float:
    """Standard deviation sigma_1 (m/s) of the longitudinal wind in the IEC normal turbulence model.

    mean: hub-height 10-min mean wind speed V_hub, m/s.
    """
    return i_ref(turbulence_class) * (0.75 * float(mean) + NTM_B)


def turbulence_scale(hub_height: float = DEFAULT_HUB_HEIGHT) -> float:
    """IEC longitudinal turbulence scale parameter Lambda_1 (m): 0.7 z below 60 m, 42 m above."""
    return 0.7 * hub_height if hub_height <= 60.0 else 42.0


def kaimal_spectrum(f, mean: float, sigma: float, length_scale: float) -> np.ndarray:
    """One-sided Kaimal spectrum S_k(f) in (m/s)^2/Hz at frequencies f (Hz).

    S_k = 4 sigma^2 (L/V) / (1 + 6 f L/V)^(5/3); it integrates to sigma^2 over [0, inf).
    length_scale: integral scale L_k in m (L_1 = 8.1 Lambda_1 for the u component).
    """
    f = np.asarray(f, dtype=float)
    a = length_scale / mean
    return 4.0 * sigma**2 * a / (1.0 + 6.0 * np.abs(f) * a) ** (5.0 / 3.0)


def coherence_decay(f, mean: float, coherence_scale: float) -> np.ndarray:
    """Decay rate c (1/m) of the IEC coherence, Coh(r, f) = exp(-c r).

    Both terms under the IEC square root are proportional to r, so the coherence is a
    pure exponential in the separation; this is what makes the inner disc integral
    closed-form (see disc_coherence_factor).
    """
    f = np.asarray(f, dtype=float)
    return 12.0 * np.sqrt((f / mean) ** 2 + (0.12 / coherence_scale) ** 2)


def _q(x: np.ndarray) -> np.ndarray:
    """q(x) = (1 - (1 + x) e^-x) / x^2, with q(0) = 1/2; so that int_0^rho e^(-c s) s ds = rho^2 q(c rho)."""
    x = np.asarray(x, dtype=float)
    out = np.empty_like(x)
    small = x < 1e-3
    xs = x[small]
    # The closed form cancels catastrophically near 0; the series is exact to ~1e-13 there.
    out[small] = 0.5 - xs / 3.0 + xs**2 / 8.0 - xs**3 / 30.0
    xl = x[~small]
    out[~small] = (-np.expm1(-xl) - xl * np.exp(-xl)) / xl**2
    return out


def _disc_nodes(n_r: int, n_phi: int):
    """Polar nodes on the unit disc: graded Gauss-Legendre in r, periodic trapezoid in direction phi."""
    xs, ws = np.polynomial.legendre.leggauss(n_r)
    s = 0.5 * (xs + 1.0)
    # r = 1 - (1 - s)^2 crowds nodes towards the rim: at high frequency the inner integral
    # falls to half its interior value within ~V/(12 f) of the rim, and a plain
    # Gauss-Legendre grid in r misses that layer (1e-4 error at c R ~ 6000 instead of 1e-8).
    r = 1.0 - (1.0 - s) ** 2           # outer point radius on [0, 1]
    dr = 2.0 * (1.0 - s) * 0.5 * ws
    w_r = dr * 2.0 * r                 # area weight 2 r dr of the normalised disc (sum = 1)
    # rho_max is even in phi, so integrate [0, pi] with end-point half weights and double.
    phi = np.linspace(0.0, np.pi, n_phi + 1)
    w_phi = np.full(n_phi + 1, np.pi / n_phi)
    w_phi[[0, -1]] *= 0.5
    w_phi *= 2.0
    # distance from the outer point (r, 0) to the unit circle in direction phi
    rr, pp = np.meshgrid(r, phi, indexing='ij')
    rho = -rr * np.cos(pp) + np.sqrt(np.maximum(1.0 - (rr * np.sin(pp)) ** 2, 0.0))
    w = (w_r[:, None] * w_phi[None, :]).ravel() / np.pi   # / pi: area of the unit disc
    return rho.ravel(), w


def disc_coherence_factor(c, rotor_radius: float = DEFAULT_ROTOR_RADIUS,
                          n_r: int = N_R, n_phi: int = N_PHI) -> np.ndarray:
    """gamma = (1/A^2) int_A int_A exp(-c |x - x'|) dA dA' for a disc of radius R (m), c in 1/m.

    Outer point x on a polar grid of the disc (graded Gauss-Legendre in |x|; the azimuth of x
    drops out by symmetry).  Inner point x' in polar coordinates (s, phi) centred on x:
    the radial integral int_0^rho_max e^(-c s) s ds is done in closed form, the
    direction phi by the periodic trapezoid rule.  gamma is 1 at c = 0 and about
    2 / (c R)^2 for c R >> 1.
    """
    c = np.asarray(c, dtype=float)
    rho, w = _disc_nodes(n_r, n_phi)
    flat_c = np.atleast_1d(c).ravel()
    flat_o = np.empty(flat_c.shape)
    # chunks keep the (frequency x node) work array near 4 MB
    step = max(1, 500_000 // rho.size)
    for i in range(0, flat_c.size, step):
        x = flat_c[i:i + step, None] * rotor_radius * rho[None, :]
        # A plain reduction rather than a BLAS matrix product: BLAS sums in an order that
        # depends on its thread count, and the record must repeat bit for bit by seed.
        flat_o[i:i + step] = np.sum(rho**2 * _q(x) * w, axis=1)
    return flat_o.reshape(c.shape) if c.shape else float(flat_o[0])


def rotor_coherence_factor(f, mean: float, rotor_radius: float = DEFAULT_ROTOR_RADIUS,
                           hub_height: float = DEFAULT_HUB_HEIGHT) -> np.ndarray:
    """gamma(f) = S_eff(f) / S_k(f), the rotor-averaging transfer of the spectrum (-)."""
    lc = 8.1 * turbulence_scale(hub_height)
    return disc_coherence_factor(coherence_decay(f, mean, lc), rotor_radius)


def rotor_effective_spectrum(f, mean: float, turbulence_class: str,
                             hub_height: float = DEFAULT_HUB_HEIGHT,
                             rotor_radius: float = DEFAULT_ROTOR_RADIUS) -> np.ndarray:
    """One-sided spectrum S_eff(f), (m/s)^2/Hz, of the rotor-disc-averaged longitudinal wind.

    f: frequencies, Hz.  mean: hub-height mean wind speed, m/s.  hub_height, rotor_radius: m.
    More than 512 frequencies go through the spline table of _fast_coherence_factor
    (1e-6 relative to the direct quadrature).
    """
    f = np.asarray(f, dtype=float)
    lam = turbulence_scale(hub_height)
    s_k = kaimal_spectrum(f, mean, ntm_sigma(mean, turbulence_class), 8.1 * lam)
    flat = np.abs(np.atleast_1d(f).ravel())
    g = _fast_coherence_factor(flat, mean, rotor_radius, hub_height).reshape(f.shape)
    return s_k * g


def _fast_coherence_factor(f: np.ndarray, mean: float, rotor_radius: float,
                           hub_height: float) -> np.ndarray:
    """gamma on many frequencies: exact quadrature on a log table, cubic spline in log-log.

    gamma is smooth and monotone in log f; 256 table points reproduce the direct
    quadrature to < 1e-6 relative (test_turbulence), at a few percent of its cost.
    """
    if f.size <= 512:
        return rotor_coherence_factor(f, mean, rotor_radius, hub_height)
    pos = f > 0
    if not pos.any():
        return np.full(f.shape, rotor_coherence_factor(0.0, mean, rotor_radius, hub_height))
    lo, hi = f[pos].min(), f.max()
    # Kept on disk (fwt_config/diskcache.py): the table and scipy.interpolate's import cost about 0.3 s of
    # every `fwt simulate`, and the factor depends only on these numbers and this code.
    from fwt_config import diskcache
    f = np.asarray(f, dtype=float)

    def compute():
        from scipy.interpolate import CubicSpline   # here: a sweep worker unpickles records without scipy
        table, g = _coherence_table(float(lo), float(hi), mean, rotor_radius, hub_height)
        spline = CubicSpline(np.log(table), np.log(g))
        out = np.empty_like(f)
        out[pos] = np.exp(spline(np.log(f[pos])))
        out[~pos] = rotor_coherence_factor(0.0, mean, rotor_radius, hub_height)
        return {'gamma': out}
    return diskcache.cached(diskcache.key('rotor-coherence', ('fwt_env',), f, float(mean), float(rotor_radius),
                                          float(hub_height)), compute)['gamma']


@functools.lru_cache(maxsize=32)
def _coherence_table(lo: float, hi: float, mean: float, rotor_radius: float, hub_height: float):
    """(frequencies, gamma) of the spline table of _fast_coherence_factor, read-only.

    The table is the costly part of a record (about 60 ms). It depends only on these scalars, so the seeds of
    a sweep, which share duration and mean wind, compute it once per process."""
    table = np.geomspace(lo, hi, 256) if hi > lo else np.array([lo, lo * 2])
    g = rotor_coherence_factor(table, mean, rotor_radius, hub_height)
    table.setflags(write=False)
    g.setflags(write=False)
    return table, g


@functools.lru_cache(maxsize=64)
def effective_variance(mean: float, turbulence_class: str,
                       hub_height: float = DEFAULT_HUB_HEIGHT,
                       rotor_radius: float = DEFAULT_ROTOR_RADIUS) -> float:
    """sigma_eff^2 = int_0^inf S_eff df, (m/s)^2.

    Integrated in the Kaimal variable s = 6 f L/V, where S_k df = (2/3) sigma^2 (1+s)^(-5/3) ds,
    by the trapezoid rule in ln s from s = 1e-9 (the part below, added as a rectangle, is
    < 1e-9 sigma^2) to 1e6 (the tail above is < 1e-15 sigma^2, damped by gamma ~ 1/s^2).
    The integrand is smooth and decays at both ends, so the rule converges fast: 801 and
    6001 nodes agree to 1e-13.
    """
    sigma = ntm_sigma(mean, turbulence_class)
    length = 8.1 * turbulence_scale(hub_height)
    s = np.geomspace(1e-9, 1e6, 801)
    f = s * mean / (6.0 * length)
    g = rotor_coherence_factor(f, mean, rotor_radius, hub_height)
    integrand = (2.0 / 3.0) * (1.0 + s) ** (-5.0 / 3.0) * g * s   # d(ln s) form
    ln_s = np.log(s)
    body = np.sum(0.5 * (integrand[1:] + integrand[:-1]) * np.diff(ln_s))
    below = (2.0 / 3.0) * g[0] * s[0]
    return sigma**2 * float(body + below)


def rotor_averaging_factor(mean: float, hub_height: float = DEFAULT_HUB_HEIGHT,
                           rotor_radius: float = DEFAULT_ROTOR_RADIUS) -> float:
    """sigma_eff / sigma_1 (-): the reduction of the wind std by averaging over the rotor disc.

    Independent of the turbulence class (both spectra scale with sigma_1^2).
    """
    return float(np.sqrt(effective_variance(mean, 'A', hub_height, rotor_radius)
                         / ntm_sigma(mean, 'A') ** 2))


def n_samples(duration: float, dt: float) -> int:
    """Number of samples N of a generated record: the period N dt is the duration rounded to dt."""
    return max(2, int(round(duration / dt)))


def generate(mean: float, turbulence_class: str, duration: float = 3600.0, dt: float = 0.05,
             seed: int = 0, hub_height: float = DEFAULT_HUB_HEIGHT,
             rotor_radius: float = DEFAULT_ROTOR_RADIUS):
    """Rotor-effective wind speed record (t, v): t = n dt (s), v in m/s, n = 0 .. N-1.

    Inverse FFT with deterministic amplitudes sqrt(2 S_eff(f_k) df) and phases drawn from
    numpy.random.default_rng(seed) (the TurbSim approach): every record has the design
    spectrum on its own frequency grid f_k = k / (N dt), so the record variance is exactly
    sum_k S_eff(f_k) df and the record mean is exactly `mean` (no k = 0 term).  The
    Nyquist bin is left empty so the variance does not depend on its phase.  The record
    is periodic with period N dt.
    """
    n = n_samples(duration, dt)
    nf = n // 2 + 1
    df = 1.0 / (n * dt)
    f = np.arange(nf) * df
    rng = np.random.default_rng(seed)
    phase = rng.uniform(0.0, 2.0 * np.pi, nf)
    s_eff = np.zeros(nf)
    s_eff[1:] = rotor_effective_spectrum(f[1:], mean, turbulence_class, hub_height, rotor_radius)
    if n % 2 == 0:
        s_eff[-1] = 0.0
    amp = np.sqrt(2.0 * s_eff * df)
    # numpy's irfft divides by N and counts each 0 < k < N/2 bin twice -> X_k = N/2 * A_k e^{i phi}
    spectrum = 0.5 * n * amp * np.exp(1j * phase)
    v = mean + np.fft.irfft(spectrum, n)
    return np.arange(n) * dt, v
