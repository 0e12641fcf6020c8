#!/bin/sh
# The manipulation banks' tables of docs/RESULTS.md ("Manipulation banks")
# from the committed banks in results/banks/mopo-per-candidate/adroit/ into
# results/banks/mopo-per-candidate/adroit/tables/, with K = 20 evaluation episodes as the paper
# uses on pen (100-step episodes). They live apart from the MuJoCo banks
# so the MuJoCo tables and the tuning replays do not mix them in. CTest
# `BankTables.CommittedTablesRegenerate` runs the same command into a
# temporary folder and requires identical files.
# usage: scripts/adroit_tables.sh BOMS_BINARY OUT_DIR
set -eu
exec sh "$(dirname "$0")/dir_tables.sh" results/banks/mopo-per-candidate/adroit 20 "${1:-build/bin/boms}" "${2:-results/banks/mopo-per-candidate/adroit/tables}"
