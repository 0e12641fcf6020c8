#!/usr/bin/python3
"""BankTables.CommittedTablesRegenerate: the tables committed under
results/banks/{tables,adroit/tables,metaworld/tables,crn/tables,
crn/adroit/tables,crn/metaworld/tables}/ (the v2 banks, and crn/ the v2 banks with shared
evaluation seeds, each once its folder holds a bank), the range tables of
crn/unscored/range-tables/ (scripts/unscored_tables.sh), results/banks/rambo/tables/ and the control
banks' results/banks/mopo-per-candidate/{tables,adroit/tables,
metaworld/tables}/ come out of the committed banks again
(scripts/bank_tables.sh, rambo_tables.sh, mopo_per_candidate_tables.sh,
adroit_tables.sh and door_tables.sh, the last two with the control folder
as their third argument, into a temporary folder, every file identical).

usage: bank_tables.py BOMS_BINARY SOURCE_DIR [--scripts a.sh,b.sh]
--scripts: only these scripts' tables (the sanitizer build's smaller set: its
replays are about 10x slower, and every script runs the same replay code).
"""
import filecmp
import glob
import os
import subprocess
import sys
import tempfile


def regenerate(boms, source, script, committed, args=()):
    """Runs scripts/SCRIPT BOMS TMP ARGS into a temporary folder; the committed files that differ."""
    if not os.path.isdir(committed):
        print("no committed tables in", committed)
        return None
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(["sh", os.path.join(source, "scripts", script), boms, tmp, *args], cwd=source, check=True)
        bad = []
        for dirpath, _, files in os.walk(committed):
            rel = os.path.relpath(dirpath, committed)
            for f in files:
                if f == "README.md":  # what made the folder, not a table
                    continue
                new = os.path.join(tmp, rel, f)
                if not os.path.exists(new) or not filecmp.cmp(os.path.join(dirpath, f), new, shallow=False):
                    bad.append(os.path.normpath(os.path.join(os.path.relpath(committed, source), rel, f)))
        print("%s: %d committed table files, %d differ" % (script, sum(len([x for x in f if x != "README.md"]) for _, _, f in os.walk(committed)), len(bad)))
        return bad


def main():
    boms, source = os.path.abspath(sys.argv[1]), sys.argv[2]
    only = None
    if len(sys.argv) > 4 and sys.argv[3] == "--scripts":
        only = set(sys.argv[4].split(","))
    bad, missing = [], False
    control = ("results", "banks", "mopo-per-candidate")
    # (script, committed tables, the bank folder passed as its third argument or None for its default,
    #  v2: a folder whose banks may not be built yet)
    every = (("bank_tables.sh", ("results", "banks", "tables"), None, ("results", "banks")),
             ("rambo_tables.sh", ("results", "banks", "rambo", "tables"), None, None),
             ("mopo_per_candidate_tables.sh", control + ("tables",), None, None),
             ("adroit_tables.sh", ("results", "banks", "adroit", "tables"), None, ("results", "banks", "adroit")),
             ("adroit_tables.sh", control + ("adroit", "tables"), control + ("adroit",), None),
             ("door_tables.sh", ("results", "banks", "metaworld", "tables"), None, ("results", "banks", "metaworld")),
             ("door_tables.sh", control + ("metaworld", "tables"), control + ("metaworld",), None),
             # the v2 banks re-evaluated with shared evaluation seeds (common random numbers)
             ("bank_tables.sh", ("results", "banks", "crn", "tables"), ("results", "banks", "crn"),
              ("results", "banks", "crn")),
             ("adroit_tables.sh", ("results", "banks", "crn", "adroit", "tables"), ("results", "banks", "crn", "adroit"),
              ("results", "banks", "crn", "adroit")),
             ("door_tables.sh", ("results", "banks", "crn", "metaworld", "tables"), ("results", "banks", "crn", "metaworld"),
              ("results", "banks", "crn", "metaworld")),
             # the banks the paper's normalization cannot score, on the range scale
             ("unscored_tables.sh", ("results", "banks", "crn", "unscored", "range-tables"), None,
              ("results", "banks", "crn", "unscored")),
             ("ensemble_kernel.sh", ("results", "banks", "crn", "ensemble-kernel"), ("results", "banks", "crn"),
              ("results", "banks", "crn")))
    unknown = (only or set()) - {s for s, *_ in every}
    if unknown:
        sys.exit(f"--scripts: expected some of {', '.join(sorted({s for s, *_ in every}))}, found {', '.join(sorted(unknown))}")
    for script, committed, bank_dir, v2 in every:
        if only is not None and script not in only:
            continue
        if v2 and not glob.glob(os.path.join(source, *v2, "*.json")):
            print(f"{script}: no v2 banks committed yet ({os.path.join(*v2)}/*.json), nothing to regenerate")
            continue
        args = (os.path.join(*bank_dir),) if bank_dir else ()
        b = regenerate(boms, source, script, os.path.join(source, *committed), args)
        if b is None:
            missing = True
        else:
            bad += b
    for b in bad:
        print("DIFFERS", b)
    return 1 if bad or missing else 0


if __name__ == "__main__":
    sys.exit(main())
