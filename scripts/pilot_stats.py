#!/usr/bin/python3
"""The policy pilot's readings for one dataset and arm.

From the whole set (a bank file: every candidate's stored returns and its
paper-distance row):
  premise   Spearman(d_ij, |J_i - J_j|) over the pairs i < j of the
            symmetrized paper distance, with a permutation (Mantel) p-value
            from --perms relabellings of the returns (one-sided: the
            alternative is a positive correlation) and the null's 5-95% range;
  quality   best, median and worst candidate mean return, against the
            behavior policy's return; spread = best - worst in % of it;
  ICC(1) by ensemble  how much of the return variance lies between the
            candidates' ensembles (training seeds).
From the reproducibility CSV (candidate,seed,return,return_sd,episodes,seconds):
  ICC(1) over candidates (groups) x seeds (repeats) with its 95% interval
  (Shrout & Fleiss), collapse (runs below 25% of the behavior policy's
  return), and the cost per policy (mean seconds, evaluation included for a
  planner).
Usage: /usr/bin/python3 scripts/pilot_stats.py --set BANK.json [--repro PILOT.csv] [--behavior 1018.8]
       [--perms 2000] [--groups 3] [--json OUT.json]
"""
import argparse
import csv
import json
import sys

import numpy as np
from scipy import stats

import curve_stats  # scripts/curve_stats.py: the one ICC(1)


def icc1(table):
    """table: [n groups, k repeats]. Returns (icc, lo, hi): curve_stats's ICC(1) with its 95% interval."""
    icc, lo, hi, _ = curve_stats.icc1(table)
    return icc, lo, hi


def icc1_unbalanced(groups):
    """One-way ICC(1) for groups of unequal size (k0 of Snedecor & Cochran)."""
    ns = np.array([len(g) for g in groups], dtype=float)
    allv = np.concatenate(groups)
    N, a = ns.sum(), len(groups)
    grand = allv.mean()
    msb = sum(len(g) * (np.mean(g) - grand) ** 2 for g in groups) / (a - 1)
    msw = sum(((np.asarray(g) - np.mean(g)) ** 2).sum() for g in groups) / (N - a)
    k0 = (N - (ns ** 2).sum() / N) / (a - 1)
    return (msb - msw) / (msb + (k0 - 1) * msw) if msb + (k0 - 1) * msw > 0 else float("nan")


def premise(d, J, perms, seed=0):
    n = len(J)
    iu = np.triu_indices(n, 1)
    ds = 0.5 * (d + d.T)
    x = ds[iu]
    rho = stats.spearmanr(x, np.abs(J[:, None] - J[None, :])[iu]).correlation
    rng = np.random.default_rng(seed)
    null = np.empty(perms)
    for p in range(perms):
        Jp = J[rng.permutation(n)]
        null[p] = stats.spearmanr(x, np.abs(Jp[:, None] - Jp[None, :])[iu]).correlation
    pval = (1 + (null >= rho).sum()) / (perms + 1)
    return rho, pval, np.percentile(null, 5), np.percentile(null, 95), null.mean()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--set", required=True, help="the whole set as a bank (boms-bank/1 JSON)")
    ap.add_argument("--repro", help="the reproducibility CSV")
    ap.add_argument("--behavior", type=float, default=1018.8, help="behavior policy's return (hopper medium)")
    ap.add_argument("--perms", type=int, default=2000)
    ap.add_argument("--groups", type=int, default=3, help="ensembles (training seeds) of the set, stored in order")
    ap.add_argument("--json", help="also write the readings here")
    a = ap.parse_args()
    with open(a.set) as f:
        bank = json.load(f)
    cands = bank.get("candidates")
    if not cands:
        sys.exit(f"{a.set}: expected a bank with candidates, found none")
    J = np.array([np.mean(c["returns"]) for c in cands])
    n = len(J)
    d = np.array(bank["distances"]["paper"], dtype=float)
    if d.shape != (n, n):
        sys.exit(f"{a.set}: expected a {n} x {n} paper distance matrix, found {d.shape}")
    out = {"set": a.set, "candidates": n, "episodes": len(cands[0]["returns"]),
           "policy_method": bank.get("built_with", {}).get("policy_method", "mopo"),
           "policy_seeds": bank.get("built_with", {}).get("policy_seeds", "per-candidate")}
    rho, p, lo, hi, mean = premise(d, J, a.perms)
    out.update(premise=rho, premise_p=p, null_5=lo, null_95=hi, null_mean=mean, perms=a.perms)
    out.update(best=J.max(), median=float(np.median(J)), worst=J.min(), behavior=a.behavior,
               spread_pct=100 * (J.max() - J.min()) / a.behavior)
    # Candidates are stored ensemble by ensemble (seeds x keep_last, as `boms bank build` orders them).
    if a.groups > 1:
        if n % a.groups:
            sys.exit(f"--groups: expected a divisor of the {n} candidates, found {a.groups}")
        k = n // a.groups
        out["icc_by_ensemble"] = icc1_unbalanced([J[g * k:(g + 1) * k] for g in range(a.groups)])
    print(f"## {a.set}: {n} candidates, {out['episodes']} episodes each ({out['policy_method']}, "
          f"seeds {out['policy_seeds']})")
    print(f"premise (paper distance) {rho:+.3f}, permutation p = {p:.4f} ({a.perms} relabellings; "
          f"null mean {mean:+.3f}, 5-95% [{lo:+.3f}, {hi:+.3f}])")
    print(f"returns: best {J.max():.1f}, median {np.median(J):.1f}, worst {J.min():.1f} "
          f"(behavior {a.behavior:.1f}: best {100 * J.max() / a.behavior:.0f}%, median "
          f"{100 * np.median(J) / a.behavior:.0f}%, spread {out['spread_pct']:.0f}%)")
    if "icc_by_ensemble" in out:
        print(f"ICC(1) by ensemble: {out['icc_by_ensemble']:+.2f}")
    if a.repro:
        with open(a.repro, newline="") as f:
            rows = list(csv.DictReader(f))
        want = ["candidate", "seed", "return", "return_sd", "episodes", "seconds"]
        if not rows or list(rows[0]) != want:
            sys.exit(f"{a.repro}: expected the header {','.join(want)}, found {list(rows[0]) if rows else 'no rows'}")
        cs = sorted({int(r["candidate"]) for r in rows})
        ss = sorted({int(r["seed"]) for r in rows})
        val = {(int(r["candidate"]), int(r["seed"])): float(r["return"]) for r in rows}
        missing = [(c, s) for c in cs for s in ss if (c, s) not in val]
        if missing:
            sys.exit(f"{a.repro}: rows missing for (candidate, seed) {missing}")
        table = np.array([[val[(c, s)] for s in ss] for c in cs])
        icc, ilo, ihi = icc1(table)
        secs = np.array([float(r["seconds"]) for r in rows])
        collapse = float((table < 0.25 * a.behavior).mean())
        out.update(repro=a.repro, repro_candidates=cs, repro_seeds=ss, icc=icc, icc_lo=ilo, icc_hi=ihi,
                   collapse=collapse, seconds_per_policy=float(secs.mean()))
        print(f"reproducibility ({len(cs)} candidates x {len(ss)} seeds): ICC(1) = {icc:.2f} "
              f"[95% CI {ilo:.2f}, {ihi:.2f}]; collapse (< 25% of behavior) {100 * collapse:.0f}% of runs; "
              f"{secs.mean():.1f} s per policy")
        print("| candidate | " + " | ".join(f"seed {s}" for s in ss) + " | mean |")
        print("|---|" + "---|" * (len(ss) + 1))
        for c, row in zip(cs, table):
            print(f"| {c} | " + " | ".join(f"{x:.0f}" for x in row) + f" | {row.mean():.0f} |")
    if a.json:
        with open(a.json, "w") as f:
            json.dump({k: (float(v) if isinstance(v, (np.floating, float)) else v) for k, v in out.items()}, f,
                      indent=1)
            f.write("\n")


if __name__ == "__main__":
    main()
