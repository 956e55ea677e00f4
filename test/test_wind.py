"""Simple wind inputs, CSV wind, EOG and the scenario `wind:` parser (fwt_env.wind, fwt_env.gust)."""
import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from fwt_env import gust
from fwt_env.wind import (WIND_TYPES, ConstantWind, CsvWind, GustWind, RampWind, StepWind,
                          TurbulentWind, wind_from_config)
from fwt_config.schema import ConfigError

SRC = 'scen.yaml'


# ------------------------------------------------------------------ simple inputs

def test_constant_step_ramp_values():
    t = np.array([0.0, 49.999, 50.0, 200.0])
    # exact: these inputs only copy or select the given numbers
    c = ConstantWind(16.0).speed(t)
    assert c.dtype == np.float64 and np.array_equal(c, [16.0] * 4)
    assert np.array_equal(StepWind(16.0, 17.0, 50.0).speed(t), [16.0, 16.0, 17.0, 17.0])
    r = RampWind(12.0, 18.0, 10.0, 110.0)
    # linear in between, held outside; 1e-12 for the interpolation arithmetic
    np.testing.assert_allclose(r.speed([0.0, 10.0, 60.0, 110.0, 500.0]),
                               [12.0, 12.0, 15.0, 18.0, 18.0], atol=1e-12)
    assert ConstantWind(5.0).speed(3.0).shape == ()         # scalar in, 0-d out
    assert r.speed(np.zeros((2, 3))).shape == (2, 3)


# ------------------------------------------------------------------ CSV

def write(tmp_path, text, name='wind.csv'):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


def test_csv_interpolates_and_holds(tmp_path):
    p = write(tmp_path, '# logged at the met mast\ntime,speed\n0,10\n10, 12\n20;11\n')
    w = CsvWind(p)
    # piecewise linear through the rows, constant outside; 1e-12 interpolation arithmetic
    np.testing.assert_allclose(w.speed([-5, 0, 5, 10, 15, 20, 99]),
                               [10, 10, 11, 12, 11.5, 11, 11], atol=1e-12)
    # trapezoid time average over 0..20 s: (11*10 + 11.5*10) / 20 = 11.25
    assert w.mean == pytest.approx(11.25, rel=1e-12)


@pytest.mark.parametrize('text, line, words', [
    ('t,v\n0,10\n5,11\n5,12\n', 4, 'not after the previous time'),
    ('0,10\n5,nan\n', 2, 'NaN'),
    ('0,10\n5,-1\n', 2, 'out of range'),
    ('0,10\n5,80\n', 2, '[0, 70] m/s'),
    ('0,10\nabc,3\n', 2, 'not two numbers'),
    ('0,10\n5,11,3\n', 2, 'expected 2 columns'),
])
def test_csv_errors_name_file_and_line(tmp_path, text, line, words):
    p = write(tmp_path, text)
    with pytest.raises(ConfigError) as e:
        CsvWind(p)
    msg = str(e.value)
    assert msg.startswith(p) and f'line {line}' in msg and words in msg


def test_csv_too_short_or_missing(tmp_path):
    with pytest.raises(ConfigError, match='1 data row'):
        CsvWind(write(tmp_path, 'time,speed\n0,10\n'))
    with pytest.raises(ConfigError, match='file not found'):
        CsvWind(str(tmp_path / 'nope.csv'))


# ------------------------------------------------------------------ EOG

def test_eog_shape_extrema():
    T = gust.EOG_PERIOD
    assert T == 10.5
    # peak +0.740 V_gust at T/2: -0.37 sin(3pi/2)(1 - cos pi) = 0.74 exactly (1e-12 rounding)
    assert gust.eog_shape(T / 2) == pytest.approx(0.740, abs=1e-12)
    # dips: located numerically; -0.268 at 0.234 T and 0.766 T to 1e-3 relative (3-digit values)
    for lo, hi, where in [(0.1, 0.4, 0.234), (0.6, 0.9, 0.766)]:
        r = minimize_scalar(lambda x: float(gust.eog_shape(x * T)), bounds=(lo, hi),
                            method='bounded', options={'xatol': 1e-10})
        assert r.fun == pytest.approx(-0.268, rel=1e-3)
        assert r.x == pytest.approx(where, rel=1e-3)
    # zero outside [0, T] and continuous at both ends (sin(0) = sin(3 pi) = 0; 1e-15)
    assert np.all(gust.eog_shape(np.array([-5.0, -1e-9, T + 1e-9, 100.0])) == 0.0)
    assert abs(gust.eog_shape(0.0)) < 1e-15 and abs(gust.eog_shape(T)) < 1e-15


def test_eog_amplitude_hand_value_16ms_IA():
    # sigma_1 = 0.16 (0.75*16 + 5.6) = 2.816 m/s;  3.3 * 2.816 / (1 + 0.1*126/42) = 9.2928/1.3
    # = 7.148307692 m/s;  1.35 (0.8*1.4*50 - 16) = 54 m/s -> the turbulence bound governs.
    assert gust.eog_amplitude(16.0, 'A', 'I') == pytest.approx(7.148307692, rel=1e-9)
    # near V_e1 the first bound governs: class III, V_e1 = 42 m/s, at 40 m/s: 1.35 * 2 = 2.7 m/s
    assert gust.eog_amplitude(40.0, 'A', 'III') == pytest.approx(2.7, rel=1e-12)


def test_gust_wind_starts_at_start_time():
    w = GustWind(16.0, 'A', 'I', start_time=550.0)
    vg = 7.148307692
    # 1e-8: the hand value above has 10 digits
    assert w.speed(550.0 + 5.25) == pytest.approx(16.0 + 0.74 * vg, rel=1e-8)
    assert np.array_equal(w.speed([0.0, 549.99, 560.51, 1e4]), [16.0] * 4)
    assert w.mean == 16.0


# ------------------------------------------------------------------ scenario block

def test_config_builds_each_type(tmp_path):
    write(tmp_path, '0,10\n100,20\n')
    cases = [
        ({'type': 'constant', 'speed': 16.0}, ConstantWind, [16.0, 16.0]),
        ({'type': 'step', 'speed': 16.0, 'step': 1.0, 'time': 50.0}, StepWind, [16.0, 17.0]),
        ({'type': 'ramp', 'start_speed': 12, 'end_speed': 18, 'start_time': 10, 'end_time': 110},
         RampWind, [12.0, 18.0]),
        ({'type': 'csv', 'file': 'wind.csv'}, CsvWind, [10.0, 20.0]),
        ({'type': 'eog', 'mean': 16.0, 'class': 'A', 'turbine_class': 'I', 'start_time': 550},
         GustWind, [16.0, 16.0]),
    ]
    for block, cls, expect in cases:
        w = wind_from_config(block, SRC, base_dir=str(tmp_path))
        assert isinstance(w, cls)
        # exact: values before the change / long after it
        np.testing.assert_allclose(w.speed([0.0, 200.0]), expect, atol=1e-12)
    w = wind_from_config({'type': 'turbulent', 'mean': 16.0, 'class': 'A', 'seed': 1,
                          'duration': 600, 'dt': 0.05}, SRC)
    assert isinstance(w, TurbulentWind) and w.mean == 16.0
    # the record mean is exact by construction (see test_turbulence); 1e-9 m/s
    assert abs(w.v.mean() - 16.0) < 1e-9


@pytest.mark.parametrize('block, key, words', [
    ({'type': 'breeze'}, 'wind.type', "'constant', 'step', 'ramp', 'csv', 'turbulent', 'eog', 'turbsim'"),
    ({'speed': 3.0}, 'wind.type', 'missing'),
    ({'type': 'constant', 'speed': 80.0}, 'wind.speed', '[0, 70] m/s'),
    ({'type': 'constant', 'speed': -1.0}, 'wind.speed', '[0, 70] m/s'),
    ({'type': 'constant'}, 'wind.speed', 'missing'),
    ({'type': 'constant', 'speed': 10.0, 'gust': 1}, 'wind.gust', 'unknown key'),
    ({'type': 'step', 'speed': 69.0, 'step': 5.0, 'time': 1.0}, 'wind.step', '[0, 70] m/s'),
    ({'type': 'ramp', 'start_speed': 1, 'end_speed': 2, 'start_time': 10, 'end_time': 5},
     'wind.end_time', 'not after start_time'),
    ({'type': 'turbulent', 'mean': 16.0, 'class': 'D'}, 'wind.class', "'A+', 'A', 'B', 'C'"),
    ({'type': 'turbulent', 'mean': 16.0, 'dt': 0.0}, 'wind.dt', '(0, 1] s'),
    ({'type': 'turbulent', 'mean': 16.0, 'seed': 1.5}, 'wind.seed', 'not an integer'),
    ({'type': 'eog', 'mean': 60.0}, 'wind.mean', 'V_e1 = 56'),
    ({'type': 'eog', 'mean': 16.0, 'turbine_class': 'IV'}, 'wind.turbine_class', "'I', 'II', 'III'"),
    ({'type': 'csv', 'file': 'missing.csv'}, 'wind.file', 'file not found'),
    ('16 m/s', 'wind', 'expected a mapping'),
])
def test_config_errors_name_source_key_range(block, key, words):
    with pytest.raises(ConfigError) as e:
        wind_from_config(block, SRC)
    msg = str(e.value)
    assert msg.startswith(f"{SRC}: key '{key}'") and words in msg, msg


def test_config_csv_error_keeps_file_and_line(tmp_path):
    write(tmp_path, '0,10\n-1,12\n')
    with pytest.raises(ConfigError) as e:
        wind_from_config({'type': 'csv', 'file': 'wind.csv'}, SRC, base_dir=str(tmp_path))
    msg = str(e.value)
    assert msg.startswith(f"{SRC}: key 'wind.file'") and 'wind.csv: line 2' in msg


def test_wind_types_listed():
    assert WIND_TYPES == ('constant', 'step', 'ramp', 'csv', 'turbulent', 'eog', 'turbsim')
