#!/usr/bin/python3
"""Our replayed regrets next to the paper's Table 2 (normalized regret).

usage: scripts/paper_table.py [TABLES_DIR]           (default results/banks/mopo-per-candidate/tables)
       scripts/paper_table.py --alpha [TABLES_DIR]   (Table 5: alpha = 10 / 1 / 0.1)

Reads TABLES_DIR/regret.csv (written by scripts/bank_tables.sh) and prints one
markdown row per bank: BOMS with the paper preset at T = 5 / 10 / 20, tuned
BOMS and Random at T = 20, Validation and OPE, then the paper's BOMS at
T = 5 / 10 / 20, its Validation ("MOPO" column) and its OPE for the same
dataset (the paper: N = 150 candidates, 10^6 transitions, 10 trials). Then
the count of banks where BOMS is ahead of Validation, OPE and Random at T = 20.
Where TABLES_DIR/success.csv exists (banks of pen or door), the same picks'
success rates (%), next to the paper's door success row.

With --premise DIR...: for each tables folder, the banks whose paper-distance
premise has a permutation p < 0.05, and the (variant, bank) pairs that do
(premise.csv). With --variant DIR...: for each folder of
scripts/select_variants.sh, the banks where the variant's BOMS row is ahead
of / behind the paper preset at T = 20 (+B / -B in regret.md).

With --claims [TABLES_DIR [ADROIT_TABLES [DOOR_TABLES]]] [--unscored DIR] (defaults
results/banks/tables, results/banks/adroit/tables and
results/banks/metaworld/tables, the v2 banks): the paper's claims, each with
the paper's number and ours on the banks present, stated met, not met, or
open (too few banks to decide either way):
  1. BOMS ahead of Random at T = 5 and at T = 10 on at least 7 of 9;
  2. BOMS ahead of Validation, OPE and Random at T = 20 on at least 7 of 9;
  3. the mean of BOMS's normalized regret at T = 20 over the nine at most
     15.7 (the mean of the paper's Table 2 BOMS T = 20 column);
  4. the one-step distance ahead of l = 5 and l = 20 at T = 20 (its rollout
     length figure), 7 of 9;
  5. alpha = 1 not behind alpha = 0.1 or 10 at T = 20 (its Table 5: the
     influence "is not significant"), 7 of 9;
  6. the model-induced distance ahead of the weight, model-based, model-free
     and uniform-policy distances at T = 20 (its ablation figure: "across
     almost all tasks"), 7 of 9;
  7. pen: BOMS ahead of Validation and OPE at T = 20 on the three pen banks;
  8. door: the success rate of BOMS's pick at T = 20 (the paper: 16.3%,
     Validation and OPE 0%) above Validation's and OPE's by 2 standard errors.
--unscored DIR: a folder of MuJoCo bank files that are built but cannot be
scored (every candidate's true value <= 0: the paper's normalized regret is
undefined and boms bench refuses them); each counts as built and not holding
the 7-of-9 claims, and makes the mean-regret claim undefined.
"Ahead" is the tables' paired mark (+R, +V, +O; +P / -P in a kernel-VARIANT
table: the variant against the paper distance; beyond 2 standard errors).

With --alpha: BOMS (paper preset) at T = 20 with alpha = 10, 1 and 0.1 (the
kernel-paper-alpha10 and kernel-paper-alpha0.1 folders of TABLES_DIR) next to
the paper's Table 5 at T = 20, and the alpha with the lowest regret on each.
"""
import csv
import glob
import json
import os
import sys

# The paper's Table 2 (tab:mopo_regrets): (T = 5, T = 10, T = 20, Validation, OPE).
PAPER = {
    "walker2d-medium": ("2.6", "2.2", "1.9", "99.9", "7.5"),
    "walker2d-medium-replay": ("69.9", "44.0", "16.9", "77.1", "94.3"),
    "walker2d-medium-expert": ("91.8", "86.2", "74.3", "99.9", "19.4"),
    "hopper-medium": ("27.0", "20.6", "20.4", "66.0", "78.4"),
    "hopper-medium-replay": ("5.5", "5.1", "5.2", "3.1", "59.3"),
    "hopper-medium-expert": ("40.8", "31.4", "13.1", "27.6", "59.9"),
    "halfcheetah-medium": ("2.9", "2.7", "2.4", "6.0", "36.8"),
    "halfcheetah-medium-replay": ("6.2", "5.9", "5.8", "9.6", "6.9"),
    "halfcheetah-medium-expert": ("3.0", "1.6", "1.4", "29.6", "17.2"),
    # Adroit pen (the same table, its pen rows; K = 20 episodes there)
    "pen-cloned": ("66.5", "62.0", "52.5", "62.0", "74.0"),
    "pen-mixed": ("21.8", "15.3", "10.9", "40.9", "61.7"),
    "pen-expert": ("36.3", "30.4", "16.1", "18.6", "64.9"),
    # Meta-World door-open (tab:door_open_regrets, its regret row; "MOPO" column as Validation)
    "door-medium-expert": ("57.7", "51.5", "39.6", "66.7", "86.4"),
}

# The paper's door table's success-rate row (%): (T = 5, T = 10, T = 20, MOPO, OPE).
PAPER_SUCCESS = {"door-medium-expert": ("1.3", "6.5", "16.3", "0.0", "0.0")}

# The paper's Table 5 (tab:rescale_reward), BOMS at T = 20 for alpha = 10, 1, 0.1.
PAPER_ALPHA = {
    "walker2d-medium": ("2.0", "1.9", "8.6"),
    "walker2d-medium-replay": ("38.4", "17.0", "17.2"),
    "walker2d-medium-expert": ("40.4", "74.3", "73.1"),
    "hopper-medium": ("18.5", "20.4", "16.7"),
    "hopper-medium-replay": ("5.5", "5.2", "3.9"),
    "hopper-medium-expert": ("22.1", "13.1", "40.3"),
    "halfcheetah-medium": ("2.6", "2.4", "1.9"),
    "halfcheetah-medium-replay": ("6.0", "5.8", "6.7"),
    "halfcheetah-medium-expert": ("5.8", "1.4", "8.3"),
}


def paper_key(label):
    best = ""
    for k in PAPER:
        if (label == k or label.startswith(k + "-")) and len(k) > len(best):
            rest = label[len(k):]
            if k.endswith("medium") and rest.startswith(("-replay", "-expert")):
                continue
            best = k
    return best


def read_marks(path):
    """(dataset, column header) -> the cell's marks ("+R", "-V", ...) from regret.md."""
    marks, head = {}, None
    for line in open(path):
        if not line.startswith("| "):
            continue
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if cells[0] == "dataset":
            head = cells
            continue
        if head is None or cells[0].startswith("mean over"):
            continue
        name = cells[0].split(" (N = ")[0]
        for h, c in zip(head[1:], cells[1:]):
            marks[(name, h)] = {w for w in c.split() if len(w) == 2 and w[0] in "+-" and w[1].isalpha()}
    return marks


def read_means(path, method, T):
    out, order = {}, []
    for r in csv.DictReader(open(path)):
        if r["method"] == method and int(r["T"]) == T:
            out[r["dataset"]] = float(r["mean"])
            order.append(r["dataset"])
    return out, order


def alpha_table(d):
    cols = [("10", "kernel-paper-alpha10"), ("1", ""), ("0.1", "kernel-paper-alpha0.1")]
    ours, order = {}, []
    for a, sub in cols:
        ours[a], o = read_means(os.path.join(d, sub, "regret.csv"), "boms", 20)
        order = order or o
    print("| bank | alpha = 10 / 1 / 0.1, T = 20 | best alpha | paper: alpha = 10 / 1 / 0.1 | paper: best |")
    print("|---|---|---|---|---|")
    for b in order:
        v = [ours[a][b] for a, _ in cols]
        p = PAPER_ALPHA.get(paper_key(b))
        def best(vals):  # at the printed precision; ties named together
            r = [round(x, 1) for x in vals]
            return " = ".join(cols[k][0] for k in range(3) if r[k] == min(r))
        print(f"| {b} | {' / '.join(f'{x:.1f}' for x in v)} | {best(v)} "
              f"| {' / '.join(p) if p else ''} | {best([float(x) for x in p]) if p else ''} |")


def premise_counts(dirs):
    for d in dirs:
        rows = list(csv.DictReader(open(os.path.join(d, "premise.csv"))))
        paper = [r for r in rows if r["variant"] == "paper"]
        sig = [r["dataset"] for r in paper if float(r["p_value"]) < 0.05]
        pairs = sum(float(r["p_value"]) < 0.05 for r in rows)
        print(f"{d}: paper distance p < 0.05 on {len(sig)} of {len(paper)} banks {sig}; "
              f"any variant: {pairs} of {len(rows)} (variant, bank) pairs")


def variant_counts(dirs):
    for d in dirs:
        marks = read_marks(os.path.join(d, "regret.md"))
        cols = {h for (_, h) in marks if h.startswith("BOMS (") and h.endswith("T = 20")}
        banks = sorted({b for (b, _) in marks})
        for c in sorted(cols):
            ahead = sum("+B" in marks[(b, c)] for b in banks)
            behind = sum("-B" in marks[(b, c)] for b in banks)
            print(f"{d}: {c}: ahead of the paper preset on {ahead}, behind on {behind}, of {len(banks)} banks")


MUJOCO = [k for k in PAPER if k.split("-")[0] in ("walker2d", "hopper", "halfcheetah")]


def count_claim(name, ok, seen, need=7, total=9, unscored=0):
    """A claim 'at least NEED of TOTAL banks': met, not met or open on the banks seen. An unscored bank
    (unscored_banks) is built but cannot hold the claim: it counts as seen and not met."""
    good, seen = sum(ok), seen + unscored
    if good >= need:
        state = "met"
    elif good + (total - seen) < need:
        state = "not met"
    else:
        state = f"open ({total - seen} of {total} banks not built)"
    extra = f" ({unscored} unscored)" if unscored else ""
    print(f"| {name} | at least {need} of {total} | {good} of {seen} built{extra} | {state} |")


def unscored_banks(d, scored):
    """MuJoCo banks in folder D (--unscored; None: none): built, but every candidate's true value is
    <= 0, so the paper's normalized regret (100 = a return of 0) is undefined and boms bench refuses
    them. {paper key: best true value}, without banks in SCORED."""
    out = {}
    for path in sorted(glob.glob(os.path.join(d, "*.json")) if d else []):
        try:
            bank = json.load(open(path))
            key = paper_key(bank["dataset"])
            best = max(sum(c["returns"]) / len(c["returns"]) for c in bank["candidates"])
        except (ValueError, KeyError, TypeError, ZeroDivisionError) as e:
            sys.exit(f"{path}: expected a bank file (dataset, candidates with their returns), found "
                     f"{type(e).__name__}: {e}")
        if best > 0:
            sys.exit(f"{path}: expected an unscored bank (every candidate's true value <= 0), found a best "
                     f"true value of {best:.1f}: its bank can be scored, so it belongs with the tables' banks")
        if key in MUJOCO and key not in scored:
            out[key] = best
    return out


def variant_marks(d, variant, banks):
    """bank -> the marks of the variant's BOMS T = 20 cell (its +P / -P against the paper distance), for
    the banks whose kernel-VARIANT table holds them; {} where the folder is missing."""
    path = os.path.join(d, f"kernel-{variant}", "regret.md")
    if not os.path.exists(path):
        return {}
    marks = read_marks(path)
    return {b: marks[(label, "BOMS T = 20")] for b, label in banks.items() if (label, "BOMS T = 20") in marks}


def variant_claim(d, banks, name, variants, ok, lost=()):
    """A claim about the paper distance against kernel variants at T = 20, 'at least 7 of 9': a bank
    counts where it holds every variant's table and ok(marks of each variant) holds for all of them."""
    per = [variant_marks(d, v, banks) for v in variants]
    seen = [b for b in banks if all(b in m for m in per)]
    count_claim(name, [all(ok(m[b]) for m in per) for b in seen], len(seen), unscored=len(lost))
    ahead = sum(all("-P" in m[b] for m in per) for b in seen)
    behind = sum(any("+P" in m[b] for m in per) for b in seen)
    return f"{name}: the paper distance ahead of all of {', '.join(variants)} on {ahead}, behind one on {behind}"


def pen_claim(d):
    """Pen (the paper's Table 2, its pen rows): BOMS ahead of Validation and OPE at T = 20 on the three
    pen datasets (the paper: 3 of 3)."""
    path = os.path.join(d, "regret.md") if d else ""
    marks = read_marks(path) if path and os.path.exists(path) else {}
    pens = sorted({b for (b, _) in marks if paper_key(b).startswith("pen-")})
    count_claim("pen: BOMS ahead of Validation and OPE at T = 20",
                [{"+V", "+O"} <= marks[(b, "BOMS T = 20")] for b in pens], len(pens), need=3, total=3)


def door_claim(d):
    """Door: the success rate of BOMS's pick at T = 20 against the paper's 16.3% (its door table, where
    Validation ("MOPO") and OPE pick 0%): met where ours is above Validation's and OPE's by more than 2
    standard errors (their picks are fixed: no spread)."""
    path = os.path.join(d, "success.csv") if d else ""
    paper = PAPER_SUCCESS["door-medium-expert"]
    rows = [r for r in csv.DictReader(open(path))] if path and os.path.exists(path) else []
    cell = {(r["method"], int(r["T"])): r for r in rows if paper_key(r["dataset"]) == "door-medium-expert"}
    if ("boms", 20) not in cell:
        print(f"| door: success rate of BOMS's pick at T = 20 | {paper[2]}% (Validation {paper[3]}%, OPE "
              f"{paper[4]}%) | no door bank | open (1 of 1 banks not built) |")
        return
    b = cell[("boms", 20)]
    mean, se = float(b["mean"]), float(b["sd"]) / max(1, int(b["trials"])) ** 0.5
    others = {m: float(cell[(m, 20)]["mean"]) for m in ("validation", "ope") if (m, 20) in cell}
    if len(others) < 2:  # the comparison needs both one-shot picks
        state = "open (Validation or OPE missing from the door bank's success table)"
    else:
        state = "met" if mean - 2 * se > max(others.values()) else "not met"
    print(f"| door: success rate of BOMS's pick at T = 20 | {paper[2]}% (Validation {paper[3]}%, OPE "
          f"{paper[4]}%) | {mean:.1f}% +- {se:.1f} (Validation {others.get('validation', float('nan')):.1f}%, "
          f"OPE {others.get('ope', float('nan')):.1f}%) | {state} |")


def independent_note(d, label):
    """Not a claim of the paper (it runs no such arm): the paper preset against the same preset on
    independent arms (boms-independent, no covariance between candidates), from the +B / -B marks of
    the independent arms' cells at T = 5, 10, 20: where the paper distance helps selection, and where
    it hurts."""
    path = os.path.join(d, "regret.md") if d else ""
    if not path or not os.path.exists(path):
        return None
    marks = read_marks(path)
    banks = sorted({b for (b, h) in marks if h.startswith("BOMS (independent arms)")})
    if not banks:
        return None
    parts = []
    for T in (5, 10, 20):
        col = f"BOMS (independent arms) T = {T}"
        helps = sum("-B" in marks.get((b, col), set()) for b in banks)
        hurts = sum("+B" in marks.get((b, col), set()) for b in banks)
        parts.append(f"T = {T}: ahead on {helps}, behind on {hurts}")
    return f"{label}: the paper distance against independent arms (paired, of {len(banks)} banks): " + \
        "; ".join(parts)


def noise_note(d, label):
    """Not a claim: the banks of D whose candidates do not differ beyond episode noise (banks.csv: the one-way
    analysis of variance of the stored returns by candidate, p >= 0.05). On such a bank no method can rank
    the candidates, so a claim that fails there says the bank cannot test it."""
    path = os.path.join(d, "banks.csv") if d else ""
    if not path or not os.path.exists(path):
        return None
    rows = [r for r in csv.DictReader(open(path)) if r.get("anova_p")]
    if not rows:
        return None
    flat = [r["dataset"] for r in rows if float(r["anova_p"]) >= 0.05]
    return (f"{label}: candidates not distinguishable from episode noise (analysis of variance p >= 0.05) on "
            f"{len(flat)} of {len(rows)} banks" + (f" ({', '.join(flat)})" if flat else ""))


def claims(d, adroit=None, door=None, unscored=None):
    cells, marks = {}, read_marks(os.path.join(d, "regret.md"))
    for r in csv.DictReader(open(os.path.join(d, "regret.csv"))):
        cells[(paper_key(r["dataset"]), r["method"], int(r["T"]))] = float(r["mean"])
    banks = {}
    for (b, _h) in marks:
        k = paper_key(b)
        if k in MUJOCO:
            banks[k] = b
    print("| claim (paper) | paper | ours | state |")
    print("|---|---|---|---|")
    m = lambda b, col: marks.get((banks[b], col), set())
    lost = unscored_banks(unscored, banks)
    count_claim("BOMS ahead of Random at T = 5 and T = 10",
                ["+R" in m(b, "BOMS T = 5") and "+R" in m(b, "BOMS T = 10") for b in banks], len(banks),
                unscored=len(lost))
    count_claim("BOMS ahead of Validation, OPE and Random at T = 20",
                [{"+R", "+V", "+O"} <= m(b, "BOMS T = 20") for b in banks], len(banks), unscored=len(lost))
    paper_mean = sum(float(PAPER[k][2]) for k in MUJOCO) / len(MUJOCO)
    ours = [cells[(b, "boms", 20)] for b in banks if (b, "boms", 20) in cells]
    mean = sum(ours) / len(ours) if ours else float("nan")
    state = ("met" if mean <= 15.7 else "not met") if len(ours) == len(MUJOCO) else \
        f"undefined ({len(lost)} bank(s) unscored)" if lost else \
        f"open ({len(MUJOCO) - len(ours)} of {len(MUJOCO)} banks not built)"
    print(f"| mean normalized regret of BOMS at T = 20 | <= 15.7 (Table 2: {paper_mean:.1f}) "
          f"| {mean:.1f} over {len(ours)} bank(s) | {state} |")
    notes = [
        # Its Figure 3 (rollout length): l = 1 has the best regret, l = 5 and 20 progress more slowly.
        variant_claim(d, banks, "one-step distance ahead of l = 5 and l = 20 at T = 20", ["paper-l5", "paper-l20"],
                      lambda mk: "-P" in mk, lost),
        # Its Table 5: alpha changes the picks, "though the influence is not significant"; alpha = 1 is good.
        variant_claim(d, banks, "alpha = 1 not behind alpha = 0.1 or 10 at T = 20",
                      ["paper-alpha0.1", "paper-alpha10"], lambda mk: "+P" not in mk, lost),
        # Its Figure 2: the model-induced distance has better regret than the four heuristics "across
        # almost all tasks".
        variant_claim(d, banks, "model-induced distance ahead of weights and fixed-policy distances at T = 20",
                      ["weights", "fixed-model-based", "fixed-model-free", "fixed-uniform"], lambda mk: "-P" in mk,
                      lost),
    ]
    notes += [n for n in (independent_note(d, "MuJoCo"), independent_note(adroit, "pen"),
                          independent_note(door, "door"), noise_note(d, "MuJoCo"), noise_note(adroit, "pen"),
                          noise_note(door, "door")) if n]
    pen_claim(adroit)
    door_claim(door)
    print(f"\nBanks read ({len(banks)} of {len(MUJOCO)}): {', '.join(banks.values()) or 'none'}")
    for k, best in lost.items():
        print(f"- {k}: built, unscored (every candidate's true value <= 0, best {best:.1f}: the paper's "
              "normalized regret is undefined); it counts as not holding the claims it cannot be read on")
    for n in notes:
        print(f"- {n}")


def main():
    args = sys.argv[1:]
    if args and args[0] == "--claims":
        rest, unscored = args[1:], None
        if "--unscored" in rest:
            i = rest.index("--unscored")
            if i + 1 >= len(rest):
                sys.exit("paper_table.py --claims: --unscored expects a folder of bank files, found nothing")
            unscored = rest[i + 1]
            if not os.path.isdir(unscored):
                sys.exit(f"paper_table.py --claims --unscored: expected a folder of bank files, found {unscored!r}")
            rest = rest[:i] + rest[i + 2:]
        rest += [None] * 3
        return claims(rest[0] or "results/banks/tables", rest[1] or "results/banks/adroit/tables",
                      rest[2] or "results/banks/metaworld/tables", unscored)
    if args and args[0] == "--premise":
        return premise_counts(args[1:])
    if args and args[0] == "--variant":
        return variant_counts(args[1:])
    if args and args[0] == "--alpha":
        return alpha_table(args[1] if len(args) > 1 else "results/banks/mopo-per-candidate/tables")
    d = args[0] if args else "results/banks/mopo-per-candidate/tables"
    cells = {}
    order = []
    for r in csv.DictReader(open(os.path.join(d, "regret.csv"))):
        if r["dataset"] not in order:
            order.append(r["dataset"])
        cells[(r["dataset"], r["method"], int(r["T"]))] = float(r["mean"])
    marks = read_marks(os.path.join(d, "regret.md"))
    print("| bank | BOMS T = 5 / 10 / 20 | tuned T = 20 | authors T = 20 | Random T = 20 | Validation | OPE "
          "| paper: BOMS T = 5 / 10 / 20 | paper: Validation | paper: OPE |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    ahead = {"boms": 0, "boms-tuned": 0, "boms-authors": 0}
    paired = {"boms": 0, "boms-tuned": 0, "boms-authors": 0}
    label = {"boms": "BOMS", "boms-tuned": "BOMS (tuned)", "boms-authors": "BOMS (authors)"}
    beats_random = {5: 0, 10: 0}
    for b in order:
        g = lambda m, T: cells.get((b, m, T), float("nan"))
        p = PAPER.get(paper_key(b), ("",) * 5)
        print(f"| {b} | {g('boms', 5):.1f} / {g('boms', 10):.1f} / {g('boms', 20):.1f} | {g('boms-tuned', 20):.1f} "
              f"| {g('boms-authors', 20):.1f} | {g('random', 20):.1f} | {g('validation', 20):.1f} | {g('ope', 20):.1f} "
              f"| {' / '.join(p[:3])} | {p[3]} | {p[4]} |")
        for m in ahead:
            others = [g(o, 20) for o in ("random", "validation", "ope")]
            ahead[m] += all(g(m, 20) < x for x in others)
            paired[m] += {"+R", "+V", "+O"} <= marks.get((b, f"{label[m]} T = 20"), set())
        for T in beats_random:
            beats_random[T] += "+R" in marks.get((b, f"BOMS T = {T}"), set())
    n = len(order)
    print(f"\nAhead of Validation, OPE and Random at T = 20, each by more than 2 standard errors of the paired "
          f"difference: BOMS on {paired['boms']} of {n} banks, tuned on {paired['boms-tuned']}, authors on "
          f"{paired['boms-authors']} (by the means alone: {ahead['boms']}, {ahead['boms-tuned']}, "
          f"{ahead['boms-authors']}). BOMS ahead of Random by 2 standard errors at T = 5: {beats_random[5]} of {n}, "
          f"at T = 10: {beats_random[10]} of {n}.")
    success = os.path.join(d, "success.csv")
    if os.path.exists(success):
        sc = {}
        for r in csv.DictReader(open(success)):
            sc[(r["dataset"], r["method"], int(r["T"]))] = float(r["mean"])
        print("\nSuccess rate (%) of the pick:\n")
        print("| bank | BOMS T = 5 / 10 / 20 | tuned T = 20 | Random T = 20 | Validation | OPE | best candidate | max "
              "| paper: BOMS T = 5 / 10 / 20 | paper: MOPO | paper: OPE |")
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for b in dict.fromkeys(k[0] for k in sc):
            g = lambda m, T: sc.get((b, m, T), float("nan"))
            p = PAPER_SUCCESS.get(paper_key(b), ("",) * 5)
            print(f"| {b} | {g('boms', 5):.1f} / {g('boms', 10):.1f} / {g('boms', 20):.1f} | {g('boms-tuned', 20):.1f} "
                  f"| {g('random', 20):.1f} | {g('validation', 20):.1f} | {g('ope', 20):.1f} | {g('best', 0):.1f} "
                  f"| {g('max', 0):.1f} | {' / '.join(p[:3])} | {p[3]} | {p[4]} |")


if __name__ == "__main__":
    main()
