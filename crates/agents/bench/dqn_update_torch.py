#!/usr/bin/env python3
"""Side-by-side reference for `cropcrl bench agents` (optional, not run in CI).

The identical network and DQN update in PyTorch: GRU(18 -> 64) over windows of 5 steps,
last hidden state -> Linear(64, 64) + ReLU -> Linear(64, 21); batch 640 from a replay of
5000 random transitions; target network; Huber (smooth L1) TD loss, gamma 0.99;
Adam lr 1e-5 (no weight decay); gradient-norm clip 10. Prints `name value unit` lines
like the Rust bench. Usage: python3 dqn_update_torch.py [--threads 2] [--updates 300]
"""
import argparse
import time

import torch
from torch import nn


class QNet(nn.Module):
    def __init__(self, obs_dim=18, hidden=64, mlp=64, actions=21):
        super().__init__()
        self.gru = nn.GRU(obs_dim, hidden, batch_first=True)
        self.mlp = nn.Sequential(nn.Linear(hidden, mlp), nn.ReLU(), nn.Linear(mlp, actions))

    def forward(self, x):
        _, h = self.gru(x)
        return self.mlp(h[-1])


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--updates", type=int, default=300)
    args = ap.parse_args()
    torch.set_num_threads(args.threads)
    torch.manual_seed(0)
    obs_dim, window, actions, batch, n = 18, 5, 21, 640, 5000
    online, target = QNet(obs_dim, actions=actions), QNet(obs_dim, actions=actions)
    target.load_state_dict(online.state_dict())
    opt = torch.optim.Adam(online.parameters(), lr=1e-5)
    obs = torch.rand(n, window, obs_dim) * 2 - 1
    nxt = torch.rand(n, window, obs_dim) * 2 - 1
    act = torch.randint(0, actions, (n,))
    rew = torch.rand(n) * 2 - 1
    term = (torch.rand(n) < 0.01).float()

    def update():
        idx = torch.randint(0, n, (batch,))
        with torch.no_grad():
            q_next = target(nxt[idx]).max(dim=1).values
            y = rew[idx] + 0.99 * (1 - term[idx]) * q_next
        q = online(obs[idx]).gather(1, act[idx].unsqueeze(1)).squeeze(1)
        loss = nn.functional.smooth_l1_loss(q, y)
        opt.zero_grad()
        loss.backward()
        nn.utils.clip_grad_norm_(online.parameters(), 10.0)
        opt.step()

    for _ in range(5):
        update()
    t = time.perf_counter()
    for _ in range(args.updates):
        update()
    print(f"dqn_update_per_s_torch {args.updates / (time.perf_counter() - t):.3f} updates/s")

    torch.set_num_threads(1)
    for b in (1, 64):
        x = torch.rand(b, window, obs_dim)
        reps = max(20000 // b, 200)
        with torch.no_grad():
            for _ in range(20):
                online(x).argmax(dim=1)
            t = time.perf_counter()
            for _ in range(reps):
                online(x).argmax(dim=1)
        print(f"act_batch{b}_us_torch {(time.perf_counter() - t) * 1e6 / reps:.3f} us")


if __name__ == "__main__":
    main()
