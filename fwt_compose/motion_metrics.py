"""What a record does to the platform and the pitch actuator: the platform-motion and blade-pitch-duty figures
that the paper's cost J (eq. 15) cannot see (issue 19.1).

One reduction of one record's rows (a run's ``data``, columns Model.channels), over the rows with
time >= transient − 1e-9 (every row when none is: the window of fwt_compose.batch's statistics), to

=========================== ====== ==========================================================================
name                        unit   definition (β_p platform pitch, β blade pitch, n rows in the window)
=========================== ====== ==========================================================================
platform_pitch_std          rad    population standard deviation of β_p
platform_pitch_max          rad    max |β_p|
limit_cycle_growth          -      RMS of β_p − mean in the last third of the window over the same in the
                                   first third (thirds of n // 3 rows, each about its own mean): the growth of
                                   the platform-pitch envelope over the record; nan when a third has < 2 rows
limit_cycle_amplitude       rad    √2 · RMS of the last third: the half-amplitude of a sinusoid of that RMS,
                                   the size of the oscillation the record ends in
platform_pitch_kurtosis     -      E[(β_p − mean)⁴] / E[(β_p − mean)²]² over the window: 3 for a Gaussian
                                   (turbulence-driven) response, 1.5 for a sinusoid; nan for < 4 rows or none
                                   varying
limit_cycle                 bool   limit_cycle_growth > LIMIT_CYCLE_GROWTH (the oscillation grows over the
                                   window) or platform_pitch_kurtosis < LIMIT_CYCLE_KURTOSIS (an established
                                   oscillation carries most of the variance), decided in windows of at least
                                   LIMIT_CYCLE_MIN_WINDOW = 1800 s (False in shorter ones); 1.0 / 0.0 in the
                                   array
pitch_travel_per_hour       rad/h  Σ |β_k − β_k−1| over consecutive rows of the window / its duration in h
pitch_rate_limit_fraction   -      fraction of those steps with |β_k − β_k−1| ≥ (1 − 1e-6) · PC_MaxRat · Δt_k
                                   (the controller's rate limit binds: DISCON limits the command's change)
fine_pitch_fraction         -      fraction of the window's rows with β ≤ PC_MinPit + 1e-6 rad (at fine pitch)
=========================== ====== ==========================================================================

Sums are exactly rounded (fwt_compose.exact_sum.fsum, math.fsum's algorithm), so the figures have one correct
value: :func:`motion_metrics` on a run alone and fwt_compose.batch.run_batch(..., motion=True) call the same
compiled :func:`reduce_motion` on the same rows and agree bit for bit (test/test_motion_metrics.py).

The limit-cycle indicator and its thresholds. Past the linear stability boundary the combi (platform-pitch)
mode is negatively damped; from the steady start its oscillation grows for some 600-900 s and then saturates (the
nonlinearity, pitch saturation and the thrust curve, holds it) into a slow limit cycle. Two signatures:

* while it grows, the envelope rises over the window: RMS(last third) / RMS(first third) > 1.5. In stationary
  turbulence the ratio scatters about 1 (0.3-1.1 in the 1800-s records inside the boundary below: the RMS of a
  third of a record is itself a random variable of a slow, 30-60-s-period motion);
* once it is established, a near-sinusoid carries most of the variance and the kurtosis falls from the
  Gaussian 3 towards the sinusoid's 1.5; a sinusoid plus Gaussian noise reaches 2.2 when the sinusoid carries
  about 70 % of the variance.

The evidence (4-DOF, turbulent 16 m/s class A, no waves, T_i = 30 s, 2100-s records after a 300-s transient,
seeds 1-3; kp as a fraction f of the linear boundary of the DISCON schedule; docs/results.md "Platform motion"):
inside the boundary (f = 0.5, 0.8; 12 records) the kurtosis is 2.47-3.06, the growth 0.56-1.24, the
platform-pitch std 0.8-1.4 deg and no record is flagged; past it (f = 1.25-3; 24 records) the kurtosis is
1.56-2.26, the std 2.3-8.1 deg, and 23 of 24 are flagged (not spar 1 at f = 1.25, seed 2: kurtosis 2.26); on the
boundary itself (f = 1, no linear damping left) 2 of 6 are (spar 3). The growth ratio stays below 1.4 in all of
them: with a 300-s transient the growth is mostly over before the window starts, which is why the kurtosis
criterion is needed. Records too short for the limit cycle to build up (600 s, or the quick profile's 240 s)
show neither signature reliably (kurtosis 2.2-2.8 past the boundary at 600 s, and inside it down to 2.14): they
cannot see the instability, so limit_cycle is only decided in windows of LIMIT_CYCLE_MIN_WINDOW or more, and the report says so.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from .exact_sum import fsum as _fsum

#: The figures of one record, in this order along the last axis of the arrays (run_batch's ``motion``).
MOTION = ('platform_pitch_std', 'platform_pitch_max', 'limit_cycle_growth', 'limit_cycle_amplitude',
          'platform_pitch_kurtosis', 'limit_cycle', 'pitch_travel_per_hour', 'pitch_rate_limit_fraction',
          'fine_pitch_fraction')
#: Units of MOTION.
MOTION_UNITS = ('rad', 'rad', '-', 'rad', '-', '-', 'rad/h', '-', '-')
#: limit_cycle, growing: the platform-pitch RMS of the window's last third exceeds that of its first third by
#: this factor.
LIMIT_CYCLE_GROWTH = 1.5
#: limit_cycle, established: the kurtosis of the platform pitch is below this (Gaussian response 3, a sinusoid
#: 1.5; a sinusoid plus Gaussian noise reaches 2.2 when the sinusoid carries about 70 % of the variance).
LIMIT_CYCLE_KURTOSIS = 2.2
#: s: the shortest window (after the transient) in which limit_cycle is decided; in a shorter one it reads 0 (not
#: seen), whatever the growth and kurtosis say: over a few dozen periods of the 30-60-s pitch motion both scatter
#: past their thresholds in stationary turbulence (540-s windows inside the boundary: kurtosis down to 2.14, growth
#: up to 2.4), and the limit cycle has not built up yet anyway
LIMIT_CYCLE_MIN_WINDOW = 1800.0
#: relative margin under PC_MaxRat·Δt at which a pitch step counts as rate-limited (rounding of the command)
RATE_TOLERANCE = 1e-6
#: rad above PC_MinPit at which the blade pitch counts as at fine pitch
FINE_PITCH_TOLERANCE = 1e-6


@numba.njit(cache=True)
def _rms_about_mean(y, a, b):
    """RMS of y[a:b] about its own mean (exactly rounded sums); nan for fewer than 2 values."""
    m = b - a
    if m < 2:
        return math.nan
    z = y[a:b].copy()
    mean = _fsum(z) / m
    for i in range(m):
        z[i] = (z[i] - mean) * (z[i] - mean)
    return math.sqrt(_fsum(z) / m)


@numba.njit(cache=True)
def reduce_motion(data, nrows, i_time, i_pitch, i_blade, transient, max_rate, fine_pitch, growth_limit,
                  kurtosis_limit, min_window, out):
    """out[:] = the MOTION figures of data[:nrows] (module docstring); max_rate rad/s, fine_pitch rad; limit_cycle
    decided in windows of at least min_window s (0 in shorter ones)."""
    first = nrows
    for k in range(nrows):
        if data[k, i_time] >= transient - 1e-9:
            first = k
            break
    if first == nrows:
        first = 0
    ns = nrows - first
    for q in range(out.shape[0]):
        out[q] = math.nan
    if ns == 0:
        return
    y = np.empty(ns)
    peak = 0.0
    for i in range(ns):
        v = data[first + i, i_pitch]
        y[i] = v
        if abs(v) > peak:
            peak = abs(v)
    out[0] = _rms_about_mean(y, 0, ns) if ns >= 2 else 0.0
    out[1] = peak
    if ns >= 4 and out[0] > 0.0:
        mean = _fsum(y) / ns
        z2 = np.empty(ns)
        z4 = np.empty(ns)
        for i in range(ns):
            d = (y[i] - mean) * (y[i] - mean)
            z2[i] = d
            z4[i] = d * d
        m2 = _fsum(z2) / ns
        out[4] = (_fsum(z4) / ns) / (m2 * m2)
    n3 = ns // 3
    r0 = _rms_about_mean(y, 0, n3)
    r1 = _rms_about_mean(y, ns - n3, ns)
    if n3 >= 2:
        if r0 > 0.0:
            out[2] = r1 / r0
        else:
            out[2] = math.inf if r1 > 0.0 else 1.0
        out[3] = math.sqrt(2.0) * r1
    # nan compares False: a window too short for a figure sees no limit cycle by it
    long = data[nrows - 1, i_time] - data[first, i_time] >= min_window * (1.0 - 1e-9)
    out[5] = 1.0 if long and (out[2] > growth_limit or out[4] < kurtosis_limit) else 0.0
    fine = 0
    for i in range(ns):
        if data[first + i, i_blade] <= fine_pitch + FINE_PITCH_TOLERANCE:
            fine += 1
    out[8] = fine / ns
    if ns < 2:
        out[6] = 0.0
        out[7] = 0.0
        return
    steps = np.empty(ns - 1)
    limited = 0
    for i in range(ns - 1):
        d = abs(data[first + i + 1, i_blade] - data[first + i, i_blade])
        steps[i] = d
        if d >= (1.0 - RATE_TOLERANCE) * max_rate * (data[first + i + 1, i_time] - data[first + i, i_time]):
            limited += 1
    span = data[nrows - 1, i_time] - data[first, i_time]
    out[6] = _fsum(steps) / (span / 3600.0) if span > 0.0 else 0.0
    out[7] = limited / (ns - 1)


def channel_indices(channels) -> tuple[int, int, int]:
    """(time, platform pitch, blade pitch) columns of a model's channels (Model.channels)."""
    names = [c[0] for c in channels]
    return names.index('time'), names.index('pitch'), names.index('blade_pitch')


def motion_array(data, channels, transient: float, max_pitch_rate: float, min_pitch: float,
                 min_window: float = LIMIT_CYCLE_MIN_WINDOW) -> np.ndarray:
    """The MOTION figures of a run's rows as an array (the order of MOTION); min_window: s, see
    LIMIT_CYCLE_MIN_WINDOW (a test of the definition on a short synthetic signal passes 0)."""
    data = np.ascontiguousarray(data, dtype=float)
    it, ip, ib = channel_indices(channels)
    out = np.empty(len(MOTION))
    reduce_motion(data, data.shape[0], it, ip, ib, float(transient), float(max_pitch_rate), float(min_pitch),
                  LIMIT_CYCLE_GROWTH, LIMIT_CYCLE_KURTOSIS, float(min_window), out)
    return out


def as_dict(values) -> dict:
    """{name: figure} of a MOTION array; limit_cycle as a bool."""
    d = {k: float(v) for k, v in zip(MOTION, values)}
    d['limit_cycle'] = bool(d['limit_cycle'])
    return d


def motion_metrics(result, transient: float, params=None) -> dict:
    """{name: figure} (MOTION) of a Result (fwt_compose.simulate.run) after ``transient`` s.

    params: the controller's BaselineParams (PC_MaxRat, PC_MinPit); default: those of the result's scenario."""
    if params is None:
        from .scenario import build_controller
        params = build_controller(result.scenario).params
    return as_dict(motion_array(result.data, result.channels, transient, params.max_pitch_rate, params.min_pitch))
