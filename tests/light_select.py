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
        r = run("select", "demo", "--trials", "2", "--T", "3")
        check(r.returncode == 0, "select demo without boms-full")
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
