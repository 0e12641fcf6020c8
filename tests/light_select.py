#!/usr/bin/python3
"""The light `boms` runs distance-file selection sessions by itself: a copy of
it alone in a folder (no boms-full beside it) does init, next (single and
batch), tell, status, best and repair; anything else fails with a clear error
naming the missing boms-full (exit 2). And it does not link LibTorch or MuJoCo.

  light_select.py BOMS_BINARY SOURCE_DIR
"""
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_util import Checks  # noqa: E402
import tempfile

BOMS = sys.argv[1]
check = Checks()


def main():
    tmp = tempfile.mkdtemp(prefix="boms-light-")
    try:
        alone = os.path.join(tmp, "bin", "boms")
        os.makedirs(os.path.dirname(alone))
        shutil.copy2(BOMS, alone)
        run = lambda *a: subprocess.run([alone, "--quiet", *a], capture_output=True, text=True)
        n = 6
        with open(os.path.join(tmp, "d.txt"), "w") as f:
            for i in range(n):
                f.write(" ".join(str(abs(i - j) / n) for j in range(n)) + "\n")
        s = os.path.join(tmp, "s")
        r = run("select", "init", s, "--distances", os.path.join(tmp, "d.txt"), "--seed", "2")
        check(r.returncode == 0, f"init without boms-full ({r.stderr.strip()[:80]})")
        # Bytes that are not UTF-8 in --id or a session path: bad input (exit 2), nothing written.
        before = open(os.path.join(s, "journal.jsonl"), "rb").read()
        r = subprocess.run([os.fsencode(alone), b"--quiet", b"select", b"tell", os.fsencode(s), b"--candidate", b"1",
                            b"--returns", b"5,6", b"--id", b"id\xff"], capture_output=True)
        check(r.returncode == 2 and b"UTF-8" in r.stderr, f"--id with a non-UTF-8 byte refused ({r.stderr[:80]!r})")
        r = subprocess.run([os.fsencode(alone), b"--quiet", b"select", b"init", os.fsencode(tmp) + b"/s\xfe",
                            b"--distances", os.fsencode(os.path.join(tmp, "d.txt"))], capture_output=True)
        check(r.returncode == 2 and b"UTF-8" in r.stderr, f"a non-UTF-8 session folder refused ({r.stderr[:80]!r})")
        check(open(os.path.join(s, "journal.jsonl"), "rb").read() == before, "nothing written by the refused tell")
        for k in range(3):
            r = run("select", "next", s)
            c = r.stdout.split()[0] if r.returncode == 0 else "?"
            t = run("select", "tell", s, "--candidate", c, "--returns", f"{100 - 10 * abs(int(c) - 4)},{99 - 10 * abs(int(c) - 4)}")
            check(r.returncode == 0 and t.returncode == 0, f"next + tell {k} without boms-full (candidate {c})")
        r = run("select", "next", s, "--batch", "2")
        check(r.returncode == 0 and len([x for x in r.stdout.split() if x.isdigit()]) == 2, "a batch of 2")
        for cmd in (["status", s], ["best", s, "--json"], ["repair", s]):
            r = run("select", *cmd)
            check(r.returncode == 0, f"select {cmd[0]} without boms-full")
        # Offline scores (e.g. FQE) as a GP covariate: required by score_prior,
        # kept in the init record, replayed on every reopen.
        with open(os.path.join(tmp, "ope.toml"), "w") as f:
            f.write("[select]\npreset = 'tuned'\nscore_prior = 0.5\nscore = 'fqe'\nscore_first = true\n")
        with open(os.path.join(tmp, "scores.txt"), "w") as f:
            f.write("# FQE estimates\n1.0, 2.0, 5.0\n3.0 4.0 0.5\n")
        with open(os.path.join(tmp, "short.txt"), "w") as f:
            f.write("1 2 3\n")
        base = ["select", "init", None, "--distances", os.path.join(tmp, "d.txt"), "--config", os.path.join(tmp, "ope.toml")]
        def init(name, *extra):
            a = list(base)
            a[2] = os.path.join(tmp, name)
            return run(*a, *extra)
        r = init("s-noscores")
        check(r.returncode == 2 and "--scores" in r.stderr and not os.path.exists(os.path.join(tmp, "s-noscores", "journal.jsonl")),
              f"score_prior without --scores: exit 2, nothing written ({r.stderr.strip()[:80]})")
        r = init("s-short", "--scores", os.path.join(tmp, "short.txt"))
        check(r.returncode == 2 and "6 scores" in r.stderr and "found 3" in r.stderr,
              f"3 scores for 6 candidates: exit 2 ({r.stderr.strip()[:80]})")
        r = init("s-ope", "--scores", os.path.join(tmp, "scores.txt"))
        nx = run("select", "next", os.path.join(tmp, "s-ope"))
        check(r.returncode == 0 and nx.returncode == 0 and nx.stdout.split()[0] == "2",
              f"with scores, the first pick is the top-scored candidate ({nx.stdout.strip()[:40]} {nx.stderr.strip()[:60]})")
        t = run("select", "tell", os.path.join(tmp, "s-ope"), "--candidate", "2", "--returns", "80,82")
        st1 = run("select", "status", os.path.join(tmp, "s-ope"), "--json").stdout
        st2 = run("select", "status", os.path.join(tmp, "s-ope"), "--json").stdout
        check(t.returncode == 0 and st1 == st2 and st1, "a scored session reopens to the same state")
        # preset tuned carries the validation covariate: without a manifest
        # (whose holdout MSEs it would use) it needs --scores.
        r = run("select", "init", os.path.join(tmp, "s-tuned"), "--distances", os.path.join(tmp, "d.txt"), "--preset", "tuned")
        check(r.returncode == 2 and "--scores" in r.stderr and not os.path.exists(os.path.join(tmp, "s-tuned")),
              f"preset tuned on a distance file without --scores: exit 2, nothing written ({r.stderr.strip()[:80]})")
        r = run("select", "demo", "--trials", "2", "--T", "3")
        check(r.returncode == 0, "select demo without boms-full")
        r = subprocess.run([alone, "select", "demo", "--trials", "2", "--T", "3", "--preset", "tuned"], capture_output=True, text=True)
        check(r.returncode == 0 and "no offline score" in r.stderr and "no score covariate" in r.stdout,
              f"select demo --preset tuned says the synthetic set has no score ({r.stderr.strip()[:80]})")
        r = run("run", "--help")
        check(r.returncode == 2 and "boms-full" in r.stderr and "expected the full boms binary" in r.stderr,
              f"another command names the missing boms-full, exit 2 ({r.stderr.strip()[:90]})")
        libs = subprocess.run(["ldd", BOMS], capture_output=True, text=True).stdout
        check("torch" not in libs and "mujoco" not in libs, "boms links neither LibTorch nor MuJoCo")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    check.finish()


if __name__ == "__main__":
    main()
