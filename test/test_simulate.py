"""In-process simulation: steady state, step response, reproducibility, output files."""
import subprocess
import sys

import numpy as np
import pytest

from fwt_compose.scenario import load_scenario
from fwt_compose.simulate import read_result, run, write_result

RATED_ROTOR = 122.9096 / 97.0  # rad/s, PC_RefSpd / N


def _scenario(tmp_path, body, name='s.yaml'):
    p = tmp_path / name
    p.write_text(body)
    return load_scenario(str(p))


def test_steady_state_is_an_equilibrium_of_the_simulation(tmp_path):
    """Started in the operating point at constant wind, nothing moves.

    The steady state is solved to ~1e-10 relative; in 60 s an error that small grows to
    at most ~1e-7 rad/s through the lightly damped modes.
    """
    scn = _scenario(tmp_path, 'platform: spar1\nwind: {type: constant, speed: 16.0}\n'
                              'duration: 60.0\n')
    r = run(scn)
    for ch, tol in (('rotor_speed', 1e-7), ('pitch', 1e-8), ('surge', 1e-6), ('tower_top', 1e-7),
                    ('blade_pitch', 1e-8)):
        assert np.ptp(r[ch]) < tol, ch
    assert r['gen_power'][-1] == pytest.approx(5e6, rel=1e-4)


def test_small_wind_step_settles_back_to_rated_speed(tmp_path):
    """A +1 m/s step at 20 s: the PI integrator brings the rotor back to rated speed.

    The lightly damped platform mode (paper: negative-damping problem) keeps a decaying
    oscillation; after 900 s its amplitude in rotor speed is below 0.5 % of rated and the
    mean over the last 100 s equals rated to 0.1 % (integral action: zero steady error).
    """
    scn = _scenario(tmp_path, 'platform: spar1\nwind: {type: step, speed: 16.0, step: 1.0, '
                              'time: 20.0}\nduration: 900.0\n')
    r = run(scn)
    w = r['rotor_speed']
    t = r['time']
    late = t > 800.0
    assert np.max(w) > 1.02 * RATED_ROTOR                      # the step did excite the rotor
    assert np.mean(w[late]) == pytest.approx(RATED_ROTOR, rel=1e-3)
    assert np.max(np.abs(w[late] - RATED_ROTOR)) < 5e-3 * RATED_ROTOR
    assert np.max(np.abs(w[late] - RATED_ROTOR)) < 0.25 * np.max(np.abs(w - RATED_ROTOR))


def test_runs_repeat_bit_for_bit_and_files_round_trip(tmp_path):
    body = ('platform: spar2\nwind: {type: ramp, start_speed: 14, end_speed: 18, start_time: 5,'
            ' end_time: 40}\nduration: 50.0\n')
    a = run(_scenario(tmp_path, body, 'a.yaml'))
    b = run(_scenario(tmp_path, body, 'b.yaml'))
    assert np.array_equal(a.data, b.data)
    csv = write_result(a, str(tmp_path / 'out' / 'a.csv'))
    npz = write_result(a, str(tmp_path / 'out' / 'a.npz'))
    for path in (csv, npz):
        back = read_result(path)
        for i, name in enumerate(a.names):
            assert np.array_equal(back[name], a.data[:, i]), (path, name)
    import pandas as pd
    df = pd.read_csv(csv)
    assert list(df.columns)[:3] == ['time[s]', 'wind[m/s]', 'surge[m]']
    assert np.array_equal(df['rotor_speed[rad/s]'].to_numpy(), a['rotor_speed'])
    arr = np.genfromtxt(csv, delimiter=',', names=True)
    assert np.array_equal(arr['thrustN'], a['thrust'])


def test_csv_is_exact_for_every_float(tmp_path):
    """The CSV holds the shortest decimal of every float64 (fwt_compose.simulate.csv_rows): reading it back gives
    the same bits, for random bit patterns of every magnitude, subnormals, signed zeros and non-finite values
    (those rows are spelled by repr: nan, inf), and each value is Python's repr digits."""
    from fwt_compose.simulate import Result, csv_rows
    rng = np.random.default_rng(18)
    bits = rng.integers(0, 2**63, size=6000, dtype=np.int64) * rng.choice([1, -1], size=6000)
    x = bits.view(np.float64)
    x = x[np.isfinite(x)]
    special = [0.0, -0.0, 5e-324, -2.2250738585072014e-308, 1.7976931348623157e308, 0.1, 1e16, 1e-5, 123.0,
               1e22, 2.0**-1074 * 3, np.pi]
    data = np.concatenate([x[:3000 // 3 * 3], special]).reshape(-1, 3)
    data = np.vstack([data, [np.nan, 1.5, -np.inf], [np.inf, -0.0, 2.5]])
    channels = (('a', '-', ''), ('b', 'm', ''), ('c', 's', ''))
    path = write_result(Result(data=data, channels=channels), str(tmp_path / 'x.csv'))
    back = np.column_stack(list(read_result(path).values()))
    assert back.shape == data.shape
    assert np.array_equal(back.view(np.int64)[np.isfinite(data)], data.view(np.int64)[np.isfinite(data)])
    assert np.array_equal(np.isnan(back), np.isnan(data)) and np.array_equal(back[np.isinf(data)],
                                                                          data[np.isinf(data)])
    lines = open(path, encoding='utf-8').read().split('\n')
    assert lines[0] == 'a[-],b[m],c[s]' and lines[-1] == '' and len(lines) == data.shape[0] + 2
    assert [float(v) for v in lines[1].split(',')] == data[0].tolist()
    assert lines[-3] == 'nan,1.5,-inf'
    def digits(text):          # the significant digits: no sign, point, exponent or leading/trailing zeros
        return text.split('e')[0].lstrip('-').replace('.', '').strip('0')
    assert [digits(v) for line in lines[1:-3] for v in line.split(',')] == \
        [digits(repr(v)) for v in data[:-2].ravel().tolist()]
    assert csv_rows(np.empty((0, 3))) == b''


def test_integration_step_is_converged(tmp_path):
    """RK4 at 25 ms (2 substeps) against 6.25 ms (8 substeps): the 4th-order error is
    (1/4)^4 smaller in the fine run, so their difference is the coarse run's error;
    require < 1e-5 of rated rotor speed and < 1e-4 m of tower-top motion."""
    body = 'platform: spar1\nwind: {type: step, speed: 16.0, step: 2.0, time: 5}\nduration: 60\n'
    coarse = run(_scenario(tmp_path, body + 'substeps: 2\n', 'c.yaml'))
    fine = run(_scenario(tmp_path, body + 'substeps: 8\n', 'f.yaml'))
    assert np.max(np.abs(coarse['rotor_speed'] - fine['rotor_speed'])) < 1e-5 * RATED_ROTOR
    assert np.max(np.abs(coarse['tower_top'] - fine['tower_top'])) < 1e-4


def test_cli_simulate_default_scenario(tmp_path):
    out = tmp_path / 'run.csv'
    r = subprocess.run([sys.executable, '-m', 'fwt_cli.main', 'simulate', '--duration', '30',
                        '--output', str(out), '--quiet'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert 'rotor speed' in r.stdout and 'real time' in r.stdout
    assert out.exists() and (tmp_path / 'run.png').stat().st_size > 10_000
    data = read_result(str(out))
    assert data['time'][-1] == pytest.approx(30.0, abs=1e-9)


def test_measurement_nacelle_motion_equals_the_output_channels(tmp_path):
    """Plant.measure() takes the nacelle position and velocity from the kinematics alone; they
    are the same numbers as the tower_top_abs and nacelle_velocity channels (bit for bit)."""
    from fwt_sim.model import CHANNEL_INDEX
    from fwt_compose.simulate import make_plant
    scn = _scenario(tmp_path, 'platform: spar3\nwind: {type: step, speed: 16, step: 2, time: 1}\n'
                              'duration: 5.0\n')
    _, ctl, _, plant = make_plant(scn)
    for _ in range(60):
        plant.step(18.0, 18.0, 0.2, 43093.55)
    m = plant.measure()
    out = plant.record(18.0, 0.2, 43093.55)
    assert m['nacelle_position'] == out[CHANNEL_INDEX['tower_top_abs']]
    assert m['nacelle_velocity'] == out[CHANNEL_INDEX['nacelle_velocity']]
