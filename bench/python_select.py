#!/usr/bin/python3
"""One BOMS ask/tell iteration from Python (boms_select) against scikit-learn's
GaussianProcessRegressor refit on the same kernel, N candidates.

Both sides do the same work per iteration: condition the GP on the t candidates
evaluated so far (standardized mean returns, RBF on the distances with the
median lengthscale, noise floor 1e-4), compute the posterior mean and sd of all
N candidates, and take the GP-UCB argmax (Srinivas' beta_t). The simulated
evaluation (5 noisy episode returns) is drawn outside the timed part. boms_select
updates its Cholesky factor incrementally; scikit-learn refits from scratch, as
a Python user without boms would. The synthetic candidates have a 2-d hidden
embedding, so the distance is Euclidean and scikit-learn's RBF on the
embedding is exactly the kernel on the distances.

  PYTHONPATH=build/python /usr/bin/python3 bench/python_select.py [--n 150] [--iterations 30] [--repeats 5] [--out FILE]
"""
import argparse
import json
import math
import os
import platform
import sys
import time

import numpy as np

import boms_select as bs

try:
    from sklearn.gaussian_process import GaussianProcessRegressor
    from sklearn.gaussian_process.kernels import RBF, ConstantKernel
    import sklearn
except ImportError:
    sys.exit("bench/python_select.py needs scikit-learn (Debian: python3-sklearn; scripts/install-deps.sh installs it)")


def problem(n, seed):
    rng = np.random.default_rng(seed)
    z = rng.random((n, 2))
    d = np.linalg.norm(z[:, None, :] - z[None, :, :], axis=-1)
    f = 3000.0 * np.exp(-6.0 * ((z - rng.random(2)) ** 2).sum(axis=1))
    return z, d, f, rng


def beta(n, t, delta=0.1):
    return 2.0 * math.log(n * t * t * math.pi ** 2 / (6.0 * delta))


def run_boms(d, f, rng, iterations):
    """ask + tell per iteration (the ask computes the posterior it needs)."""
    sel = bs.Selector(d.shape[0], distances=d, seed=1)
    times = []
    for _ in range(iterations):
        t0 = time.perf_counter()
        i = sel.ask()
        t1 = time.perf_counter()
        r = (f[i] + 300.0 * rng.standard_normal(5)).tolist()  # the evaluation, not timed
        t2 = time.perf_counter()
        sel.tell(i, returns=r)
        times.append(time.perf_counter() - t2 + t1 - t0)
    return times, sel.recommend()["candidate"]


def run_sklearn(z, d, f, rng, iterations):
    """The same iteration written with scikit-learn: refit, predict all N, UCB argmax."""
    n = d.shape[0]
    told, means = [], []
    times = []
    i = int(rng.integers(n))
    for t in range(1, iterations + 1):
        r = f[i] + 300.0 * rng.standard_normal(5)  # the evaluation, not timed
        t0 = time.perf_counter()
        if i in told:
            means[told.index(i)] = r.mean()
        else:
            told.append(i)
            means.append(r.mean())
        rows = d[told, :]
        v = rows[(rows > 0)]
        ell = float(np.sort(v)[len(v) // 2]) if len(v) else 1.0
        gp = GaussianProcessRegressor(kernel=ConstantKernel(1.0, "fixed") * RBF(ell, "fixed"), alpha=1e-4,
                                      optimizer=None, normalize_y=True)
        gp.fit(z[told], np.array(means))
        mu, sd = gp.predict(z, return_std=True)
        i = int(np.argmax(mu + math.sqrt(beta(n, t + 1)) * sd))
        times.append(time.perf_counter() - t0)
    return times, i


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--n", type=int, default=150)
    ap.add_argument("--iterations", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--out", default="")
    a = ap.parse_args()
    b_all, s_all = [], []
    for k in range(a.repeats):
        z, d, f, rng = problem(a.n, k)
        tb, _ = run_boms(d, f, rng, a.iterations)
        z, d, f, rng = problem(a.n, k)
        ts, _ = run_sklearn(z, d, f, rng, a.iterations)
        b_all += tb
        s_all += ts
    b_med, s_med = float(np.median(b_all)), float(np.median(s_all))
    # By the number of evaluated points t (the cost grows with t): iterations
    # t = 1..T are interleaved over the repeats, so slice by position.
    T = a.iterations
    bt = np.array(b_all).reshape(a.repeats, T)
    st = np.array(s_all).reshape(a.repeats, T)
    thirds = [(lo, min(T, lo + max(1, T // 3) - 1)) for lo in range(1, T + 1, max(1, T // 3))]
    by_t = [{"t": f"{lo}-{hi}", "boms_select_us": 1e6 * float(np.median(bt[:, lo - 1:hi])),
             "sklearn_us": 1e6 * float(np.median(st[:, lo - 1:hi]))} for lo, hi in thirds]
    res = {
        "n": a.n, "iterations": a.iterations, "repeats": a.repeats,
        "boms_select_us_median": 1e6 * b_med, "boms_select_us_mean": 1e6 * float(np.mean(b_all)),
        "sklearn_us_median": 1e6 * s_med, "sklearn_us_mean": 1e6 * float(np.mean(s_all)),
        "speedup_median": s_med / b_med, "speedup_mean": float(np.mean(s_all) / np.mean(b_all)), "by_t": by_t,
        "sklearn": sklearn.__version__, "numpy": np.__version__,
        "python": platform.python_version(), "machine": platform.processor() or platform.machine(),
        "threads": os.environ.get("OPENBLAS_NUM_THREADS", "default"),
        "command": "PYTHONPATH=build/python /usr/bin/python3 bench/python_select.py " + " ".join(sys.argv[1:]),
    }
    print(f"N = {a.n}, {a.iterations} iterations x {a.repeats} problems, one ask + tell each (the evaluation not timed):")
    print(f"  boms_select     median {res['boms_select_us_median']:9.1f} us   mean {res['boms_select_us_mean']:9.1f} us")
    print(f"  scikit-learn    median {res['sklearn_us_median']:9.1f} us   mean {res['sklearn_us_mean']:9.1f} us")
    print(f"  speed-up: {res['speedup_median']:.0f}x (medians), {res['speedup_mean']:.0f}x (means)")
    for r in by_t:
        print(f"  t = {r['t']:>6}: boms_select {r['boms_select_us']:8.1f} us, scikit-learn {r['sklearn_us']:8.1f} us, "
              f"{r['sklearn_us'] / r['boms_select_us']:.0f}x")
    if a.out:
        with open(a.out, "w") as fh:
            json.dump(res, fh, indent=2)
            fh.write("\n")


if __name__ == "__main__":
    main()
