"""The compiled closed loop (fwt_compose.closed_loop) against the step-at-a-time path (Plant + Python controller,
the path of the node graph).

Both call the same compiled kernels (model: advance, outputs, kinematics; controller: controller_step) in the
same order with the same arguments, so every comparison here is EXACT (np.array_equal, no tolerance): a single
differing bit is a bug in the sequence, not rounding. Durations are shortened to keep the file at a few seconds;
each case still crosses the event that matters (the wind step, the gust, the waves, the stop).
"""
import math
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest

from fwt_controller.baseline import (BaselineController, Measurement, controller_step,
                                     load_controller_params)
from fwt_compose import closed_loop
from fwt_compose.scenario import build_controller, load_scenario
from fwt_config.schema import resolve_named
from fwt_compose.simulate import make_plant, read_result, run, wind_samples

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))

CASES = {
    # the shipped scenarios, shortened; each keeps its character
    'default': ('default', {'duration': 130.0}),                          # the 1 m/s step at 100 s
    'turbulent+waves': ('turbulent', {'duration': 65.0}),     # IEC A turbulence, JONSWAP sea, a wave chunk edge
    # the 9-DOF model (issue 9): the same loop on its kernels
    '9dof default': ('default', {'duration': 110.0, 'variant': {'model': '9dof'}}),
    '9dof turbulent+waves': ('turbulent', {'duration': 65.0, 'variant': {'model': '9dof'}}),
    '9dof eog, nacelle feedback': ('eog', {'duration': 40.0, 'wind': {'start_time': 20.0},
                                           'variant': {'model': '9dof'}, 'controller': {'kind': 'nacelle_feedback'}}),
    'eog': ('eog', {'duration': 50.0, 'wind': {'start_time': 20.0}}),     # the whole 10.5 s gust
    # the controller variants
    'nacelle_feedback': ('turbulent', {'duration': 40.0, 'controller': {'kind': 'nacelle_feedback'}}),
    'constant_power': ('default', {'duration': 120.0, 'controller': {'file': 'nrel5mw_onshore', 'dt': 0.05}}),
    'below_rated_turbulent': ('turbulent', {'duration': 60.0, 'wind': {'mean': 9.0}}),
    'start_at_rest': ('default', {'duration': 40.0, 'initial': 'rest', 'wind': {'type': 'constant', 'speed': 8.0}}),
}


def _both(scn, controller_factory=None):
    if controller_factory is not None:
        return (run(scn, controller=controller_factory(), engine='compiled'),
                run(scn, controller=controller_factory(), engine='stepwise'))
    return run(scn, engine='compiled'), run(scn, engine='stepwise')


@pytest.mark.parametrize('case', list(CASES))
def test_compiled_loop_equals_step_at_a_time_bit_for_bit(case):
    name, over = CASES[case]
    a, b = _both(load_scenario(name, over))
    assert not a.stopped_early and not b.stopped_early
    assert a.data.shape == b.data.shape == (int(round(over['duration'] / 0.05)) + 1, len(a.names))
    assert a.names == b.names
    assert np.array_equal(a.data, b.data)
    assert np.std(a['rotor_speed']) > 0                 # something happened


def test_pitch_rate_against_measured_pitch_bit_for_bit():
    """The ROSCO-style rate limit (pitch_rate_reference: measured) through both paths."""
    path = resolve_named('nrel5mw_oc3', 'controller', 'controller')
    params = load_controller_params(path, {'dt': 0.05, 'pitch_rate_reference': 'measured'})
    scn = load_scenario('eog', {'duration': 40.0, 'wind': {'start_time': 10.0}})
    a, b = _both(scn, lambda: BaselineController(params))
    assert np.array_equal(a.data, b.data)


def test_a_run_that_leaves_its_range_stops_both_paths_at_the_same_step_with_the_same_message():
    """Started at rest in 30 m/s with almost no pitch action the rotor runs away: Plant.step raises PlantError;
    the compiled loop stops at the same step, keeps the same rows and reports the same message."""
    scn = load_scenario('default', {'duration': 200.0, 'initial': 'rest', 'wind': {'type': 'constant', 'speed': 30.0},
                                    'controller': {'gains': {'kp': 0.0001, 'Ti': 1000.0}}})
    a, b = _both(scn)
    assert b.stopped_early.startswith('the system left its physical range after t = ')
    assert a.stopped_early == b.stopped_early
    assert a.data.shape == b.data.shape and a.data.shape[0] < 4001
    assert np.array_equal(a.data, b.data)


@pytest.mark.parametrize('waves', [False, True], ids=['still water', 'waves'])
def test_blocks_do_not_change_the_numbers_and_the_objects_end_in_the_same_state(waves):
    """Block edges anywhere: in still water blocks of 7, 200, 201 and 4096 steps; with waves the plant's wave
    chunks (7 and 50 steps here, on both paths alike) set the blocks, and the step across a chunk edge takes its
    end value from the next chunk, as Plant.step does. Same rows in every case; the plant and the controller
    objects end where the step-at-a-time loop leaves them."""
    scn = load_scenario('turbulent', {'duration': 10.0, **({} if waves else {'waves': None})})
    n = 200
    for size in ((7, 50) if waves else (7, 200, 201, 4096)):
        _, ctl_s, wind, plant_s = make_plant(scn)
        if waves:
            plant_s.waves.chunk = size
        v = wind_samples(wind, 0.0, scn.dt, n)
        from fwt_compose.simulate import _run_stepwise
        ref, _ = _run_stepwise(plant_s, ctl_s, v, n, None)
        _, ctl, _, plant = make_plant(scn)
        if waves:
            plant.waves.chunk = size
        seen = []
        data, stopped = closed_loop.simulate(plant, ctl, v, n, progress=seen.append,
                                             block=4096 if waves else size)
        assert stopped == '' and np.array_equal(data, ref), size
        assert len(seen) == math.ceil((n + 1) / size) - 1
        assert np.array_equal(plant.x, plant_s.x) and plant.k == plant_s.k == n
        assert (plant.pitch, plant.gen_torque, plant.wind) == (plant_s.pitch, plant_s.gen_torque, plant_s.wind)
        assert ctl.state == ctl_s.state


def test_interrupt_keeps_the_computed_rows():
    """A KeyboardInterrupt between blocks (where Ctrl-C lands) returns the rows computed so far."""
    scn = load_scenario('default', {'duration': 60.0})
    ref = run(scn, engine='stepwise')
    _, ctl, wind, plant = make_plant(scn)
    n = 1200

    def interrupt(t):
        if t > 20.0:
            raise KeyboardInterrupt
    data, stopped = closed_loop.simulate(plant, ctl, wind_samples(wind, 0.0, scn.dt, n), n, progress=interrupt,
                                         block=300)
    assert stopped == 'interrupted at t = 30.00 s' and data.shape[0] == 600
    assert np.array_equal(data, ref.data[:600])


def test_controller_object_and_kernel_are_one_law():
    """BaselineController.step is controller_step on the object's arrays (the kernel the compiled loop calls)."""
    path = resolve_named('nrel5mw_oc3', 'controller', 'controller')
    a = BaselineController(load_controller_params(path, {'dt': 0.05}))
    b = BaselineController(load_controller_params(path, {'dt': 0.05}))
    a.reset(122.9, 0.2, 43093.55)
    b.reset(122.9, 0.2, 43093.55)
    s = b.kernel_state.copy()
    for k in range(500):
        m = Measurement(k * 0.05, 122.9 + 3 * math.sin(0.05 * k), 0.2 + 0.01 * math.cos(0.03 * k), 0.1)
        c = a.step(m)
        assert (c.pitch, c.gen_torque) == controller_step(b.kernel_constants, s, m.gen_speed, m.pitch, 0.1)
    assert a.state == tuple(s)


def test_sigint_stops_a_long_fwt_simulate_and_keeps_what_was_computed(tmp_path):
    """Ctrl-C (SIGINT) on a 1e5 s `fwt simulate`: it stops within a block, says so, exits 1 and writes the rows
    computed (as the partial result), which equal a run of that length."""
    out = tmp_path / 'long.npz'
    env = dict(os.environ, PYTHONPATH=ROOT)
    p = subprocess.Popen([sys.executable, '-m', 'fwt_cli.main', 'simulate', 'default', '--duration', '100000',
                          '--output', str(out), '--no-plot'], env=env, cwd=str(tmp_path),
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        t0 = time.monotonic()
        buf = ''
        while 'real time' not in buf and time.monotonic() - t0 < 120:      # the first progress line
            ch = p.stderr.read(1)
            if not ch:
                break
            buf += ch
        time.sleep(0.2)
        p.send_signal(signal.SIGINT)
        stdout, stderr = p.communicate(timeout=60)
    finally:
        if p.poll() is None:
            p.kill()
            p.wait()
    assert p.returncode == 1, stderr[-2000:]
    assert 'stopped early: interrupted at t = ' in stdout
    from fwt_config.files import partial_path
    part = partial_path(str(out))                   # a stopped run never writes the complete-result path
    assert f'partial result: {part}' in stdout and not out.exists()
    d = read_result(part)
    t_end = float(d['time'][-1])
    assert 1.0 < t_end < 1e5 and 'Traceback' not in stderr
    ref = run(load_scenario('default', {'duration': round(t_end, 6)}))
    assert np.array_equal(ref.data, np.column_stack([d[n] for n in ref.names]))


def test_stepwise_engine_for_other_controllers():
    """A controller without the kernel arrays runs step at a time (supports() says so)."""
    from fwt_controller.baseline import Command
    real = build_controller(load_scenario('default'))

    class Hold:
        params, steady_torque = real.params, real.steady_torque

        def step(self, m):
            return Command(0.2, 40_000.0)

        def reset(self, **kw):
            pass
    assert not closed_loop.supports(Hold())
    assert closed_loop.supports(real)
    r = run(load_scenario('default', {'duration': 5.0}), controller=Hold())
    assert np.all(r['blade_pitch'] == 0.2) and r.data.shape[0] == 101
