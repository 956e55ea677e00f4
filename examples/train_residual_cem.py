#!/usr/bin/env python3
"""Train a linear residual pitch policy on fwt/FloatingTurbine-v0 with the cross-entropy method (numpy only).

    .venv/bin/python examples/train_residual_cem.py --out out/policy.npz      # ~30 s of CPU, one core

The policy adds tanh(W (obs - mu)/sigma + b) x residual_limit (rad) to the baseline PI's pitch command
(mode 'residual'); obs is the measurement of the contract (generator speed, applied pitch and torque, nacelle
fore-aft velocity and acceleration). CEM: each generation draws --population weight vectors from a Gaussian,
runs each on the same --episodes training episodes (seeds from --seed; never the evaluation seeds), keeps the
best --elite fraction and refits the Gaussian to them. All candidates x episodes of a generation run as ONE
vectorized environment (fwt_learn.vector, one compiled call per control step), so a generation costs about
population x episodes x duration / dt environment steps.

The zero policy is the baseline itself (the residual is tanh(0) = 0): the script prints its return beside the
best candidate's, and a candidate must beat it on the training episodes to be written. A gradient RL library
(stable-baselines3) can train the same environment: see examples/train_sb3.py.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time

import numpy as np

import fwt_learn  # noqa: F401  (registers fwt/FloatingTurbine-v0)
from fwt_learn.policy import LinearPolicy
from fwt_learn.vector import FloatingTurbineVectorEnv

# Feature normalisation (typical magnitude of each measurement above rated): the policy sees O(1) numbers.
MU = np.array([122.9096, 0.2, 43093.55, 0.0, 0.0])          # rad/s, rad, N m, m/s, m/s^2
SIGMA = np.array([5.0, 0.05, 1000.0, 0.5, 0.5])


def rollout(env, W, b, mu, sigma):
    """Mean return per episode of each policy row (W[i], b[i]) on the vector env's episodes (one per env)."""
    obs, _ = env.reset(seed=env._train_seed)
    N = obs.shape[0]
    total = np.zeros(N)
    alive = np.ones(N, dtype=bool)
    while alive.any():
        z = (obs - mu) / sigma
        a = np.tanh(np.einsum('ij,ij->i', z, W) + b)[:, None]
        obs, r, term, trunc, _ = env.step(a)
        total += np.where(alive, r, 0.0)
        alive &= ~(term | trunc)
    return total


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--out', default='out/policy.npz', help='policy file to write (.npz)')
    ap.add_argument('--scenario', default='learn')
    ap.add_argument('--duration', type=float, default=120.0, help='training episode length, s (default 120)')
    ap.add_argument('--episodes', type=int, default=2, help='training episodes per candidate (default 2)')
    ap.add_argument('--population', type=int, default=16)
    ap.add_argument('--elite', type=float, default=0.25)
    ap.add_argument('--init-std', type=float, default=0.15, help='initial spread of the weights (default 0.15)')
    ap.add_argument('--generations', type=int, default=15)
    ap.add_argument('--residual-limit', type=float, default=math.radians(2.0), help='rad (default 2 deg)')
    ap.add_argument('--seed', type=int, default=7, help='seed of the training episodes and of CEM')
    ap.add_argument('--threads', type=int, default=1, help='threads stepping the batch (default 1: one core)')
    ap.add_argument('--reward', default=None, help="the environment's reward: 'paper_J' or a JSON mapping "
                    '{term: weight} (default: its defaults, docs/learning.md)')
    a = ap.parse_args(argv)
    P, E = a.population, a.episodes
    reward = a.reward if a.reward in (None, 'paper_J') else json.loads(a.reward)
    env = FloatingTurbineVectorEnv(P * E, scenario=a.scenario, mode='residual', residual_limit=a.residual_limit,
                                   overrides={'duration': a.duration}, threads=a.threads, reward=reward)
    env._train_seed = a.seed
    n_obs = env.single_observation_space.shape[0]
    rng = np.random.default_rng(a.seed)
    mean = np.zeros(n_obs + 1)
    std = np.full(n_obs + 1, a.init_std)
    n_elite = max(2, int(round(a.elite * P)))
    t0, c0 = time.perf_counter(), time.process_time()
    base = rollout(env, np.zeros((P * E, n_obs)), np.zeros(P * E), MU, SIGMA).reshape(P, E).mean(axis=1)[0]
    print(f'baseline (zero residual): mean return {base:.2f} per {a.duration:g} s episode')
    best, best_ret = np.zeros(n_obs + 1), base
    steps = 0
    for g in range(a.generations):
        cand = mean + std * rng.standard_normal((P, n_obs + 1))
        cand[0] = mean                                   # the current mean is always evaluated
        th = np.repeat(cand, E, axis=0)
        ret = rollout(env, th[:, :n_obs], th[:, n_obs], MU, SIGMA).reshape(P, E).mean(axis=1)
        steps += P * E * int(round(a.duration / 0.05))
        order = np.argsort(ret)[::-1]
        elite = cand[order[:n_elite]]
        mean = elite.mean(axis=0)
        std = elite.std(axis=0) + 0.02
        if ret[order[0]] > best_ret:
            best, best_ret = cand[order[0]].copy(), ret[order[0]]
        print(f'generation {g + 1:2d}: best {ret[order[0]]:8.2f}  elite mean {ret[order[:n_elite]].mean():8.2f}  '
              f'baseline {base:8.2f}  ({time.perf_counter() - t0:5.1f} s)', flush=True)
    wall, cpu = time.perf_counter() - t0, time.process_time() - c0
    print(f'{steps} environment steps in {wall:.1f} s wall, {cpu:.1f} s CPU ({steps / cpu:,.0f} steps/s CPU); '
          f'load average {os.getloadavg()[0]:.1f}')
    if best_ret <= base:
        print('no candidate beat the baseline on the training episodes: nothing written', file=sys.stderr)
        return 1
    pol = LinearPolicy(best[:n_obs][None, :], best[n_obs:], np.tile(MU, n_obs // 5), np.tile(SIGMA, n_obs // 5),
                       mode='residual', history=0, residual_limit=a.residual_limit, controller='nrel5mw_oc3',
                       note=f'CEM, reward {a.reward or "default"}, {a.generations} generations x {P} candidates x {E} episodes of '
                            f'{a.duration:g} s of {a.scenario}, seed {a.seed}; training return {best_ret:.3f} '
                            f'vs baseline {base:.3f}')
    print(f'best: return {best_ret:.2f} vs baseline {base:.2f}; W = {np.array2string(best[:n_obs], precision=3)}, '
          f'b = {best[n_obs]:.3f}; written to {pol.save(a.out)}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
