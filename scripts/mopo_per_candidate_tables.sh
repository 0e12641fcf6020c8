#!/bin/sh
# The control banks' tables (results/banks/mopo-per-candidate/: the MuJoCo
# banks of boms 0.2, MOPO policies with a seed per candidate) into
# results/banks/mopo-per-candidate/tables/, as scripts/bank_tables.sh makes
# the v2 banks' tables. CTest `BankTables.CommittedTablesRegenerate` runs
# the same command into a temporary folder and requires identical files.
# usage: scripts/mopo_per_candidate_tables.sh BOMS_BINARY OUT_DIR
set -eu
exec sh "$(dirname "$0")/bank_tables.sh" "${1:-build/bin/boms}" "${2:-results/banks/mopo-per-candidate/tables}" \
  results/banks/mopo-per-candidate
