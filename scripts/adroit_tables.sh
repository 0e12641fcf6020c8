#!/bin/sh
# The pen banks' tables of docs/RESULTS.md ("Manipulation banks") from the
# committed banks of one folder (BANK_DIR/*.json; default results/banks/adroit,
# the v2 banks; the control banks are results/banks/mopo-per-candidate/adroit)
# into OUT_DIR (default BANK_DIR/tables), with K = 20 evaluation episodes as
# the paper uses on pen (100-step episodes). They live apart from the MuJoCo
# banks so the MuJoCo tables and the tuning replays do not mix them in. CTest
# `BankTables.CommittedTablesRegenerate` runs the same command into a
# temporary folder and requires identical files.
# usage: scripts/adroit_tables.sh BOMS_BINARY [OUT_DIR] [BANK_DIR]
set -eu
DIR=${3:-results/banks/adroit}
exec sh "$(dirname "$0")/dir_tables.sh" "$DIR" 20 "${1:-build/bin/boms}" "${2:-$DIR/tables}"
