#!/usr/bin/python3
"""PyTorch-Python reference for one SAC update, written the idiomatic way (as
OfflineRL-Kit's SACPolicy: separate actor and critic modules, torch.optim.Adam,
backward through the critic for the actor loss). Same sizes as bench_sac:
obs 17, act 6, batch 256, two hidden layers. Run with Debian's python3-torch:
  /usr/bin/python3 bench/sac_reference.py --threads 1
Prints one line per width: ms per update."""
import argparse
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class MLP(nn.Module):
    def __init__(self, inp, hidden, out):
        super().__init__()
        dims = [inp] + hidden
        self.body = nn.ModuleList(nn.Linear(a, b) for a, b in zip(dims[:-1], dims[1:]))
        self.head = nn.Linear(dims[-1], out)

    def forward(self, x):
        for layer in self.body:
            x = F.relu(layer(x))
        return self.head(x)


class Actor(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden):
        super().__init__()
        self.net = MLP(obs_dim, hidden, 2 * act_dim)
        self.act_dim = act_dim

    def forward(self, obs):
        out = self.net(obs)
        mu, log_std = out[:, : self.act_dim], out[:, self.act_dim :].clamp(-5, 2)
        dist = torch.distributions.Normal(mu, log_std.exp())
        u = dist.rsample()
        a = torch.tanh(u)
        logp = dist.log_prob(u) - torch.log(1 - a.pow(2) + 1e-6)
        return a, logp.sum(-1, keepdim=True)


class Critic(nn.Module):
    def __init__(self, obs_dim, act_dim, hidden):
        super().__init__()
        self.net = MLP(obs_dim + act_dim, hidden, 1)

    def forward(self, obs, act):
        return self.net(torch.cat([obs, act], dim=-1))


class SAC:
    def __init__(self, obs_dim, act_dim, hidden):
        self.actor = Actor(obs_dim, act_dim, hidden)
        self.critic1, self.critic2 = Critic(obs_dim, act_dim, hidden), Critic(obs_dim, act_dim, hidden)
        self.critic1_old, self.critic2_old = Critic(obs_dim, act_dim, hidden), Critic(obs_dim, act_dim, hidden)
        self.critic1_old.load_state_dict(self.critic1.state_dict())
        self.critic2_old.load_state_dict(self.critic2.state_dict())
        self.actor_optim = torch.optim.Adam(self.actor.parameters(), lr=1e-4)
        self.critic1_optim = torch.optim.Adam(self.critic1.parameters(), lr=3e-4)
        self.critic2_optim = torch.optim.Adam(self.critic2.parameters(), lr=3e-4)
        self.log_alpha = torch.zeros(1, requires_grad=True)
        self.alpha_optim = torch.optim.Adam([self.log_alpha], lr=1e-4)
        self.target_entropy = -act_dim
        self.gamma, self.tau = 0.99, 0.005

    def soft_update(self):
        for o, n in ((self.critic1_old, self.critic1), (self.critic2_old, self.critic2)):
            for po, pn in zip(o.parameters(), n.parameters()):
                po.data.copy_(po.data * (1.0 - self.tau) + pn.data * self.tau)

    def learn(self, obs, act, rew, next_obs, done):
        alpha = self.log_alpha.exp().detach()
        with torch.no_grad():
            next_a, next_logp = self.actor(next_obs)
            next_q = torch.min(self.critic1_old(next_obs, next_a), self.critic2_old(next_obs, next_a)) - alpha * next_logp
            target_q = rew + self.gamma * (1 - done) * next_q
        q1, q2 = self.critic1(obs, act), self.critic2(obs, act)
        c1 = ((q1 - target_q).pow(2)).mean()
        self.critic1_optim.zero_grad(); c1.backward(); self.critic1_optim.step()
        c2 = ((q2 - target_q).pow(2)).mean()
        self.critic2_optim.zero_grad(); c2.backward(); self.critic2_optim.step()
        a, logp = self.actor(obs)
        q = torch.min(self.critic1(obs, a), self.critic2(obs, a))
        actor_loss = (alpha * logp - q).mean()
        self.actor_optim.zero_grad(); actor_loss.backward(); self.actor_optim.step()
        alpha_loss = -(self.log_alpha * (logp.detach() + self.target_entropy)).mean()
        self.alpha_optim.zero_grad(); alpha_loss.backward(); self.alpha_optim.step()
        self.soft_update()
        return actor_loss.item(), c1.item(), c2.item()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--widths", type=int, nargs="+", default=[64, 128, 256])
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--flush-denormal", action="store_true", help="what boms does (nn/threads.cpp)")
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    torch.set_flush_denormal(args.flush_denormal)
    torch.manual_seed(0)
    n, od, ad, b = 10000, 17, 6, 256
    data = (torch.randn(n, od), torch.rand(n, ad) * 2 - 1, torch.randn(n, 1), torch.randn(n, od), torch.zeros(n, 1))
    for w in args.widths:
        sac = SAC(od, ad, [w, w])
        def step():
            idx = torch.randint(0, n, (b,))
            sac.learn(*(t[idx] for t in data))
        for _ in range(20):
            step()
        t0, k = time.perf_counter(), 0
        while time.perf_counter() - t0 < args.seconds:
            step(); k += 1
        ms = (time.perf_counter() - t0) / k * 1e3
        print(f"python_sac_update width={w} threads={args.threads} ms_per_update={ms:.3f}")


if __name__ == "__main__":
    main()
