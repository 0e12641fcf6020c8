#!/usr/bin/python3
"""Checks on a bank behind docs/RESULTS.md ("Choosing `tuned`"):

  relabel BANK SEED OUT            candidates and both axes of every distance
                                   matrix permuted together (random.Random(SEED)):
                                   the same problem under other candidate indices
  shuffle-distances BANK SEED OUT  only the distance matrices permuted
                                   (random.Random(SEED)): distances unrelated to returns
  neighbours BANK [VARIANT] [TOP]  the TOP best candidates (true value = mean of the
                                   stored returns), their 4 nearest candidates by
                                   row i of VARIANT (default paper), and the median
                                   off-diagonal distance
  groups G BANK...                 per bank, a markdown row: candidates in contiguous
                                   groups of G (G = 0: 5 for banks named *-quick-*,
                                   else 10) (a bank lists
                                   them ensemble seed by seed, G = the profile's
                                   keep_last): the share of the true values' variance
                                   between groups (one-way ANOVA, ICC(1) with G per
                                   group), and the mean paper distance within groups
                                   over the mean distance between them
  grouping G BANK... [--variants V,...]
                                   per bank, a markdown row: the premise (Spearman
                                   of d(i, j) with |J_i - J_j| over the ordered pairs,
                                   one-sided permutation p over 1,000 relabellings
                                   of J) of the ensemble indicator (0 for two
                                   candidates of one group of G, as above, 1 for
                                   two groups), and per distance V (default
                                   paper,weights) the within / between ratio and
                                   its premise over all pairs, over the pairs of one
                                   ensemble and over the pairs of two: how much of
                                   a distance's premise is the ensemble grouping
  episodes G BANK [BELOW]           the stored episodes' returns (min, 1 / 5 / 50 / 95%
                                   points, the share below BELOW, default 0) and,
                                   where the bank stores successes (pen, door),
                                   each candidate's success rate (min / median /
                                   max) and its mean by group of G, as above
  summary BANK...                  a markdown row per bank: N, best / median / worst
                                   true value, spread over the best, the largest
                                   episode standard deviation, and the Spearman
                                   correlation with the true values of Validation's
                                   score (-holdout MSE) and of OPE's (FQE)
  candidates BANK                  every candidate, best first: true value, episode
                                   standard deviation, holdout MSE and FQE estimate,
                                   with Validation's pick (lowest MSE) and OPE's
                                   (highest FQE) marked

Replay a rewritten bank with e.g. `boms --seed 0 bench --bank OUT --methods
boms-tuned,boms,random --trials 50 --T 20 --K 5`.
"""
import json
import random
import sys

import numpy as np


def load(path):
    with open(path) as f:
        return json.load(f)


def permuted(b, seed, candidates):
    n = len(b["candidates"])
    p = list(range(n))
    random.Random(seed).shuffle(p)
    c = dict(b)
    if candidates:
        c["candidates"] = [b["candidates"][p[i]] for i in range(n)]
    c["distances"] = {k: [[m[p[i]][p[j]] for j in range(n)] for i in range(n)] for k, m in b["distances"].items()}
    return c


def neighbours(b, variant, top):
    J = np.array([np.mean(c["returns"]) for c in b["candidates"]])
    d = np.array(b["distances"][variant])
    n = len(J)
    for i in np.argsort(-J)[:top]:
        near = [j for j in np.argsort(d[i], kind="stable") if j != i][:4]
        print(f"candidate {i} ({J[i]:.0f}): nearest " +
              ", ".join(f"{j} ({J[j]:.0f}, d = {d[i, j]:.3f})" for j in near))
    print(f"median off-diagonal distance {np.median(d[~np.eye(n, dtype=bool)]):.3f}")


def spearman(x, y):
    rx = np.argsort(np.argsort(x)).astype(float)
    ry = np.argsort(np.argsort(y)).astype(float)
    return float(np.corrcoef(rx, ry)[0, 1])


def average_ranks(x):
    """Ranks 0..n-1 of x, tied values sharing the mean of their ranks (Spearman's convention)."""
    r = np.empty(len(x))
    r[np.argsort(x, kind="stable")] = np.arange(len(x))
    _, inv = np.unique(x, return_inverse=True)
    return (np.bincount(inv, weights=r) / np.bincount(inv))[inv]


def grouping(path, g, variants, shuffles=1000, seed=0):
    """The premise of each distance split into pairs of one ensemble and pairs of two, beside the
    premise of the ensemble indicator itself (0 within an ensemble, 1 between): a distance that only
    tells the ensembles apart has the indicator's premise, and that premise comes from ICC(1)."""
    b = load(path)
    J = np.array([np.mean(c["returns"]) for c in b["candidates"]])
    n = len(J)
    _, _, same, diff = ensembles(path, n, g)
    off = same | diff
    rng = np.random.default_rng(seed)
    perms = [rng.permutation(n) for _ in range(shuffles)]

    def premise(d, mask):  # Spearman over the masked ordered pairs, one-sided permutation p over relabellings of J
        if np.ptp(d[mask]) == 0:  # a distance constant on these pairs ranks nothing
            return None
        rd = average_ranks(d[mask])

        def rho(v):
            return float(np.corrcoef(rd, average_ranks(np.abs(v[:, None] - v[None, :])[mask]))[0, 1])
        obs = rho(J)
        null = np.array([rho(J[p]) for p in perms])
        return obs, (1 + (null >= obs - 1e-12).sum()) / (1 + shuffles)

    cells = []
    ind, p = premise(diff.astype(float), off)
    cells.append(f"{ind:+.3f} (p {p:.2f})")
    for v in variants:
        if v not in b["distances"]:
            sys.exit(f"{path}: no distance '{v}' (it has {', '.join(sorted(b['distances']))})")
        d = np.array(b["distances"][v], dtype=float)
        ratio = d[same].mean() / d[diff].mean()
        parts = [premise(d, m) for m in (off, same, diff)]
        cells.append(f"{ratio:.2f}; " + " / ".join("-" if x is None else f"{x[0]:+.2f} (p {x[1]:.2f})"
                                                    for x in parts))
    name = path.split("/")[-1].removesuffix(".json")
    print(f"| {name} | " + " | ".join(cells) + " |")


def episodes(path, g, below):
    """The stored episodes of a bank: their spread (percentiles, the share below BELOW), and where the bank
    stores successes, each candidate's success rate (min / median / max) and the mean by ensemble of g."""
    c = load(path)["candidates"]
    r = np.array([x for k in c for x in k["returns"]], dtype=float)
    q = np.percentile(r, [1, 5, 50, 95])
    print(f"{path}: {len(r)} episodes of {len(c)} candidates; min {r.min():.1f}, 1 / 5 / 50 / 95% "
          + " / ".join(f"{v:.1f}" for v in q) + f"; {100 * np.mean(r < below):.1f}% below {below:g}")
    if all(k.get("successes") for k in c):
        s = np.array([np.mean(k["successes"]) for k in c])
        g, lab, _, _ = ensembles(path, len(c), g)
        print(f"success rate by candidate: min {100 * s.min():.1f}%, median {100 * np.median(s):.1f}%, "
              f"max {100 * s.max():.1f}%; by ensemble of {g}: "
              + " / ".join(f"{100 * s[lab == k].mean():.1f}%" for k in range(len(c) // g)))


def summary(paths):
    print("| bank | N | best | median | worst | spread | max episode sd | Spearman(-MSE, J) | Spearman(FQE, J) |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in paths:
        c = load(path)["candidates"]
        J = np.array([np.mean(x["returns"]) for x in c])
        sd = max(np.std(x["returns"]) for x in c)
        mse = -np.array([x["holdout_mse"] for x in c])
        fqe = np.array([x["fqe"] for x in c])
        spread = 100 * (J.max() - J.min()) / abs(J.max())
        print(f"| {path.split('/')[-1].removesuffix('.json')} | {len(J)} | {J.max():.0f} | {np.median(J):.0f} | "
              f"{J.min():.0f} | {spread:.0f}% | {sd:.1f} | {spearman(mse, J):+.2f} | {spearman(fqe, J):+.2f} |")


def candidates(path):
    c = load(path)["candidates"]
    J = np.array([np.mean(x["returns"]) for x in c])
    val = int(np.argmin([x["holdout_mse"] for x in c]))
    ope = int(np.argmax([x["fqe"] for x in c]))
    print("| candidate | true value | episode sd | holdout MSE | FQE | pick |")
    print("|---|---|---|---|---|---|")
    for i in np.argsort(-J, kind="stable"):
        pick = " ".join(n for n, k in (("Validation", val), ("OPE", ope)) if k == i)
        print(f"| {i} | {J[i]:.0f} | {np.std(c[i]['returns']):.0f} | {c[i]['holdout_mse']:.4f} | {c[i]['fqe']:.2f} | {pick} |")


def ensembles(path, n, g):
    """Labels of n candidates in contiguous groups of g (g = 0: 5 for banks named *-quick-*, else 10), and
    the masks of the ordered pairs within one group and between two; exits unless g splits them into two
    or more groups."""
    if g == 0:
        g = 5 if "-quick-" in path else 10
    if n % g or n == g:
        sys.exit(f"{path}: {n} candidates do not split into two or more groups of {g}")
    lab = np.arange(n) // g
    same = (lab[:, None] == lab[None, :]) & ~np.eye(n, dtype=bool)
    return g, lab, same, lab[:, None] != lab[None, :]


def groups(path, g, variant="paper"):
    b = load(path)
    name = path.split("/")[-1].removesuffix(".json")
    J = np.array([np.mean(c["returns"]) for c in b["candidates"]])
    d = np.array(b["distances"][variant])
    n = len(J)
    g, lab, same, diff = ensembles(path, n, g)
    k = n // g
    means = np.array([J[lab == i].mean() for i in range(k)])
    msb = g * ((means - J.mean()) ** 2).sum() / (k - 1)
    msw = sum(((J[lab == i] - means[i]) ** 2).sum() for i in range(k)) / (n - k)
    icc = (msb - msw) / (msb + (g - 1) * msw)
    ratio = d[same].mean() / d[diff].mean()
    print(f"| {name} | {k} x {g} | " + ", ".join(f"{m:.0f}" for m in means) + f" | {icc:+.2f} | {ratio:.2f} |")


def main():
    a = sys.argv[1:]
    if len(a) >= 4 and a[0] in ("relabel", "shuffle-distances"):
        with open(a[3], "w") as f:
            json.dump(permuted(load(a[1]), int(a[2]), a[0] == "relabel"), f)
    elif len(a) >= 2 and a[0] == "neighbours":
        neighbours(load(a[1]), a[2] if len(a) > 2 else "paper", int(a[3]) if len(a) > 3 else 4)
    elif len(a) >= 3 and a[0] == "groups":
        print("| bank | groups | group means of J | ICC(1) | within / between distance |")
        print("|---|---|---|---|---|")
        for path in a[2:]:
            groups(path, int(a[1]))
    elif len(a) >= 3 and a[0] == "grouping":
        variants = ["paper", "weights"]
        if "--variants" in a:
            k = a.index("--variants")
            variants, a = a[k + 1].split(","), a[:k] + a[k + 2:]
        print("| bank | premise of the ensemble indicator | " +
              " | ".join(f"{v}: within / between ratio; premise all / within / between pairs" for v in variants) + " |")
        print("|---|---|" + "---|" * len(variants))
        for path in a[2:]:
            grouping(path, int(a[1]), variants)
    elif len(a) in (3, 4) and a[0] == "episodes":
        episodes(a[2], int(a[1]), float(a[3]) if len(a) == 4 else 0.0)
    elif len(a) == 2 and a[0] == "candidates":
        candidates(a[1])
    elif len(a) >= 2 and a[0] == "summary":
        summary(a[1:])
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
