#!/usr/bin/env python3
"""A copy of a bank with one more distance variant: the candidates' pairwise
action distance from `boms policies influence --out FILE` (its
`action_distance`), so that `boms bench --kernel NAME` replays BOMS with a
kernel on the policies' own actions.

    /usr/bin/python3 scripts/bank_add_distance.py BANK.json INFLUENCE.json OUT.json [--name action]

The influence file must cover the bank's candidates in the bank's order
(both follow the candidate manifest): its matrix must be N x N for the
bank's N, finite, non-negative, zero on the diagonal, and its per-candidate
list must number 0..N-1. The bank must not already hold a distance of that
name, and OUT must not exist: nothing is overwritten.
"""
import argparse
import json
import math
import os
import sys


def fail(what, expected, found):
    sys.exit(f"bank_add_distance.py: {what}: expected {expected}, found {found}")


def load(path, what):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        fail(path, what, f"an unreadable file ({e.strerror})")
    except json.JSONDecodeError as e:
        fail(path, what + " (JSON)", f"unparsable JSON ({e})")


def checked_matrix(inf, path, n):
    m = inf.get("action_distance") if isinstance(inf, dict) else None
    if not isinstance(m, list):
        fail(path, "a `boms policies influence` file with an `action_distance` matrix", "no such matrix")
    if len(m) != n or any(not isinstance(r, list) or len(r) != n for r in m):
        shape = f"{len(m)} rows" + (f" of {sorted({len(r) for r in m if isinstance(r, list)})}" if m else "")
        fail(path + ": action_distance", f"{n} x {n} (the bank's {n} candidates)", shape)
    for i, row in enumerate(m):
        for k, v in enumerate(row):
            if not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                fail(f"{path}: action_distance[{i}][{k}]", "a finite distance >= 0", repr(v))
        if row[i] != 0:
            fail(f"{path}: action_distance[{i}][{i}]", "0 (a candidate's distance to itself)", repr(row[i]))
    order = [c.get("candidate") for c in inf.get("candidates", []) if isinstance(c, dict)]
    if order and order != list(range(n)):
        fail(path + ": candidates", f"candidates 0..{n - 1} in order (the bank's)", f"{order[:6]}...")
    return m


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("bank")
    ap.add_argument("influence")
    ap.add_argument("out")
    ap.add_argument("--name", default="action", help="the new distance variant's name (default action)")
    a = ap.parse_args()
    bank = load(a.bank, "a boms-bank/1 bank")
    if not isinstance(bank, dict) or not isinstance(bank.get("candidates"), list) or \
            not isinstance(bank.get("distances"), dict):
        fail(a.bank, "a boms-bank/1 bank (candidates and distances)", "another JSON document")
    n = len(bank["candidates"])
    if a.name in bank["distances"]:
        fail(a.bank + ": distances", f"no variant named '{a.name}' yet", "one (choose another --name)")
    if os.path.exists(a.out):
        fail(a.out, "a path that does not exist yet (nothing is overwritten)", "an existing file")
    bank["distances"][a.name] = checked_matrix(load(a.influence, "a policies influence file"), a.influence, n)
    built = bank.setdefault("built_with", {})
    if isinstance(built, dict):
        built[f"distance_{a.name}"] = f"action_distance of {a.influence} (scripts/bank_add_distance.py)"
    with open(a.out, "w") as f:
        json.dump(bank, f)
    print(f"{a.out}: {a.bank} with distance '{a.name}' ({n} x {n}) from {a.influence}")


if __name__ == "__main__":
    main()
