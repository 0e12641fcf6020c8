#!/usr/bin/env python3
"""The paper's Table 4 from RAMBO banks: BOMS on RAMBO candidates against
vanilla RAMBO, in normalized regret (0: the bank's best candidate, 100: a
return of 0).

usage: /usr/bin/python3 scripts/rambo_table.py REGRET_CSV BANK.json...

REGRET_CSV is `boms bench`'s regret.csv over the RAMBO banks (e.g.
`boms --seed 0 bench --bank results/banks/rambo/*.json --methods boms,boms-tuned,random,validation,ope
--trials 50 --T 20 --K 5 --kernel paper --out results/banks/rambo/tables`). A RAMBO bank's candidates
come from `boms rambo train --index I,J,...`: each candidate's policy lies in
start-I/policy_EPOCH.pt. Vanilla RAMBO is what one RAMBO run hands over,
its last saved candidate: its regret here is the mean over the bank's starts
of their last candidate's regret (each start's value is printed too).
"""
import csv
import json
import re
import sys

from paper_table import paper_key  # the same dataset-label matching as Table 2

# The paper's Table 4 (tab:rambo_regrets): BOMS-RAMBO at T = 5, 10, 20 and vanilla RAMBO.
PAPER = {
    "walker2d-medium": ("79.3", "70.2", "37.7", "73.6"),
    "walker2d-medium-replay": ("93.0", "93.0", "92.7", "99.3"),
    "walker2d-medium-expert": ("53.3", "43.0", "38.9", "65.4"),
}


def vanilla(bank_path):
    b = json.load(open(bank_path))
    values = [sum(c["returns"]) / len(c["returns"]) for c in b["candidates"]]
    best = max(values)
    if best <= 0:
        sys.exit(f"{bank_path}: the best candidate's return is {best:.1f}; normalized regret needs it > 0")
    last = {}
    for i, c in enumerate(b["candidates"]):
        m = re.search(r"start-(\d+)/policy_(\d+)\.pt$", c.get("policy", ""))
        if not m:
            sys.exit(f"{bank_path}: candidate {i}'s policy '{c.get('policy', '')}' is not start-I/policy_EPOCH.pt "
                     "(a bank of `boms rambo train --index I,J,...` candidates was expected)")
        start, epoch = int(m.group(1)), int(m.group(2))
        if start not in last or epoch > last[start][0]:
            last[start] = (epoch, i)
    per_start = {s: 100.0 * (best - values[i]) / best for s, (_, i) in sorted(last.items())}
    return b["dataset"], per_start


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    cells = {}
    for r in csv.DictReader(open(sys.argv[1])):
        cells[(r["dataset"], r["method"], int(r["T"]))] = float(r["mean"])
    banks = [vanilla(path) for path in sys.argv[2:]]  # refused before anything is printed
    print("| bank | BOMS-RAMBO T = 5 / 10 / 20 | tuned T = 20 | Random T = 20 | Validation | OPE "
          "| vanilla RAMBO (per start) | paper: BOMS-RAMBO T = 5 / 10 / 20 | paper: RAMBO |")
    print("|---|---|---|---|---|---|---|---|---|")
    for dataset, per_start in banks:
        g = lambda m, T: cells.get((dataset, m, T), float("nan"))
        p = PAPER.get(paper_key(dataset), ("", "", "", ""))
        v = sum(per_start.values()) / len(per_start)
        starts = ", ".join(f"{x:.1f}" for x in per_start.values())
        print(f"| {dataset} | {g('boms', 5):.1f} / {g('boms', 10):.1f} / {g('boms', 20):.1f} | {g('boms-tuned', 20):.1f} "
              f"| {g('random', 20):.1f} | {g('validation', 20):.1f} | {g('ope', 20):.1f} | {v:.1f} ({starts}) "
              f"| {' / '.join(p[:3])} | {p[3]} |")


if __name__ == "__main__":
    main()
