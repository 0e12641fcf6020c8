#!/bin/sh
# The behavior runs behind medium-replay (assets/behavior/README.md): for each
# task, online SAC with the committed protocol (configs/behavior.toml, seed 0,
# one thread) until its first evaluation at or above the committed medium
# policy's return, then `boms behavior export-replay`, which copies the run's
# actors (one per 10,000 steps from start_steps) next to the behavior policies
# with the plan that replays them. Resumable: a run continues from its checkpoint.
# usage: scripts/replay-runs.sh [BOMS] [TASK...]     (default: build/bin/boms, hopper halfcheetah walker2d)
set -eu
boms=${1:-build/bin/boms}
[ $# -gt 0 ] && shift
tasks=${*:-hopper halfcheetah walker2d}
for t in $tasks; do
  target=$(/usr/bin/python3 -c "import json; print(json.load(open('assets/behavior/$t.json'))['medium']['mean_return'])")
  out=runs/replay/behavior-$t
  reached() {
    [ -f "$out/curve.csv" ] && /usr/bin/python3 - "$out/curve.csv" "$target" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
sys.exit(0 if any(float(r["mean_return"]) >= float(sys.argv[2]) for r in rows) else 1)
PY
  }
  if ! reached; then
    echo "$t: training until an evaluation reaches $target (the committed medium return)"
    "$boms" --seed 0 --threads 1 --quiet behavior train "$t" --config configs/behavior.toml --steps 1000000 --out "$out" &
    pid=$!
    while kill -0 $pid 2>/dev/null && ! reached; do sleep 15; done
    kill $pid 2>/dev/null || true
    wait $pid 2>/dev/null || true
  fi
  "$boms" --threads 1 behavior export-replay "$t" --run "$out" --config configs/behavior.toml
done
