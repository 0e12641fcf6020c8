#!/bin/sh
# A [select] variant of the paper preset against the preset itself on every
# committed bank folder, on held-out trial seeds (--seed 1000; the reported
# tables use --seed 0), 200 trials, T = 20, each folder with its tables' K:
#   results/select/negative-variance: negative_variance = "project" (configs/experiments/select/negative-variance/project.toml)
#   results/select/repeats:           repeats = "separate" (configs/experiments/select/repeats/separate.toml)
# usage: scripts/select_variants.sh BOMS_BINARY [OUT_ROOT]
set -eu
BOMS=${1:-build/bin/boms}
ROOT=${2:-results/select}
run() {  # toml out folder K name
  mkdir -p "$2/$5"
  "$BOMS" --seed 1000 bench --bank $(ls "$3"/*.json) --methods boms,boms-custom,random --select "$1" \
    --trials 200 --T 20 --K "$4" --kernel paper --shuffles 0 --out "$2/$5" > /dev/null
  rm -f "$2/$5/premise.md" "$2/$5/premise.csv" "$2/$5/curves.csv" "$2/$5/rewards.md" "$2/$5/rewards.csv" \
    "$2/$5/banks.md" "$2/$5/banks.csv"
}
for v in negative-variance/project repeats/separate; do
  out="$ROOT/$(dirname $v)"
  toml="configs/experiments/select/$v.toml"
  run "$toml" "$out" results/banks/mopo-per-candidate 5 mujoco
  run "$toml" "$out" results/banks/rambo 5 rambo
  run "$toml" "$out" results/banks/mopo-per-candidate/adroit 20 adroit
  run "$toml" "$out" results/banks/mopo-per-candidate/metaworld 10 metaworld
done
