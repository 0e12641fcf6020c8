#!/usr/bin/python3
"""Whole-process cost of `boms select next` and `boms select tell` on a
distance-file session (N = 150): the light `boms` (no LibTorch, no MuJoCo)
against `boms-full` (every command), in the same run, R repeats each.
Goal (issue "Hardening"): at most 20 ms per call for the light binary.

  /usr/bin/python3 bench/select_process.py [BUILD_BIN] [--repeats 30] [--out FILE]
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

import numpy as np


def timed(cmd):
    t0 = time.perf_counter()
    r = subprocess.run(cmd, capture_output=True, text=True)
    dt = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr}")
    return dt, r.stdout


def main():
    args = sys.argv[1:]
    bin_dir = args[0] if args and not args[0].startswith("--") else "build/bin"
    repeats = int(args[args.index("--repeats") + 1]) if "--repeats" in args else 30
    out = args[args.index("--out") + 1] if "--out" in args else ""
    tmp = tempfile.mkdtemp(prefix="boms-select-bench-")
    try:
        rng = np.random.default_rng(0)
        z = rng.random((150, 2))
        d = np.linalg.norm(z[:, None] - z[None], axis=-1)
        np.savetxt(os.path.join(tmp, "d.txt"), d, fmt="%.17g")
        res = {"n": 150, "repeats": repeats}
        for name in ("boms", "boms-full"):
            exe = os.path.join(bin_dir, name)
            sdir = os.path.join(tmp, name)
            timed([exe, "--quiet", "select", "init", sdir, "--distances", os.path.join(tmp, "d.txt")])
            nxt, tell = [], []
            for k in range(repeats):
                dt, outp = timed([exe, "--quiet", "select", "next", sdir])
                nxt.append(dt)
                c = int(outp.split()[0])
                r = 1000.0 * np.exp(-4 * ((z[c] - 0.6) ** 2).sum()) + rng.normal(size=3) * 20
                dt, _ = timed([exe, "--quiet", "select", "tell", sdir, "--candidate", str(c), "--returns",
                               ",".join(f"{x:.4f}" for x in r), "--id", f"t{k}"])
                tell.append(dt)
            res[name] = {"next_ms_median": 1e3 * float(np.median(nxt)), "tell_ms_median": 1e3 * float(np.median(tell)),
                         "next_ms_max": 1e3 * float(np.max(nxt)), "tell_ms_max": 1e3 * float(np.max(tell))}
            print(f"{name:10s} next {res[name]['next_ms_median']:7.1f} ms   tell {res[name]['tell_ms_median']:7.1f} ms"
                  f"   (medians of {repeats}; max {res[name]['next_ms_max']:.1f} / {res[name]['tell_ms_max']:.1f})")
        res["command"] = "/usr/bin/python3 bench/select_process.py " + " ".join(args)
        if out:
            with open(out, "w") as f:
                json.dump(res, f, indent=2)
                f.write("\n")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
