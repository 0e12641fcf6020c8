#!/usr/bin/python3
"""The kernel ablation of docs/RESULTS.md as one markdown table.

usage: scripts/ablation_table.py [TABLES_DIR] [T]   (defaults: results/banks/mopo-per-candidate/tables, 20)

Reads TABLES_DIR/regret.csv (BOMS, paper distance) and every
TABLES_DIR/kernel-VARIANT/regret.csv that scripts/bank_tables.sh writes, and
prints BOMS's (paper preset) mean normalized regret at T per bank and
variant, the number of clipped trials in brackets, and the mean over banks.
"""
import csv
import os
import sys


def read(path, T):
    out = {}
    for r in csv.DictReader(open(path)):
        if r["method"] == "boms" and int(r["T"]) == T:
            out[r["dataset"]] = (float(r["mean"]), int(r.get("clipped", 0) or 0), int(r["failed"]))
    return out


def main():
    d = sys.argv[1] if len(sys.argv) > 1 else "results/banks/mopo-per-candidate/tables"
    T = int(sys.argv[2]) if len(sys.argv) > 2 else 20
    cols = {"paper": read(os.path.join(d, "regret.csv"), T)}
    for v in sorted(os.listdir(d)):
        p = os.path.join(d, v, "regret.csv")
        if v.startswith("kernel-") and os.path.exists(p):
            cols[v[len("kernel-"):]] = read(p, T)
    banks = list(cols["paper"])
    print(f"BOMS (paper preset), mean normalized regret at T = {T} (clipped trials in brackets)\n")
    print("| bank | " + " | ".join(cols) + " |")
    print("|---|" + "---|" * len(cols))
    for b in banks:
        cells = []
        for v in cols:
            m, c, f = cols[v].get(b, (float("nan"), 0, 0))
            cells.append(f"{m:.1f}" + (f" ({c})" if c else "") + (f" ({f} failed)" if f else ""))
        print(f"| {b} | " + " | ".join(cells) + " |")
    means = [sum(cols[v][b][0] for b in banks) / len(banks) for v in cols]
    print("| mean | " + " | ".join(f"{m:.1f}" for m in means) + " |")


if __name__ == "__main__":
    main()
