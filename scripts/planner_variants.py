#!/usr/bin/python3
"""Planner settings tried on one candidate: each variant is a copy of a base
profile with some [planner] keys overridden; the candidate's planner policy
is set up in one cache folder (the prior, trained once, is shared by the
variants whose prior settings agree) and evaluated online.

Writes a CSV: variant,overrides,mean_return,sd,episodes,eval_seconds.

Usage: /usr/bin/python3 scripts/planner_variants.py --boms build/bin/boms --candidates MANIFEST \\
         --index 9 --dataset FILE.hdf5 --base configs/profiles/small.toml --episodes 10 \\
         --work runs/planner-variants --out results/policies/planner-variants-hopper-medium.csv \\
         'prior:population=1,horizon=1,sigma=0.0' 'default:' 'kappa0:kappa=0.0' ...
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
    ap.add_argument("--index", type=int, required=True)
    ap.add_argument("--dataset", required=True)
    ap.add_argument("--base", required=True)
    ap.add_argument("--kind", default="medium")
    ap.add_argument("--episodes", type=int, default=10)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--work", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("variants", nargs="+", help="NAME:key=value,key=value ([planner] keys)")
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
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
        text = base
        for kv in filter(None, spec.split(",")):
            k, _, val = kv.partition("=")
            text, n = re.subn(rf"^{re.escape(k)} = .*$", f"{k} = {val}", text, count=1, flags=re.M)
            if n != 1:
                sys.exit(f"{v}: expected a key '{k}' in {a.base}, found none")
        prof = os.path.join(a.work, f"{name}.toml")
        with open(prof, "w") as f:
            f.write(text)
        common = ["--candidates", one, "--dataset", a.dataset, "--profile", prof, "--kind", a.kind,
                  "--cache", os.path.join(a.work, "cache")]
        boms = [a.boms, "--threads", "1", "--seed", str(a.seed), "-q"]
        subprocess.run(boms + ["policies", "train", *common], check=True)
        out = os.path.join(a.work, f"{name}.csv")
        subprocess.run(boms + ["policies", "eval", *common, "--episodes", str(a.episodes), "--out", out], check=True)
        with open(out, newline="") as f:
            r = next(csv.DictReader(f))
        rets = [float(x) for x in r["returns"].split()]
        rows.append([name, spec, f"{statistics.mean(rets):.1f}", f"{statistics.stdev(rets):.1f}", len(rets),
                     r["eval_seconds"]])
        print(",".join(map(str, rows[-1])), flush=True)
    with open(a.out, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["variant", "overrides", "mean_return", "sd", "episodes", "eval_seconds"])
        w.writerows(rows)


if __name__ == "__main__":
    main()
