#!/usr/bin/env python3
"""What a rebuild changed between two banks of the same candidates.

    /usr/bin/python3 scripts/bank_diff.py OLD.json NEW.json [--markdown]

For every distance variant both banks hold: the correlation (Pearson, and
Spearman of ranks) of their off-diagonal entries, each row compared with
itself, and the mean ratio NEW / OLD; the same for the FQE estimates, the
validation losses and the candidates' mean returns (identical returns say
the episodes were kept). Banks of other candidate counts are refused.
"""
import argparse
import json
import sys

import numpy as np


def ranks(x):
    order = np.argsort(x, kind="stable")
    r = np.empty(len(x))
    r[order] = np.arange(len(x))
    return r


def compare(a, b):
    """Pearson, Spearman and mean ratio of two equal-length vectors."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    if np.all(a == b):
        return 1.0, 1.0, 1.0
    pear = float(np.corrcoef(a, b)[0, 1]) if a.std() > 0 and b.std() > 0 else float("nan")
    spear = float(np.corrcoef(ranks(a), ranks(b))[0, 1]) if a.std() > 0 and b.std() > 0 else float("nan")
    ratio = float(b.mean() / a.mean()) if a.mean() != 0 else float("nan")
    return pear, spear, ratio


def rows_of(old, new):
    n = len(old["candidates"])
    if len(new["candidates"]) != n:
        sys.exit(f"bank_diff.py: {n} candidates in the old bank, {len(new['candidates'])} in the new one")
    off = ~np.eye(n, dtype=bool)
    out = []
    for v in sorted(set(old.get("distances", {})) & set(new.get("distances", {}))):
        a, b = np.asarray(old["distances"][v], float), np.asarray(new["distances"][v], float)
        per_row = [compare(a[i][off[i]], b[i][off[i]])[0] for i in range(n)]
        p, s, r = compare(a[off], b[off])
        out.append((f"distance {v}", p, s, r, float(np.nanmin(per_row))))
    for key, label in (("fqe", "FQE estimate"), ("holdout_mse", "validation loss")):
        p, s, r = compare([c[key] for c in old["candidates"]], [c[key] for c in new["candidates"]])
        out.append((label, p, s, r, None))
    p, s, r = compare([np.mean(c["returns"]) for c in old["candidates"]],
                      [np.mean(c["returns"]) for c in new["candidates"]])
    out.append(("mean return", p, s, r, None))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old")
    ap.add_argument("new")
    a = ap.parse_args()
    try:
        old, new = json.load(open(a.old)), json.load(open(a.new))
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"bank_diff.py: {e}")
    print("| quantity | Pearson old / new | Spearman | mean ratio new / old | lowest Pearson of one row |")
    print("|---|---|---|---|---|")
    try:
        rows = rows_of(old, new)
    except (KeyError, IndexError, TypeError, ValueError) as e:
        sys.exit(f"bank_diff.py: expected two boms-bank/1 banks of the same candidates, found a candidate "
                 f"or distance matrix without {e}")
    for label, p, s, r, low in rows:
        print(f"| {label} | {p:+.3f} | {s:+.3f} | {r:.3f} | {'' if low is None else f'{low:+.3f}'} |")


if __name__ == "__main__":
    main()
