#!/usr/bin/python3
"""Planner settings tried on one candidate: each variant is a copy of a base
profile with some [planner] keys overridden; the candidate's planner policy
is set up in one cache folder (the prior, trained once, is shared by the
variants whose prior settings agree) and evaluated online.

Writes a CSV: variant,overrides,mean_return,sd,episodes,eval_seconds.

With --influence STATES (and no --index), every candidate of the manifest
gets each variant's planner and `boms policies influence` measures how much
their actions come from their models at STATES data states (nothing is run
online). CSV: variant,overrides,between,noise,model_share,move,prior_gap,ess.

Usage: /usr/bin/python3 scripts/planner_variants.py --boms build/bin/boms --candidates MANIFEST \\
         --index 9 --dataset FILE.hdf5 --base configs/profiles/small.toml --episodes 10 \\
         --work runs/planner-variants --out results/policies/planner-variants-hopper-medium.csv \\
         'prior:population=1,horizon=1,sigma=0.0' 'default:' 'kappa0:kappa=0.0' ...
       /usr/bin/python3 scripts/planner_variants.py --boms build/bin/boms --candidates MANIFEST \
         --influence 200 --dataset FILE.hdf5 --base configs/profiles/small.toml --work runs/influence \
         --out results/policies/planner-influence-halfcheetah-medium.csv 'default:' 'kappa1:kappa=1.0' ...
"""
import argparse
import csv
import json
import os
import re
import statistics
import subprocess
import sys


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--boms", required=True)
    ap.add_argument("--candidates", required=True)
    ap.add_argument("--index", type=int, help="the candidate evaluated online (not with --influence)")
    ap.add_argument("--influence", type=int, metavar="STATES",
                    help="measure every candidate's model influence at STATES data states instead")
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--base", required=True)
    ap.add_argument("--kind", default="medium")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--work", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("variants", nargs="+", help="NAME:key=value,key=value ([planner] keys)")
    a = ap.parse_args()
    if (a.index is None) == (a.influence is None):
        sys.exit("expected exactly one of --index (one candidate, online) and --influence STATES (all candidates)")
    os.makedirs(a.work, exist_ok=True)
    one = a.candidates
    if a.index is not None:
        with open(a.candidates) as f:
            m = json.load(f)
        if not 0 <= a.index < len(m["candidates"]):
            sys.exit(f"--index: expected a candidate in [0, {len(m['candidates'])}), found {a.index}")
        m["candidates"] = [m["candidates"][a.index]]
        one = os.path.join(os.path.dirname(os.path.abspath(a.candidates)), f"variant-{a.index}.json")
        with open(one, "w") as f:
            json.dump(m, f, indent=1)
    base = open(a.base).read()
    rows = []
    for v in a.variants:
        name, _, spec = v.partition(":")
        prof = os.path.join(a.work, f"{name}.toml")
        with open(prof, "w") as f:
            f.write(variant_text(base, spec, v, a.base))
        common = ["--candidates", one, "--dataset", a.dataset, "--profile", prof, "--kind", a.kind,
                  "--cache", os.path.join(a.work, "cache")]
        boms = [a.boms, "--threads", "1", "--seed", str(a.seed), "-q"]
        subprocess.run(boms + ["policies", "train", *common, "--batch", "1000"], check=True,
                       stdout=subprocess.DEVNULL)
        if a.influence is not None:
            out = os.path.join(a.work, f"{name}.json")
            subprocess.run(boms + ["policies", "influence", *common, "--states", str(a.influence), "--out", out],
                           check=True, stdout=subprocess.DEVNULL)
            with open(out) as f:
                r = json.load(f)
            rows.append([name, spec] + [f"{r[k]:.4f}" for k in INFLUENCE])
        else:
            out = os.path.join(a.work, f"{name}.csv")
            subprocess.run(boms + ["policies", "eval", *common, "--episodes", str(a.episodes), "--out", out],
                           check=True)
            with open(out, newline="") as f:
                r = next(csv.DictReader(f))
            rets = [float(x) for x in r["returns"].split()]
            rows.append([name, spec, f"{statistics.mean(rets):.1f}", f"{statistics.stdev(rets):.1f}", len(rets),
                         r["eval_seconds"]])
        print(",".join(map(str, rows[-1])), flush=True)
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "overrides"] + (INFLUENCE if a.influence is not None else
                                                ["mean_return", "sd", "episodes", "eval_seconds"]))
        w.writerows(rows)


INFLUENCE = ["between", "noise", "model_share", "move", "prior_gap", "ess"]


def variant_text(base, spec, variant, base_path):
    """The base profile with the keys of SPEC (key=value,...) overridden, each exactly once."""
    text = base
    for kv in filter(None, spec.split(",")):
        k, _, val = kv.partition("=")
        text, n = re.subn(rf"^{re.escape(k)} = .*$", f"{k} = {val}", text, count=1, flags=re.M)
        if n != 1:
            sys.exit(f"{variant}: expected a key '{k}' in {base_path}, found none")
    return text


if __name__ == "__main__":
    main()
