#!/usr/bin/python3
"""scripts/paper_table.py --claims on synthetic tables: a claim 'at least 7
of 9' is met at 7 successes, not met once 3 banks fail, and open otherwise;
the mean-regret claim waits for all nine banks; the kernel-variant claims read
the +P / -P marks of the kernel-VARIANT tables; pen and door read their own
folders and are open without them (door also without its Validation
and OPE rows); the note on independent arms counts their cells' marks, and
the noise note names the banks whose candidates do not differ (p >= 0.05);
banks of --unscored count as built and not holding a claim, and a bank
there that can be scored, or a file that is not a bank, is refused.

usage: tests/paper_claims.py SOURCE_DIR"""
import os
import subprocess
import sys
import tempfile

MUJOCO = [f"{t}-{k}" for t in ("hopper", "walker2d", "halfcheetah") for k in ("medium", "medium-replay", "medium-expert")]


def tables(d, rows):
    """rows: (dataset, marks at T = 5, T = 10, T = 20, regret at T = 20)."""
    with open(os.path.join(d, "regret.md"), "w") as f:
        f.write("| dataset | BOMS T = 5 | BOMS T = 10 | BOMS T = 20 |\n|---|---|---|---|\n")
        for name, m5, m10, m20, _ in rows:
            f.write(f"| {name} (N = 30) | 1.0 +- 0.1 {m5} | 1.0 +- 0.1 {m10} | 1.0 +- 0.1 {m20} |\n")
    with open(os.path.join(d, "regret.csv"), "w") as f:
        f.write("dataset,method,T,mean,sd,se,trials,failed,clipped,negative_trials,negative_variances\n")
        for name, _, _, _, r in rows:
            f.write(f"{name},boms,20,{r},1,0.1,200,0,0,0,0\n")


def variant(d, name, rows):
    """rows: (dataset, marks of the variant's BOMS T = 20 cell)."""
    os.makedirs(os.path.join(d, f"kernel-{name}"))
    with open(os.path.join(d, f"kernel-{name}", "regret.md"), "w") as f:
        f.write("| dataset | BOMS T = 20 | Random T = 20 |\n|---|---|---|\n")
        for b, mk in rows:
            f.write(f"| {b} (N = 30) | 1.0 +- 0.1 {mk} | 1.0 +- 0.1 |\n")


def claims(src, d, adroit="-", door="-"):
    out = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "paper_table.py"), "--claims", d,
                          adroit, door],
                         check=True, capture_output=True, text=True).stdout
    return [line.split("|")[-2].strip() for line in out.splitlines() if line.startswith("| ") and "claim" not in line
            and not line.startswith("|---")]


def main():
    src = sys.argv[1]
    failures = []

    def expect(rows, want, what, extra=None):
        with tempfile.TemporaryDirectory() as d:
            tables(d, rows)
            if extra:
                extra(d)
            got = claims(src, d, os.path.join(d, "adroit"), os.path.join(d, "door"))
            n = len(want)
            if [g.split(" (")[0] for g in got[:n]] != want:
                failures.append(f"{what}: expected {want}, got {got}")

    ahead = ("+R", "+R", "+R +V +O", 10.0)
    behind = ("-R", "+R", "+V", 30.0)
    expect([(b, *ahead) for b in MUJOCO[:7]], ["met", "met", "open"], "7 of 9 ahead, 2 banks missing")
    expect([(b, *behind) for b in MUJOCO[:3]], ["not met", "not met", "open"], "3 of 9 behind")
    expect([(b, *ahead) for b in MUJOCO[:2]], ["open", "open", "open"], "2 of 9 ahead")
    expect([(b, *ahead) for b in MUJOCO[:6]] + [(b, *behind) for b in MUJOCO[6:]], ["not met", "not met", "not met"],
           "6 ahead, 3 behind, mean 16.7")
    expect([(b, *ahead) for b in MUJOCO], ["met", "met", "met", "open", "open", "open", "open", "open"],
           "all nine ahead, mean 10; no variant, pen or door tables")

    def ablations(d):
        variant(d, "paper-l5", [(b, "-P") for b in MUJOCO])
        variant(d, "paper-l20", [(b, "-P" if k < 8 else "+P") for k, b in enumerate(MUJOCO)])
        variant(d, "paper-alpha0.1", [(b, "+P" if k < 3 else "") for k, b in enumerate(MUJOCO)])
        variant(d, "paper-alpha10", [(b, "") for b in MUJOCO])
        for v in ("weights", "fixed-model-based", "fixed-model-free"):  # fixed-uniform missing: no bank is read
            variant(d, v, [(b, "-P") for b in MUJOCO])
        os.makedirs(os.path.join(d, "adroit"))
        with open(os.path.join(d, "adroit", "regret.md"), "w") as f:
            f.write("| dataset | BOMS T = 20 |\n|---|---|\n")
            for b, mk in (("pen-cloned", "+V +O"), ("pen-expert", "+V +O"), ("pen-mixed", "+V")):
                f.write(f"| {b} (N = 30) | 1.0 +- 0.1 {mk} |\n")
        os.makedirs(os.path.join(d, "door"))
        with open(os.path.join(d, "door", "success.csv"), "w") as f:
            f.write("dataset,method,T,mean,sd,trials\ndoor-medium-expert,boms,20,20.0,10.0,200\n"
                    "door-medium-expert,validation,20,0.0,0.0,200\ndoor-medium-expert,ope,20,0.0,0.0,200\n")

    expect([(b, *ahead) for b in MUJOCO], ["met", "met", "met", "met", "not met", "open", "not met", "met"],
           "l = 1 ahead on 8, alpha 0.1 ahead on 3, a heuristic missing, pen 2 of 3, door 20% +- 0.7", ablations)

    def door_without_baselines(d):
        os.makedirs(os.path.join(d, "door"))
        with open(os.path.join(d, "door", "success.csv"), "w") as f:
            f.write("dataset,method,T,mean,sd,trials\ndoor-medium-expert,boms,20,20.0,10.0,200\n")

    expect([(b, *ahead) for b in MUJOCO], ["met", "met", "met", "open", "open", "open", "open", "open"],
           "door bank without Validation and OPE rows: open, not 'not met'", door_without_baselines)
    # The note on independent arms counts the +B / -B marks of their cells: -B (independent arms behind
    # the paper preset) where the distance helps, +B where it hurts.
    with tempfile.TemporaryDirectory() as d:
        with open(os.path.join(d, "regret.md"), "w") as f:
            f.write("| dataset | BOMS T = 20 | BOMS (independent arms) T = 5 | BOMS (independent arms) T = 10 "
                    "| BOMS (independent arms) T = 20 |\n|---|---|---|---|---|\n")
            for b, m5, m10, m20 in ((MUJOCO[0], "-B", "-B", "+B"), (MUJOCO[1], "-B", "", "+B"),
                                    (MUJOCO[2], "+B -R", "", "")):
                f.write(f"| {b} (N = 30) | 1.0 +- 0.1 | 1.0 +- 0.1 {m5} | 1.0 +- 0.1 {m10} | 1.0 +- 0.1 {m20} |\n")
        with open(os.path.join(d, "regret.csv"), "w") as f:
            f.write("dataset,method,T,mean,sd,se,trials,failed,clipped,negative_trials,negative_variances\n")
        out = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "paper_table.py"), "--claims", d,
                              "-", "-"], check=True, capture_output=True, text=True).stdout
        want = ("- MuJoCo: the paper distance against independent arms (paired, of 3 banks): T = 5: ahead on 2, "
                "behind on 1; T = 10: ahead on 1, behind on 0; T = 20: ahead on 0, behind on 2")
        if want not in out.splitlines():
            failures.append(f"independent arms note: expected {want!r} in {out!r}")
        # The noise note lists the banks whose analysis of variance has p >= 0.05.
        with open(os.path.join(d, "banks.csv"), "w") as f:
            f.write("dataset,n,anova_f,anova_p,reliability\n")
            f.write(f"{MUJOCO[0]},30,1.0,0.47,0.0\n{MUJOCO[1]},30,300,1e-9,0.99\n{MUJOCO[2]},30,1.4,0.05,0.3\n")
        out = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "paper_table.py"), "--claims", d,
                              "-", "-"], check=True, capture_output=True, text=True).stdout
        want = (f"- MuJoCo: candidates not distinguishable from episode noise (analysis of variance p >= 0.05) on "
                f"2 of 3 banks ({MUJOCO[0]}, {MUJOCO[2]})")
        if want not in out.splitlines():
            failures.append(f"noise note: expected {want!r} in {out!r}")
    # --unscored: banks built whose every true value is <= 0 count as built and not holding a 7-of-9 claim,
    # and leave the mean regret undefined. 5 ahead and 3 unscored (one missing): not met, where 5 ahead
    # alone (four missing) is open; a bank of another dataset in the folder, or one of a scored dataset,
    # is not counted.
    with tempfile.TemporaryDirectory() as d:
        tables(d, [(b, *ahead) for b in MUJOCO[:5]])
        lost = os.path.join(d, "unscored")
        os.makedirs(lost)
        for k, b in enumerate(MUJOCO[5:8] + ["pen-cloned", MUJOCO[0]]):
            with open(os.path.join(lost, f"{k}.json"), "w") as f:
                f.write('{"dataset": "%s", "candidates": [{"returns": [-5.0, -3.0]}, {"returns": [-9.0]}]}' % b)
        base = ["/usr/bin/python3", os.path.join(src, "scripts", "paper_table.py"), "--claims", d, "-", "-"]
        out = subprocess.run(base + ["--unscored", lost], check=True, capture_output=True, text=True).stdout
        got = [line.split("|")[-2].strip() for line in out.splitlines() if line.startswith("| ")][1:4]
        note = f"- {MUJOCO[5]}: built, unscored (every candidate's true value <= 0, best -4.0"
        if got != ["not met", "not met", "undefined (3 bank(s) unscored)"] or not any(
                line.startswith(note) for line in out.splitlines()) or "(3 unscored)" not in out:
            failures.append(f"unscored banks: expected not met, not met, undefined and the note, got {out!r}")
        plain = subprocess.run(base, check=True, capture_output=True, text=True).stdout
        if "| open (4 of 9 banks not built) |" not in plain:
            failures.append(f"without --unscored: expected open, got {plain!r}")
        bad = subprocess.run(base + ["--unscored", os.path.join(d, "nowhere")], capture_output=True, text=True)
        if bad.returncode == 0 or "expected a folder of bank files" not in bad.stderr:
            failures.append(f"--unscored on a missing folder: expected a clear error, got {bad.stderr!r}")
        # A bank that can be scored, or a file that is not a bank, is refused with its path named.
        for name, text, want in (("scored.json", '{"dataset": "%s", "candidates": [{"returns": [5.0]}]}' % MUJOCO[8],
                                  "expected an unscored bank"),
                                 ("broken.json", '{"dataset": "%s"}' % MUJOCO[8], "expected a bank file")):
            with open(os.path.join(lost, name), "w") as f:
                f.write(text)
            bad = subprocess.run(base + ["--unscored", lost], capture_output=True, text=True)
            if bad.returncode == 0 or want not in bad.stderr or name not in bad.stderr:
                failures.append(f"--unscored with {name}: expected {want!r} naming the file, got {bad.stderr!r}")
            os.remove(os.path.join(lost, name))
    for f in failures:
        print("FAIL", f)
    print(f"paper_claims: {12 - len(failures)} of 12 cases as expected")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
