#!/usr/bin/env python3
"""Unpack a committed bank into the per-candidate entries `boms bank build` resumes from.

A bank's work folder (runs/bank-NAME/bank/candidate-I.json) is gone on a fresh
machine, but the bank file holds every entry's episodes, FQE estimate, rows
and matrices. With the candidates retrained (they retrain bit-identically for
the same seed: results/banks/entries/README.md), this writes those entries
back, so that a build keeps what still holds and recomputes only the rest:

    /usr/bin/python3 scripts/bank_entries.py results/banks/crn/BANK.json \\
        runs/bank-BANK/candidates/manifest.json runs/NAME/bank \\
        --policies runs/bank-BANK/policies [--episodes-only]

--policies names the policy folder as the build will (its --policies, or
runs/NAME/policies without it): a build reuses an entry only if the entry
names its policy file by that path. Without it, the bank's own path is
taken, relative to the bank file.

--episodes-only keeps the episodes and drops the rows, matrices and FQE
estimate, so the build asks the policies again (for a fix in how they are
asked). Entries written without a `previous_actions` mark count as asked the
0.3.0-development way for planner policies (a previous action of 0), and the
build recomputes their rows and estimate anyway.

Each entry's candidate hash comes from the manifest, and the policy file named
in the bank must belong to that hash: a candidate set that retrained
differently is refused instead of pairing one candidate's episodes with
another's model.
"""
import argparse
import json
import os
import sys


def fail(msg):
    sys.exit(f"bank_entries.py: {msg}")


def entries(bank, manifest, bank_path, episodes_only, policies=None):
    cands = bank.get("candidates")
    if not isinstance(cands, list) or not cands:
        fail(f"{bank_path}: expected a list of candidates, found {type(cands).__name__}")
    mc = manifest.get("candidates", [])
    if len(mc) != len(cands):
        fail(f"the manifest lists {len(mc)} candidates, the bank {len(cands)}: not the same set")
    seeds = bank.get("built_with", {}).get("evaluation_seeds", "per-candidate")
    base = os.path.dirname(bank_path)
    out = []
    for i, c in enumerate(cands):
        policy = (policies.rstrip("/") + "/" + os.path.basename(c["policy"]) if policies else
                  os.path.relpath(os.path.normpath(os.path.join(base, c["policy"]))))
        h = mc[i]["hash"]
        if not os.path.basename(policy).startswith(h + "-"):
            fail(f"candidate {i}: the bank's policy file {os.path.basename(policy)} is not of "
                 f"candidate hash {h} (the retrained set differs from the bank's)")
        j = {"hash": h, "policy": policy, "holdout_mse": mc[i]["holdout_mse"], "returns": c["returns"],
             "rows": {}}
        if seeds == "shared":
            j["evaluation_seeds"] = "shared"
        if "successes" in c:
            j["successes"] = c["successes"]
        if not episodes_only:
            j["fqe"] = c["fqe"]
            for name, m in bank.get("distances", {}).items():
                if name in bank.get("built_with", {}).get("rows", "").split(","):
                    j["rows"][name] = m[i]
            pm = {k: v[i] for k, v in bank.get("policy_matrices", {}).items()}
            if pm:
                j["matrices"] = pm
            if "previous_actions" in bank.get("built_with", {}):
                j["previous_actions"] = bank["built_with"]["previous_actions"]
        out.append(j)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("bank")
    ap.add_argument("manifest", help="the retrained candidates' manifest.json")
    ap.add_argument("out", help="the bank's work folder (runs/bank-NAME/bank)")
    ap.add_argument("--policies", help="the policy folder as the build names it (its --policies)")
    ap.add_argument("--episodes-only", action="store_true",
                    help="keep only the episodes: rows, matrices and the FQE estimate are recomputed")
    a = ap.parse_args()
    try:
        bank = json.load(open(a.bank))
        manifest = json.load(open(a.manifest))
    except (OSError, json.JSONDecodeError) as e:
        fail(str(e))
    try:
        es = entries(bank, manifest, a.bank, a.episodes_only, a.policies)
    except (KeyError, IndexError, TypeError) as e:
        fail(f"{a.bank} or {a.manifest}: expected a boms-bank/1 bank and a candidate manifest, "
             f"found no field {e} where a candidate needs one")
    os.makedirs(a.out, exist_ok=True)
    for i, j in enumerate(es):
        path = os.path.join(a.out, f"candidate-{i}.json")
        if os.path.exists(path):
            fail(f"{path} exists: this script never overwrites a computed entry")
        with open(path + ".tmp", "w") as f:
            f.write(json.dumps(j) + "\n")
        os.replace(path + ".tmp", path)
    print(f"{len(es)} entries written to {a.out}" + (" (episodes only)" if a.episodes_only else ""))


if __name__ == "__main__":
    main()
