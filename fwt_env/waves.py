"""Long-crested linear (Airy) waves: JONSWAP sea states, regular waves, kinematics.

JONSWAP in the DNV-RP-C205 (section 3.5.5) form, per rad/s,

    S(w) = A_g * (5/16) Hs^2 wp^4 w^-5 exp(-5/4 (w/wp)^-4) * g^exp(-(w - wp)^2 / (2 s^2 wp^2))
    A_g = 1 - 0.287 ln(g),  s = 0.07 (w <= wp), 0.09 (w > wp),  wp = 2 pi / Tp

with the default peak enhancement (OpenFAST HydroDyn WaveGamma = DEFAULT, IEC 61400-3):
g = 5 for Tp/sqrt(Hs) <= 3.6, exp(5.75 - 1.15 Tp/sqrt(Hs)) below 5, 1 from 5 on.
Source: /work/shared/reference/model_data.md section 5.3.

Waves travel along the heading chi (``heading``, rad from +x toward +y; default 0: +x, the wind
direction); x below is the distance along the heading and u the velocity along it.  Free surface
and kinematics are linear
superpositions of Airy components a cos(k x - w t + phi) with the finite-depth
dispersion w^2 = g k tanh(k h).  Kinematics are given for -h <= z <= 0 only and are
zero above the mean sea level (no stretching, like HydroDyn WaveStMod = 0) and below
the seabed.  Accelerations are the local ones, du/dt at a fixed point (linear theory).
Units: m, s, rad/s; z up from the mean sea level.
"""
from __future__ import annotations

import math
from typing import Any, Mapping

import numpy as np

from fwt_config.schema import ConfigError, Field, check_value, validate

#: standard gravity, m/s^2 (as in the OpenFAST OC3-Hywind deck)
G = 9.80665


def default_gamma(Hs: float, Tp: float) -> float:
    """Default JONSWAP peak enhancement factor (-) for Hs (m) and Tp (s), DNV-RP-C205 / IEC 61400-3."""
    r = Tp / math.sqrt(Hs)
    if r <= 3.6:
        return 5.0
    if r < 5.0:
        return math.exp(5.75 - 1.15 * r)
    return 1.0


def _resolve_gamma(Hs: float, Tp: float, gamma) -> float:
    if gamma is None or (isinstance(gamma, str) and gamma.lower() == 'default'):
        return default_gamma(Hs, Tp)
    return float(gamma)


def jonswap(omega, Hs: float, Tp: float, gamma=None) -> np.ndarray:
    """One-sided JONSWAP wave spectrum S(omega) in m^2/(rad/s) at omega (rad/s).

    Hs: significant wave height, m.  Tp: peak period, s.  gamma: peak enhancement factor
    (-), or None / 'default' for the DNV default rule.  S = 0 at omega <= 0.
    """
    g = _resolve_gamma(Hs, Tp, gamma)
    w = np.asarray(omega, dtype=float)
    wp = 2.0 * math.pi / Tp
    out = np.zeros(w.shape)
    pos = w > 0
    wq = w[pos]
    s_pm = 5.0 / 16.0 * Hs**2 * wp**4 * wq**-5.0 * np.exp(-1.25 * (wq / wp) ** -4.0)
    sigma = np.where(wq <= wp, 0.07, 0.09)
    peak = g ** np.exp(-0.5 * ((wq - wp) / (sigma * wp)) ** 2)
    out[pos] = (1.0 - 0.287 * math.log(g)) * s_pm * peak
    return out if out.shape else out[()]


def wave_number(omega, depth: float = math.inf, g: float = G) -> np.ndarray:
    """Wave number k (rad/m) solving omega^2 = g k tanh(k h), vectorised over omega (rad/s).

    depth h in m (math.inf for deep water).  Newton iteration on x tanh x = y with
    x = k h, y = omega^2 h / g, from Eckart's approximation x0 = y / sqrt(tanh y), which
    is within 5 % everywhere; converges to machine precision in < 8 steps.
    """
    w = np.asarray(omega, dtype=float)
    k_deep = w**2 / g
    if math.isinf(depth):
        return k_deep
    y = k_deep * depth
    x = np.where(y > 0, y / np.sqrt(np.tanh(np.maximum(y, 1e-300))), 0.0)
    for _ in range(60):
        th = np.tanh(x)
        f = x * th - y
        fp = th + x * (1.0 - th**2)
        step = np.where(fp > 0, f / np.where(fp > 0, fp, 1.0), 0.0)
        x = np.maximum(x - step, 0.0)
        if np.all(np.abs(step) <= 1e-15 * np.maximum(x, 1e-300)):
            break
    return x / depth


def depth_factors(k, z, depth: float):
    """cosh(k(z+h))/sinh(kh) and sinh(k(z+h))/sinh(kh) for k (N,) and z (M,), shape (N, M).

    Written with exp(-2kh) so deep-water components (k h in the hundreds) do not overflow;
    zero where z > 0 or z < -h.
    """
    k = np.asarray(k, dtype=float)[:, None]
    z = np.asarray(z, dtype=float)[None, :]
    valid = (z <= 0.0) & (z >= -depth)
    zc = np.clip(z, -depth, 0.0)
    if math.isinf(depth):
        c = np.exp(k * zc)
        s = c
    else:
        e1 = np.exp(k * zc)
        e2 = np.exp(-k * (zc + 2.0 * depth))
        den = -np.expm1(-2.0 * k * depth)
        c = (e1 + e2) / den
        s = (e1 - e2) / den
    return np.where(valid, c, 0.0), np.where(valid, s, 0.0)


class WaveInput:
    """Interface of a sea state.

    elevation(t, x=0) -> free-surface elevation (m), shape of t (s).
    kinematics(t, z, x=0) -> (u, w, du/dt, dw/dt) in m/s and m/s^2, each of shape
        shape(t) + shape(z): horizontal (+x) and vertical (+z up) particle velocity and
        local acceleration at heights z (m, <= 0 below the mean sea level).
    """

    description: str = ''
    Hs: float = 0.0          # significant wave height (m), 4 sqrt(m0); for a regular wave H / sqrt(2)
    heading: float = 0.0     # direction of propagation, rad from +x toward +y

    def elevation(self, t, x: float = 0.0) -> np.ndarray:
        raise NotImplementedError

    def kinematics(self, t, z, x: float = 0.0):
        raise NotImplementedError


class NoWaves(WaveInput):
    """Still water."""

    description = 'no waves'

    def elevation(self, t, x: float = 0.0) -> np.ndarray:
        return np.zeros(np.shape(t))

    def kinematics(self, t, z, x: float = 0.0):
        shape = np.shape(t) + np.shape(z)
        return tuple(np.zeros(shape) for _ in range(4))


class LinearSea(WaveInput):
    """Superposition of Airy components.

    omega (rad/s), amplitude (m), phase (rad): arrays (N,).  depth h (m).
    Component n: eta_n = a_n cos(k_n x - omega_n t + phase_n).
    """

    def __init__(self, omega, amplitude, phase, depth: float, g: float = G,
                 description: str = 'linear waves'):
        self.omega = np.atleast_1d(np.asarray(omega, dtype=float))
        self.amplitude = np.atleast_1d(np.asarray(amplitude, dtype=float))
        self.phase = np.atleast_1d(np.asarray(phase, dtype=float))
        if not (self.omega.shape == self.amplitude.shape == self.phase.shape):
            raise ValueError('omega, amplitude and phase must have the same length')
        if np.any(self.omega <= 0):
            raise ValueError('component frequencies must be positive')
        self.depth = float(depth)
        self.g = float(g)
        self.k = wave_number(self.omega, self.depth, self.g)
        self.description = description
        self.Hs = 4.0 * math.sqrt(0.5 * float(np.sum(self.amplitude**2)))

    def _sum(self, t, x: float, coeffs: np.ndarray) -> np.ndarray:
        """Re( sum_n coeffs[n, j] exp(i (k_n x - omega_n t + phase_n)) ), shape (t.size, J)."""
        t = np.ravel(np.asarray(t, dtype=float))
        p = np.exp(1j * (self.k * x + self.phase))[:, None] * coeffs
        out = np.empty((t.size, coeffs.shape[1]))
        # chunks keep the (time x component) phasor matrix near 32 MB
        step = max(1, 2_000_000 // self.omega.size)
        for i in range(0, t.size, step):
            e = np.exp(-1j * np.outer(t[i:i + step], self.omega))
            out[i:i + step] = (e @ p).real
        return out

    def elevation(self, t, x: float = 0.0) -> np.ndarray:
        """Free-surface elevation (m) at times t (s) and position x (m)."""
        shape = np.shape(t)
        return self._sum(t, x, self.amplitude[:, None])[:, 0].reshape(shape)

    def kinematics(self, t, z, x: float = 0.0):
        """(u, w, du/dt, dw/dt) at times t (s), heights z (m), position x (m); shape shape(t)+shape(z)."""
        shape = np.shape(t) + np.shape(z)
        zf = np.ravel(np.asarray(z, dtype=float))
        c, s = depth_factors(self.k, zf, self.depth)
        a, w = self.amplitude[:, None], self.omega[:, None]
        # u = a w C cos, w = a w S sin, du/dt = a w^2 C sin, dw/dt = -a w^2 S cos;  sin = Re(-i e^{i theta})
        coeffs = np.concatenate([a * w * c, -1j * a * w * s, -1j * a * w**2 * c, -a * w**2 * s],
                                axis=1)
        res = self._sum(t, x, coeffs)
        m = zf.size
        return tuple(res[:, j * m:(j + 1) * m].reshape(shape) for j in range(4))


class RegularWave(LinearSea):
    """Regular Airy wave of height H (m, crest to trough) and period T (s) in depth h (m).

    eta = H/2 cos(k x - 2 pi t / T + phase).
    """

    def __init__(self, H: float, T: float, depth: float, phase: float = 0.0, g: float = G):
        self.H, self.T = float(H), float(T)
        super().__init__([2.0 * math.pi / T], [0.5 * H], [phase], depth, g,
                         f'regular wave H={H:g} m, T={T:g} s, depth {depth:g} m')


class IrregularSea(LinearSea):
    """Irregular long-crested JONSWAP sea with random phases.

    Hs (m), Tp (s), depth (m), seed (numpy.random.default_rng), n_components N,
    omega_max (rad/s, default 5 wp: the cut tail holds 1.25 (wp/omega_max)^4 = 0.2 % of m0),
    gamma (None = default rule), omega_min (rad/s, default wp/2: less than 1e-7 of m0 below).

    The band [omega_min, omega_max] is cut into N equal bins; each component gets a
    random frequency inside its bin, amplitude sqrt(2 S(omega_n) d_omega) and a random
    phase.  Random frequencies make the record non-periodic; equal spacing would repeat
    after 2 pi / d_omega (about 30 min for N = 500 at Tp = 13.5 s).
    """

    def __init__(self, Hs: float, Tp: float, depth: float, seed: int = 0, n_components: int = 500,
                 omega_max: float | None = None, gamma=None, omega_min: float | None = None,
                 g: float = G):
        wp = 2.0 * math.pi / Tp
        w_lo = 0.5 * wp if omega_min is None else float(omega_min)
        w_hi = 5.0 * wp if omega_max is None else float(omega_max)
        if not 0.0 < w_lo < w_hi:
            raise ValueError(f'need 0 < omega_min < omega_max, got {w_lo:g}, {w_hi:g} rad/s')
        self.Tp, self.gamma = float(Tp), _resolve_gamma(Hs, Tp, gamma)
        self.seed, self.n_components = seed, int(n_components)
        self.omega_min, self.omega_max = w_lo, w_hi
        rng = np.random.default_rng(seed)
        dw = (w_hi - w_lo) / n_components
        omega = w_lo + (np.arange(n_components) + rng.uniform(0.0, 1.0, n_components)) * dw
        phase = rng.uniform(0.0, 2.0 * math.pi, n_components)
        amp = np.sqrt(2.0 * jonswap(omega, Hs, Tp, self.gamma) * dw)
        super().__init__(omega, amp, phase, depth, g,
                         f'JONSWAP Hs={Hs:g} m, Tp={Tp:g} s, gamma={self.gamma:.3g}, '
                         f'depth {depth:g} m, seed {seed}, {n_components} components')
        self.Hs_target = float(Hs)


# --------------------------------------------------------------------------- configuration

WAVE_TYPES = ('none', 'jonswap', 'regular')


def _gamma_field(value, source, key, base_dir):
    if value is None or value == 'default':
        return None
    if isinstance(value, str):
        raise ConfigError(f"{source}: key '{key}': {value!r} is not accepted; "
                          f"expected 'default' or a number in [1, 7]")
    # A_gamma = 1 - 0.287 ln(gamma) keeps Hs within 1 % only up to gamma = 7 (DNV range)
    return check_value(source, key, value, Field('float', 1.0, 7.0))


_DEPTH = Field('float', 1.0, 10000.0, 'm', 'water depth (default: the site, i.e. the turbine file)', default=None)
_SPECS = {
    'none': {'type': Field('choice', choices=WAVE_TYPES)},
    'jonswap': {
        'type': Field('choice', choices=WAVE_TYPES),
        'Hs': Field('float', 0.0, 30.0, 'm', 'significant wave height', lo_open=True),
        'Tp': Field('float', 1.0, 40.0, 's', 'peak period'),
        'gamma': _gamma_field,
        'seed': Field('int', 0, 2**63 - 1, default=0),
        'depth': _DEPTH,
        'n_components': Field('int', 1, 100000, default=500),
        'omega_max': Field('float', 0.0, 50.0, 'rad/s', lo_open=True, default=None),
        'heading': Field('float', -2 * math.pi, 2 * math.pi, 'rad', 'direction of propagation from +x',
                         default=0.0),
    },
    'regular': {
        'type': Field('choice', choices=WAVE_TYPES),
        'H': Field('float', 0.0, 40.0, 'm', 'wave height', lo_open=True),
        'T': Field('float', 1.0, 40.0, 's', 'wave period'),
        'phase': Field('float', -10.0, 10.0, 'rad', default=0.0),
        'depth': _DEPTH,
        'heading': Field('float', -2 * math.pi, 2 * math.pi, 'rad', 'direction of propagation from +x',
                         default=0.0),
    },
}


def waves_from_config(section: Any, source: str, key: str = 'waves', base_dir: str = '.',
                      site_depth: float | None = None, site: str = '') -> WaveInput:
    """Build a WaveInput from a scenario block ``{type: none | jonswap | regular, ...}``.

    site_depth (m): the water depth of the site (the turbine file's ``environment.water_depth``,
    named by ``site``); a block without ``depth`` uses it, one with another depth is refused: the
    waves and the hull must see the same sea.  A bad block raises ConfigError naming `source`, the key
    and the accepted range.
    """
    if section is None:
        section = {'type': 'none'}
    if not isinstance(section, Mapping):
        raise ConfigError(f"{source}: key '{key}': expected a mapping with a 'type' "
                          f"(one of {', '.join(WAVE_TYPES)}), got {type(section).__name__}")
    tfield = Field('choice', choices=WAVE_TYPES)
    if 'type' not in section:
        raise ConfigError(f"{source}: key '{key}.type': missing; expected {tfield.describe()}")
    kind = check_value(source, f'{key}.type', section['type'], tfield)
    cfg = validate(section, _SPECS[kind], source, prefix=f'{key}.', base_dir=base_dir)
    if kind == 'none':
        return NoWaves()
    if cfg['depth'] is None:
        if site_depth is None:
            raise ConfigError(f"{source}: key '{key}.depth': missing; expected {_DEPTH.describe()}")
        cfg['depth'] = float(site_depth)
    elif site_depth is not None and abs(cfg['depth'] - site_depth) > 1e-9 * site_depth:
        raise ConfigError(f"{source}: key '{key}.depth': {cfg['depth']:g} m differs from the water depth "
                          f"{site_depth:g} m of {site or 'the site'}; leave it out or give the same depth")
    if kind == 'regular':
        k = float(wave_number(2.0 * math.pi / cfg['T'], cfg['depth']))
        h_max = 0.142 * (2.0 * math.pi / k) * math.tanh(k * cfg['depth'])
        if cfg['H'] > h_max:
            # Miche limit H/L = 0.142 tanh(kh): a higher wave would have broken
            raise ConfigError(f"{source}: key '{key}.H': {cfg['H']:g} m exceeds the breaking "
                              f"limit {h_max:.3g} m (Miche) for T = {cfg['T']:g} s in "
                              f"{cfg['depth']:g} m of water")
        sea = RegularWave(cfg['H'], cfg['T'], cfg['depth'], cfg['phase'])
        sea.heading = cfg['heading']
        return sea
    wp = 2.0 * math.pi / cfg['Tp']
    steep = 2.0 * math.pi * cfg['Hs'] / (G * cfg['Tp'] ** 2)
    if steep > 1.0 / 7.0:
        # the breaking limit H/L = 1/7 in deep water on the peak wave: no such sea exists (DNV-RP-C205
        # bounds design seas far lower, 1/15 to 1/25)
        raise ConfigError(f"{source}: key '{key}.Hs': {cfg['Hs']:g} m with Tp = {cfg['Tp']:g} s is a steepness "
                          f"2 pi Hs/(g Tp^2) = {steep:.3g}, above the breaking limit 1/7; expected Hs at most "
                          f"{G * cfg['Tp'] ** 2 / (7.0 * 2.0 * math.pi):.3g} m for this Tp")
    if cfg['omega_max'] is not None and cfg['omega_max'] <= 0.5 * wp:
        raise ConfigError(f"{source}: key '{key}.omega_max': {cfg['omega_max']:g} rad/s is below "
                          f"the band start wp/2 = {0.5 * wp:.3g} rad/s; expected a number in "
                          f"({0.5 * wp:.3g}, 50] rad/s")
    sea = IrregularSea(cfg['Hs'], cfg['Tp'], cfg['depth'], cfg['seed'], cfg['n_components'],
                       cfg['omega_max'], cfg['gamma'])
    sea.heading = cfg['heading']
    return sea
