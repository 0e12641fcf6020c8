#!/bin/sh
# The RAMBO tables of docs/RESULTS.md ("RAMBO candidates: the paper's Table 4")
# from the committed RAMBO banks (results/banks/rambo/*.json) into
# results/banks/rambo/tables/. CTest `BankTables.CommittedTablesRegenerate`
# runs the same command into a temporary folder and requires identical files.
# usage: scripts/rambo_tables.sh BOMS_BINARY OUT_DIR
set -eu
BOMS=${1:-build/bin/boms}
OUT=${2:-results/banks/rambo/tables}
BANKS=$(ls results/banks/rambo/*.json)
"$BOMS" --seed 0 bench --bank $BANKS --methods boms,boms-tuned,random,validation,ope --trials 50 --T 20 --K 5 \
  --kernel paper --out "$OUT" > /dev/null
