"""The vectorized form of fwt/FloatingTurbine-v0: N episodes of one scenario stepped by one compiled call per step.

``gymnasium.make_vec('fwt/FloatingTurbine-v0', num_envs=N, vectorization_mode='vector_entry_point', ...)`` or
:class:`FloatingTurbineVectorEnv` directly. Every step is :func:`fwt_compose.stepping.batch_step` over the N
episodes (compiled, without the GIL; ``threads`` > 1 cuts the batch into that many slices stepped at once in as
many threads); each episode is the single environment's episode with the same options
(so the same bits, test/test_learn_env.py). Episodes that end are reset on the next step (Gymnasium's
NEXT_STEP autoreset: that step's action is ignored for them, their reward is 0). Each episode's wind and wave
seeds are drawn from the vector environment's generator, seeded by reset(seed=...).
"""
from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from fwt_compose.closed_loop import OK
from fwt_compose.stepping import F_REWARD, I_K, I_N, I_STATUS, EpisodeBatch

from .env import ActionError
from .episodes import ENV_ID, DEFAULT_RESIDUAL_LIMIT, LearnConfigError, Scenarios, check_options


class FloatingTurbineVectorEnv(gym.vector.VectorEnv):
    """num_envs episodes of one scenario; threads: slices of the batch stepped at once (None or 1: the calling
    thread only). The other options are those of fwt_learn.env.FloatingTurbineEnv (one scenario only; rows are
    not kept)."""

    metadata = {'render_modes': [], 'autoreset_mode': AutoresetMode.NEXT_STEP}

    def __init__(self, num_envs: int = 8, scenario='learn', overrides=None, mode='pitch', history=0,
                 residual_limit=DEFAULT_RESIDUAL_LIMIT, reward=None, out_of_space='error', seeds='episode',
                 threads=None, render_mode=None):
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= 4096:
            raise LearnConfigError(f'{ENV_ID}: num_envs={num_envs!r}; expected an integer in [1, 4096]')
        if threads is not None and (isinstance(threads, bool) or not isinstance(threads, (int, np.integer))
                                    or threads < 1):
            raise LearnConfigError(f'{ENV_ID}: threads={threads!r}; expected None or an integer >= 1')
        if render_mode is not None:
            raise LearnConfigError(f'{ENV_ID}: render_mode={render_mode!r}; this environment does not render')
        if not isinstance(scenario, str):
            raise LearnConfigError(f'{ENV_ID}: the vectorized form runs one scenario (one model), got {scenario!r}')
        self.options = check_options(scenario, overrides, mode, history, residual_limit, reward, out_of_space, seeds,
                                     keep_rows=False)
        self.scenarios = Scenarios(self.options)
        self.num_envs = int(num_envs)
        self.threads = threads
        lo, hi = self.scenarios.observation_bounds()
        self.single_observation_space = gym.spaces.Box(lo, hi, dtype=np.float64)
        alo, ahi, self.action_labels = self.scenarios.action_bounds()
        self.single_action_space = gym.spaces.Box(alo, ahi, dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._alo, self._ahi = alo, ahi
        self._na = alo.shape[0]
        self._batch = None
        self._autoreset = np.zeros(self.num_envs, dtype=bool)
        self._A = np.zeros((self.num_envs, 2))
        self._warned = False
        self.seeds = [None] * self.num_envs

    def _episode(self, i: int):
        if self.options.seeds == 'scenario':
            ws = vs = None
        else:
            ws, vs = self.np_random.integers(0, 2**31 - 1, size=2).tolist()
        ep, _scn, ws, vs = self.scenarios.episode(0, ws, vs)
        self.seeds[i] = (ws, vs)
        return ep

    def reset(self, *, seed=None, options=None):
        """N new episodes (seed: the generator of their seeds). options: none accepted."""
        super().reset(seed=seed)
        if options:
            raise LearnConfigError(f'{ENV_ID}: the vectorized form takes no reset options, got {sorted(options)}')
        eps = [self._episode(i) for i in range(self.num_envs)]
        if self._batch is not None:
            self.close_extras()
        self._batch = EpisodeBatch(eps, self.threads)
        self._autoreset[:] = False
        return self._batch.OBS.copy(), {}

    def step(self, actions):
        b = self._batch
        if b is None:
            raise RuntimeError(f'{ENV_ID}: step() before reset()')
        a = np.asarray(actions, dtype=float)
        if a.shape == (self.num_envs,) and self._na == 1:
            a = a[:, None]
        if a.shape != (self.num_envs, self._na):
            raise ActionError(f'{ENV_ID}: actions of shape {a.shape}; expected ({self.num_envs}, {self._na}): '
                              f'{", ".join(self.action_labels)} per environment')
        live = ~self._autoreset
        if not np.all(np.isfinite(a[live])):
            i, j = np.argwhere(~np.isfinite(a) & live[:, None])[0]
            raise ActionError(f'{ENV_ID}: actions[{i}, {j}] ({self.action_labels[j]}) is {a[i, j]}; expected a '
                              f'finite number in [{self._alo[j]:g}, {self._ahi[j]:g}]')
        out = ((a < self._alo) | (a > self._ahi)) & live[:, None]
        if out.any():
            i, j = np.argwhere(out)[0]
            if self.options.out_of_space == 'error':
                raise ActionError(f'{ENV_ID}: actions[{i}, {j}] ({self.action_labels[j]}) = {a[i, j]:g} is outside '
                                  f'the action space [{self._alo[j]:g}, {self._ahi[j]:g}]; clip it in the policy, '
                                  f"or make the environment with out_of_space='clip'")
            if not self._warned:
                warnings.warn(f'{ENV_ID}: {int(out.sum())} action values outside the action space clipped '
                              f'(out_of_space=clip; warned once)', stacklevel=2)
                self._warned = True
            a = np.clip(a, self._alo, self._ahi)
        self._A[:, :self._na] = a
        b.step(self._A)
        ist = b.IST
        status = ist[:, I_STATUS]
        rewards = b.FST[:, F_REWARD].copy()
        terminated = status != OK
        truncated = (status == OK) & (ist[:, I_K] >= ist[:, I_N])
        obs = b.OBS
        for i in np.flatnonzero(self._autoreset):
            b.load(i, self._episode(i))
        if self._autoreset.any():
            rewards[self._autoreset] = 0.0
            terminated[self._autoreset] = False
            truncated[self._autoreset] = False
        self._autoreset = terminated | truncated
        return obs.copy(), rewards, terminated, truncated, {}

    def close_extras(self, **kwargs):
        pool = getattr(self._batch, '_pool', None)
        if pool is not None:
            pool.shutdown()
