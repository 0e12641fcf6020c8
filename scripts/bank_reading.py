#!/usr/bin/python3
"""One v2 bank beside its control: the reading table of docs/RESULTS.md ("The
v2 banks"), from the two bank files and their committed tables.

usage: scripts/bank_reading.py V2_BANK CONTROL_BANK [--behavior R]
           [--tables DIR] [--control-tables DIR] [--names "FIRST,SECOND"]
           [--retest OTHER] [--influence FILE]

--names: the two columns' headings (default "v2 bank,control bank").
--retest OTHER: a bank-format file (e.g. a pilot's candidate set) holding the
same policies as V2_BANK, evaluated on other episodes: adds the test-retest
row of V2_BANK against it (the row is there anyway where CONTROL_BANK holds
the same policies).
--influence FILE: the JSON of `boms policies influence --out FILE` on
V2_BANK's candidates (planner policies): adds the row of how much their
actions come from their models, and the premise of the distance between
their actions (does the gap between two candidates' actions rank the gap
between their returns? a kernel built from the policies could do no better).
--behavior R: the behavior policy's return (assets/behavior/README.md), to
state the candidates' true values as a share of it. --tables (default
results/banks/tables) and --control-tables (default
results/banks/mopo-per-candidate/tables) are the folders of
scripts/bank_tables.sh that hold each bank's rows. A bank's row in its
tables is found by its candidate count and best true value (banks.csv), so
banks of one dataset with distinct labels are told apart.

Rows: true values (best / median / worst, spread over the best); candidates
within one standard error of the best; whether the candidates differ beyond
episode noise at all (banks.md: a one-way analysis of variance of the stored
returns by candidate, F and p, and the reliability 1 - 1/F of the true
values); the episodes' standard deviation (mean over candidates) and how many
episodes per candidate a gap of 5% of the mean return needs to show beyond 2
standard errors of the difference; the correlation of episode k's returns
between two candidates (about 0 with per-candidate evaluation seeds, high
where shared seeds make the episodes alike); ICC(1) of the true value by ensemble
(contiguous groups of the profile's keep_last, 10) with the group means, its
95% interval (the F-distribution one of Shrout and Fleiss, 1979: wide with
3 ensembles) and a one-sided permutation p over 2,000 relabellings; the
premise of the paper distance (Spearman, permutation p, the null's 5-95%
range), the same premise recomputed on 1,000 resamplings of the stored
episodes (median and 2.5-97.5% points: how far the episodes drawn move
it; resampling adds noise, so on a noisy bank they centre below the
premise) and the range over the other variants; the paper distance within
ensembles over between them; the Spearman correlation with the true values
of Validation's score (-holdout MSE) and OPE's (FQE); and normalized regret
of BOMS (paper preset, with its paired marks), Random, Validation and OPE;
where the tables hold success.csv (pen, door), the picks' success rates; and
where the two banks hold the same policies (a bank re-evaluated), the
Spearman correlation of their true values (does a candidate's value
replicate?).
"""
import csv
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bank_checks import average_ranks, spearman  # noqa: E402
from curve_stats import icc1  # noqa: E402

RETEST_ROW = "test-retest: Spearman of the true values between the two banks (the same policies)"
CORR_ROW = "correlation of episode k's returns between two candidates (mean over pairs)"
NOISE_ROW = "episode standard deviation; episodes per candidate to show a gap of 5% of the mean return (2 SE)"
ANOVA_ROW = "candidates differ beyond episode noise: F, p; reliability of the true values (1 - 1/F)"
INFLUENCE_ROW = ("planner actions at data states (boms policies influence): SD between candidates / one "
                 "planner's noise, model share; move from the equal-weight plan; effective sample size")
ACTION_PREMISE_ROW = ("premise of the policies' action distance (boms policies influence): Spearman with "
                      "the return gaps, permutation p")
ZERO_PREV_ROW = ("planner actions with a previous action of 0 (how banks without previous_actions = data "
                 "asked them): RMS gap to the actions with the data's previous action")
ICC_ROW = "ICC(1) of the true value by ensemble (group means; 95% interval, permutation p)"
PREMISE_CI_ROW = ("premise, paper distance, recomputed on resampled episodes: median [2.5%, 97.5%] "
                  "(how far the episodes drawn move it)")


def label_in(tables, n, best):
    """The dataset label of the bank with n candidates and this best true value in TABLES/banks.csv."""
    for r in csv.DictReader(open(os.path.join(tables, "banks.csv"))):
        if int(r["n"]) == n and abs(float(r["best_value"]) - best) < 5e-4 * max(1.0, abs(best)):
            return r
    sys.exit(f"{tables}/banks.csv: no bank with {n} candidates and best true value {best:.4f} "
             "(regenerate the tables with scripts/bank_tables.sh)")


def reading(path, tables, behavior, group=10):
    b = json.load(open(path))
    c = b["candidates"]
    J = np.array([np.mean(x["returns"]) for x in c])
    n = len(J)
    row = label_in(tables, n, J.max())
    name = row["dataset"]
    out = {}
    spread = 100 * (J.max() - J.min()) / abs(J.max())
    vals = f"{J.max():.1f} / {np.median(J):.1f} / {J.min():.1f}"
    if behavior:
        vals += " (" + " / ".join(f"{100 * v / behavior:.0f}%" for v in (J.max(), np.median(J), J.min())) + \
            f" of the behavior policy's {behavior:g})"
    out["true values: best / median / worst, spread"] = f"{vals}, spread {spread:.0f}%"
    k = int(row["within_one_se"])
    out["within 1 SE of the best (best identifiable?)"] = f"{k} ({'yes' if k == 1 else 'no'})"
    sd = float(np.mean([np.std(x["returns"], ddof=1) for x in c if len(x["returns"]) > 1] or [0]))
    mean = float(np.mean([r for x in c for r in x["returns"]]))
    if sd > 0 and mean != 0:  # n with 2 * sd * sqrt(2 / n) = 5% of the mean return
        out[NOISE_ROW] = f"{sd:.0f}; {2 * (2 * sd / (0.05 * abs(mean))) ** 2:.0f}"
    lens = {len(x["returns"]) for x in c}
    if len(lens) == 1 and lens.pop() > 2:  # episode k of two candidates: shared seeds make them alike
        R = np.array([x["returns"] for x in c], dtype=float)
        C = np.corrcoef(R)
        iu = np.triu_indices(n, 1)
        out[CORR_ROW] = f"{np.nanmean(C[iu]):+.2f}"
    if row.get("anova_f"):  # tables of boms 0.3 on: the candidates' analysis of variance (banks.md)
        f, pv = float(row["anova_f"]), float(row["anova_p"])
        out[ANOVA_ROW] = f"F = {f:.2f}, {'p < 0.001' if pv < 0.001 else f'p = {pv:.3f}'}; " \
                         f"{float(row['reliability']):+.2f}"
    if n % group == 0 and n > group:
        lab = np.arange(n) // group
        g = n // group
        means = np.array([J[lab == i].mean() for i in range(g)])
        icc, lo, hi, _ = icc1(J.reshape(g, group))
        # Permutation p: the share of 2,000 relabellings of the candidates over the ensembles whose ICC is
        # at least the bank's (one-sided: does the return follow the ensemble?).
        rng = np.random.default_rng(0)
        null = np.array([icc1(rng.permutation(J).reshape(g, group))[0] for _ in range(2000)])
        p = (1 + (null >= icc - 1e-12).sum()) / (1 + len(null))
        out[ICC_ROW] = f"{icc:+.2f} ({' / '.join(f'{m:.0f}' for m in means)}; 95% [{lo:+.2f}, {hi:+.2f}], p = {p:.2f})"
        d = np.array(b["distances"]["paper"])
        off = ~np.eye(n, dtype=bool)
        same = (lab[:, None] == lab[None, :]) & off
        ratio = d[same].mean() / d[lab[:, None] != lab[None, :]].mean()
    else:
        ratio = None
    prem = [r for r in csv.DictReader(open(os.path.join(tables, "premise.csv"))) if r["dataset"] == name]
    paper = [r for r in prem if r["variant"] == "paper"]
    if paper:
        p = paper[0]
        out["premise, paper distance: Spearman, permutation p"] = \
            f"{float(p['spearman']):+.3f}, p = {float(p['p_value']):.2f} (null 5-95% " \
            f"[{float(p['null_lo']):+.2f}, {float(p['null_hi']):+.2f}])"
    ci = premise_interval(b)
    if ci is not None:
        out[PREMISE_CI_ROW] = f"{ci[2]:+.2f} [{ci[0]:+.2f}, {ci[1]:+.2f}]"
    others = [r for r in prem if r["variant"] != "paper"]
    if others:
        s = [float(r["spearman"]) for r in others]
        low = min(others, key=lambda r: float(r["p_value"]))
        out["premise of the other variants"] = \
            f"{min(s):+.2f} to {max(s):+.2f}; lowest p {float(low['p_value']):.2f} ({low['variant']})"
    if ratio is not None:
        out["within / between-ensemble paper distance"] = f"{ratio:.2f}"
    mse = -np.array([x["holdout_mse"] for x in c])
    fqe = np.array([x["fqe"] for x in c])
    out["Spearman with J of Validation's score / OPE's"] = f"{spearman(mse, J):+.2f} / {spearman(fqe, J):+.2f}"
    cells, marks = {}, {}
    for r in csv.DictReader(open(os.path.join(tables, "regret.csv"))):
        if r["dataset"] == name:
            cells[(r["method"], int(r["T"]))] = (float(r["mean"]), float(r["se"]))
    for line in open(os.path.join(tables, "regret.md")):
        if line.startswith(f"| {name} (N = "):
            parts = [x.strip() for x in line.strip().strip("|").split("|")]
            marks = {T: " ".join(w for w in parts[1 + i].split() if len(w) == 2 and w[0] in "+-" and w[1].isalpha())
                     for i, T in enumerate((5, 10, 20))}

    def triple(m):
        return " / ".join(f"{cells[(m, T)][0]:.1f}" for T in (5, 10, 20) if (m, T) in cells)

    se = max(cells[("boms", T)][1] for T in (5, 10, 20) if ("boms", T) in cells) if cells else 0
    mk = "; ".join(f"T = {T}: {marks[T]}" for T in (5, 10, 20) if marks.get(T))
    out["normalized regret, BOMS (paper) T = 5 / 10 / 20"] = \
        f"{triple('boms')} (+- {se:.1f}{'; ' + mk if mk else ''})"
    out["Random T = 5 / 10 / 20"] = triple("random")
    if ("boms-independent", 20) in cells:  # what the distance adds: the same preset without covariances
        out["BOMS on independent arms T = 5 / 10 / 20"] = triple("boms-independent")
    vo = [cells.get((m, 20), (float("nan"), 0))[0] for m in ("validation", "ope")]
    out["Validation / OPE (one pick each)"] = f"{vo[0]:.1f} / {vo[1]:.1f}"
    success = os.path.join(tables, "success.csv")  # tasks with a success rule (pen, door)
    if os.path.exists(success):
        sr = {(r["method"], int(r["T"])): float(r["mean"]) for r in csv.DictReader(open(success))
              if r["dataset"] == name}
        if sr:
            def pct(m, T):
                return f"{sr[(m, T)]:.1f}" if (m, T) in sr else "-"
            out["success rate (%) of the pick: BOMS T = 5 / 10 / 20; Random T = 20; Validation / OPE; "
                "best candidate / highest"] = \
                f"{pct('boms', 5)} / {pct('boms', 10)} / {pct('boms', 20)}; {pct('random', 20)}; " \
                f"{pct('validation', 20)} / {pct('ope', 20)}; {pct('best', 0)} / {pct('max', 0)}"
    return name, b["built_with"], out


def main():
    args = sys.argv[1:]
    opts = {"--behavior": None, "--tables": "results/banks/tables",
            "--control-tables": "results/banks/mopo-per-candidate/tables", "--names": "v2 bank,control bank",
            "--retest": None, "--influence": None}
    pos = []
    while args:
        a = args.pop(0)
        if a in opts:
            if not args:
                sys.exit(f"{a}: expected a value, found the end of the command line")
            opts[a] = args.pop(0)
        else:
            pos.append(a)
    if len(pos) != 2:
        sys.exit(__doc__)
    behavior = float(opts["--behavior"]) if opts["--behavior"] else None
    a, b = (json.load(open(x))["candidates"] for x in pos)
    other = None
    if opts["--retest"]:  # checked before anything is printed
        other = json.load(open(opts["--retest"]))["candidates"]
        if not same_policies(a, other):
            sys.exit(f"--retest {opts['--retest']}: expected the policies of {pos[0]} in the same order, "
                     f"found {len(other)} candidates whose policy files differ")
    influence = None
    if opts["--influence"]:
        influence = json.load(open(opts["--influence"]))
        if len(influence["candidates"]) != len(a):
            sys.exit(f"--influence {opts['--influence']}: expected the {len(a)} candidates of {pos[0]}, "
                     f"found {len(influence['candidates'])}")
    name, bw, v2 = reading(pos[0], opts["--tables"], behavior)
    _, cbw, control = reading(pos[1], opts["--control-tables"], behavior)
    def what(w):  # the evaluation seeds only where shared (banks of boms 0.2 have per-candidate ones)
        shared = ", evaluation seeds shared" if w.get("evaluation_seeds") == "shared" else ""
        return f"{w.get('policy_method', 'mopo')}, seeds {w.get('policy_seeds', 'per-candidate')}{shared}"
    first, _, second = opts["--names"].partition(",")
    print(f"| reading ({name}) | {first} ({what(bw)}) | {second} ({what(cbw)}) |")
    print("|---|---|---|")
    for k in v2:
        print(f"| {k} | {v2[k]} | {control.get(k, '')} |")
    if same_policies(a, b):
        print(f"| {RETEST_ROW} | {retest(a, b):+.2f} | |")
    if other is not None:
        print(f"| test-retest: Spearman of the true values against {opts['--retest']} (the same policies, "
              f"{len(other[0]['returns'])} other episodes each) | {retest(a, other):+.2f} | |")
    if influence is not None:
        print(f"| {INFLUENCE_ROW} | {influence['between']:.3f} / {influence['noise']:.3f}, "
              f"{influence['model_share']:.2f}; {influence['move']:.3f}; {influence['ess']:.2f} | |")
        if "zero_prev_gap" in influence:
            print(f"| {ZERO_PREV_ROW} | {influence['zero_prev_gap']:.3f} | |")
        if "action_distance" in influence:
            rho, p, lo, hi = action_premise(np.array(influence["action_distance"]),
                                            np.array([np.mean(x["returns"]) for x in a]))
            print(f"| {ACTION_PREMISE_ROW} | {rho:+.3f}, p = {p:.2f} (null 5-95% [{lo:+.2f}, {hi:+.2f}]) | |")


def action_premise(d, j, shuffles=2000, seed=0):
    """Spearman of the policies' action distance d[i][k] with |J_i - J_k| over the pairs, and a one-sided
    permutation p over relabellings of the true values (with the null's 5-95% range), as the bank premise."""
    iu = np.triu_indices(len(j), 1)
    rho = spearman(d[iu], np.abs(j[:, None] - j[None, :])[iu])
    rng = np.random.default_rng(seed)
    null = []
    for _ in range(shuffles):
        q = rng.permutation(j)
        null.append(spearman(d[iu], np.abs(q[:, None] - q[None, :])[iu]))
    null = np.array(null)
    return rho, (1 + np.sum(null >= rho)) / (1 + shuffles), np.percentile(null, 5), np.percentile(null, 95)


def premise_interval(bank, boots=1000, seed=0):
    """The paper distance's premise (Spearman of d(i, k), row i under candidate i's policy, with |J_i - J_k|
    over the ordered pairs, as the tables') recomputed on true values from resampled episodes: each
    candidate's stored returns drawn with replacement, one draw of episode indices for every candidate
    where the bank shares its evaluation seeds (episode k is the same start and noise for all), a draw of
    its own otherwise. Returns the 2.5% and 97.5% points and the median of the resampled premises: how far
    the particular episodes drawn move the premise. Not a confidence interval for the premise of noise-free
    true values: resampling adds episode noise to true values that already hold some, and noise pulls a rank
    correlation toward 0, so on a noisy bank the resampled premises centre below the bank's own. None where
    the bank has no paper distance or a candidate fewer than 2 returns."""
    c = bank["candidates"]
    if "paper" not in bank.get("distances", {}) or any(len(x["returns"]) < 2 for x in c):
        return None
    n = len(c)
    off = ~np.eye(n, dtype=bool)
    rd = average_ranks(np.array(bank["distances"]["paper"], dtype=float)[off])
    lens = {len(x["returns"]) for x in c}
    paired = bank.get("built_with", {}).get("evaluation_seeds") == "shared" and len(lens) == 1
    R = np.array([x["returns"] for x in c], dtype=float) if paired else None
    rng = np.random.default_rng(seed)
    rhos = []
    for _ in range(boots):
        if paired:
            J = R[:, rng.integers(0, R.shape[1], R.shape[1])].mean(axis=1)
        else:
            J = np.array([np.mean(np.asarray(x["returns"], float)[rng.integers(0, len(x["returns"]),
                                                                                len(x["returns"]))]) for x in c])
        gaps = np.abs(J[:, None] - J[None, :])[off]
        rhos.append(np.corrcoef(rd, average_ranks(gaps))[0, 1])
    return np.percentile(rhos, 2.5), np.percentile(rhos, 97.5), float(np.median(rhos))



def same_policies(a, b):
    return [os.path.basename(x["policy"]) for x in a] == [os.path.basename(x["policy"]) for x in b]


def retest(a, b):
    """The same candidates' policies evaluated twice: do their true values replicate?"""
    ja, jb = (np.array([np.mean(x["returns"]) for x in c]) for c in (a, b))
    return spearman(ja, jb)


if __name__ == "__main__":
    main()
