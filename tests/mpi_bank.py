#!/usr/bin/python3
"""BankBuild.MpiexecTwoRanksEqualOneProcess: `mpiexec -n 2 boms bank build`
(Debian's OpenMPI, found at configure time) and `boms bank build --workers 2`
(started before the dataset exists, so the two processes share its making
and the seeds' training) build the same tiny bank as one process: every
candidate's returns and FQE estimate equal, every distance matrix equal to
1e-9, and each worker computed part of the entries.

usage: mpi_bank.py MPIEXEC BOMS_BINARY WORK_DIR
"""
import json
import os
import shutil
import subprocess
import sys


def build(cmd, work, name, env, workers=1, data="data"):
    out = os.path.join(work, name + ".json")
    args = cmd + ["--quiet", "--threads", "1", "bank", "build", "hopper-medium", "--profile", "tiny",
                  "--episodes", "3", "--workers", str(workers), "--name", name, "--runs-dir",
                  os.path.join(work, "runs"), "--data-dir", os.path.join(work, data), "--out", out]
    r = subprocess.run(args, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=900)
    if r.returncode != 0:
        print(" ".join(args))
        print(r.stdout[-4000:])
        sys.exit(f"bank build {name} exited with {r.returncode}")
    with open(out) as f:
        return json.load(f)


def compare(one, two, label, bad):
    """Appends to bad where the bank `two` (built by LABEL) differs from the one-process bank."""
    if len(one["candidates"]) != len(two["candidates"]):
        bad.append(f"{len(two['candidates'])} candidates from {label}, {len(one['candidates'])} from one")
    for i, (a, b) in enumerate(zip(one["candidates"], two["candidates"])):
        for key in ("returns", "fqe", "holdout_mse"):
            if a[key] != b[key]:
                bad.append(f"candidate {i}: {key} {b[key]} from {label}, {a[key]} from one")
    for v, m in one["distances"].items():
        n = two["distances"].get(v)
        if n is None:
            bad.append(f"distance variant {v} missing from the bank of {label}")
            continue
        diff = max(abs(x - y) for r, s in zip(m, n) for x, y in zip(r, s))
        if diff > 1e-9:
            bad.append(f"{label}: distance {v}: largest difference {diff}")


def main():
    mpiexec, boms, work = sys.argv[1], os.path.abspath(sys.argv[2]), sys.argv[3]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    env = dict(os.environ)
    for v in ("OMPI_COMM_WORLD_RANK", "OMPI_COMM_WORLD_SIZE", "PMI_RANK", "PMI_SIZE", "SLURM_PROCID", "SLURM_NTASKS"):
        env.pop(v, None)
    one = build([boms], work, "single", env)
    launcher = [mpiexec, "-n", "2", "--oversubscribe"]
    if os.geteuid() == 0:
        launcher.append("--allow-run-as-root")
    bad = []
    # Two ranks, then two local workers (--workers 2) from a fresh data folder: the workers start
    # together, so they share the dataset's making (one makes it, the other waits) and the seeds.
    for label, two, name in (("2 ranks", build(launcher + [boms], work, "ranks", env), "ranks"),
                             ("2 local workers", build([boms], work, "local", env, 2, "data-local"), "local")):
        compare(one, two, label, bad)
        # Both took part: each entry file names the worker (rank) that computed it.
        folder = os.path.join(work, "runs", name, "bank")
        workers = []
        for f in sorted(os.listdir(folder)):
            if f.startswith("candidate-") and f.endswith(".json"):
                with open(os.path.join(folder, f)) as e:
                    workers.append(json.load(e)["worker"])
        if sorted(set(workers)) != [0, 1]:
            bad.append(f"{label}: entries computed by workers {sorted(set(workers))}, expected 0 and 1")
        print(f"{label}: {len(one['candidates'])} candidates, {len(one['distances'])} distance variants; "
              f"entries by worker 0: {workers.count(0)}, by worker 1: {workers.count(1)}")
    for b in bad:
        print("DIFFERS", b)
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
