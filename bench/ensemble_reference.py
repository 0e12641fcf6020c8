#!/usr/bin/python3
"""PyTorch-Python reference for one ensemble training step (as OfflineRL-Kit's
EnsembleDynamicsModel: batched EnsembleLinear layers via torch.einsum/bmm,
swish, soft log-variance bounds, Adam). 7 members, 4 x 200, batch 256,
obs 17 + act 6. Prints samples per second.
  /usr/bin/python3 bench/ensemble_reference.py --threads 1"""
import argparse
import time

import torch
import torch.nn as nn
import torch.nn.functional as F


class EnsembleLinear(nn.Module):
    def __init__(self, inp, out, k, wd):
        super().__init__()
        self.weight = nn.Parameter(torch.randn(k, inp, out) / (2 * inp ** 0.5))
        self.bias = nn.Parameter(torch.zeros(k, 1, out))
        self.wd = wd

    def forward(self, x):
        return torch.einsum("kbi,kio->kbo", x, self.weight) + self.bias

    def decay(self):
        return self.wd * 0.5 * (self.weight ** 2).sum()


class EnsembleDynamics(nn.Module):
    def __init__(self, inp, out, k=7, hidden=(200, 200, 200, 200), wds=(2.5e-5, 5e-5, 7.5e-5, 7.5e-5, 1e-4)):
        super().__init__()
        dims = [inp] + list(hidden)
        self.backbones = nn.ModuleList(EnsembleLinear(a, b, k, w) for a, b, w in zip(dims[:-1], dims[1:], wds))
        self.out = EnsembleLinear(dims[-1], 2 * out, k, wds[-1])
        self.max_logvar = nn.Parameter(torch.ones(out) * 0.5)
        self.min_logvar = nn.Parameter(torch.ones(out) * -10)
        self.n_out = out

    def forward(self, x):
        for l in self.backbones:
            x = F.silu(l(x))
        mean, logvar = torch.chunk(self.out(x), 2, dim=-1)
        logvar = self.max_logvar - F.softplus(self.max_logvar - logvar)
        logvar = self.min_logvar + F.softplus(logvar - self.min_logvar)
        return mean, logvar

    def decay(self):
        return sum(l.decay() for l in self.backbones) + self.out.decay()


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--flush-denormal", action="store_true", help="what boms does (nn/threads.cpp)")
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.set_flush_denormal(a.flush_denormal)
    torch.manual_seed(0)
    k, b, od, ad = 7, 256, 17, 6
    m = EnsembleDynamics(od + ad, od + 1, k)
    opt = torch.optim.Adam(m.parameters(), lr=1e-3)
    x, y = torch.randn(k, b, od + ad), torch.randn(k, b, od + 1)

    def step():
        mean, logvar = m(x)
        inv = torch.exp(-logvar)
        loss = (((mean - y) ** 2) * inv).mean(dim=(1, 2)).sum() + logvar.mean(dim=(1, 2)).sum()
        loss = loss + 0.01 * m.max_logvar.sum() - 0.01 * m.min_logvar.sum() + m.decay()
        opt.zero_grad()
        loss.backward()
        opt.step()

    for _ in range(20):
        step()
    t0, n = time.perf_counter(), 0
    while time.perf_counter() - t0 < a.seconds:
        step()
        n += 1
    dt = (time.perf_counter() - t0) / n
    print(f"python_ensemble_step threads={a.threads} ms_per_step={dt * 1e3:.3f} samples_per_s={b / dt:.0f}")


if __name__ == "__main__":
    main()
