#!/usr/bin/env python3
"""Per bank: range of true values J (mean stored return) and of FQE estimates;
per D4RL-style HDF5 file: episode count and mean / median / best episode return,
and the mean episode return of each half (medium-expert files: medium, then expert).
usage: /usr/bin/python3 scripts/fqe_and_returns.py FILE.json|FILE.hdf5 ..."""
import json
import sys

import numpy as np

for f in sys.argv[1:]:
    if f.endswith(".json"):
        c = json.load(open(f))["candidates"]
        J = np.array([np.mean(x["returns"]) for x in c])
        F = np.array([x["fqe"] for x in c])
        print(f"{f}: J {J.min():.0f} to {J.max():.0f}, FQE {F.min():.1f} to {F.max():.1f}")
    else:
        import h5py
        h = h5py.File(f, "r")
        r, ends = h["rewards"][:], (h["terminals"][:] > 0) | (h["timeouts"][:] > 0)
        idx = np.where(ends)[0]
        rets = np.array([r[s:e + 1].sum() for s, e in zip(np.r_[0, idx[:-1] + 1], idx)])
        half = len(r) // 2
        halves = [r[:half].sum() / max(1, ends[:half].sum()), r[half:].sum() / max(1, ends[half:].sum())]
        print(f"{f}: {len(rets)} episodes, mean {rets.mean():.1f}, median {np.median(rets):.1f}, best {rets.max():.1f}; "
              f"halves {halves[0]:.1f} / {halves[1]:.1f}")
