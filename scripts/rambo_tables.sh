#!/bin/sh
# The RAMBO tables of docs/RESULTS.md ("RAMBO candidates: the paper's Table 4")
# from the committed RAMBO banks (results/banks/rambo/*.json, K = 5) into
# results/banks/rambo/tables/. CTest `BankTables.CommittedTablesRegenerate`
# runs the same command into a temporary folder and requires identical files.
# usage: scripts/rambo_tables.sh BOMS_BINARY OUT_DIR
set -eu
exec sh "$(dirname "$0")/dir_tables.sh" results/banks/rambo 5 "${1:-build/bin/boms}" "${2:-results/banks/rambo/tables}"
