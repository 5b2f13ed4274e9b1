"""Steps per second from Python (random actions, fixed seeds), in one sitting: the in-process
envs of the ``cropcrl`` package next to the JSON-lines adapter (``cropcrl_gym``, one
``cropcrl env-server`` per env). The figures of docs/python.md. Each row gives steps per
second of wall-clock time and, for the in-process envs, steps per CPU-second of this process
(all its threads, the Rust vector env's too): on a machine shared with other work the first is
what the machine gave, the second what the env costs.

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


def timed(run):
    """(runs per wall-clock second, runs per CPU-second of this process) of ``run()``, which
    returns how many steps it made."""
    wall, cpu = time.perf_counter(), time.process_time()
    steps = run()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return steps / wall, steps / cpu


def single(make, steps, **options):
    """(wall, CPU) steps per second of one env."""
    env = make(**options)
    env.reset(seed=0)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]

    def run():
        for action in actions:
            _, _, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                env.reset()
        return steps

    rates = timed(run)
    env.close()
    return rates


def vector(make, n, steps, **options):
    """(wall, CPU) env-steps per second of a vector of n envs (actions drawn beforehand)."""
    envs = make(n, **options)
    envs.reset(seed=0)
    envs.action_space.seed(0)
    actions = [np.asarray(envs.action_space.sample()) for _ in range(steps)]

    def run():
        for action in actions:
            envs.step(action)
        return n * steps

    rates = timed(run)
    envs.close()
    return rates


def rows():
    """(what, (wall, CPU) steps per second) of every row this machine can run."""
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


def paired(ours, theirs, rounds=3):
    """Best wall-clock steps per second of each of two measurements, taken alternately
    `rounds` times: on a shared machine the load drifts between rows measured seconds apart."""
    best = [0.0, 0.0]
    for _ in range(rounds):
        for k, measure in enumerate((ours, theirs)):
            best[k] = max(best[k], measure()[0])
    return best


if __name__ == "__main__":
    figures = rows()
    for what, (rate, cpu_rate) in figures:
        # the JSON-lines work is mostly in the env-server process, not counted here
        cpu = f"{cpu_rate:>11,.0f} per CPU-s" if what.startswith("in-process") else ""
        print(f"{what:<46} {rate:>11,.0f} steps/s {cpu}".rstrip())
    by_name = {what: rate for what, (rate, _) in figures}
    for ours, theirs in [("in-process: one env", "JSON lines: one env"),
                         ("in-process: VectorEnv(64), history 5",
                          "JSON lines: CropcrlVectorEnv(64), history 5")]:
        if ours in by_name and theirs in by_name:
            print(f"{ours} / {theirs}: {by_name[ours] / by_name[theirs]:.1f}x")
    if "in-process: one env" in by_name and "JSON lines: one env" in by_name:
        ours, theirs = paired(lambda: single(cropcrl.FertilizationEnv, 100_000),
                              lambda: single(cropcrl_gym.CropcrlEnv, 10_000))
        print(f"one env, in-process / JSON lines, alternating, best of 3: {ours:,.0f} / "
              f"{theirs:,.0f} steps/s = {ours / theirs:.1f}x")
