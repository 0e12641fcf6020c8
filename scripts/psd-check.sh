#!/usr/bin/env bash
# How often is the RBF kernel of the paper's distance matrix not PSD on real
# candidate sets? Runs `boms run --oracle` (full N x N distance matrices, paper
# and RMS kinds, rows under each candidate's own MOPO policy) on the `tiny`
# profile for 3 tasks x 5 seeds, and collects the minimum kernel eigenvalue
# at 0.5x, 1x and 2x the median distance into results/psd/psd.csv.
# Usage: scripts/psd-check.sh [BOMS_BINARY]   (~2 min on 2 cores)
set -euo pipefail
boms=${1:-build/bin/boms}
out=results/psd
runs=$(mktemp -d)
mkdir -p "$out"
echo "set,task,seed,candidates,kind,lengthscale,min_eigenvalue,median_distance,asymmetry_max" > "$out/psd.csv"
for task in hopper walker2d halfcheetah; do
  for seed in 0 1 2 3 4; do
    "$boms" --quiet --seed "$seed" run --task "$task" --profile tiny --oracle --no-baselines \
      --runs-dir "$runs" --data-dir "$runs/data" --name "$task-s$seed" > /dev/null
    /usr/bin/python3 - "$runs/$task-s$seed/summary.json" "$task" "$seed" >> "$out/psd.csv" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
for kind in ("paper", "rms"):
    e = s["oracle"]["min_kernel_eigenvalue_" + kind]
    for ls in ("0.5x_median", "1.0x_median", "2.0x_median"):
        print("tiny-%s-s%s,%s,%s,%d,%s,%s,%.6g,%.6g,%.6g" % (sys.argv[2], sys.argv[3], sys.argv[2], sys.argv[3],
              s["candidates"], kind, ls, e[ls], e["median_distance"], e["asymmetry_max"]))
PY
  done
done
rm -rf "$runs"
/usr/bin/python3 - "$out/psd.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
for kind in ("paper", "rms"):
    r = [x for x in rows if x["kind"] == kind]
    neg = [x for x in r if float(x["min_eigenvalue"]) < 0]
    print("%s: %d of %d (set, lengthscale) cases not PSD; smallest eigenvalue %.3g" %
          (kind, len(neg), len(r), min(float(x["min_eigenvalue"]) for x in r)))
PY
