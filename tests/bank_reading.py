#!/usr/bin/python3
"""scripts/bank_reading.py on hand-made banks whose readings are known: two
ensembles of 10 whose true values are 100 and 200 (ICC(1) = 1 up to the
episode noise, within / between distance 1 / 2), Validation's score ordered
as the true values and OPE's against them, and the bank's row found in the
tables by its candidate count and best value, not by its name; the picks'
success rates where the tables hold success.csv; the premise recomputed on
resampled episodes, a single value where every between-ensemble gap exceeds
every within-ensemble one whatever the episodes drawn; and scripts/bank_checks.py
grouping on the same bank (the paper distance is the ensemble indicator plus
one, a distance that is the return gap ranks every set of pairs perfectly, a
distance the bank lacks is refused), and bank_checks.py episodes (the episodes'
spread, each candidate's success rate and its mean by ensemble).

usage: tests/bank_reading.py SOURCE_DIR"""
import json
import os
import subprocess
import sys
import tempfile

import numpy as np


def bank(d, name, offset):
    n = 20
    J = [100 + offset + 100 * (i // 10) + i % 10 * 0.2 for i in range(n)]
    cands = [{"policy": "p.pt", "returns": [j - 1, j, j + 1], "holdout_mse": 1.0 / j, "fqe": -j}
             for j in J]
    dist = [[0 if i == k else (1.0 if i // 10 == k // 10 else 2.0) for k in range(n)] for i in range(n)]
    path = os.path.join(d, name + ".json")
    json.dump({"dataset": "hopper-medium", "candidates": cands, "distances": {"paper": dist},
               "built_with": {"policy_method": "planner", "policy_seeds": "shared"}}, open(path, "w"))
    return path, max(J)


def tables(d, rows, success=False, anova=False):
    """rows: (label, best value, scale of BOMS's regrets); success: a success.csv as pen's and door's tables hold;
    anova: banks.csv with the candidates' analysis of variance (tables of boms 0.3 on)."""
    os.makedirs(d)
    with open(os.path.join(d, "banks.csv"), "w") as f:
        f.write("dataset,n,returns_min,returns_max,best,best_value,best_se,median_value,within_one_se" +
                (",anova_f,anova_p,reliability\n" if anova else "\n"))
        for label, best, _ in rows:
            f.write(f"{label},20,3,3,19,{best:.4f},0.5774,150.0,2" + (",1.2500,0.2,0.2000\n" if anova else "\n"))
    with open(os.path.join(d, "premise.csv"), "w") as f:
        f.write("dataset,variant,spearman,shuffled,null_lo,null_hi,p_value,pairs,nn_gap_ratio,nn_gap_ratio_shuffled\n")
        for label, _, _ in rows:
            f.write(f"{label},paper,0.8000,0.0,-0.1,0.1,0.0005,380,0.1,1.0\n")
    with open(os.path.join(d, "regret.csv"), "w") as f:
        f.write("dataset,method,T,mean,sd,se,trials,failed,clipped,negative_trials,negative_variances\n")
        for label, _, x in rows:
            for T in (5, 10, 20):
                f.write(f"{label},boms,{T},{x * T / 10:.4f},1,0.1,200,0,0,0,0\n{label},random,{T},3.0,1,0.1,200,0,0,0,0\n")
            f.write(f"{label},validation,20,0.0,0,0,200,0,0,0,0\n{label},ope,20,50.0,0,0,200,0,0,0,0\n")
    if success:
        with open(os.path.join(d, "success.csv"), "w") as f:
            f.write("dataset,method,T,mean,sd,trials\n")
            for label, _, x in rows:
                for T in (5, 10, 20):
                    f.write(f"{label},boms,{T},{10 * x + T},1,200\n")
                f.write(f"{label},random,20,7.5,1,200\n{label},validation,20,0.0,0,200\n"
                        f"{label},ope,20,2.0,0,200\n{label},best,0,40.0,0,1\n{label},max,0,44.0,0,1\n")
    with open(os.path.join(d, "regret.md"), "w") as f:
        for label, _, _ in rows:
            f.write(f"| {label} (N = 20) | 0.5 +- 0.1 +R | 1.0 +- 0.1 +R | 2.0 +- 0.1 -V +O |\n")


def main():
    src = sys.argv[1]
    with tempfile.TemporaryDirectory() as d:
        v2, best = bank(d, "v2", 0)
        control, cbest = bank(d, "control", 50)
        tables(os.path.join(d, "t"), [("hopper-medium", best, 1)], success=True, anova=True)
        # The control's tables hold two banks of the dataset; the reading must take the one with its best value.
        tables(os.path.join(d, "c"), [("hopper-medium-other", best, 3), ("hopper-medium-small", cbest, 1)])
        out = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "bank_reading.py"), v2, control,
                              "--behavior", "400", "--tables", os.path.join(d, "t"), "--control-tables",
                              os.path.join(d, "c")], check=True, capture_output=True, text=True).stdout
        # --retest: the same policies in another file (here the control) add a row; other policies are refused
        script = [os.path.join(src, "scripts", "bank_reading.py"), v2, control, "--tables", os.path.join(d, "t"),
                  "--control-tables", os.path.join(d, "c"), "--retest"]
        again = subprocess.run(["/usr/bin/python3"] + script + [control], check=True, capture_output=True,
                               text=True).stdout
        other = json.load(open(control))
        other["candidates"][0]["policy"] = "q.pt"
        json.dump(other, open(os.path.join(d, "other.json"), "w"))
        refused = subprocess.run(["/usr/bin/python3"] + script + [os.path.join(d, "other.json")],
                                 capture_output=True, text=True)
        # --influence: the row from a `boms policies influence` file of the same candidates; another count refused
        n = len(json.load(open(v2))["candidates"])
        js = [np.mean(c["returns"]) for c in json.load(open(v2))["candidates"]]
        inf = {"between": 0.0123, "noise": 0.0456, "model_share": 0.0678, "move": 0.1, "ess": 0.43,
               "zero_prev_gap": 0.0821,
               "candidates": [{"candidate": i} for i in range(n)],
               # the action distance of two policies is their return gap: the premise is +1
               "action_distance": [[abs(x - y) for y in js] for x in js]}
        json.dump(inf, open(os.path.join(d, "inf.json"), "w"))
        script[-1] = "--influence"
        with_inf = subprocess.run(["/usr/bin/python3"] + script + [os.path.join(d, "inf.json")], check=True,
                                  capture_output=True, text=True).stdout
        inf["candidates"].pop()
        json.dump(inf, open(os.path.join(d, "inf.json"), "w"))
        inf_refused = subprocess.run(["/usr/bin/python3"] + script + [os.path.join(d, "inf.json")],
                                     capture_output=True, text=True)
        # bank_checks.py grouping: the paper distance here is the ensemble indicator plus 1 (the indicator's
        # premise, constant within an ensemble and between two); the return gap itself ranks every set of pairs
        g = json.load(open(v2))
        g["distances"]["gap"] = [[abs(x - y) for y in js] for x in js]
        json.dump(g, open(os.path.join(d, "g.json"), "w"))
        grouped = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "bank_checks.py"), "grouping",
                                  "10", os.path.join(d, "g.json"), "--variants", "paper,gap"], check=True,
                                 capture_output=True, text=True).stdout
        for i, c in enumerate(g["candidates"]):  # the first ensemble always succeeds, the second in 1 of 3
            c["successes"] = [1, 1, 1] if i < 10 else [1, 0, 0]
        json.dump(g, open(os.path.join(d, "s.json"), "w"))
        eps = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "bank_checks.py"), "episodes",
                              "10", os.path.join(d, "s.json"), "150"], check=True, capture_output=True,
                             text=True).stdout
        missing = subprocess.run(["/usr/bin/python3", os.path.join(src, "scripts", "bank_checks.py"), "grouping",
                                  "10", os.path.join(d, "g.json"), "--variants", "weights"],
                                 capture_output=True, text=True)
    rows = {line.split("|")[1].strip(): [c.strip() for c in line.split("|")[2:4]] for line in out.splitlines()
            if line.startswith("| ") and not line.startswith("| reading")}
    retest_rows = [line for line in again.splitlines() if line.startswith(f"| test-retest: Spearman of the true "
                                                                           f"values against {control}")]
    want = {
        "true values: best / median / worst, spread": ("201.8 / 150.9 / 100.0 (50% / 38% / 25% of the behavior "
                                                       "policy's 400), spread 50%", "251.8 / 200.9 / 150.0"),
        "ICC(1) of the true value by ensemble (group means; 95% interval, permutation p)":
            ("+1.00 (101 / 201; 95% [+1.00, +1.00], p = 0.00)", "+1.00 (151 / 251; 95% [+1.00, +1.00], p = 0.00)"),
        "within / between-ensemble paper distance": ("0.50", "0.50"),
        # returns j - 1, j, j + 1: sd 1; mean 175.9 (v2) and 225.9 (control): n = 2 (2 / (0.05 mean))^2
        "episode standard deviation; episodes per candidate to show a gap of 5% of the mean return (2 SE)":
            ("1; 0", "1; 0"),
        # every candidate's returns are j - 1, j, j + 1: episode k moves alike in all of them
        "correlation of episode k's returns between two candidates (mean over pairs)": ("+1.00", "+1.00"),
        # both banks name the same policy files (p.pt): their true values, J and J + 50, rank alike
        "test-retest: Spearman of the true values between the two banks (the same policies)": ("+1.00", ""),
        # read from banks.csv where it has the columns (the v2 tables here), empty where not
        "candidates differ beyond episode noise: F, p; reliability of the true values (1 - 1/F)":
            ("F = 1.25, p = 0.200; +0.20", ""),
        "Spearman with J of Validation's score / OPE's": ("+1.00 / -1.00", "+1.00 / -1.00"),
        "premise, paper distance: Spearman, permutation p": ("+0.800, p = 0.00", "+0.800"),
        "normalized regret, BOMS (paper) T = 5 / 10 / 20": ("0.5 / 1.0 / 2.0 (+- 0.1; T = 5: +R; T = 10: +R; "
                                                            "T = 20: -V +O)", "0.5 / 1.0 / 2.0"),
        "Validation / OPE (one pick each)": ("0.0 / 50.0", "0.0 / 50.0"),
        # the v2 tables hold a success table, the control's none: its cell stays empty
        "success rate (%) of the pick: BOMS T = 5 / 10 / 20; Random T = 20; Validation / OPE; best candidate / "
        "highest": ("15.0 / 20.0 / 30.0; 7.5; 0.0 / 2.0; 40.0 / 44.0", ""),
    }
    failures = []
    # Distance 1 within an ensemble, 2 between; gaps within <= 1.8 + 2, between >= 98: every resampling ranks
    # the 180 within pairs below the 200 between ones, so the median and both points are the Spearman of that
    # split.
    split = np.corrcoef(np.r_[np.zeros(180), np.ones(200)], np.arange(380.0))[0, 1]
    ci = rows.get("premise, paper distance, recomputed on resampled episodes: median [2.5%, 97.5%] (how far the "
                  "episodes drawn move it)")
    got = [[float(x) for x in cell.replace("[", " ").replace("]", " ").replace(",", " ").split()]
           for cell in ci] if ci else []
    if len(got) != 2 or any(len(g) != 3 or max(abs(x - split) for x in g) > 0.006 for g in got):
        failures.append(f"resampled premise: expected {split:+.3f} [{split:+.3f}, {split:+.3f}] in both, got {ci}")
    for k, (a, b) in want.items():
        got = rows.get(k)
        if not got or not got[0].startswith(a) or not got[1].startswith(b):
            failures.append(f"{k}: expected '{a}' / '{b}...', got {got}")
    if len(retest_rows) != 1 or "(the same policies, 3 other episodes each) | +1.00 |" not in retest_rows[0]:
        failures.append(f"--retest: expected one row with +1.00, got {retest_rows}")
    if refused.returncode == 0 or "policy files differ" not in refused.stderr or refused.stdout:
        failures.append(f"--retest with other policies: expected a refusal before any output, got "
                        f"{refused.returncode}, {refused.stdout!r}, {refused.stderr!r}")
    inf_rows = [line for line in with_inf.splitlines() if line.startswith("| planner actions at data")]
    if len(inf_rows) != 1 or "| 0.012 / 0.046, 0.07; 0.100; 0.43 |" not in inf_rows[0]:
        failures.append(f"--influence: expected one row '0.012 / 0.046, 0.07; 0.100; 0.43', got {inf_rows}")
    zero_rows = [line for line in with_inf.splitlines() if line.startswith("| planner actions with a previous")]
    if len(zero_rows) != 1 or "| 0.082 |" not in zero_rows[0]:
        failures.append(f"--influence: expected the zero-previous-action row 0.082, got {zero_rows}")
    prem_rows = [line for line in with_inf.splitlines() if line.startswith("| premise of the policies' action")]
    if len(prem_rows) != 1 or "| +1.000, p = 0.00" not in prem_rows[0]:
        failures.append(f"--influence: expected the action premise +1.000, p = 0.00, got {prem_rows}")
    if inf_refused.returncode == 0 or f"expected the {n} candidates" not in inf_refused.stderr:
        failures.append(f"--influence of another set: expected a refusal, got {inf_refused.returncode}, "
                        f"{inf_refused.stderr!r}")
    grow = [[c.strip() for c in line.split("|")[1:-1]] for line in grouped.splitlines() if line.startswith("| g |")]
    # J within an ensemble spans 1.8 and the gaps between two are about 100: the ratio of the mean gaps
    gaps = np.abs(np.subtract.outer(js, js))
    lab = np.arange(len(js)) // 10
    same = (lab[:, None] == lab[None, :]) & ~np.eye(len(js), dtype=bool)
    gap_ratio = gaps[same].mean() / gaps[lab[:, None] != lab[None, :]].mean()
    want_g = [f"{split:+.3f} (p 0.00)", f"0.50; {split:+.2f} (p 0.00) / - / -",
              f"{gap_ratio:.2f}; +1.00 (p 0.00) / +1.00 (p 0.00) / +1.00 (p 0.00)"]
    if len(grow) != 1 or grow[0][1:] != want_g:
        failures.append(f"grouping: expected {want_g}, got {grow}")
    if missing.returncode == 0 or "no distance 'weights'" not in missing.stderr:
        failures.append(f"grouping of a distance the bank lacks: expected a refusal, got {missing.returncode}, "
                        f"{missing.stderr!r}")
    # returns j - 1, j, j + 1 with j = 100..101.8 and 200..201.8: 60 episodes, half below 150, the least 99
    want_e = ("60 episodes of 20 candidates; min 99.0", "50.0% below 150",
              "success rate by candidate: min 33.3%, median 66.7%, max 100.0%; by ensemble of 10: 100.0% / 33.3%")
    if any(w not in eps for w in want_e):
        failures.append(f"episodes: expected {want_e} in {eps!r}")
    for f in failures:
        print("FAIL", f)
    print(f"bank_reading: {len(want) + 10 - len(failures)} of {len(want) + 10} readings as expected")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
