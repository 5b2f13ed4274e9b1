"""Instructions per step of the in-process envs, counted by Valgrind (cachegrind without its
cache simulation): the difference between two runs of different lengths, so that start-up
(imports, building the envs, the first reset) cancels out. Unlike steps per second, the count
does not depend on what else the machine runs, so two builds compare on a shared machine:

    pip install ./python
    python3 python/bench_instructions.py      # needs valgrind (Debian: apt-get install valgrind)

Random actions (drawn beforehand and cycled) and fixed seeds, as in bench_adapter.py. The count is of the whole process, every
thread (the Rust vector env's workers too); repeated runs agree within a few tenths of a
percent. Valgrind's own memcpy and memset run more instructions than libc's, so array
copies count a little more than they cost.
"""

import os
import re
import shutil
import subprocess
import sys

# what -> (env kind, num_envs, shorter run, longer run) in steps of the env or vector
CASES = {
    "in-process: one env": ("single", 1, 2_000, 22_000),
    "in-process: VectorEnv(64)": ("vector", 64, 200, 1_200),
    "in-process: VectorEnv(1024)": ("vector", 1024, 20, 120),
}


def run(kind, n, steps):
    """Steps `steps` times, cycling through actions drawn beforehand."""
    import numpy as np

    import cropcrl

    if kind == "single":
        env = cropcrl.FertilizationEnv()
        env.reset(seed=0)
        env.action_space.seed(0)
        actions = [env.action_space.sample() for _ in range(1000)]
        for k in range(steps):
            _, _, terminated, truncated, _ = env.step(actions[k % 1000])
            if terminated or truncated:
                env.reset()
    else:
        envs = cropcrl.VectorEnv(n)
        envs.reset(seed=0)
        envs.action_space.seed(0)
        actions = [np.asarray(envs.action_space.sample()) for _ in range(50)]
        for k in range(steps):
            envs.step(actions[k % 50])


def instructions(kind, n, steps):
    """Instructions of a whole run of `steps` steps under Valgrind."""
    command = ["valgrind", "--tool=cachegrind", "--cache-sim=no",
               "--cachegrind-out-file=/dev/null",
               sys.executable, __file__, "--run", kind, str(n), str(steps)]
    # NumPy's OpenBLAS threads wait for work by spinning, which adds a varying count: one
    environment = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    out = subprocess.run(command, capture_output=True, text=True, env=environment)
    found = re.search(r"I\s+refs:\s+([\d,]+)", out.stderr)
    if out.returncode != 0 or not found:
        sys.exit(f"{' '.join(command)} failed:\n{out.stderr[-2000:]}")
    return int(found.group(1).replace(",", ""))


def per_env_step(kind, n, short, long):
    return (instructions(kind, n, long) - instructions(kind, n, short)) / ((long - short) * n)


if __name__ == "__main__":
    if sys.argv[1:2] == ["--run"]:
        run(sys.argv[2], int(sys.argv[3]), int(sys.argv[4]))
        sys.exit(0)
    if shutil.which("valgrind") is None:
        sys.exit("valgrind is not installed (Debian: apt-get install valgrind)")
    for what, (kind, n, short, long) in CASES.items():
        print(f"{what:<30} {per_env_step(kind, n, short, long):>9,.0f} instructions per env-step",
              flush=True)
