"""The execution path of `fwt optimize` (issue 12): a sweep's shortcuts give the numbers of the plain path.

A worker keeps the models, the parsed controller file and each platform's steady state, receives its runs in
batches of one spar and seed, and runs them in the compiled closed loop. Every row must equal, bit for bit,
the row of the same task computed the long way: a fresh scenario, model, controller and steady state, the
step-at-a-time loop (the node graph's path) and the same statistics. Short runs (20 s) keep this file fast.
"""
import numpy as np
import pytest

from fwt_studies import sweep_config, sweep_cost, sweep_grid, sweep_run, sweep_task

TINY = {'spars': ['spar1', 'spar2'], 'seeds': 2, 'duration': 20.0, 'transient': 5.0, 'optimum': 'grid',
        'grid': {'n_kp': 2, 'n_Ti': 2, 'boundary_points': []}}


@pytest.fixture(scope='module')
def cfg():
    return sweep_config.load_config('optimize', TINY)


def _row_the_long_way(task):
    """The row of a task without any of the sweep's caches: scenario, model, controller and steady state built
    from the files, the step-at-a-time loop, the same statistics."""
    from fwt_controller.baseline import load_controller_params
    from fwt_compose.scenario import build_controller, build_model_for, build_wind
    from fwt_config.schema import resolve_named
    from fwt_compose.simulate import run
    s = task['settings']
    scn = sweep_task._scenario(task['spar'], task['kp'], task['Ti'], sweep_task._wind_block(s, task['seed']), s, s['duration'])
    res = run(scn, model=build_model_for(scn), controller=build_controller(scn), wind=build_wind(scn),
              engine='stepwise')
    p = load_controller_params(resolve_named(s['controller'], 'controller', 'controller'))
    stats = sweep_cost.run_stats(res, s['transient'], p.rated_gen_speed / p.gearbox_ratio, s['k_phi'], s['k_xt'])
    from fwt_compose.motion_metrics import motion_array
    motion = sweep_task.motion_columns(motion_array(res.data, res.channels, s['transient'], p.max_pitch_rate,
                                                    p.min_pitch))
    return {'spar': task['spar'], 'kp': float(task['kp']), 'Ti': float(task['Ti']), 'seed': int(task['seed']),
            **stats, **motion}


def test_sweep_rows_equal_the_plain_path_bit_for_bit(cfg):
    tasks = sweep_grid.make_tasks(cfg)
    pick = [tasks[0], tasks[3], tasks[-1]]          # both spars, both seeds, grid and OC3 gains
    winds = sweep_task.sweep_winds(pick)
    for t in pick:
        assert sweep_task.evaluate(t, winds[t['seed']]) == _row_the_long_way(t)


def test_batches_keep_order_and_group_one_spar_and_seed(cfg):
    tasks = sweep_grid.make_tasks(cfg)
    bs = sweep_run.batches(tasks, size=3)
    assert [t for b in bs for t in b] == tasks
    for b in bs:
        assert 1 <= len(b) <= 3
        assert len({(t['spar'], t['seed']) for t in b}) == 1
    # a new batch starts only where the (spar, seed) changes or the batch is full
    for a, b in zip(bs, bs[1:]):
        assert len(a) == 3 or (a[0]['spar'], a[0]['seed']) != (b[0]['spar'], b[0]['seed'])
    winds = sweep_task.sweep_winds(bs[0])
    assert sweep_task.evaluate_batch(bs[0], winds[bs[0][0]['seed']]) == [sweep_task.evaluate(t, winds[t['seed']]) for t in bs[0]]


def test_steady_state_is_shared_by_the_gain_pairs_of_a_platform(cfg):
    """The cached initial state is the steady state solved afresh with any other gains."""
    from fwt_sim.model import build_model
    from fwt_sim.platform import load_platform
    from fwt_compose.scenario import build_controller
    from fwt_compose.simulate import initial_state
    from fwt_sim.turbine import load_turbine
    s = sweep_config.settings_signature(cfg)
    wb = sweep_task._wind_block(s, 1)
    a = sweep_task._initial(s, 'spar2', build_controller(sweep_task._scenario('spar2', 0.004, 10.0, wb, s, 20.0)), 16.0)
    t = load_turbine('nrel5mw')
    b = initial_state(build_model(t, load_platform('spar2', t)),
                      build_controller(sweep_task._scenario('spar2', 0.03, 90.0, wb, s, 20.0)), 16.0, 'steady')
    assert np.array_equal(a[0], b[0]) and a[1:] == b[1:]
