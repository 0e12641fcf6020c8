#!/usr/bin/python3
"""scripts/bank_diff.py on hand-made banks: a bank against itself reads 1
everywhere; doubled distances keep correlation 1 at ratio 2; FQE estimates
in reverse order read Spearman -1; banks of other sizes are refused.

usage: tests/bank_diff.py SOURCE_DIR"""
import json
import os
import subprocess
import sys
import tempfile


def bank(path, scale=1.0, reverse_fqe=False, n=6):
    d = [[0.0 if i == k else scale * (1 + abs(i - k) + 0.1 * i) for k in range(n)] for i in range(n)]
    fqe = [float(n - i) if reverse_fqe else float(i) for i in range(n)]
    cands = [{"policy": "p.pt", "returns": [i, i + 1.0], "holdout_mse": 1.0 + i, "fqe": fqe[i]} for i in range(n)]
    json.dump({"candidates": cands, "distances": {"paper": d}}, open(path, "w"))


def table(script, a, b):
    r = subprocess.run(["/usr/bin/python3", script, a, b], stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True)
    rows = {}
    for line in r.stdout.splitlines()[2:]:
        cells = [c.strip() for c in line.strip("|").split("|")]
        rows[cells[0]] = cells[1:]
    return r.returncode, rows, r.stdout


def main():
    script = os.path.join(sys.argv[1], "scripts", "bank_diff.py")
    bad = []
    with tempfile.TemporaryDirectory() as d:
        a, b, c, e = (os.path.join(d, f + ".json") for f in "abce")
        bank(a)
        bank(b, scale=2.0, reverse_fqe=True)
        bank(e, n=5)
        _, same, _ = table(script, a, a)
        for k, v in same.items():
            if v[:3] != ["+1.000", "+1.000", "1.000"]:
                bad.append(f"bank against itself: {k} {v}")
        _, rows, out = table(script, a, b)
        if rows.get("distance paper", [None] * 4)[:3] != ["+1.000", "+1.000", "2.000"]:
            bad.append(f"doubled distances: {rows.get('distance paper')}")
        if rows.get("FQE estimate", [None, None])[1] != "-1.000":
            bad.append(f"reversed FQE: {rows.get('FQE estimate')}")
        rc, _, out = table(script, a, e)
        if rc == 0 or "6 candidates in the old bank, 5 in the new one" not in out:
            bad.append(f"banks of other sizes not refused: {out.strip()}")
        t = os.path.join(d, "torn.json")
        torn = json.load(open(a))
        del torn["candidates"][2]["fqe"]
        json.dump(torn, open(t, "w"))
        rc, _, out = table(script, a, t)
        if rc == 0 or "expected two boms-bank/1 banks" not in out:
            bad.append(f"a candidate without an FQE estimate not refused clearly: {out.strip()}")
    if bad:
        sys.exit("\n".join(bad))
    print("bank_diff.py: identical, doubled, reversed and mismatched banks read as expected")


if __name__ == "__main__":
    main()
