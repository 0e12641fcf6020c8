#!/usr/bin/python3
"""Episodes of a D4RL file, before and after a split row (docs/TASKS.md, pen's
datasets): rows, episodes and mean episode return of each part; the split is
a row number or a metadata entry holding one (pen-cloned: cloned_rollout_rows,
where the imitation rollouts end and the tiled demos begin); --first N also
prints the first N episodes after the split (the demos themselves).
usage: /usr/bin/python3 scripts/episode_stats.py FILE (--split ROWS | --split-metadata KEY) [--first N]"""
import argparse

import h5py
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file")
    g = ap.add_mutually_exclusive_group(required=True)
    g.add_argument("--split", type=int)
    g.add_argument("--split-metadata")
    ap.add_argument("--first", type=int, default=0)
    a = ap.parse_args()
    with h5py.File(a.file, "r") as f:
        r, t, to = f["rewards"][:], f["terminals"][:], f["timeouts"][:]
        split = a.split
        if a.split_metadata:
            m = f["metadata"].attrs if "metadata" in f else {}
            if a.split_metadata not in m:
                raise SystemExit(f"{a.file}: expected metadata '{a.split_metadata}', found {sorted(m.keys())}")
            v = m[a.split_metadata]
            split = int(v.decode() if isinstance(v, bytes) else v)
    eps, s, start = [], 0.0, 0
    for i in range(len(r)):
        s += float(r[i])
        if t[i] or to[i]:
            eps.append((start, i + 1 - start, s))
            s, start = 0.0, i + 1
    for name, part in (("before", [e for e in eps if e[0] < split]), ("after", [e for e in eps if e[0] >= split])):
        rows = sum(e[1] for e in part)
        print(f"{name} row {split}: {len(part)} episodes, {rows} rows in them, mean return {np.mean([e[2] for e in part]):.1f}")
    if a.first:
        first = [e for e in eps if e[0] >= split][: a.first]
        print(f"first {len(first)} episodes after it: {sum(e[1] for e in first)} rows, mean return "
              f"{np.mean([e[2] for e in first]):.1f}")


if __name__ == "__main__":
    main()
