#!/usr/bin/python3
"""The diagnostic commands end to end, and two `policies train` processes
sharing a cache: `boms env rollout --stochastic`
(sampled actions differ from tanh(mean), deterministic runs repeat) and
`boms mopo check` on candidates trained from tests/data/hopper-tiny.hdf5
(counts consistent, one closed-loop replay per episode, JSON and text
agree, clear errors), `boms policies influence` on their planner policies. Usage: diagnostics_cli.py BOMS SOURCE_DIR"""
import json, os, subprocess, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_util import runner, tiny_candidates

boms, root = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp(prefix="boms-diag-cli-")

_run = runner(boms)
def run(*args, rc=0):
    return _run(*args, rc=rc, stderr_too=True)  # error messages are checked too

policy = os.path.join(root, "assets", "behavior", "hopper-medium.pt")
det = json.loads(run("env", "rollout", "hopper", "--policy", policy, "-n", "3", "--json"))
det2 = json.loads(run("env", "rollout", "hopper", "--policy", policy, "-n", "3", "--json"))
sto = json.loads(run("env", "rollout", "hopper", "--policy", policy, "-n", "3", "--json", "--stochastic"))
assert det["returns"] == det2["returns"], (det, det2)  # same seed, deterministic actions: same episodes
assert not det["stochastic"] and sto["stochastic"]
assert sto["returns"] != det["returns"], (sto, det)  # sampled actions change the episodes
assert all(r > 0 for r in det["returns"] + sto["returns"])

data, manifest = tiny_candidates(run, root, tmp)
c = json.loads(run("mopo", "check", "--candidates", manifest, "--index", "0", "--dataset", data, "--policy", policy,
                   "--episodes", "2", "--horizon", "4", "--json"))
assert c["episodes"] == 2 and c["horizon"] == 4
assert len(c["rmse_policy"]) == 12 and len(c["rmse_data"]) == 12  # 11 delta obs + reward
assert c["transitions"] == sum(c["real_lengths"]), c
assert len(c["model_lengths"]) == 2 and all(1 <= m <= r + 100 for m, r in zip(c["model_lengths"], c["real_lengths"]))
assert 0 <= c["caught_terminals"] <= c["real_terminals"] <= 2
assert c["windows_model_fall"] <= c["windows_real_fall"] <= c["windows"]
assert abs(sum(c["real_returns"]) / 2 - c["mean_return"]) < 1e-6 * max(1.0, abs(c["mean_return"]))
if c["from_data_lengths"]:
    assert all(1 <= l <= c["from_data_cap"] for l in c["from_data_lengths"])
    assert len(c["from_data_returns"]) == len(c["from_data_lengths"])
text = run("mopo", "check", "--candidates", manifest, "--index", "0", "--dataset", data, "--policy", policy,
           "--episodes", "2", "--horizon", "4")
assert "mean return %.1f" % c["mean_return"] in text, text
out = run("mopo", "check", "--candidates", manifest, "--index", "5", "--dataset", data, "--policy", policy, rc=2)
assert "--index" in out and "[0, 4)" in out, out
out = run("mopo", "check", "--candidates", manifest, "--dataset", data, rc=2)
assert "--policy FILE or --cache DIR" in out, out

# Two `policies train` processes on one cache, both going forward: each
# candidate's policy is trained exactly once (claims), nothing left behind.
cache = os.path.join(tmp, "cache")
cmd = [boms, "--quiet", "policies", "train", "--candidates", manifest, "--dataset", data, "--profile", "tiny",
       "--cache", cache]
procs = [subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in range(2)]
outs = [p.communicate(timeout=600) for p in procs]
assert all(p.returncode == 0 for p in procs), outs
trained = [[l for l in o.splitlines() if l.startswith("candidate ")] for o, _ in outs]
assert sum(len(t) for t in trained) == 4, trained
assert len(set(trained[0]) & set(trained[1])) == 0, trained
files = sorted(os.listdir(cache))
assert len([f for f in files if f.endswith(".pt")]) == 4 and not [f for f in files if f.endswith(".claim")], files
again = run("policies", "train", "--candidates", manifest, "--dataset", data, "--profile", "tiny", "--cache", cache)
assert "candidate " not in again, again  # all cached: nothing trained
print("policies train x2: trained %d + %d" % (len(trained[0]), len(trained[1])))

# `policies influence` on tiny planner policies of the same candidates: one
# row per candidate, SDs and shares in range, the JSON and the text agree;
# a cache of MOPO policies is refused, naming the candidate.
# (hopper-tiny.hdf5's rows are unrelated transitions, so the states come from
# a small protocol dataset of the same task, whose rows form episodes.)
run("data", "make", "hopper-medium", "--size", "1000", "--data-dir", tmp)
episodes = os.path.join(tmp, "hopper-medium-1000.hdf5")
pcache = os.path.join(tmp, "planner-cache")
pargs = ["--candidates", manifest, "--dataset", episodes, "--profile", "tiny-planner", "--cache", pcache]
run("policies", "train", *pargs, "--batch", "4")
inf_json = os.path.join(tmp, "influence.json")
text = run("policies", "influence", *pargs, "--states", "50", "--out", inf_json)
inf = json.load(open(inf_json))
assert inf["states"] == 50 and inf["draws"] == 2 and inf["population"] == 8, inf
assert [c["candidate"] for c in inf["candidates"]] == [0, 1, 2, 3], inf
assert 0 <= inf["model_share"] <= 1 and 1 / 8 - 1e-9 <= inf["ess"] <= 1 + 1e-9, inf
assert inf["noise"] > 0 and all(c["move"] >= 0 and c["prior_gap"] > 0 for c in inf["candidates"]), inf
assert "policies influence" in inf["command"] and "--states 50" in inf["command"], inf["command"]
assert "model share %.3f" % inf["model_share"] in text, text
out = run("policies", "influence", "--candidates", manifest, "--dataset", episodes, "--profile", "tiny", "--cache",
          cache, rc=2)
assert "a planner" in out and "candidate 0" in out, out
out = run("policies", "influence", *pargs[:2], "--dataset", data, *pargs[4:], rc=2)
assert "rows that continue an episode" in out, out
out = run("policies", "influence", *pargs[:-1], os.path.join(tmp, "empty-cache"), rc=2)
assert "at least two candidates" in out and "found 0" in out, out
print("policies influence: model share %.3f, move %.4f, ess %.3f" % (inf["model_share"], inf["move"], inf["ess"]))

# `mopo curves --state`: a run of 2 epochs, then the same run extended to 3
# resumes from the checkpoint: the CSV keeps epochs 1-2 and appends epoch 3.
state, curve = os.path.join(tmp, "curve-state"), os.path.join(tmp, "curve.csv")
args = ["mopo", "curves", "--candidates", manifest, "--dataset", data, "--indices", "0,1", "--seeds", "0",
        "--profile", "tiny", "--eval-every", "1", "--eval-episodes", "1", "--state", state, "--out", curve]
run(*(args + ["--epochs", "2"]))
first = open(curve).read().splitlines()
assert [l.split(",")[2] for l in first[1:]] == ["1", "1", "2", "2"], first
run(*(args + ["--epochs", "3"]))
second = open(curve).read().splitlines()
assert second[:5] == first, (first, second)
assert [l.split(",")[2] for l in second[5:]] == ["3", "3"], second
# A damaged curve file is refused with its line named, not resumed over.
with open(curve, "a") as f:
    f.write("garbage line\n")
out = run(*(args + ["--epochs", "3"]), rc=2)
assert "curve.csv:8" in out and "a curve row" in out, out
print("mopo curves --state: resumed after epoch 2, %d rows" % (len(second) - 1))
print("diagnostics CLI: rollout returns det %s sto %s; check: %d transitions, falls %d/%d, model lengths %s vs %s" % (
    det["returns"], sto["returns"], c["transitions"], c["caught_terminals"], c["real_terminals"],
    c["model_lengths"], c["real_lengths"]))
