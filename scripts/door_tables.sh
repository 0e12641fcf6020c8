#!/bin/sh
# The door-open banks' tables of docs/RESULTS.md ("Manipulation banks") from
# the committed banks of one folder (BANK_DIR/*.json; default
# results/banks/metaworld, the v2 banks; the control banks are
# results/banks/mopo-per-candidate/metaworld) into OUT_DIR (default
# BANK_DIR/tables), with K = 10 evaluation episodes: door's episodes are 500
# steps, so 10 of them are the 5,000 transitions the paper's K = 5 MuJoCo
# episodes (1,000 steps) and K = 20 pen episodes (100 steps, 2,000) are
# about. success.md is the paper's door table's success-rate row. CTest
# `BankTables.CommittedTablesRegenerate` runs the same command into a
# temporary folder and requires identical files.
# usage: scripts/door_tables.sh BOMS_BINARY [OUT_DIR] [BANK_DIR]
set -eu
DIR=${3:-results/banks/metaworld}
exec sh "$(dirname "$0")/dir_tables.sh" "$DIR" 10 "${1:-build/bin/boms}" "${2:-$DIR/tables}"
