#!/usr/bin/python3
"""The Python module boms_select against the CLI and against numpy.

Run by CTest as PythonModule.*: python_module.py BOMS_BINARY SOURCE_DIR, with
PYTHONPATH holding the built module. Checks:
  - a session written through the module is read identically by `boms select
    status --json`, and a session written by the CLI identically by the module;
  - the posterior equals an independent numpy GP (paper preset: standardized
    returns, RBF on the distances with the median lengthscale, noise floor);
  - bad input raises ValueError carrying the C++ message, a repeated
    evaluation id raises DuplicateTell (a ValueError);
  - batches: distinct, journaled, resolved one tell at a time, visible to the CLI.
"""
import json
import os
import shutil
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_util import Checks  # noqa: E402
import tempfile

import numpy as np

import boms_select as bs

BOMS = sys.argv[1]
check = Checks()


def cli(*args):
    r = subprocess.run([BOMS, "--quiet", *args], capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"boms {' '.join(args)}: exit {r.returncode}: {r.stderr}")
    return r.stdout


def problem(n=40, seed=0):
    rng = np.random.default_rng(seed)
    z = rng.random((n, 2))
    d = np.linalg.norm(z[:, None, :] - z[None, :, :], axis=-1)
    f = 1000.0 * np.exp(-8.0 * ((z - 0.7) ** 2).sum(axis=1))
    return d, f, rng


def numpy_posterior(d, told, returns, noise_floor=1e-4, outputscale=1.0, z=None, tau2=0.0):
    """Paper preset, each candidate told once with >= 2 returns; with a score
    term, the prior covariance gains tau2 * z_i * z_j."""
    pts = list(told)
    m = np.array([np.mean(returns[c]) for c in pts])
    y_mean = m.mean()
    y_std = m.std(ddof=1) if len(pts) >= 2 and m.std(ddof=1) >= 1e-8 else 1.0
    y = (m - y_mean) / y_std
    rows = d[pts, :]
    v = np.sort(np.array([rows[p, j] for p in range(len(pts)) for j in range(d.shape[0])
                          if j != pts[p] and rows[p, j] > 0]))
    ell = v[len(v) // 2]  # the upper median, as the selector takes it
    k = lambda x: outputscale * np.exp(-x ** 2 / (2 * ell ** 2))
    zz = np.zeros(d.shape[0]) if z is None else z
    ktt = k(d[np.ix_(pts, pts)]) + tau2 * np.outer(zz[pts], zz[pts]) + noise_floor * np.eye(len(pts))
    ktn = k(rows) + tau2 * np.outer(zz[pts], zz)
    a = np.linalg.solve(ktt, ktn)
    mean = a.T @ y
    var = np.maximum(outputscale + tau2 * zz ** 2 - np.einsum("tn,tn->n", ktn, a), 0.0)
    return mean * y_std + y_mean, np.sqrt(var) * y_std


def module_posterior_matches_numpy():
    d, f, rng = problem()
    sel = bs.Selector(40, distances=d, preset="paper", seed=3)
    told = [0, 5, 9, 17, 22, 31, 38]
    returns = {c: list(f[c] + 30.0 * rng.standard_normal(3)) for c in told}
    for c in told:
        sel.tell(c, returns=returns[c])
    mean, sd = sel.posterior()
    ref_mean, ref_sd = numpy_posterior(d, told, returns)
    check(isinstance(mean, np.ndarray) and mean.shape == (40,), "posterior() gives numpy arrays of N")
    check(np.max(np.abs(mean - ref_mean)) < 1e-6 * max(1.0, np.max(np.abs(ref_mean))),
          f"posterior mean equals numpy (max diff {np.max(np.abs(mean - ref_mean)):.2e})")
    check(np.max(np.abs(sd - ref_sd)) < 1e-6 * max(1.0, np.max(ref_sd)),
          f"posterior sd equals numpy (max diff {np.max(np.abs(sd - ref_sd)):.2e})")
    best = max(told, key=lambda c: np.mean(returns[c]))
    check(sel.recommend()["candidate"] == best, "recommend() is the best observed")
    # Rows instead of a matrix: the same posterior.
    sel2 = bs.Selector(40, seed=3)
    for c in told:
        check_row = sel2.needs_row(c)
        sel2.tell(c, returns=returns[c], row=d[c])
    m2, s2 = sel2.posterior()
    check(check_row and np.allclose(m2, mean, atol=1e-9) and np.allclose(s2, sd, atol=1e-9),
          "rows told one by one give the matrix's posterior")


def raises_naming(call, text, what):
    """call() raises ValueError whose message contains text."""
    try:
        call()
        check(False, what)
    except ValueError as e:
        check(text in str(e), f"{what} ({str(e)[:70]})")


def score_prior_matches_numpy():
    d, f, rng = problem()
    fqe = 0.01 * f + 5.0 * rng.standard_normal(40)  # an offline score on another scale
    sel = bs.Selector(40, distances=d, config="[select]\npreset = 'paper'\nscore_prior = 0.5\n", seed=3)
    raises_naming(sel.ask, "offline scores", "score_prior without scores: ask() raises ValueError")
    sel.set_scores(fqe)
    check(sel.ask() == int(np.argmax(fqe)), "with a score prior the first pick is the top score")
    # preset tuned carries the validation covariate: it asks for the scores too
    # (minus the holdout MSEs), and then its first pick is at random.
    tuned = bs.Selector(40, distances=d, preset="tuned", seed=3)
    raises_naming(tuned.ask, "holdout MSE", "preset tuned without scores: ask() raises ValueError naming the holdout MSE")
    firsts = set()
    for seed in range(8):
        t = bs.Selector(40, distances=d, preset="tuned", seed=seed)
        t.set_scores(fqe)
        firsts.add(t.ask())
    check(len(firsts) > 2, f"preset tuned with scores: the first pick is at random ({sorted(firsts)})")
    told = [0, 5, 9, 17]
    returns = {c: list(f[c] + 30.0 * rng.standard_normal(3)) for c in told}
    for c in told:
        sel.tell(c, returns=returns[c])
    z = (fqe - fqe.mean()) / fqe.std(ddof=1)
    mean, sd = sel.posterior()
    ref_mean, ref_sd = numpy_posterior(d, told, returns, z=z, tau2=0.5)
    check(np.max(np.abs(mean - ref_mean)) < 1e-6 * max(1.0, np.max(np.abs(ref_mean))) and
          np.max(np.abs(sd - ref_sd)) < 1e-6 * max(1.0, np.max(ref_sd)),
          f"score-prior posterior equals numpy's rank-one covariance (max diff {np.max(np.abs(mean - ref_mean)):.2e})")
    # A session keeps the scores in its journal: reopened, it has the same posterior.
    tmp = tempfile.mkdtemp(prefix="boms-py-scores-")
    try:
        path = os.path.join(tmp, "s")
        cfg = "[select]\npreset = 'paper'\nscore_prior = 0.5\n"
        with bs.Session.init(path, distances=d, config=cfg, seed=3, scores=list(fqe)) as s:
            first = s.next()
            for c in told:
                s.tell(c, returns=returns[c])
            m1, _ = s.posterior()
        with bs.Session.open(path, mode="read") as s:
            m2, _ = s.posterior()
        check(first == int(np.argmax(fqe)) and np.allclose(m1, m2, atol=1e-12) and np.allclose(m1, ref_mean, atol=1e-6 * max(1.0, np.max(np.abs(ref_mean)))),
              "a scored Python session reopens to the same posterior, the numpy one")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


def bad_inputs_raise_value_error():
    d, f, _ = problem(10)
    sel = bs.Selector(10, distances=d)
    cases = {
        "candidate out of range": lambda: sel.tell(10, returns=[1.0, 2.0]),
        "non-finite return": lambda: sel.tell(1, returns=[float("nan")]),
        "no values": lambda: sel.tell(1),
        "batch larger than N": lambda: sel.ask(q=11),
        "unknown preset": lambda: bs.Selector(5, preset="fancy"),
        "matrix of the wrong size": lambda: bs.Selector(5, distances=np.zeros((4, 4))),
        "config key unknown": lambda: bs.Selector(5, config="[select]\nkernle = 'rbf'\n"),
        "row with a negative entry": lambda: bs.Selector(3).tell(0, returns=[1.0, 2.0], row=np.array([0.0, -1.0, 1.0])),
    }
    for what, f_ in cases.items():
        try:
            f_()
            check(False, f"{what}: raises ValueError")
        except ValueError as e:
            msg = str(e)
            check("expected" in msg and "found" in msg, f"{what}: ValueError with the message ({msg[:70]})")
    try:
        sel.tell(99, returns=[1.0])
    except ValueError as e:
        check("tell: candidate: expected an index in [0, 10), found 99" in str(e), "the message is the C++ one")


def module_session_read_by_cli(tmp):
    d, f, rng = problem(30, seed=1)
    path = os.path.join(tmp, "py-session")
    with bs.Session.init(path, distances=d, seed=11) as s:
        for _ in range(4):
            i = s.next()
            s.tell(i, returns=list(f[i] + 20.0 * rng.standard_normal(2)), transitions=2000)
        batch = s.next(batch=3)
        check(isinstance(batch, list) and len(set(batch)) == 3, f"next(batch=3) hands out 3 distinct: {batch}")
        s.tell(batch[0], returns=list(f[batch[0]] + rng.standard_normal(2)))
        mine = s.status()
    theirs = json.loads(cli("select", "status", path, "--json"))
    check(mine == theirs, "the CLI reads the module's session identically (status --json)")
    check(theirs["pending_all"] == batch[1:], f"the CLI sees the two evaluations still out: {theirs['pending_all']}")
    # Duplicate tells and a closed handle.
    s = bs.Session.open(path)
    rec = s.tell(batch[1], returns=[5.0, 6.0], id="robot-7")
    try:
        s.tell(batch[1], returns=[5.0, 6.0], id="robot-7")
        check(False, "a repeated id raises DuplicateTell")
    except bs.DuplicateTell as e:
        check(isinstance(e, ValueError) and "robot-7" in str(e), "a repeated id raises DuplicateTell (a ValueError)")
    s.close()
    check(s.closed, "close() releases the session")
    try:
        s.next()
        check(False, "a closed session refuses")
    except ValueError:
        check(True, "a closed session refuses with ValueError")
    check(rec["candidate"] == batch[1], "tell returns its record")


def cli_session_read_by_module(tmp):
    d, f, rng = problem(25, seed=2)
    dfile = os.path.join(tmp, "d.txt")
    np.savetxt(dfile, d, fmt="%.17g")
    path = os.path.join(tmp, "cli-session")
    cli("select", "init", path, "--distances", dfile, "--seed", "4")
    told = []
    for _ in range(5):
        i = int(cli("select", "next", path).split()[0])
        rs = [float(f"{x:.6f}") for x in f[i] + 10.0 * rng.standard_normal(3)]
        cli("select", "tell", path, "--candidate", str(i), "--returns", ",".join(f"{x:.6f}" for x in rs))
        told.append((i, rs))
    out = cli("select", "next", path, "--batch", "4").split()
    cli_batch = [int(x) for x in out if not x.startswith("#")]
    theirs = json.loads(cli("select", "status", path, "--json"))
    s = bs.Session.open(path, mode="read")
    check(s.status() == theirs, "the module reads the CLI's session identically")
    check(s.pending == cli_batch and len(cli_batch) == 4, f"the module sees the CLI's batch {cli_batch}")
    mean, sd = s.posterior()
    check(np.allclose(mean, [r["posterior_mean"] for r in theirs["posterior"]], rtol=1e-12, atol=1e-9),
          "posterior arrays equal the CLI's table")
    s.close()
    # An in-memory Selector with the session's seed asks what the CLI asked.
    sel = bs.Selector(25, distances=d, seed=4)
    same = True
    for i, rs in told:
        same = same and sel.ask() == i
        sel.tell(i, returns=rs)
    check(same and sel.ask(q=4) == cli_batch, "a Selector with the same seed and tells asks what the CLI asked")


def main():
    tmp = tempfile.mkdtemp(prefix="boms-py-")
    try:
        module_posterior_matches_numpy()
        score_prior_matches_numpy()
        bad_inputs_raise_value_error()
        module_session_read_by_cli(tmp)
        cli_session_read_by_module(tmp)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    check.finish()


if __name__ == "__main__":
    main()
