#!/bin/sh
# The tables of docs/RESULTS.md from the committed MuJoCo banks of one folder
# (DIR/*.json; default results/banks, the v2 banks; the control banks of
# results/banks/mopo-per-candidate/ through mopo_per_candidate_tables.sh)
# into OUT (default DIR/tables). CTest `BankTables.CommittedTablesRegenerate`
# runs the same command into a temporary folder and requires identical files.
# Reported tables use trial seeds from --seed 0; tuning replays use other
# seeds (scripts/tune_select.sh), so no table is read on the seeds that chose
# a preset. The kernel variants are replayed beside Random (for the paired
# marks) and paired with BOMS under the paper distance (+P / -P marks: the
# paper's ablations, scripts/paper_table.py --claims), each on the banks that
# hold its rows; their premise is in the main premise table.
# The banks table adds ICC(1) of the true values by ensemble (--ensemble-size
# 10: every small-profile bank lists 3 ensembles x their last 10 epochs; a
# bank that 10 does not split into two or more ensembles, such as a quick
# one of 2 x 5, gets "-").
# usage: scripts/bank_tables.sh BOMS_BINARY [OUT_DIR] [BANK_DIR]
set -eu
BOMS=${1:-build/bin/boms}
DIR=${3:-results/banks}
OUT=${2:-$DIR/tables}
BANKS=$(ls "$DIR"/*.json)
"$BOMS" --seed 0 bench --bank $BANKS --methods boms,boms-tuned,boms-authors,boms-independent,random,validation,ope --trials 200 --T 20 --K 5 \
  --kernel paper --ensemble-size 10 --out "$OUT" > /dev/null
for v in rms fixed-model-based fixed-model-free fixed-uniform weights paper-l5 paper-l20 paper-alpha0.1 paper-alpha10; do
  HOLD=$(grep -l "\"$v\":" $BANKS || true)  # a bank built with --rows may lack a variant
  [ -n "$HOLD" ] || continue
  mkdir -p "$OUT/kernel-$v"
  "$BOMS" --seed 0 bench --bank $HOLD --methods boms,random --trials 200 --T 20 --K 5 --kernel "$v" --against-kernel paper --shuffles 0 \
    --out "$OUT/kernel-$v" > /dev/null
  rm -f "$OUT/kernel-$v/premise.md" "$OUT/kernel-$v/premise.csv" "$OUT/kernel-$v/curves.csv" \
    "$OUT/kernel-$v/banks.md" "$OUT/kernel-$v/banks.csv"  # kept once
done
