#!/bin/sh
# The manipulation banks' tables of docs/RESULTS.md ("pen and door banks")
# from the committed banks in results/banks/adroit/ into
# results/banks/adroit/tables/. K = 20 evaluation episodes, as the paper uses
# on pen (100-step episodes); apart from results/banks/*.json so the MuJoCo
# tables and the tuning replays do not mix them in. CTest
# `BankTables.CommittedTablesRegenerate` runs the same command into a
# temporary folder and requires identical files.
# usage: scripts/adroit_tables.sh BOMS_BINARY OUT_DIR
set -eu
BOMS=${1:-build/bin/boms}
OUT=${2:-results/banks/adroit/tables}
BANKS=$(ls results/banks/adroit/*.json)
"$BOMS" --seed 0 bench --bank $BANKS --methods boms,boms-tuned,random,validation,ope --trials 50 --T 20 --K 20 \
  --kernel paper --out "$OUT" > /dev/null
