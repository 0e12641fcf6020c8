"""Shared by the CLI tests: run `boms --quiet ARGS`, check the exit code."""
import os
import subprocess


def runner(boms):
    def run(*args, rc=0, stderr_too=False):
        r = subprocess.run([boms, "--quiet"] + list(args), capture_output=True, text=True, timeout=600)
        assert r.returncode == rc, "%s: exit %d (wanted %d)\n%s%s" % (args, r.returncode, rc, r.stdout, r.stderr)
        return r.stdout + r.stderr if stderr_too else r.stdout
    return run


def tiny_candidates(run, root, tmp):
    """4 candidates (2 seeds x the last 2 epochs, tiny ensembles) trained on
    tests/data/hopper-tiny.hdf5 into TMP/cand; returns (dataset, manifest)."""
    data = os.path.join(root, "tests", "data", "hopper-tiny.hdf5")
    cfg = os.path.join(root, "configs", "profiles", "tiny.toml")
    cand = os.path.join(tmp, "cand")
    run("dynamics", "train", "--dataset", data, "--task", "hopper", "--seeds", "2", "--keep-last", "2",
        "--config", cfg, "--out", cand)
    return data, os.path.join(cand, "manifest.json")


class Checks:
    """Named checks that print ok/FAIL as they go; finish() exits 1 if any failed."""

    def __init__(self):
        self.failed = []

    def __call__(self, cond, what):
        print(("ok   " if cond else "FAIL ") + what)
        if not cond:
            self.failed.append(what)

    def finish(self):
        import sys
        if self.failed:
            print(f"{len(self.failed)} check(s) failed", file=sys.stderr)
            sys.exit(1)
        print("all checks passed")
