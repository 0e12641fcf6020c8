#!/usr/bin/python3
"""Reproducibility of candidate policies across seeds (the policy pilot).

Trains (or, for a planner, sets up) the policies of a fixed list of candidates
under each seed and evaluates each online, then writes one CSV row per
(candidate, seed) with exactly the header
    candidate,seed,return,return_sd,episodes,seconds
`return` is the mean over the evaluation episodes, `seconds` the policy's
cost: its share of the (stacked) training wall time for a network learner,
the planning time of its evaluation episodes for a planner.
Under [policy] seeds = "shared" a seed is the shared seed of the whole set.

Each seed's policies live in WORK/seed-S (a policy cache), so a rerun reuses
what is there; a planner's prior and a fine-tune's base (each trained once,
seed-independent) are copied from the first seed's folder to the others.

Usage: /usr/bin/python3 scripts/pilot_repro.py --boms build/bin/boms --candidates MANIFEST \\
         --dataset FILE.hdf5 --profile PROFILE --kind medium --indices 0,4,10,14,20,24 \\
         --seeds 0,1,2 --episodes 20 --work runs/pilot-ARM --out results/policies/pilot-DATASET-ARM.csv
"""
import argparse
import csv
import glob
import json
import os
import shutil
import statistics
import subprocess
import sys
import time


def run(cmd):
    print("+ " + " ".join(cmd), flush=True)
    subprocess.run(cmd, check=True)


def sub_manifest(path, indices, out):
    with open(path) as f:
        m = json.load(f)
    n = len(m["candidates"])
    bad = [i for i in indices if not 0 <= i < n]
    if bad:
        sys.exit(f"--indices: expected candidates in [0, {n}) of {path}, found {bad}")
    m["candidates"] = [m["candidates"][i] for i in indices]
    # File names are relative to the manifest's folder: the subset is written beside it.
    with open(out, "w") as f:
        json.dump(m, f, indent=1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--boms", required=True)
    ap.add_argument("--candidates", required=True, help="the set's manifest")
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--profile", required=True)
    ap.add_argument("--kind", default="medium")
    ap.add_argument("--indices", required=True, help="candidates of the set, e.g. 0,4,10,14,20,24")
    ap.add_argument("--seeds", default="0,1,2")
    ap.add_argument("--episodes", type=int, default=20)
    ap.add_argument("--threads", type=int, default=1)
    ap.add_argument("--work", required=True)
    ap.add_argument("--out", required=True)
    a = ap.parse_args()
    indices = [int(x) for x in a.indices.split(",")]
    seeds = [int(x) for x in a.seeds.split(",")]
    if a.episodes < 20:
        sys.exit(f"--episodes: expected at least 20 (the pilot's minimum), found {a.episodes}")
    os.makedirs(a.work, exist_ok=True)
    sub = os.path.join(os.path.dirname(os.path.abspath(a.candidates)), f"pilot-{'-'.join(map(str, indices))}.json")
    sub_manifest(a.candidates, indices, sub)
    rows = []
    first = None
    for s in seeds:
        cache = os.path.join(a.work, f"seed-{s}")
        os.makedirs(cache, exist_ok=True)
        if first is not None:
            for p in glob.glob(os.path.join(first, "planner-prior-*.pt")):
                if not os.path.exists(os.path.join(cache, os.path.basename(p))):
                    shutil.copy(p, cache)
            for p in glob.glob(os.path.join(first, "finetune-base-*")):
                dest = os.path.join(cache, os.path.basename(p))
                if os.path.isdir(p) and not os.path.exists(dest):
                    shutil.copytree(p, dest)
        common = ["--candidates", sub, "--dataset", a.dataset, "--profile", a.profile, "--kind", a.kind,
                  "--cache", cache]
        t0 = time.time()
        run([a.boms, "--threads", str(a.threads), "--seed", str(s), "policies", "train", *common,
             "--batch", str(len(indices))])
        train_s = (time.time() - t0) / len(indices)
        out = os.path.join(a.work, f"seed-{s}.csv")
        run([a.boms, "--threads", str(a.threads), "--seed", str(s), "policies", "eval", *common,
             "--episodes", str(a.episodes), "--out", out])
        planner = bool(glob.glob(os.path.join(cache, "*.planner.json")))
        with open(out, newline="") as f:
            for r in csv.DictReader(f):
                rets = [float(x) for x in r["returns"].split()]
                cost = float(r["eval_seconds"]) if planner else train_s
                rows.append([indices[int(r["candidate"])], s, f"{statistics.mean(rets):.2f}",
                             f"{statistics.stdev(rets) if len(rets) > 1 else 0.0:.2f}", len(rets), f"{cost:.1f}"])
        first = first or cache
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["candidate", "seed", "return", "return_sd", "episodes", "seconds"])
        w.writerows(sorted(rows))
    print(f"wrote {a.out}: {len(rows)} rows")


if __name__ == "__main__":
    main()
