"""Steps per second through the Python adapter (random actions, fixed seeds), the figures of
docs/python.md: ``CROPCRL=target/release/cropcrl python3 python/bench_adapter.py``.
Needs Gymnasium (for the action spaces and the vector env)."""

import os
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import cropcrl_gym  # noqa: E402


def single(steps, **options):
    env = cropcrl_gym.CropcrlEnv(**options)
    env.reset(seed=0)
    env.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        _, _, terminated, truncated, _ = env.step(env.action_space.sample())
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - start
    env.close()
    return steps / seconds


def vector(n, steps, **options):
    envs = cropcrl_gym.CropcrlVectorEnv(n, **options)
    envs.reset(seed=0)
    envs.action_space.seed(0)
    start = time.perf_counter()
    for _ in range(steps):
        envs.step(envs.action_space.sample())
    seconds = time.perf_counter() - start
    envs.close()
    return n * steps / seconds


if __name__ == "__main__":
    print(f"one env                  {single(7000):8.0f} steps/s")
    print(f"one env, history 5       {single(7000, history=5):8.0f} steps/s")
    print(f"vector of 64, history 5  {vector(64, 400, history=5):8.0f} env-steps/s")
