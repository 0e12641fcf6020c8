#!/usr/bin/python3
"""How often a preset evaluates each of a bank's best candidates.

usage: scripts/replay_visits.py BANK [PRESET] [TRIALS] [T] [K] [VARIANT]
  (defaults: tuned, 50, 20, 5, paper; PRESET: paper, tuned, or a TOML file
  with a [select] table such as configs/select-tuning/tuned-no-prior.toml)

Replays selection with the Python module (build/python/boms_select): each trial
is a Selector(N, PRESET, seed = trial), given the bank's offline scores (minus
the holdout MSE, or the FQE estimates where the table says score = "fqe"; a
selector without a score covariate ignores them), fed row i of the VARIANT distance matrix
and K of candidate i's stored returns drawn without replacement
(numpy.random.default_rng(1) over all trials). Prints, for the 8 best
candidates, in how many trials they were evaluated by T, how often the
recommendation at T was the best candidate, and how many distinct
candidates a trial evaluated in its T evaluations (T minus that is how often
it re-evaluated one).
"""
import json
import os
import sys
import tomllib

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "build", "python"))
import boms_select as bs  # noqa: E402


def main():
    a = sys.argv[1:]
    if not a:
        sys.exit(__doc__)
    with open(a[0]) as f:
        b = json.load(f)
    preset = a[1] if len(a) > 1 else "tuned"
    config, base, score = None, preset, "validation"
    if preset.endswith(".toml"):
        with open(preset) as f:
            config = f.read()
        table = tomllib.loads(config).get("select", {})
        base = table.get("preset", "paper")
        score = table.get("score", "validation" if base == "tuned" else "fqe")
    trials, T, K = (int(a[i]) if len(a) > i else d for i, d in ((2, 50), (3, 20), (4, 5)))
    variant = a[5] if len(a) > 5 else "paper"
    R = [np.array(c["returns"]) for c in b["candidates"]]
    J = np.array([r.mean() for r in R])
    D = np.array(b["distances"][variant])
    scores = [-c["holdout_mse"] if score == "validation" else c["fqe"] for c in b["candidates"]]
    n, best = len(J), int(np.argmax(J))
    rng = np.random.default_rng(1)
    visits, recommended_best, distinct = np.zeros(n, dtype=int), 0, []
    for t in range(trials):
        s = bs.Selector(n, preset=base, seed=t, config=config)
        s.set_scores(scores)
        seen = set()
        for _ in range(T):
            i = s.ask()
            if s.needs_row(i):
                s.provide_row(i, D[i])
            s.tell(i, returns=list(rng.choice(R[i], K, replace=False)))
            seen.add(i)
        visits[list(seen)] += 1
        distinct.append(len(seen))
        recommended_best += s.recommend()["candidate"] == best
    print(f"{preset}, {trials} trials, T = {T}, K = {K}, distance {variant}: "
          f"recommended the best candidate ({best}) in {recommended_best}; distinct candidates evaluated: "
          f"mean {np.mean(distinct):.1f}, min {min(distinct)}, max {max(distinct)}")
    for i in np.argsort(-J)[:8]:
        print(f"candidate {i} (true value {J[i]:.0f}): evaluated in {visits[i]} of {trials} trials")


if __name__ == "__main__":
    main()
