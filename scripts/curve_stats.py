#!/usr/bin/python3
"""Statistics of `boms mopo curves` CSVs: is a candidate's return its model's or its SAC seed's?

For each file (one setting), at the last epoch (or --epoch E):
  ICC(1)   one-way random-effects intraclass correlation of the returns over
           candidates (groups) x SAC seeds (repeats): (MSB - MSW) / (MSB + (k - 1) MSW),
           with the exact 95% interval from the F distribution (Shrout & Fleiss 1979);
  spread   best / median / worst over candidates of the mean return over seeds;
  collapse the share of runs whose return at E is at least 80% of their best
           evaluation up to E ("held");
  curve    the mean return over all runs at every evaluated epoch.
--window W reads each run out as the mean of its last W evaluations up to E
(a steadier readout of an oscillating policy: what a bank would store if it
evaluated the last W snapshots); --by-epoch prints ICC(1) and the spread at
every common epoch instead of the last one only.
Usage: /usr/bin/python3 scripts/curve_stats.py results/profiles/curves-*.csv [--epoch E] [--window W]
       [--by-epoch] [--behavior 1018.8]
"""
import argparse
import csv
import sys

import numpy as np
from scipy import stats


def load(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows (expected the CSV of `boms mopo curves`)")
    for key in ("candidate", "seed", "epoch", "mean_return"):
        if key not in rows[0]:
            sys.exit(f"{path}: expected a column '{key}', found {list(rows[0])}")
    runs = {}
    for i, r in enumerate(rows, start=2):
        try:
            runs.setdefault((int(r["candidate"]), int(r["seed"])), {})[int(r["epoch"])] = float(r["mean_return"])
        except ValueError as e:
            sys.exit(f"{path}:{i}: {e}")
    return runs


def icc1(table):
    """table: [n groups, k repeats]. Returns (icc, lo, hi, F)."""
    n, k = table.shape
    grand = table.mean()
    msb = k * ((table.mean(axis=1) - grand) ** 2).sum() / (n - 1)
    msw = ((table - table.mean(axis=1, keepdims=True)) ** 2).sum() / (n * (k - 1))
    if msw == 0:
        return 1.0, 1.0, 1.0, float("inf")
    F = msb / msw
    icc = (msb - msw) / (msb + (k - 1) * msw)
    fl = F / stats.f.ppf(0.975, n - 1, n * (k - 1))
    fu = F * stats.f.ppf(0.975, n * (k - 1), n - 1)
    return icc, (fl - 1) / (fl + k - 1), (fu - 1) / (fu + k - 1), F


def readout(runs, cands, seeds, epochs, e, window):
    """[candidates, seeds] table: each run's mean return over its last `window` common epochs up to e."""
    last = [ep for ep in epochs if ep <= e][-window:]
    return np.array([[np.mean([runs[(c, s)][ep] for ep in last]) for s in seeds] for c in cands])


def by_epoch(path, runs, cands, seeds, epochs, a):
    win = f", each run read out as the mean of its last {a.window} evaluations" if a.window > 1 else ""
    print(f"## {path} ({len(cands)} candidates x {len(seeds)} seeds{win})")
    print("| epoch | mean | ICC(1) [95% CI] | candidate means worst-median-best | spread % of behavior | held |")
    print("|---|---|---|---|---|---|")
    for e in epochs:
        table = readout(runs, cands, seeds, epochs, e, a.window)
        per_cand = table.mean(axis=1)
        icc, lo, hi, _ = icc1(table) if len(cands) > 1 and len(seeds) > 1 else (float("nan"),) * 4
        held = sum(runs[r][e] >= 0.8 * max(v for ep, v in runs[r].items() if ep <= e) for r in runs)
        print(f"| {e} | {table.mean():.0f} | {icc:.2f} [{lo:.2f}, {hi:.2f}] | {per_cand.min():.0f}-"
              f"{np.median(per_cand):.0f}-{per_cand.max():.0f} | "
              f"{100 * (per_cand.max() - per_cand.min()) / a.behavior:.0f} | {held}/{len(runs)} |")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("--epoch", type=int, default=0, help="epoch to compare at (default: the last one every run has)")
    ap.add_argument("--window", type=int, default=1, help="read each run out as the mean of its last W evaluations")
    ap.add_argument("--by-epoch", action="store_true", help="ICC(1) and spread at every common epoch")
    ap.add_argument("--behavior", type=float, default=1018.8, help="behavior policy's return (hopper medium: 1018.8)")
    a = ap.parse_args()
    if a.window < 1:
        sys.exit(f"--window: expected a positive number of evaluations, found {a.window}")
    for path in a.csv:
        runs = load(path)
        common = set.intersection(*(set(c) for c in runs.values()))
        if not common:
            sys.exit(f"{path}: no epoch evaluated in every run")
        e = a.epoch or max(common)
        if e not in common:
            sys.exit(f"{path}: epoch {e} is not evaluated in every run (common: {sorted(common)})")
        cands = sorted({c for c, _ in runs})
        seeds = sorted({s for _, s in runs})
        missing = [(c, s) for c in cands for s in seeds if (c, s) not in runs]
        if missing:
            sys.exit(f"{path}: runs missing for (candidate, seed) {missing}")
        if a.by_epoch:
            by_epoch(path, runs, cands, seeds, sorted(common), a)
            continue
        table = readout(runs, cands, seeds, sorted(common), e, a.window)
        held = [runs[r][e] >= 0.8 * max(v for ep, v in runs[r].items() if ep <= e) for r in runs]
        per_cand = table.mean(axis=1)
        win = f", mean of the last {a.window} evaluations" if a.window > 1 else ""
        print(f"## {path} (epoch {e}{win}: {len(cands)} candidates x {len(seeds)} seeds)")
        if len(cands) > 1 and len(seeds) > 1:
            icc, lo, hi, F = icc1(table)
            print(f"ICC(1) = {icc:.2f} [95% CI {lo:.2f}, {hi:.2f}], F = {F:.2f}")
        print(f"candidate means: best {per_cand.max():.1f}, median {np.median(per_cand):.1f}, worst {per_cand.min():.1f}"
              f" (behavior {a.behavior:.1f}; best - worst = {100 * (per_cand.max() - per_cand.min()) / a.behavior:.0f}%"
              f" of it)")
        print(f"runs: best {table.max():.1f}, median {np.median(table):.1f}, worst {table.min():.1f}; "
              f"held (>= 80% of own best): {sum(held)}/{len(held)}")
        print("| candidate | " + " | ".join(f"seed {s}" for s in seeds) + " | mean |")
        print("|---|" + "---|" * (len(seeds) + 1))
        for c, row in zip(cands, table):
            print(f"| {c} | " + " | ".join(f"{x:.1f}" for x in row) + f" | {row.mean():.1f} |")
        eps = sorted(common)
        print("mean over runs by epoch: " + ", ".join(
            f"{ep}: {np.mean([runs[r][ep] for r in runs]):.0f}" for ep in eps))
        print()


if __name__ == "__main__":
    main()
