"""The platform-motion and blade-pitch-duty figures (fwt_compose.motion_metrics) on signals whose figures are
known exactly, and the batch's figures against the same reduction of each run alone.

Exact comparisons: the synthetic signals are built from powers of two and step counts, so each figure is a
ratio of small integers or a sum that floating point holds exactly; the batch runs the same compiled reduction
on the same rows (test_batch.py: the rows are the same bits), so a differing bit is a bug.
"""
import math

import numpy as np
import pytest

from fwt_compose.motion_metrics import (LIMIT_CYCLE_GROWTH, LIMIT_CYCLE_KURTOSIS, LIMIT_CYCLE_MIN_WINDOW, MOTION,
                                        as_dict, motion_array, motion_metrics)

CHANNELS = (('time', 's', ''), ('pitch', 'rad', ''), ('blade_pitch', 'rad', ''))
DT = 0.05


def _rows(pitch, blade, t0=0.0):
    t = t0 + DT * np.arange(len(pitch))
    return np.c_[t, pitch, blade]


def test_envelope_growth_amplitude_and_kurtosis_of_a_square_wave_that_triples():
    """Platform pitch: a ±a square wave (mean 0, RMS a) for the first third of the window, ±3a for the rest:
    growth 3, amplitude √2·3a; the transient rows before (a large offset) are left out. A square wave has
    kurtosis 1 in each part; over the window, with 1/3 of rows at a and 2/3 at 3a: E[x⁴]/E[x²]² =
    (1 + 2·81)/3 / ((1 + 2·9)/3)² = 163·3/361."""
    a = 2.0 ** -6
    n3 = 200                                        # rows per third, an even number: the square wave has mean 0
    sq = np.tile([1.0, -1.0], n3 // 2)
    pitch = np.r_[np.full(40, 0.3), a * sq, 3 * a * sq, 3 * a * sq]
    blade = np.zeros(pitch.size)
    d = as_dict(motion_array(_rows(pitch, blade), CHANNELS, 40 * DT, 0.1, 0.0, min_window=0.0))
    assert d['limit_cycle_growth'] == 3.0
    assert d['limit_cycle_amplitude'] == math.sqrt(2.0) * 3 * a
    assert d['platform_pitch_max'] == 3 * a
    assert d['platform_pitch_std'] == math.sqrt((a * a + 2 * 9 * a * a) / 3)
    assert d['platform_pitch_kurtosis'] == pytest.approx(163 * 3 / 361, rel=1e-15)
    assert d['limit_cycle'] is True                # growth 3 > 1.5 (and kurtosis 1.35 < 2.2)


def test_gaussian_noise_is_no_limit_cycle_and_a_sinusoid_is():
    """Stationary Gaussian noise: growth ≈ 1, kurtosis ≈ 3 (sampling spread for 6000 samples: ±0.02 and
    ±√(24/6000) = ±0.06, the thresholds 1.5 and 2.2 are 20 and 13 of them away); a constant-amplitude sinusoid
    (50-s period, two periods per third): growth 1, kurtosis 1.5."""
    rng = np.random.default_rng(7)
    noise = 0.01 * rng.standard_normal(6000)
    d = as_dict(motion_array(_rows(noise, np.zeros(6000)), CHANNELS, 0.0, 0.1, 0.0, min_window=0.0))
    assert abs(d['limit_cycle_growth'] - 1.0) < 0.2 and abs(d['platform_pitch_kurtosis'] - 3.0) < 0.35
    assert d['limit_cycle'] is False
    t = DT * np.arange(6000)
    sine = 0.05 * np.sin(2 * math.pi * t / 50.0)
    d = as_dict(motion_array(_rows(sine, np.zeros(6000)), CHANNELS, 0.0, 0.1, 0.0, min_window=0.0))
    assert d['limit_cycle_growth'] == pytest.approx(1.0, abs=1e-9)
    assert d['platform_pitch_kurtosis'] == pytest.approx(1.5, abs=1e-9)
    assert d['limit_cycle'] is True and d['limit_cycle_growth'] < LIMIT_CYCLE_GROWTH
    assert d['platform_pitch_kurtosis'] < LIMIT_CYCLE_KURTOSIS
    # a 300-s window is shorter than LIMIT_CYCLE_MIN_WINDOW: the flag is not decided there (reads False), the
    # figures are the same
    short = as_dict(motion_array(_rows(sine, np.zeros(6000)), CHANNELS, 0.0, 0.1, 0.0))
    assert short['limit_cycle'] is False and LIMIT_CYCLE_MIN_WINDOW > 300.0
    assert {k: v for k, v in short.items() if k != 'limit_cycle'} == {k: v for k, v in d.items() if k != 'limit_cycle'}


def test_blade_pitch_duty_of_a_known_profile():
    """Blade pitch after 20 transient rows: 100 rows at fine pitch (0), 50 steps up at the rate limit r, 100
    steps at r/2, 50 steps held, 49 steps down at r (ending 51 limit steps above fine pitch): 349 rows, 348
    steps, travel (50 + 50 + 49)·r·Δt in 348·Δt s, 99 steps at the rate limit, 100 rows at fine pitch (exact
    counts); the travel to the rounding of the steps (1e-12 relative)."""
    r = 0.125
    step = r * DT
    up = step * np.arange(1, 51)
    half = up[-1] + 0.5 * step * np.arange(1, 101)
    hold = np.full(50, half[-1])
    down = hold[-1] - step * np.arange(1, 50)
    blade = np.r_[np.full(20, 0.7), np.zeros(100), up, half, hold, down]
    pitch = np.zeros(blade.size)
    d = as_dict(motion_array(_rows(pitch, blade), CHANNELS, 20 * DT, r, 0.0, min_window=0.0))
    steps = 348
    assert d['pitch_travel_per_hour'] == pytest.approx(149 * step / (steps * DT / 3600.0), rel=1e-12)
    assert d['pitch_rate_limit_fraction'] == 99 / steps
    assert d['fine_pitch_fraction'] == 100 / 349
    assert d['platform_pitch_std'] == 0.0 and d['platform_pitch_max'] == 0.0
    assert math.isnan(d['platform_pitch_kurtosis']) and d['limit_cycle'] is False


def test_batch_motion_equals_the_runs_alone_bit_for_bit():
    """run_batch(motion=True) gives, per record, motion_metrics of the same record run alone, bit for bit: two
    gain pairs, two seeds, a 9-DOF record (threads 2 and 1)."""
    from fwt_compose.batch import Record, run_batch
    from fwt_compose.scenario import load_scenario
    from fwt_compose.simulate import run
    scns = [load_scenario('turbulent', {'duration': 40.0, 'wind': {'seed': seed},
                                        'controller': {'gains': {'kp': kp, 'Ti': Ti}}})
            for seed in (1, 2) for kp, Ti in ((0.006, 20.0), (0.02, 6.0))]
    scns.append(load_scenario('turbulent', {'duration': 40.0, 'variant': {'model': '9dof'}}))
    alone = [motion_metrics(run(s), 10.0) for s in scns]
    for threads in (2, 1):
        res = run_batch([Record(s) for s in scns], [('rotor_speed', 1.0)], transient=10.0, threads=threads,
                        motion=True)
        assert res.motion.shape == (len(scns), len(MOTION))
        for a, b in zip(alone, res.motion):
            assert as_dict(b) == a
    assert all(a['platform_pitch_std'] > 0 and a['pitch_travel_per_hour'] > 0 for a in alone)
    assert run_batch([Record(scns[0])], [('rotor_speed', 1.0)]).motion is None
