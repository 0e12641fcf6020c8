#!/bin/sh
# Choosing the `tuned` preset on held-out trial seeds (issue "Benchmark banks"):
# every [select] variant in configs/select-tuning/ replayed on the committed
# banks of BANK_DIR (default results/banks/mopo-per-candidate, the control
# banks; results/banks for the v2 banks) with trial seeds from --seed 1000
# (the reported tables use --seed 0), 200 trials, T = 20, K = 5 (K=20 in the
# environment for the pen banks, as their tables use), the paper distance. Writes per-variant tables and a summary (mean normalized regret
# over the banks at T = 5, 10, 20) to OUT (default BANK_DIR/tuning).
# AGAINST_TUNED=1 also replays the tuned preset on the same trial seeds and
# marks each variant's cells +T / -T where it is ahead of / behind `tuned`
# beyond 2 standard errors of the paired difference; the summary then counts,
# per variant, the banks where it is ahead / behind at T = 20 (the test of
# dropping or changing a part of the preset).
# usage: [JOBS=N] [K=5] [SUMMARY_ONLY=1] [AGAINST_TUNED=1] scripts/tune_select.sh [BOMS] [OUT] [BANK_DIR]
set -eu
BOMS=${1:-build/bin/boms}
DIR=${3:-results/banks/mopo-per-candidate}
OUT=${2:-$DIR/tuning}
BANKS=$(ls "$DIR"/*.json)
mkdir -p "$OUT"
METHODS=boms-custom,random
[ "${AGAINST_TUNED:-0}" = 1 ] && METHODS=boms-tuned,boms-custom,random
# One replay per variant; JOBS of them at a time (default 1; the variants are
# independent, so JOBS=2 halves the wall time on two free cores).
# SUMMARY_ONLY=1 skips the replays and only rewrites the summary from OUT.
[ "${SUMMARY_ONLY:-0}" = 1 ] || ls configs/select-tuning/*.toml | xargs -P "${JOBS:-1}" -I{} sh -c '
  v=$(basename "$1" .toml)
  "$2" --seed 1000 bench --bank $4 --methods $6 --select "$1" --trials 200 --T 20 --K "$5" \
    --kernel paper --out "$3/$v" > /dev/null
  rm -f "$3/$v/premise.md" "$3/$v/premise.csv" "$3/$v/curves.csv" "$3/$v/rewards.md" "$3/$v/rewards.csv" \
    "$3/$v/banks.md" "$3/$v/banks.csv"
' sh {} "$BOMS" "$OUT" "$BANKS" "${K:-5}" "$METHODS"
/usr/bin/python3 - "$OUT" <<'PY'
import csv, os, sys
out = sys.argv[1]
rows, banks, against = {}, set(), {}
for v in sorted(os.listdir(out)):
    p = os.path.join(out, v, "regret.csv")
    if not os.path.exists(p):
        continue
    md = open(os.path.join(out, v, "regret.md")).read().splitlines()
    head = [x.strip() for x in next((l for l in md if l.startswith("| dataset |")), "").strip("|").split("|")]
    col = f"BOMS ({v}) T = 20"
    if any("T: BOMS (tuned" in l for l in md) and col in head:  # AGAINST_TUNED=1: count the +T / -T banks
        i = head.index(col)
        cells = [[x.strip() for x in l.strip().strip("|").split("|")][i] for l in md if "(N = " in l]
        against[v] = (sum("+T" in c.split() for c in cells), sum("-T" in c.split() for c in cells))
    for r in csv.DictReader(open(p)):
        if r["method"] == "boms-tuned":
            continue
        m = v if r["method"] == "boms-custom" else "random"
        rows.setdefault(m, {}).setdefault(int(r["T"]), {})[r["dataset"]] = float(r["mean"])
        banks.add(r["dataset"])
vs = " ahead of / behind tuned at T = 20 (banks) |" if against else ""
lines = ["| variant | T = 5 | T = 10 | T = 20 | banks |" + vs, "|---|---|---|---|---|" + ("---|" if vs else "")]
with open(os.path.join(out, "summary.csv"), "w") as f:
    f.write("variant,T,mean_normalized_regret,banks\n")
    for m in sorted(rows, key=lambda m: (m == "random", sum(rows[m][20].values()) / len(rows[m][20]))):
        cells = []
        for T in (5, 10, 20):
            mean = sum(rows[m][T].values()) / len(rows[m][T])
            f.write(f"{m},{T},{mean:.2f},{len(rows[m][T])}\n")
            cells.append(f"{mean:.1f}")
        ab = (" %d / %d |" % against[m] if m in against else " |") if against else ""
        lines.append(f"| {m} | " + " | ".join(cells) + f" | {len(rows[m][20])} |" + ab)
open(os.path.join(out, "summary.md"), "w").write("\n".join(lines) + "\n")
print("\n".join(lines))
PY
