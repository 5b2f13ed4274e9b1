"""PPO on cropcrl's Rust vector env, in the style of CleanRL's ppo.py (one file, no framework).

    pip install ./python torch
    python3 python/examples/ppo_cropcrl.py --num-envs 64 --total-timesteps 2000000

Each of the ``--num-envs`` envs plays Ames seasons (a fresh WGEN year per episode unless
``--weather`` is given); the policy picks each day's dose (Discrete(21), 10 kg N/ha steps)
from the last five observations. Settings follow cropcrl's defaults for PPO (gamma 1 and GAE
lambda 1 over a whole season, rewards scaled by 0.01, learning rate annealed to 0) and
CleanRL's for the rest. Every finished episode's return, yield and N are printed as they come.
PyTorch is needed only for this script (the package and its tests do without it).
"""

import argparse
import sys
import time

import numpy as np

import cropcrl

try:
    import torch
    import torch.nn as nn
    from torch.distributions.categorical import Categorical
except ImportError:
    sys.exit("this example needs PyTorch: pip install torch")


def parse_args():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--num-envs", type=int, default=64)
    p.add_argument("--num-steps", type=int, default=160, help="steps per env per rollout")
    p.add_argument("--total-timesteps", type=int, default=2_000_000)
    p.add_argument("--learning-rate", type=float, default=3e-4)
    p.add_argument("--gamma", type=float, default=1.0)
    p.add_argument("--gae-lambda", type=float, default=1.0)
    p.add_argument("--reward-scale", type=float, default=0.01)
    p.add_argument("--num-minibatches", type=int, default=8)
    p.add_argument("--update-epochs", type=int, default=10)
    p.add_argument("--clip-coef", type=float, default=0.2)
    p.add_argument("--ent-coef", type=float, default=0.0)
    p.add_argument("--vf-coef", type=float, default=0.5)
    p.add_argument("--max-grad-norm", type=float, default=0.5)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--weather", default=None, help="a .WTH file (default: WGEN years)")
    p.add_argument("--history", type=int, default=5)
    return p.parse_args()


def layer(module, std=np.sqrt(2), bias=0.0):
    nn.init.orthogonal_(module.weight, std)
    nn.init.constant_(module.bias, bias)
    return module


class Agent(nn.Module):
    def __init__(self, obs_dim, n_actions):
        super().__init__()
        self.critic = nn.Sequential(layer(nn.Linear(obs_dim, 64)), nn.Tanh(),
                                    layer(nn.Linear(64, 64)), nn.Tanh(),
                                    layer(nn.Linear(64, 1), std=1.0))
        self.actor = nn.Sequential(layer(nn.Linear(obs_dim, 64)), nn.Tanh(),
                                   layer(nn.Linear(64, 64)), nn.Tanh(),
                                   layer(nn.Linear(64, n_actions), std=0.01))

    def value(self, x):
        return self.critic(x)

    def action_and_value(self, x, action=None):
        dist = Categorical(logits=self.actor(x))
        if action is None:
            action = dist.sample()
        return action, dist.log_prob(action), dist.entropy(), self.critic(x)


def main():
    args = parse_args()
    torch.manual_seed(args.seed)
    envs = cropcrl.VectorEnv(args.num_envs, weather=args.weather, fill_missing=bool(args.weather),
                             history=args.history, normalize=True)
    n, obs_dim = args.num_envs, envs.single_observation_space.shape[0]
    agent = Agent(obs_dim, envs.single_action_space.n)
    optimizer = torch.optim.Adam(agent.parameters(), lr=args.learning_rate, eps=1e-5)
    batch = n * args.num_steps
    minibatch = batch // args.num_minibatches
    updates = args.total_timesteps // batch

    obs_buf = torch.zeros((args.num_steps, n, obs_dim))
    act_buf = torch.zeros((args.num_steps, n), dtype=torch.long)
    logp_buf = torch.zeros((args.num_steps, n))
    rew_buf = torch.zeros((args.num_steps, n))
    done_buf = torch.zeros((args.num_steps, n))
    val_buf = torch.zeros((args.num_steps, n))

    next_obs = torch.tensor(envs.reset(seed=args.seed)[0])
    next_done = torch.zeros(n)
    returns_so_far = np.zeros(n)
    start = time.time()
    for update in range(1, updates + 1):
        for group in optimizer.param_groups:  # CleanRL's anneal_lr
            group["lr"] = (1.0 - (update - 1.0) / updates) * args.learning_rate
        for step in range(args.num_steps):
            obs_buf[step], done_buf[step] = next_obs, next_done
            with torch.no_grad():
                action, logp, _, value = agent.action_and_value(next_obs)
            val_buf[step], act_buf[step], logp_buf[step] = value.flatten(), action, logp
            obs, reward, terminated, truncated, infos = envs.step(action.numpy())
            returns_so_far += reward
            rew_buf[step] = torch.tensor(reward * args.reward_scale, dtype=torch.float32)
            done = terminated | truncated
            next_obs, next_done = torch.tensor(obs), torch.tensor(done, dtype=torch.float32)
            for i in np.flatnonzero(done):
                final = infos["final_info"]
                print(f"step {update * batch}: return {returns_so_far[i]:.1f}, yield "
                      f"{final['yield_kg_ha'][i]:.0f} kg/ha, N {final['n_applied_kg_ha'][i]:.0f} "
                      f"kg/ha ({final['status'][i]})")
                returns_so_far[i] = 0.0
        # GAE over the rollout; an ended season's next value is 0 (same-step autoreset: the
        # next observation already starts another season)
        with torch.no_grad():
            next_value = agent.value(next_obs).flatten()
            advantages = torch.zeros_like(rew_buf)
            last = torch.zeros(n)
            for t in reversed(range(args.num_steps)):
                ended = done_buf[t + 1] if t + 1 < args.num_steps else next_done
                following = val_buf[t + 1] if t + 1 < args.num_steps else next_value
                delta = rew_buf[t] + args.gamma * following * (1 - ended) - val_buf[t]
                last = delta + args.gamma * args.gae_lambda * (1 - ended) * last
                advantages[t] = last
            returns = advantages + val_buf
        b_obs, b_act = obs_buf.reshape(-1, obs_dim), act_buf.reshape(-1)
        b_logp, b_adv = logp_buf.reshape(-1), advantages.reshape(-1)
        b_ret, b_val = returns.reshape(-1), val_buf.reshape(-1)
        for _ in range(args.update_epochs):
            for idx in torch.randperm(batch).split(minibatch):
                _, logp, entropy, value = agent.action_and_value(b_obs[idx], b_act[idx])
                ratio = (logp - b_logp[idx]).exp()
                adv = b_adv[idx]
                adv = (adv - adv.mean()) / (adv.std() + 1e-8)
                pg_loss = torch.max(-adv * ratio,
                                    -adv * ratio.clamp(1 - args.clip_coef, 1 + args.clip_coef)).mean()
                v_loss = 0.5 * ((value.flatten() - b_ret[idx]) ** 2).mean()
                loss = pg_loss - args.ent_coef * entropy.mean() + args.vf_coef * v_loss
                optimizer.zero_grad()
                loss.backward()
                nn.utils.clip_grad_norm_(agent.parameters(), args.max_grad_norm)
                optimizer.step()
        rate = update * batch / (time.time() - start)
        print(f"update {update}/{updates}: {rate:,.0f} steps/s, value loss {v_loss.item():.3f}")
    envs.close()


if __name__ == "__main__":
    main()
