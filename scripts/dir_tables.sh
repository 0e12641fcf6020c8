#!/bin/sh
# The tables of the banks in one folder (e.g. results/banks/rambo/) replayed
# as the MuJoCo tables are (200 trials, T = 20, the paper distance, seed 0)
# with K evaluation episodes. Called by scripts/rambo_tables.sh and
# scripts/adroit_tables.sh, whose outputs CTest
# `BankTables.CommittedTablesRegenerate` compares with the committed ones.
# The banks table adds ICC(1) of the true values by ensemble (--ensemble-size
# 10: every small-profile bank lists 3 ensembles x their last 10 epochs; a
# bank that 10 does not split into two or more ensembles, such as a quick
# one of 2 x 5, gets "-").
# usage: scripts/dir_tables.sh BANK_DIR K BOMS_BINARY OUT_DIR
set -eu
DIR=$1
K=$2
BOMS=$3
OUT=$4
BANKS=$(ls "$DIR"/*.json)
"$BOMS" --seed 0 bench --bank $BANKS --methods boms,boms-tuned,boms-authors,boms-independent,random,validation,ope --trials 200 --T 20 --K "$K" \
  --kernel paper --ensemble-size 10 --out "$OUT" > /dev/null
