"""Steps per second from Python (random actions, fixed seeds), in one sitting: the in-process
envs of the ``cropcrl`` package next to the JSON-lines adapter (``cropcrl_gym``, one
``cropcrl env-server`` per env). The figures of docs/python.md:

    pip install ./python
    CROPCRL=target/release/cropcrl python3 python/bench_adapter.py

Without ``CROPCRL`` (or ``cropcrl`` on the PATH) the JSON-lines rows are left out; without the
package, the in-process rows. Needs Gymnasium (for the action spaces and the vector envs).
"""

import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

import cropcrl_gym  # noqa: E402

try:
    import cropcrl
except ImportError:
    cropcrl = None


def single(make, steps, **options):
    """Steps per second of one env."""
    env = make(**options)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    seconds = time.perf_counter() - start
    env.close()
    return steps / seconds


def vector(make, n, steps, **options):
    """Env-steps per second of a vector of n envs (actions drawn beforehand)."""
    envs = make(n, **options)
    envs.reset(seed=0)
    envs.action_space.seed(0)
    actions = [np.asarray(envs.action_space.sample()) for _ in range(steps)]
    start = time.perf_counter()
    for action in actions:
        envs.step(action)
    seconds = time.perf_counter() - start
    envs.close()
    return n * steps / seconds


def rows():
    """(what, steps per second) of every row this machine can run."""
    have_cli = bool(os.environ.get("CROPCRL")) or cropcrl_gym.shutil.which("cropcrl")
    out = []
    if cropcrl is not None:
        out += [
            ("in-process: one env", single(cropcrl.FertilizationEnv, 200_000)),
            ("in-process: one env, history 5", single(cropcrl.FertilizationEnv, 100_000, history=5)),
            ("in-process: VectorEnv(1)", vector(cropcrl.VectorEnv, 1, 100_000)),
            ("in-process: VectorEnv(64)", vector(cropcrl.VectorEnv, 64, 4_000)),
            ("in-process: VectorEnv(64), history 5", vector(cropcrl.VectorEnv, 64, 4_000, history=5)),
            ("in-process: VectorEnv(1024)", vector(cropcrl.VectorEnv, 1024, 600)),
        ]
    if have_cli:
        out += [
            ("JSON lines: one env", single(cropcrl_gym.CropcrlEnv, 14_000)),
            ("JSON lines: one env, history 5", single(cropcrl_gym.CropcrlEnv, 7_000, history=5)),
            ("JSON lines: CropcrlVectorEnv(64)", vector(cropcrl_gym.CropcrlVectorEnv, 64, 400)),
            ("JSON lines: CropcrlVectorEnv(64), history 5",
             vector(cropcrl_gym.CropcrlVectorEnv, 64, 400, history=5)),
        ]
    return out


if __name__ == "__main__":
    figures = rows()
    for what, rate in figures:
        print(f"{what:<46} {rate:>11,.0f} steps/s")
    by_name = dict(figures)
    for ours, theirs in [("in-process: one env", "JSON lines: one env"),
                         ("in-process: VectorEnv(64), history 5",
                          "JSON lines: CropcrlVectorEnv(64), history 5")]:
        if ours in by_name and theirs in by_name:
            print(f"{ours} / {theirs}: {by_name[ours] / by_name[theirs]:.1f}x")
