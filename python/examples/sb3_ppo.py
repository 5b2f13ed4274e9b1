"""Stable-Baselines3 PPO on cropcrl's Rust vector env, then the trained policy next to farmer
practice on the same seeds.

    pip install ./python stable-baselines3
    python3 python/examples/sb3_ppo.py --num-envs 16 --total-timesteps 200000

Training plays a fresh WGEN Ames year per episode (or ``--weather``); the evaluation plays the
seeds 10_000.. greedily and farmer practice (150 kg N/ha at planting = action 15 on the first
day) on the same seeds, and prints both mean returns (the paper's Eq. 2). Observations and
rewards go through SB3's ``VecNormalize``.
"""

import argparse
import time

import numpy as np

import cropcrl
import cropcrl.sb3


def evaluate(model, options, episodes, farmer=False, normalize=None):
    env = cropcrl.FertilizationEnv(**options)
    totals = []
    for k in range(episodes):
        obs, _ = env.reset(seed=10_000 + k)
        total, step, done = 0.0, 0, False
        while not done:
            if farmer:
                action = 15 if step == 0 else 0
            else:
                action, _ = model.predict(normalize.normalize_obs(obs), deterministic=True)
            obs, reward, terminated, truncated, _ = env.step(int(action))
            total += reward
            step += 1
            done = terminated or truncated
        totals.append(total)
    env.close()
    return float(np.mean(totals))


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--num-envs", type=int, default=16)
    p.add_argument("--total-timesteps", type=int, default=200_000)
    p.add_argument("--weather", default=None)
    p.add_argument("--eval-episodes", type=int, default=20)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args()

    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.vec_env import VecNormalize

    torch.set_num_threads(1)
    options = {"history": 1}
    if args.weather:
        options.update(weather=args.weather, fill_missing=True)
    env = cropcrl.sb3.VecEnv(args.num_envs, **options)
    env.seed(args.seed)
    # Eq. 2 returns are in the hundreds (US$/ha): SB3's running reward normalisation keeps
    # the value targets near unit scale.
    env = VecNormalize(env, norm_obs=True, norm_reward=True, gamma=1.0)
    model = PPO("MlpPolicy", env, gamma=1.0, gae_lambda=1.0, n_steps=160, batch_size=640,
                learning_rate=3e-4, seed=args.seed, verbose=0, device="cpu")
    start = time.time()
    model.learn(args.total_timesteps)
    seconds = time.time() - start
    print(f"trained {args.total_timesteps} steps in {seconds:.0f} s "
          f"({args.total_timesteps / seconds:.0f} steps/s with the updates)")
    print(f"mean return over {args.eval_episodes} seasons: "
          f"PPO {evaluate(model, options, args.eval_episodes, normalize=env):.1f}, "
          f"farmer practice {evaluate(None, options, args.eval_episodes, farmer=True):.1f}")


if __name__ == "__main__":
    main()
