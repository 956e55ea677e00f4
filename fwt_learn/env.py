"""``fwt/FloatingTurbine-v0``: the closed loop of ``fwt simulate`` as a Gymnasium environment (docs/learning.md).

One step is one control interval (the scenario's controller.dt, 0.05 s): the action sets the command of t_k,
the plant integrates to t_k+1 with the compiled kernels of ``fwt simulate`` (fwt_compose.stepping, through
fwt_compose.closed_loop.command_step), and the observation is the measurement of t_k+1, what the contract's
/fwt/measurement carries. With the baseline controller as the policy a rollout is ``fwt simulate``'s run bit
for bit (test/test_learn_env.py).
"""
from __future__ import annotations

import math
import warnings

import gymnasium as gym
import numpy as np

from fwt_compose.closed_loop import OK
from fwt_compose.stepping import F_REWARD, I_K, I_LIMITED, I_N

from .episodes import ENV_ID, DEFAULT_RESIDUAL_LIMIT, LearnConfigError, Scenarios, check_options, feature_names


class ActionError(ValueError):
    """An action the environment refuses: NaN, the wrong shape, or outside the action space (out_of_space='error')."""


class FloatingTurbineEnv(gym.Env):
    """A floating wind turbine under a learned controller, one control interval per step.

    scenario: a scenario name (config/scenarios, default ``learn``: spar 1, IEC A turbulence at 16 m/s, Table 3
    sea, 600 s) or YAML path, or a list of them (each reset draws one, or options={'scenario': i});
    overrides: scenario keys merged into each, e.g. {'platform': 'spar2', 'variant': {'model': '9dof'}}.
    mode: 'pitch' (action: collective pitch demand, rad; torque: the baseline's law), 'pitch_torque' (pitch rad,
    generator torque N·m) or 'residual' (action in [-1, 1] times residual_limit rad added to the baseline PI's
    pitch). The pitch and torque rate limits and ranges of the controller file act on every command, as on the
    baseline's (fwt_compose.stepping); the steps where they changed the command are counted (info['limited_steps']).
    history: past measurements appended to the observation. reward: None (DEFAULT_REWARD), 'paper_J' or
    {term: weight}. out_of_space: 'error' (an action outside the space raises ActionError) or 'clip' (clipped to
    the space, with a warning per episode and the count in info['clipped_steps']). seeds: 'episode' (each reset
    draws the wind and wave seeds from the reset seed) or 'scenario' (the file's seeds every episode).
    keep_rows: keep every output row of the episode (env.unwrapped.rows()).
    """

    metadata = {'render_modes': []}

    def __init__(self, scenario='learn', overrides=None, mode='pitch', history=0,
                 residual_limit=DEFAULT_RESIDUAL_LIMIT, reward=None, out_of_space='error', seeds='episode',
                 keep_rows=True, render_mode=None):
        if render_mode is not None:
            raise LearnConfigError(f'{ENV_ID}: render_mode={render_mode!r}; this environment does not render '
                                   f'(None only): record a rollout with keep_rows and plot its rows')
        self.options = check_options(scenario, overrides, mode, history, residual_limit, reward, out_of_space, seeds,
                                     keep_rows)
        self.scenarios = Scenarios(self.options)
        lo, hi = self.scenarios.observation_bounds()
        self.observation_space = gym.spaces.Box(lo, hi, dtype=np.float64)
        alo, ahi, self.action_labels = self.scenarios.action_bounds()
        self.action_space = gym.spaces.Box(alo, ahi, dtype=np.float64)
        self.feature_names = feature_names(self.options.history)
        self._lo, self._hi = alo.tolist(), ahi.tolist()
        self._na = alo.shape[0]
        self._clip = self.options.out_of_space == 'clip'
        self._ep = None
        self._over = True
        self.episode_info = {}

    # ------------------------------------------------------------------ Gymnasium API
    def reset(self, *, seed=None, options=None):
        """A new episode. seed: seeds the environment's generator (then the same seed gives the same episode);
        options: {'scenario': index}, {'wind_seed': int, 'wave_seed': int} to choose them instead of drawing."""
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = sorted(set(options) - {'scenario', 'wind_seed', 'wave_seed'})
        if unknown:
            raise LearnConfigError(f"{ENV_ID}: reset option {unknown[0]!r}; accepted: scenario, wind_seed, wave_seed")
        n_scn = len(self.scenarios.base)
        i = int(self.np_random.integers(n_scn)) if 'scenario' not in options else options['scenario']
        if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < n_scn:
            raise LearnConfigError(f"{ENV_ID}: reset option scenario={options['scenario']!r}; expected an index in "
                                   f'[0, {n_scn - 1}]')
        drawn = self.np_random.integers(0, 2**31 - 1, size=2).tolist()
        if self.options.seeds == 'scenario':
            drawn = [None, None]
        ws = options.get('wind_seed', drawn[0])
        vs = options.get('wave_seed', drawn[1])
        for name, s in (('wind_seed', ws), ('wave_seed', vs)):
            if s is not None and (isinstance(s, bool) or not isinstance(s, (int, np.integer)) or not 0 <= s < 2**63):
                raise LearnConfigError(f'{ENV_ID}: reset option {name}={s!r}; expected an integer in [0, 2^63)')
        self._ep, scn, ws, vs = self.scenarios.episode(i, ws, vs)
        self._ist, self._fst = self._ep.ist, self._ep.fst
        self._over = False
        self._clipped = 0
        self.episode_info = {'scenario': scn.source, 'wind_seed': ws, 'wave_seed': vs,
                             'duration': scn.duration, 'dt': scn.dt, 'model': self._ep.model.model}
        return self._ep.obs.copy(), dict(self.episode_info)

    def step(self, action):
        if self._over:
            raise RuntimeError(f'{ENV_ID}: step() after the episode ended (or before reset()): call reset() first')
        a0, a1 = self._action(action)
        ep = self._ep
        code = ep.step(a0, a1)
        ist = self._ist
        reward = float(self._fst[F_REWARD])
        if code == OK and ist[I_K] < ist[I_N]:
            return ep.obs.copy(), reward, False, False, {}
        self._over = True
        terminated = code != OK
        info = {'limited_steps': int(ist[I_LIMITED]), 'clipped_steps': self._clipped,
                'time': float(ep.fst[0] + ist[I_K] * ep.fst[1]),
                'stopped': ep.stop_message() if terminated else ''}
        if self.options.keep_rows:
            info['J'] = self.episode_J()
        return ep.obs.copy(), reward, terminated, not terminated, info

    # ------------------------------------------------------------------ the action
    def _action(self, action):
        """(a0, a1) of an action: ActionError for NaN, a wrong shape or (out_of_space='error') a value outside the
        space; clipped with a warning per episode for out_of_space='clip'."""
        try:
            vals = action.tolist() if type(action) is np.ndarray else np.asarray(action, dtype=float).tolist()
        except (TypeError, ValueError) as exc:
            raise ActionError(f'{ENV_ID}: action {action!r} is not a number array ({exc}); expected shape '
                              f'({self._na},): {", ".join(self.action_labels)}') from None
        if not isinstance(vals, list) or len(vals) != self._na or any(isinstance(v, list) for v in vals):
            raise ActionError(f'{ENV_ID}: action of shape {np.shape(action)}; expected shape ({self._na},): '
                              f'{", ".join(self.action_labels)}')
        lo, hi = self._lo, self._hi
        a0 = vals[0]
        a1 = vals[1] if self._na == 2 else 0.0
        if lo[0] <= a0 <= hi[0] and (self._na == 1 or lo[1] <= a1 <= hi[1]):
            return float(a0), float(a1)
        out = []
        for j, v in enumerate(vals):
            if not math.isfinite(v):
                raise ActionError(f'{ENV_ID}: action[{j}] ({self.action_labels[j]}) is {v}; expected a finite '
                                  f'number in [{lo[j]:g}, {hi[j]:g}]')
            if not lo[j] <= v <= hi[j]:
                if not self._clip:
                    raise ActionError(f'{ENV_ID}: action[{j}] ({self.action_labels[j]}) = {v:g} is outside the '
                                      f'action space [{lo[j]:g}, {hi[j]:g}]; clip it in the policy, or make the '
                                      f"environment with out_of_space='clip'")
                if self._clipped == 0:
                    warnings.warn(f'{ENV_ID}: action[{j}] ({self.action_labels[j]}) = {v:g} outside '
                                  f'[{lo[j]:g}, {hi[j]:g}] clipped (out_of_space=clip; warned once per episode, '
                                  f"counted in the final info's clipped_steps)", stacklevel=3)
                v = min(max(v, lo[j]), hi[j])
            out.append(float(v))
        self._clipped += 1
        return out[0], (out[1] if self._na == 2 else 0.0)

    # ------------------------------------------------------------------ what else a user needs
    @property
    def episode(self):
        """The running fwt_compose.stepping.Episode (its plant, controller, wind samples, arrays)."""
        return self._ep

    def rows(self) -> np.ndarray:
        """The output rows of the episode so far (keep_rows): row j at t_j with its command (the last row with
        the last command held); columns: the model's channels (self.channels())."""
        if not self.options.keep_rows:
            raise RuntimeError(f'{ENV_ID}: rows() needs keep_rows=True')
        return self._ep.rows()

    def channels(self) -> list:
        return [c[0] for c in self._ep.model.channels]

    def episode_J(self) -> float:
        """Eq. 15 over the episode's rows (J = σ²(k_φ·φ̇) + σ²(k_xt·x_t), fwt_studies' definition, all rows)."""
        rows = self.rows()
        ci = self._ep.model.channel_index
        from fwt_compose.stepping import K_PHI, K_XT
        return float(np.var(K_PHI * rows[:, ci['rotor_speed']]) + np.var(K_XT * rows[:, ci['tower_top']]))

    def baseline_controller(self):
        """A fresh baseline controller of the episode's scenario, reset to its initial state as fwt simulate
        resets it: the reference policy (fwt_controller.baseline.Measurement -> Command)."""
        from fwt_compose.scenario import build_controller
        ep = self._ep
        c = build_controller(ep.scenario)
        m = ep.model
        x0 = ep.plant.x
        c.reset(gen_speed=x0[m.n_dof + m.dof('rotor_azimuth')] * m.gearbox_ratio, pitch=ep.plant.pitch,
                gen_torque=ep.plant.gen_torque)
        return c
