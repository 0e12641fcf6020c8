#!/usr/bin/python3
"""scripts/bank_entries.py round trip on a tiny planner bank built by `boms
bank build`: its entries unpacked from the bank file are what a rebuild
resumes from (an FQE estimate and returns marked in the file come back
unchanged, nothing else moves); with --episodes-only the marked returns stay
while the rows and estimates are recomputed to the bank's own; a manifest of
another candidate set and an existing entry are refused with a message.

usage: bank_entries.py BOMS_BINARY SOURCE_DIR WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys


def run(args, expect_ok=True):
    r = subprocess.run(args, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    if (r.returncode == 0) != expect_ok:
        print(" ".join(args))
        print(r.stdout[-4000:])
        sys.exit(f"exited with {r.returncode}")
    return r.stdout


def main():
    boms, src, work = os.path.abspath(sys.argv[1]), sys.argv[2], os.path.abspath(sys.argv[3])
    script = os.path.join(src, "scripts", "bank_entries.py")
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    os.chdir(work)  # policy paths in entries are relative to where the build runs
    out = "bank.json"
    build = [boms, "--quiet", "--threads", "1", "bank", "build", "hopper-medium", "--profile", "tiny-planner",
             "--episodes", "3", "--name", "tiny", "--runs-dir", "runs", "--data-dir", "data", "--out", out,
             "--evaluation-seeds", "shared"]
    run(build)
    first = json.load(open(out))
    bad = []
    if first["built_with"].get("previous_actions") != "data":
        bad.append(f"built_with.previous_actions: {first['built_with'].get('previous_actions')}")
    manifest = os.path.join("runs", "tiny", "candidates", "manifest.json")
    entries = os.path.join("runs", "tiny", "bank")

    marked = json.loads(json.dumps(first))
    marked["candidates"][1]["fqe"] = 123.0
    marked["candidates"][1]["returns"] = [1.0, 2.0, 3.0]
    json.dump(marked, open("marked.json", "w"))

    for episodes_only in (False, True):
        shutil.rmtree(entries)
        run(["/usr/bin/python3", script, "marked.json", manifest, entries, "--policies", "runs/tiny/policies"] +
            (["--episodes-only"] if episodes_only else []))
        run(build)
        again = json.load(open(out))
        label = "--episodes-only" if episodes_only else "whole entries"
        want_fqe = first["candidates"][1]["fqe"] if episodes_only else 123.0
        if again["candidates"][1]["fqe"] != want_fqe:
            bad.append(f"{label}: candidate 1's FQE {again['candidates'][1]['fqe']}, expected {want_fqe}")
        if again["candidates"][1]["returns"] != [1.0, 2.0, 3.0]:
            bad.append(f"{label}: candidate 1's returns were recomputed: {again['candidates'][1]['returns']}")
        for i, (a, b) in enumerate(zip(first["candidates"], again["candidates"])):
            if i != 1 and (a["returns"] != b["returns"] or a["fqe"] != b["fqe"]):
                bad.append(f"{label}: candidate {i} changed")
        for v, m in first["distances"].items():
            if again["distances"].get(v) != m:
                bad.append(f"{label}: distance {v} changed")

    # Refusals: an existing entry; a manifest whose candidate hashes are not the bank's.
    msg = run(["/usr/bin/python3", script, out, manifest, entries], expect_ok=False)
    if "never overwrites" not in msg:
        bad.append(f"no refusal to overwrite an entry: {msg.strip()}")
    m = json.load(open(manifest))
    m["candidates"][0]["hash"] = "0123456789abcdef"
    json.dump(m, open("other-manifest.json", "w"))
    msg = run(["/usr/bin/python3", script, out, "other-manifest.json", "fresh"], expect_ok=False)
    if "not of candidate hash 0123456789abcdef" not in msg:
        bad.append(f"no refusal of another candidate set: {msg.strip()}")

    torn = json.loads(json.dumps(first))
    del torn["candidates"][0]["policy"]
    json.dump(torn, open("torn.json", "w"))
    msg = run(["/usr/bin/python3", script, "torn.json", manifest, "fresh"], expect_ok=False)
    if "expected a boms-bank/1 bank" not in msg:
        bad.append(f"no clear error for a bank without policy fields: {msg.strip()}")

    if bad:
        sys.exit("\n".join(bad))
    print("bank_entries.py: round trip, --episodes-only and refusals as expected")


if __name__ == "__main__":
    main()
