#!/usr/bin/env python3
"""A copy of a bank with one more distance variant, so that `boms bench
--kernel NAME` replays BOMS with it. Either the candidates' pairwise action
distance from `boms policies influence --out FILE` (its `action_distance`),
a kernel on the policies' own actions:

    /usr/bin/python3 scripts/bank_add_distance.py BANK.json INFLUENCE.json OUT.json [--name action]

or one of the bank's variants plus an ensemble term (docs/RESULTS.md,
"Which distance sees the ensemble"): d(i, k) / (the mean of d off the
diagonal) + W for two candidates of different ensembles, the bank's
candidates taken as contiguous groups of G (the profile's keep_last; the
bank lists them ensemble seed by seed):

    /usr/bin/python3 scripts/bank_add_distance.py BANK.json OUT.json --ensemble VARIANT,G,W [--name NAME]

(default name VARIANT+ensW; G must divide the candidate count, W >= 0).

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


def ensemble_spec(spec):
    """--ensemble VARIANT,G,W parsed: (variant, G >= 1, finite W >= 0)."""
    parts = spec.split(",")
    try:
        variant, g, w = parts[0], int(parts[1]), float(parts[2])
    except (IndexError, ValueError):
        fail("--ensemble", "VARIANT,G,W (e.g. paper,10,1)", repr(spec))
    if len(parts) != 3 or g < 1 or not math.isfinite(w) or w < 0:
        fail("--ensemble", "VARIANT,G,W with G >= 1 and a finite W >= 0", repr(spec))
    return variant, g, w


def ensemble_matrix(bank, spec, where):
    """The bank's variant V scaled to a mean off-diagonal distance of 1, plus W between ensembles of G."""
    variant, g, w = spec
    d = bank["distances"].get(variant)
    if not isinstance(d, list):
        fail(where + ": distances", f"a variant '{variant}'", "none (it has " + ", ".join(sorted(bank["distances"])) + ")")
    n = len(bank["candidates"])
    if n % g or n == g:
        fail("--ensemble", f"a group size that splits the {n} candidates into two or more groups", str(g))
    off = [d[i][k] for i in range(n) for k in range(n) if i != k]
    scale = sum(off) / len(off)
    if not scale > 0:
        fail(f"{where}: distances.{variant}", "a mean off-diagonal distance above 0", repr(scale))
    return [[0.0 if i == k else d[i][k] / scale + (w if i // g != k // g else 0.0) for k in range(n)]
            for i in range(n)], f"{variant} / its mean + {w:g} between ensembles of {g} (scripts/bank_add_distance.py)"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("paths", nargs="+", metavar="BANK [INFLUENCE] OUT")
    ap.add_argument("--ensemble", metavar="VARIANT,G,W",
                    help="add the bank's VARIANT (scaled to mean 1) plus W between ensembles of G, not an influence file")
    ap.add_argument("--name", help="the new distance variant's name (default action, or VARIANT+ensW)")
    a = ap.parse_args()
    want = 2 if a.ensemble else 3
    if len(a.paths) != want:
        fail("arguments", "BANK OUT with --ensemble, else BANK INFLUENCE OUT", " ".join(a.paths))
    a.bank, a.out = a.paths[0], a.paths[-1]
    a.influence = None if a.ensemble else a.paths[1]
    spec = ensemble_spec(a.ensemble) if a.ensemble else None
    if a.name is None:
        a.name = f"{spec[0]}+ens{spec[2]:g}" if spec else "action"
    bank = load(a.bank, "a boms-bank/1 bank")
    if not isinstance(bank, dict) or not isinstance(bank.get("candidates"), list) or \
            not isinstance(bank.get("distances"), dict):
        fail(a.bank, "a boms-bank/1 bank (candidates and distances)", "another JSON document")
    n = len(bank["candidates"])
    if a.name in bank["distances"]:
        fail(a.bank + ": distances", f"no variant named '{a.name}' yet", "one (choose another --name)")
    if os.path.exists(a.out):
        fail(a.out, "a path that does not exist yet (nothing is overwritten)", "an existing file")
    if a.ensemble:
        matrix, how = ensemble_matrix(bank, spec, a.bank)
    else:
        matrix = checked_matrix(load(a.influence, "a policies influence file"), a.influence, n)
        how = f"action_distance of {a.influence} (scripts/bank_add_distance.py)"
    bank["distances"][a.name] = matrix
    built = bank.setdefault("built_with", {})
    if isinstance(built, dict):
        built[f"distance_{a.name}"] = how
    with open(a.out, "w") as f:
        json.dump(bank, f)
    print(f"{a.out}: {a.bank} with distance '{a.name}' ({n} x {n}): {how}")


if __name__ == "__main__":
    main()
