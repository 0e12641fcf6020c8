#!/bin/sh
# The range-normalized tables of the banks that the paper's normalization
# cannot score (every candidate's true value <= 0; default folder
# results/banks/crn/unscored) into OUT (default DIR/range-tables): `boms bench
# --normalize range`, 0 the best candidate and 100 the worst, a scale of its
# own that is never mixed into the paper's tables (DIR/README.md). CTest
# `BankTables.CommittedTablesRegenerate` runs the same command into a
# temporary folder and requires identical files.
# usage: scripts/unscored_tables.sh BOMS_BINARY [OUT_DIR] [BANK_DIR]
set -eu
BOMS=${1:-build/bin/boms}
DIR=${3:-results/banks/crn/unscored}
OUT=${2:-$DIR/range-tables}
BANKS=$(ls "$DIR"/*.json)
"$BOMS" --seed 0 bench --bank $BANKS --methods boms,boms-tuned,boms-independent,random,validation,ope --trials 200 --T 20 --K 5 \
  --kernel paper --normalize range --ensemble-size 10 --out "$OUT" > /dev/null
