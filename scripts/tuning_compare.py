#!/usr/bin/env python3
"""Two `tune_select.sh` variants side by side, bank by bank: mean normalized
regret +- its standard error (sd / sqrt(trials)) at T = 5, 10, 20, and how
many banks each is ahead on by more than two standard errors of the
difference (treating the two variants' replays as independent; they share trial seeds, so this is approximate).

usage: /usr/bin/python3 scripts/tuning_compare.py TUNING_DIR VARIANT_A VARIANT_B
e.g.   /usr/bin/python3 scripts/tuning_compare.py results/banks/mopo-per-candidate/tuning tuned-no-prior tuned
"""
import csv
import math
import os
import sys


def load(folder, variant):
    path = os.path.join(folder, variant, "regret.csv")
    if not os.path.exists(path):
        sys.exit(f"{path}: no such file (expected a variant folder written by scripts/tune_select.sh)")
    out = {}
    for r in csv.DictReader(open(path)):
        if r["method"] != "boms-custom":
            continue
        n = int(r["trials"])
        out[(r["dataset"], int(r["T"]))] = (float(r["mean"]), float(r["sd"]) / math.sqrt(n))
    if not out:
        sys.exit(f"{path}: no boms-custom rows")
    return out


def main():
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    folder, va, vb = sys.argv[1:]
    a, b = load(folder, va), load(folder, vb)
    banks = sorted({d for d, _ in a} & {d for d, _ in b})
    print(f"| bank | {va} T = 5 / 10 / 20 | {vb} T = 5 / 10 / 20 |")
    print("|---|---|---|")
    ahead = {va: {5: 0, 10: 0, 20: 0}, vb: {5: 0, 10: 0, 20: 0}}
    for d in banks:
        cells = []
        for v in (a, b):
            cells.append(" / ".join(f"{v[(d, T)][0]:.1f} +- {v[(d, T)][1]:.1f}" for T in (5, 10, 20)))
        print(f"| {d} | {cells[0]} | {cells[1]} |")
        for T in (5, 10, 20):
            (ma, sa), (mb, sb) = a[(d, T)], b[(d, T)]
            gap = 2 * math.hypot(sa, sb)
            if mb - ma > gap:
                ahead[va][T] += 1
            elif ma - mb > gap:
                ahead[vb][T] += 1
    for v in (va, vb):
        means = " / ".join(f"{sum((a if v == va else b)[(d, T)][0] for d in banks) / len(banks):.1f}" for T in (5, 10, 20))
        print(f"\n{v}: mean {means}; ahead by more than 2 standard errors on "
              + ", ".join(f"{ahead[v][T]} (T = {T})" for T in (5, 10, 20)) + f" of {len(banks)} banks")


if __name__ == "__main__":
    main()
