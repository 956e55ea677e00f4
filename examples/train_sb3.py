#!/usr/bin/env python3
"""Train a residual pitch policy on fwt/FloatingTurbine-v0 with stable-baselines3 (an optional extra).

    pip install stable-baselines3          # not part of fwt's install: it brings torch (large)
    .venv/bin/python examples/train_sb3.py --algo sac --steps 100000 --out out/sb3_policy.zip

A small net (2 x 32 units) on the residual mode (the baseline PI keeps the turbine in range from the first
step, the policy learns a correction of at most residual_limit), 120 s episodes of the ``learn`` scenario, one
core (torch threads 1). SB3 normalises nothing by itself: the observation is in SI units (generator speed about
123 rad/s, torque about 4.3e4 N m), so VecNormalize scales it. About 100,000 steps fit in 10 minutes of one core
with SAC's small net; PPO is faster per step and needs more of them.

The result is an SB3 model (.zip). examples/policy_controller.py runs fwt_learn.policy files (a linear policy,
numpy only, no torch in the node); to run a net in the graph, export its weights into a node of the same form
or load the .zip there with stable-baselines3 (the node then needs torch).
"""
from __future__ import annotations

import argparse
import sys


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--algo', choices=('ppo', 'sac'), default='sac')
    ap.add_argument('--steps', type=int, default=100_000)
    ap.add_argument('--duration', type=float, default=120.0, help='episode length, s')
    ap.add_argument('--seed', type=int, default=7)
    ap.add_argument('--out', default='out/sb3_policy.zip')
    a = ap.parse_args(argv)
    try:
        import torch
        from stable_baselines3 import PPO, SAC
        from stable_baselines3.common.env_util import make_vec_env
        from stable_baselines3.common.vec_env import VecNormalize
    except ImportError as exc:
        print(f'train_sb3: {exc}; install the optional extra with: pip install stable-baselines3',
              file=sys.stderr)
        return 2
    import fwt_learn  # noqa: F401  (registers fwt/FloatingTurbine-v0)
    torch.set_num_threads(1)
    venv = make_vec_env('fwt/FloatingTurbine-v0', n_envs=4, seed=a.seed,
                        env_kwargs={'mode': 'residual', 'overrides': {'duration': a.duration}, 'keep_rows': False})
    venv = VecNormalize(venv, norm_obs=True, norm_reward=True)
    algo = SAC if a.algo == 'sac' else PPO
    model = algo('MlpPolicy', venv, policy_kwargs={'net_arch': [32, 32]}, seed=a.seed, verbose=1)
    model.learn(total_timesteps=a.steps)
    model.save(a.out)
    venv.save(a.out.replace('.zip', '_vecnormalize.pkl'))
    print(f'written {a.out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
