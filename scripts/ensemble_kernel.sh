#!/bin/sh
# BOMS with the paper distance plus an ensemble term (docs/RESULTS.md,
# "Which distance sees the ensemble"): for each bank of DIR (default
# results/banks/crn), a copy with `paper+ensW` = paper / its mean + W between
# ensembles of 10 (scripts/bank_add_distance.py --ensemble) for W = 1 and 4,
# replayed beside the paper and weight distances and Random, paired against
# the paper distance (+P / -P), on trial seeds from SEED (default 1000: seeds
# no reported table uses). Writes OUT/KERNEL/regret.{md,csv} and OUT/summary.md
# (CTest BankTables.CommittedTablesRegenerate reruns it and compares).
# usage: scripts/ensemble_kernel.sh BOMS_BINARY OUT [DIR] [SEED]
set -eu
BOMS=$1
OUT=$2
DIR=${3:-results/banks/crn}
SEED=${4:-1000}
HERE=$(dirname "$0")
mkdir -p "$OUT/banks"
for B in "$DIR"/*.json; do
  n=$(basename "$B" .json)
  rm -f "$OUT/banks/$n-1.json" "$OUT/banks/$n.json"
  /usr/bin/python3 "$HERE/bank_add_distance.py" "$B" "$OUT/banks/$n-1.json" --ensemble paper,10,1 > /dev/null
  /usr/bin/python3 "$HERE/bank_add_distance.py" "$OUT/banks/$n-1.json" "$OUT/banks/$n.json" --ensemble paper,10,4 > /dev/null
  rm "$OUT/banks/$n-1.json"
done
for k in paper weights paper+ens1 paper+ens4; do
  mkdir -p "$OUT/$k"
  "$BOMS" --seed "$SEED" bench --bank "$OUT"/banks/*.json --methods boms,random --trials 200 --T 20 --K 5 \
    --kernel "$k" --against-kernel paper --shuffles 0 --out "$OUT/$k" > /dev/null
  rm -f "$OUT/$k"/curves.csv "$OUT/$k"/premise.* "$OUT/$k"/banks.* "$OUT/$k"/rewards.*  # the regret tables only
done
rm -r "$OUT/banks"
{
  echo "BOMS (paper preset) normalized regret at T = 5 / 10 / 20 by distance, trial seeds from $SEED, 200 trials;"
  echo "+R / -R against Random, +P / -P against the paper distance (paired, beyond 2 standard errors)."
  echo
  echo "| bank | paper | weights | paper+ens1 | paper+ens4 | Random |"
  echo "|---|---|---|---|---|---|"
  for row in $(grep -o '^| [^ ]* (N = ' "$OUT/paper/regret.md" | cut -d' ' -f2); do
    line="| $row"
    for k in paper weights paper+ens1 paper+ens4; do
      cells=$(grep "^| $row (N = " "$OUT/$k/regret.md" | cut -d'|' -f3-5 | sed 's/ (\([0-9]*\) clipped)//g; s/ (\([0-9]*\) neg. var.)//g; s/ +- [0-9.]*//g; s/ *| */ \/ /g; s/^ *//; s/ *$//')
      line="$line | $cells"
    done
    r=$(grep "^| $row (N = " "$OUT/paper/regret.md" | cut -d'|' -f6-8 | sed 's/ +- [0-9.]*//g; s/ *| */ \/ /g; s/^ *//; s/ *$//')
    echo "$line | $r |"
  done
  line="| mean over the banks"
  for k in paper weights paper+ens1 paper+ens4 random; do  # Random's cells are in every folder; take paper's
    f="$OUT/$k/regret.csv" m=boms
    [ "$k" = random ] && f="$OUT/paper/regret.csv" m=random
    line="$line | $(awk -F, -v m=$m '$2 == m && ($3 == 5 || $3 == 10 || $3 == 20) { s[$3] += $4; n[$3]++ }
      END { printf "%.1f / %.1f / %.1f", s[5] / n[5], s[10] / n[10], s[20] / n[20] }' "$f")"
  done
  echo "$line |"
} > "$OUT/summary.md"
cat "$OUT/summary.md"
