#!/usr/bin/env python3
"""Steps per second of fwt/FloatingTurbine-v0 (issue 22 targets: one env >= 20,000/s on one core, 4-DOF, waves
on; vectorized >= 100,000/s on 2 cores).

    .venv/bin/python bench/bench_gym.py [--steps 12000] [--envs 64] [--vector-steps 1500]

Single environment: gymnasium.make (with Gymnasium's wrappers) in mode 'residual' with a zero action, the
``learn`` scenario (turbulence, Table 3 waves, 4-DOF), whole 600 s episodes, a reset included per episode;
then the bare compiled step (fwt_compose.stepping.Episode.step) for the Python overhead. Vectorized:
FloatingTurbineVectorEnv with --envs episodes, threads 1 and 2, with and without waves. Every figure is given
over wall time and over the process's CPU time (the machine is shared: CPU time is what the code costs), with
the load average.
"""
from __future__ import annotations

import argparse
import os
import time

import numpy as np


def timed(fn):
    w, c = time.perf_counter(), time.process_time()
    n = fn()
    return n, time.perf_counter() - w, time.process_time() - c


def line(label, n, wall, cpu):
    print(f'{label:58s} {n:8d} steps  {n / wall:10,.0f} /s wall  {n / cpu:10,.0f} /s CPU  '
          f'(load {os.getloadavg()[0]:.1f})', flush=True)


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument('--steps', type=int, default=24000)
    ap.add_argument('--envs', type=int, default=64)
    ap.add_argument('--vector-steps', type=int, default=1500)
    a = ap.parse_args()
    import gymnasium as gym
    import fwt_learn  # noqa: F401
    from fwt_learn.vector import FloatingTurbineVectorEnv

    env = gym.make('fwt/FloatingTurbine-v0', mode='residual')
    env.reset(seed=0)
    env.step(np.zeros(1))                                  # compiled (or loaded from the cache)
    zero = np.zeros(1)

    def single():
        n = 0
        env.reset(seed=1)
        while n < a.steps:
            _, _, term, trunc, _ = env.step(zero)
            n += 1
            if term or trunc:
                env.reset()
        return n
    line('single env, gymnasium.make, 4-DOF, waves (resets included)', *timed(single))

    def bare():
        env.reset(seed=2)
        ep = env.unwrapped.episode
        n = 0
        while ep.k < ep.n:
            ep.step(0.0, 0.0)
            n += 1
        return n
    line('bare compiled step (Episode.step), 4-DOF, waves', *timed(bare))

    for waves in (True, False):
        for threads in (1, 2):
            venv = FloatingTurbineVectorEnv(a.envs, mode='residual', threads=threads,
                                            overrides={} if waves else {'waves': None})
            venv.reset(seed=3)
            act = np.zeros((a.envs, 1))
            venv.step(act)

            def vec():
                for _ in range(a.vector_steps):
                    venv.step(act)
                return a.envs * a.vector_steps
            line(f'vector env, {a.envs} envs, threads {threads}, {"waves" if waves else "still water"}', *timed(vec))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
