#!/usr/bin/python3
"""Episode returns of two D4RL files over their first ROWS rows: overall and per
10,000-row segment (medium-replay from the committed replay plan against the
behavior run's own replay buffer, assets/behavior/README.md).
usage: /usr/bin/python3 scripts/compare_replay.py PLAN.hdf5 BUFFER.hdf5 [ROWS]"""
import sys

import h5py
import numpy as np


def episodes(path, rows):
    with h5py.File(path, "r") as f:
        r, t, to = f["rewards"][:rows], f["terminals"][:rows], f["timeouts"][:rows]
    out, s, start = [], 0.0, 0
    for i in range(len(r)):
        s += float(r[i])
        if t[i] or to[i]:
            out.append((start, s, i + 1 - start))
            s, start = 0.0, i + 1
    return out, len(r)


def main():
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    rows = int(sys.argv[3]) if len(sys.argv) > 3 else None
    data = {}
    for name, path in (("plan", sys.argv[1]), ("buffer", sys.argv[2])):
        eps, n = episodes(path, rows)
        rows = n if rows is None else min(rows, n)
        R = np.array([e[1] for e in eps])
        q = np.percentile(R, [10, 50, 90])
        print(f"{name}: {n} rows, {len(eps)} episodes, mean return {R.mean():.1f}, "
              f"10/50/90% {q[0]:.1f} / {q[1]:.1f} / {q[2]:.1f}, max {R.max():.1f}, mean length {np.mean([e[2] for e in eps]):.1f}")
        data[name] = eps
    print("| rows | plan: episodes, mean return | buffer: episodes, mean return |")
    print("|---|---|---|")
    for k in range(0, rows, 10000):
        cells = []
        for name in ("plan", "buffer"):
            seg = [e[1] for e in data[name] if k <= e[0] < k + 10000]
            cells.append(f"{len(seg)}, {np.mean(seg):.0f}" if seg else "0, -")
        print(f"| {k // 1000}k-{(k + 10000) // 1000}k | {cells[0]} | {cells[1]} |")


if __name__ == "__main__":
    main()
