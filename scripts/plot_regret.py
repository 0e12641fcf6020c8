#!/usr/bin/python3
"""Regret curves per dataset from `boms bench --out DIR`'s curves.csv: one PNG
per dataset (normalized regret against T, one line per method, a band of one
standard deviation over trials).

usage: /usr/bin/python3 scripts/plot_regret.py DIR/curves.csv OUT_DIR
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    src, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    data = defaultdict(lambda: defaultdict(list))
    with open(src) as f:
        for r in csv.DictReader(f):
            data[r["dataset"]][r["method"]].append((int(r["t"]), float(r["mean"]), float(r["sd"])))
    for dataset, methods in data.items():
        fig, ax = plt.subplots(figsize=(5, 3.5))
        for m, rows in methods.items():
            rows.sort()
            t = [x[0] for x in rows]
            mean = [x[1] for x in rows]
            sd = [x[2] for x in rows]
            line, = ax.plot(t, mean, label=m)
            ax.fill_between(t, [a - b for a, b in zip(mean, sd)], [a + b for a, b in zip(mean, sd)],
                            color=line.get_color(), alpha=0.15)
        ax.set_xlabel("evaluations T")
        ax.set_ylabel("normalized regret")
        ax.set_title(dataset)
        ax.set_ylim(bottom=0)
        ax.legend(fontsize=8)
        fig.tight_layout()
        path = os.path.join(out, "regret-%s.png" % dataset)
        fig.savefig(path, dpi=100)
        plt.close(fig)
        print("wrote", path)


if __name__ == "__main__":
    main()
