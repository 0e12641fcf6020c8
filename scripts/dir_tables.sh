#!/bin/sh
# The tables of the banks in one folder (e.g. results/banks/rambo/) replayed
# as the MuJoCo tables are (200 trials, T = 20, the paper distance, seed 0)
# with K evaluation episodes. Called by scripts/rambo_tables.sh and
# scripts/adroit_tables.sh, whose outputs CTest
# `BankTables.CommittedTablesRegenerate` compares with the committed ones.
# usage: scripts/dir_tables.sh BANK_DIR K BOMS_BINARY OUT_DIR
set -eu
DIR=$1
K=$2
BOMS=$3
OUT=$4
BANKS=$(ls "$DIR"/*.json)
"$BOMS" --seed 0 bench --bank $BANKS --methods boms,boms-tuned,boms-authors,boms-independent,random,validation,ope --trials 200 --T 20 --K "$K" \
  --kernel paper --out "$OUT" > /dev/null
