"""fwt/FloatingTurbine-v0 (fwt_learn): Gymnasium's checker, the rollout of the baseline policy against
``fwt simulate`` bit for bit, determinism of reset(seed=), termination and truncation, the vectorized form
against the single one, the policy controller of the node against the environment, and the bad inputs.

Short episodes of the shipped ``learn`` scenario (turbulence + Table 3 waves), 4-DOF; one 9-DOF rollout."""
import math
import os
import warnings

import numpy as np
import pytest

gym = pytest.importorskip('gymnasium')

import fwt_learn  # noqa: E402,F401
from fwt_compose.scenario import load_scenario  # noqa: E402
from fwt_compose.simulate import run  # noqa: E402
from fwt_controller.baseline import Measurement  # noqa: E402
from fwt_learn.env import ActionError, FloatingTurbineEnv  # noqa: E402
from fwt_learn.episodes import LearnConfigError  # noqa: E402
from fwt_learn.policy import LinearPolicy, PolicyController, PolicyError  # noqa: E402
from fwt_learn.vector import FloatingTurbineVectorEnv  # noqa: E402

ID = 'fwt/FloatingTurbine-v0'
SHORT = {'duration': 10.0}      # 200 control steps


def _simulate(info, overrides):
    """fwt simulate's run of the episode's scenario with the episode's seeds."""
    o = dict(overrides)
    o['wind'] = {'seed': info['wind_seed']}
    o['waves'] = {'seed': info['wave_seed']}
    return run(load_scenario('learn', o))


def _state_channels(channels):
    """Channels of a row that do not depend on that row's command (the last row of a rollout holds the last
    command, fwt simulate's the controller's next one)."""
    return [i for i, c in enumerate(channels) if c in ('time', 'wind', 'surge', 'pitch', 'tower_top', 'azimuth',
                                                       'surge_velocity', 'pitch_velocity', 'tower_top_velocity',
                                                       'rotor_speed', 'gen_speed', 'tower_top_abs',
                                                       'nacelle_velocity')]


def _baseline_rollout(env, seed):
    obs, info = env.reset(seed=seed)
    ctl = env.unwrapped.baseline_controller()
    n = 0
    while True:
        c = ctl.step(Measurement(0.0, obs[0], obs[1], obs[3]))
        obs, r, term, trunc, last = env.step(np.array([c.pitch, c.gen_torque]))
        n += 1
        if term or trunc:
            return info, n, term, trunc, last


@pytest.mark.parametrize('model', ['4dof', '9dof'])
def test_baseline_policy_is_fwt_simulate_bit_for_bit(model):
    """The baseline controller as the policy (mode pitch_torque, its own command every step) gives fwt simulate's
    rows: every row but the last bit for bit, and the state channels of the last one; the episode is truncated
    (not terminated) at the scenario's duration, after duration/dt steps."""
    ov = dict(SHORT, variant={'model': model})
    env = gym.make(ID, mode='pitch_torque', overrides=ov)
    info, n, term, trunc, last = _baseline_rollout(env, 11)
    assert (n, term, trunc, last['stopped'], last['limited_steps']) == (200, False, True, '', 0)
    rows = env.unwrapped.rows()
    ref = _simulate(info, ov).data
    assert rows.shape == ref.shape
    assert np.array_equal(rows[:-1], ref[:-1])
    s = _state_channels(env.unwrapped.channels())
    assert np.array_equal(rows[-1, s], ref[-1, s])


def test_zero_residual_is_the_baseline():
    """Mode residual with a zero action runs the baseline PI inside the step: the same rows as fwt simulate."""
    env = gym.make(ID, mode='residual', overrides=SHORT)
    obs, info = env.reset(seed=5)
    for _ in range(200):
        obs, r, term, trunc, last = env.step(np.zeros(1))
    assert trunc and not term
    assert np.array_equal(env.unwrapped.rows()[:-1], _simulate(info, SHORT).data[:-1])


def test_checker_and_spaces():
    """gymnasium's env checker passes (it resets with seeds and compares, steps, checks the spaces); the
    observation is the contract's measurement with the stated bounds."""
    from gymnasium.utils.env_checker import check_env
    env = gym.make(ID, mode='residual', overrides={'duration': 2.0}, history=2)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter('always')
        check_env(env.unwrapped)
    assert not [x for x in w if 'fwt' in str(x.message)], [str(x.message) for x in w]
    u = env.unwrapped
    assert u.observation_space.shape == (15,) and u.action_space.shape == (1,)
    assert u.feature_names[:5] == ['gen_speed', 'pitch', 'gen_torque', 'nacelle_velocity', 'nacelle_acceleration']
    assert u.feature_names[5] == 'gen_speed@-1'
    lo, hi = u.observation_space.low, u.observation_space.high
    assert (lo[0], hi[0]) == (-97.0, 485.0)             # rotor speed -1 .. 5 rad/s (fwt_sim.plant), gear 97
    assert (lo[1], hi[1]) == (0.0, pytest.approx(math.pi / 2, rel=1e-4))
    assert np.isinf(hi[3]) and np.isinf(hi[4])


def test_reset_seed_is_deterministic_and_acceleration_is_the_plants():
    """reset(seed=s) gives the same episode (seeds, observation, rewards); another s another episode. The first
    observation's acceleration is Plant.nacelle_acceleration's at t_0 (the same kernels)."""
    env = gym.make(ID, mode='residual', overrides=SHORT, history=1)
    runs = []
    for seed in (3, 3, 4):
        obs, info = env.reset(seed=seed)
        rew = [env.step(np.array([0.5 * math.sin(0.1 * k)]))[1] for k in range(40)]
        runs.append((info['wind_seed'], info['wave_seed'], obs.copy(), np.array(rew)))
    assert runs[0][:2] == runs[1][:2] and runs[0][:2] != runs[2][:2]
    assert np.array_equal(runs[0][2], runs[1][2]) and np.array_equal(runs[0][3], runs[1][3])
    assert not np.array_equal(runs[0][3], runs[2][3])
    env.reset(seed=3)
    ep = env.unwrapped.episode
    plant = ep.plant
    plant.wind = float(ep.v[0])
    assert runs[0][2][4] == plant.measure(acceleration=True)['nacelle_acceleration']
    assert np.array_equal(runs[0][2][:5], runs[0][2][5:])           # the history starts filled with t_0


def test_terminated_when_the_plant_leaves_its_range():
    """Zero generator torque at fine pitch lets the rotor overspeed: terminated (not truncated), the reason in
    the info, the termination penalty 2 per remaining step, and step() refuses until reset."""
    env = gym.make(ID, mode='pitch_torque', overrides={'duration': 120.0})
    env.reset(seed=1)
    for k in range(2400):
        obs, r, term, trunc, info = env.step(np.array([0.0, 0.0]))
        if term or trunc:
            break
    assert term and not trunc
    assert 'physical range' in info['stopped'] and 'rotor speed' in info['stopped']
    assert r == -2.0 * (2400 - k)
    with pytest.raises(RuntimeError, match='reset'):
        env.step(np.array([0.0, 0.0]))


def test_vector_env_is_the_single_env():
    """The vectorized form (one compiled call per step for all episodes) gives each episode the single
    environment's observations and rewards bit for bit (its seeds in env.seeds); an episode that ends is reset
    on the next step (NEXT_STEP: reward 0, the new episode's first observation). Stepped in two threads (two
    slices of the batch at once) it gives the same bits."""
    venv = gym.make_vec(ID, num_envs=2, vectorization_mode='vector_entry_point', mode='residual',
                        overrides={'duration': 1.0}, threads=1)
    obs, _ = venv.reset(seed=9)
    seeds = list(venv.unwrapped.seeds)
    acts = np.array([[0.3], [-0.2]])
    vobs, vrew = [obs.copy()], []
    for _ in range(20):
        obs, r, term, trunc, _ = venv.step(acts)
        vobs.append(obs.copy())
        vrew.append(r.copy())
    assert trunc.all() and not term.any()
    obs, r, term, trunc, _ = venv.step(acts)
    assert np.array_equal(r, [0.0, 0.0]) and not (term.any() or trunc.any())
    env = FloatingTurbineEnv(mode='residual', overrides={'duration': 1.0}, keep_rows=False)
    for i in range(2):
        o, _ = env.reset(options={'wind_seed': seeds[i][0], 'wave_seed': seeds[i][1]})
        assert np.array_equal(o, vobs[0][i])
        for k in range(20):
            o, rr, *_ = env.step(acts[i])
            assert np.array_equal(o, vobs[k + 1][i]) and rr == vrew[k][i]
    assert venv.unwrapped.seeds != seeds                          # the reset episodes drew new seeds
    venv2 = FloatingTurbineVectorEnv(3, mode='residual', overrides={'duration': 1.0}, threads=2)
    obs2, _ = venv2.reset(seed=9)                                 # two slices, stepped in two threads at once
    assert np.array_equal(obs2[:2], vobs[0])
    for k in range(20):
        obs2, r2, *_ = venv2.step(np.array([[0.3], [-0.2], [0.0]]))
        assert np.array_equal(obs2[:2], vobs[k + 1]) and np.array_equal(r2[:2], vrew[k])
    venv2.close()


def test_policy_controller_runs_the_env_step(tmp_path):
    """PolicyController (what examples/policy_controller.py runs in the graph) computes, from the measurements,
    the command the environment applied for the same policy, bit for bit; the file round-trips."""
    rng = np.random.default_rng(0)
    mu = np.array([122.9, 0.2, 43093.0, 0.0, 0.0] * 2)
    sigma = np.array([5.0, 0.05, 1000.0, 0.5, 0.5] * 2)
    pol = LinearPolicy(rng.normal(size=(1, 10)), [0.1], mu, sigma, history=1, residual_limit=0.03)
    pol = LinearPolicy.load(pol.save(str(tmp_path / 'p.npz')))
    env = gym.make(ID, mode='residual', overrides={'duration': 5.0}, history=1, residual_limit=0.03)
    obs, _ = env.reset(seed=2)
    from fwt_compose.scenario import build_controller
    ctl = PolicyController(pol, build_controller(env.unwrapped.episode.scenario).params)
    ci = env.unwrapped.episode.model.channel_index
    for k in range(100):
        cmd = ctl.command(*obs[:5])
        obs, *_ = env.step(pol.act(obs))
        row = env.unwrapped.rows()[k]
        assert cmd == (row[ci['blade_pitch']], row[ci['gen_torque']])


def test_bad_actions():
    """NaN, a wrong shape and a value outside the space are refused with the entry, the value and the range;
    out_of_space='clip' clips with one warning per episode and counts the clipped steps."""
    env = gym.make(ID, mode='pitch_torque', overrides={'duration': 1.0})
    env.reset(seed=0)
    with pytest.raises(ActionError, match=r'action\[0\] \(pitch demand \(rad\)\) is nan'):
        env.step(np.array([math.nan, 0.0]))
    with pytest.raises(ActionError, match=r'action\[1\] \(generator torque demand \(N m\)\) = 1e\+06 is outside the action space \[0, 47402.9\]'):
        env.step(np.array([0.1, 1e6]))
    with pytest.raises(ActionError, match=r'expected shape \(2,\)'):
        env.step(np.array([0.1]))
    env = gym.make(ID, mode='residual', overrides={'duration': 1.0}, out_of_space='clip')
    env.reset(seed=0)
    with pytest.raises(ActionError, match='is inf'):
        env.step(np.array([math.inf]))
    with pytest.warns(UserWarning, match='clipped'):
        env.step(np.array([3.0]))
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        for _ in range(19):
            *_, info = env.step(np.array([-5.0]))
    assert info['clipped_steps'] == 20


def test_bad_options_and_scenarios(tmp_path):
    """Options and scenarios the environment cannot run: one clear error naming the option or the file."""
    cases = [({'mode': 'torque'}, "mode='torque'; accepted: 'pitch', 'pitch_torque', 'residual'"),
             ({'history': -1}, 'history=-1; expected an integer in'),
             ({'reward': {'speed': 1.0}}, "unknown reward term 'speed'"),
             ({'reward': {'rotor_speed': -1.0}}, 'expected a finite weight >= 0'),
             ({'scenario': 'nosuch'}, "scenario 'nosuch'"),
             ({'overrides': {'duration': 0.07}}, 'duration'),
             ({'render_mode': 'human'}, 'does not render')]
    for kw, msg in cases:
        with pytest.raises(LearnConfigError, match=msg.replace('(', r'\(').replace(')', r'\)')
                           .replace('[', r'\[').replace('.', r'\.')):
            FloatingTurbineEnv(**kw)
    bad = tmp_path / 'calm.yaml'
    bad.write_text('name: calm\nplatform: spar1\nwind: {type: constant, speed: 80.0}\nduration: 10\n')
    with pytest.raises(LearnConfigError, match='calm.yaml'):
        FloatingTurbineEnv(scenario=str(bad)).reset(seed=0)
    with pytest.raises(LearnConfigError, match='one scenario'):
        FloatingTurbineVectorEnv(2, scenario=['learn', 'default'])


def test_bad_policy_files(tmp_path):
    """A policy file that does not load: the file and the entry named."""
    p = tmp_path / 'junk.npz'
    p.write_bytes(b'not a zip')
    with pytest.raises(PolicyError, match='junk.npz: not a policy file'):
        LinearPolicy.load(str(p))
    with pytest.raises(PolicyError, match='no such policy file'):
        LinearPolicy.load(str(tmp_path / 'none.npz'))
    good = LinearPolicy(np.zeros((1, 5)), [0.0], np.zeros(5), np.ones(5))
    q = tmp_path / 'short.npz'
    np.savez(q, **{k: v for k, v in np.load(good.save(str(tmp_path / 'g.npz'))).items() if k != 'sigma'})
    with pytest.raises(PolicyError, match="entry 'sigma' missing"):
        LinearPolicy.load(str(q))
    r = tmp_path / 'shape.npz'
    d = dict(np.load(str(tmp_path / 'g.npz')))
    d['W'] = np.zeros((1, 7))
    np.savez(r, **d)
    with pytest.raises(PolicyError, match=r"entry 'W' has shape \(1, 7\); expected \(1, 5\)"):
        LinearPolicy.load(str(r))
