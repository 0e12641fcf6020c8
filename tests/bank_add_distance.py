#!/usr/bin/python3
"""scripts/bank_add_distance.py on a committed bank: a copy whose new
variant is the bank's own paper distance replays exactly as the paper
distance does (`boms bench --kernel NAME` against `--kernel paper`, same
trial seeds); a matrix of the wrong size, a negative entry, a name the bank
already holds and an existing output are refused with a clear message;
`--ensemble paper,10,W` adds the paper distance over its mean plus W between
ensembles of 10, and bad group sizes, weights and variants are refused.

usage: tests/bank_add_distance.py BOMS SOURCE_DIR"""
import json
import os
import subprocess
import sys
import tempfile

BANK = "results/banks/crn/halfcheetah-medium-expert-small-s0.json"


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    return r.returncode, r.stdout


def regrets(boms, bank, kernel, out):
    rc, text = run([boms, "--seed", "3", "bench", "--bank", bank, "--methods", "boms", "--trials", "20", "--T", "5",
                    "--shuffles", "10", "--kernel", kernel, "--out", out])
    if rc != 0:
        sys.exit(f"boms bench --kernel {kernel} failed: {text}")
    with open(os.path.join(out, "regret.csv")) as f:
        return f.read()


def main():
    boms, src = sys.argv[1], sys.argv[2]
    script = os.path.join(src, "scripts", "bank_add_distance.py")
    bank = os.path.join(src, BANK)
    paper = json.load(open(bank))["distances"]["paper"]
    n = len(paper)
    bad = []
    with tempfile.TemporaryDirectory() as d:
        def influence(name, matrix):
            p = os.path.join(d, name + ".json")
            json.dump({"action_distance": matrix, "candidates": [{"candidate": i} for i in range(n)]}, open(p, "w"))
            return p

        out = os.path.join(d, "copy.json")
        rc, text = run(["/usr/bin/python3", script, bank, influence("same", paper), out, "--name", "mine"])
        if rc != 0:
            sys.exit(f"a valid matrix refused: {text}")
        if json.load(open(out))["distances"]["mine"] != paper:
            bad.append("the new variant is not the matrix given")
        if regrets(boms, out, "mine", os.path.join(d, "a")) != regrets(boms, bank, "paper", os.path.join(d, "b")):
            bad.append("the paper matrix under another name replays differently from the paper distance")
        cases = [
            ("short", paper[:-1], "mine", os.path.join(d, "x.json"), f"{n} x {n}"),
            ("negative", [[-1.0 if (i, k) == (0, 1) else v for k, v in enumerate(r)] for i, r in enumerate(paper)],
             "mine", os.path.join(d, "y.json"), "a finite distance >= 0"),
            ("taken", paper, "paper", os.path.join(d, "z.json"), "no variant named 'paper' yet"),
            ("exists", paper, "other", out, "nothing is overwritten"),
        ]
        for name, matrix, variant, target, message in cases:
            rc, text = run(["/usr/bin/python3", script, bank, influence(name, matrix), target, "--name", variant])
            if rc == 0 or message not in text:
                bad.append(f"{name}: not refused with '{message}': {text.strip()}")
        # --ensemble: the bank's paper distance over its off-diagonal mean, plus W between ensembles of G
        ens = os.path.join(d, "ens.json")
        rc, text = run(["/usr/bin/python3", script, bank, ens, "--ensemble", "paper,10,2.5"])
        if rc != 0:
            sys.exit(f"--ensemble paper,10,2.5 refused: {text}")
        got = json.load(open(ens))["distances"].get("paper+ens2.5")
        mean = sum(paper[i][k] for i in range(n) for k in range(n) if i != k) / (n * (n - 1))
        want = [[0.0 if i == k else paper[i][k] / mean + (2.5 if i // 10 != k // 10 else 0.0) for k in range(n)]
                for i in range(n)]
        if got is None or max(abs(a - b) for r, q in zip(got, want) for a, b in zip(r, q)) > 1e-12:
            bad.append("--ensemble: the new variant 'paper+ens2.5' is not paper / mean + 2.5 between ensembles")
        for args, message in ((["--ensemble", "paper,7,1"], "two or more groups"),
                              (["--ensemble", "paper,10,-1"], "a finite W >= 0"),
                              (["--ensemble", "paper,10"], "VARIANT,G,W"),
                              (["--ensemble", "nope,10,1"], "a variant 'nope'")):
            rc, text = run(["/usr/bin/python3", script, bank, os.path.join(d, "e2.json")] + args)
            if rc == 0 or message not in text:
                bad.append(f"{args}: not refused with '{message}': {text.strip()}")
        rc, text = run(["/usr/bin/python3", script, bank, influence("three", paper), os.path.join(d, "e3.json"),
                        "--ensemble", "paper,10,1"])
        if rc == 0 or "BANK OUT with --ensemble" not in text:
            bad.append(f"--ensemble with an influence file too: not refused: {text.strip()}")
    if bad:
        sys.exit("\n".join(bad))
    print("bank_add_distance.py: the copy replays as its source; the ensemble term as defined; bad matrices, names, "
          "outputs and ensemble settings refused")


if __name__ == "__main__":
    main()
