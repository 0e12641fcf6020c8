#!/usr/bin/python3
"""BankTables.CommittedTablesRegenerate: the tables committed under
results/banks/tables/ come out of the committed banks again
(scripts/bank_tables.sh into a temporary folder, every file identical).

usage: bank_tables.py BOMS_BINARY SOURCE_DIR
"""
import filecmp
import os
import subprocess
import sys
import tempfile


def main():
    boms, source = os.path.abspath(sys.argv[1]), sys.argv[2]
    committed = os.path.join(source, "results", "banks", "tables")
    if not os.path.isdir(committed):
        print("no committed tables in", committed)
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["sh", os.path.join(source, "scripts", "bank_tables.sh"), boms, tmp], cwd=source, check=True)
        bad = []
        for dirpath, _, files in os.walk(committed):
            rel = os.path.relpath(dirpath, committed)
            for f in files:
                new = os.path.join(tmp, rel, f)
                if not os.path.exists(new) or not filecmp.cmp(os.path.join(dirpath, f), new, shallow=False):
                    bad.append(os.path.join(rel, f))
        for b in bad:
            print("DIFFERS", b)
        print("%d committed table files, %d differ" % (sum(len(f) for _, _, f in os.walk(committed)), len(bad)))
        return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
