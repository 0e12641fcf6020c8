#!/usr/bin/python3
"""The candidate-policy pilot's table: one row per dataset and arm, read from
the readings that scripts/pilot_stats.py wrote (results/policies/pilot-DATASET-ARM.json),
with the issue's targets marked (premise >= +0.3 with p < 0.01; best at or
above the behavior policy; median at least 60% of it; spread at least 30%;
ICC(1) over seeds >= 0.6).

Usage: /usr/bin/python3 scripts/pilot_table.py [results/policies] > table.md
"""
import glob
import json
import os
import sys

ARMS = ["mopo-per-candidate", "mopo-shared", "finetune", "planner"]
DATASETS = ["hopper-medium", "walker2d-medium", "halfcheetah-medium"]


def mark(ok):
    return " ✓" if ok else ""


def row(d, arm, j):
    b = j["behavior"]
    prem = f"{j['premise']:+.3f} (p {j['premise_p']:.3f}){mark(j['premise'] >= 0.3 and j['premise_p'] < 0.01)}"
    qual = (f"{100 * j['best'] / b:.0f}{mark(j['best'] >= b)} / {100 * j['median'] / b:.0f}"
            f"{mark(j['median'] >= 0.6 * b)} / {100 * j['worst'] / b:.0f}")
    spread = f"{j['spread_pct']:.0f}%{mark(j['spread_pct'] >= 30)}"
    icc = "-"
    if "icc" in j:
        icc = f"{j['icc']:+.2f} [{j['icc_lo']:+.2f}, {j['icc_hi']:+.2f}]{mark(j['icc'] >= 0.6)}"
    collapse = f"{100 * j['collapse']:.0f}%" if "collapse" in j else "-"
    cost = f"{j['seconds_per_policy']:.0f}" if "seconds_per_policy" in j else "-"
    return (f"| {d} | {arm} | {prem} | {qual} | {spread} | {j['icc_by_ensemble']:+.2f} | {icc} | {collapse} "
            f"| {cost} |")


def main():
    folder = sys.argv[1] if len(sys.argv) > 1 else "results/policies"
    print("| dataset | arm | premise (permutation p) | best / median / worst, % of behavior | spread "
          "| ICC(1) by ensemble | ICC(1) over 6 x 3 seeds [95% CI] | collapse | s per policy |")
    print("|---|---|---|---|---|---|---|---|---|")
    missing = []
    for d in DATASETS:
        for arm in ARMS:
            path = os.path.join(folder, f"pilot-{d}-{arm}.json")
            if not os.path.exists(path):
                missing.append(path)
                continue
            with open(path) as f:
                print(row(d, arm, json.load(f)))
    if missing:
        print("\nnot measured yet: " + ", ".join(os.path.basename(m) for m in missing))


if __name__ == "__main__":
    main()
