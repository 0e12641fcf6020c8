#!/usr/bin/python3
"""End-to-end `boms select` on model distances: candidates from
`boms dynamics train` on tests/data/hopper-tiny.hdf5, a session from their
manifest (rows from the models and each candidate's MOPO policy, tiny
profile), next --policy, tells, duplicate refusal, status/best --json, and a
reopen that gives the same state. Usage: select_cli.py BOMS SOURCE_DIR"""
import json, os, sys, tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from cli_util import runner, tiny_candidates

boms, root = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp(prefix="boms-select-cli-")

run = runner(boms)

data, manifest = tiny_candidates(run, root, tmp)
assert len(json.load(open(manifest))["candidates"]) == 4
s = os.path.join(tmp, "session")
run("select", "init", s, "--candidates", manifest, "--profile", "tiny", "--seed", "5")
first = json.loads(run("select", "next", s, "--policy", "--json"))
assert os.path.exists(first["policy"]), first
assert json.loads(run("select", "next", s, "--json"))["candidate"] == first["candidate"]  # stable
told = []
for k in range(3):
    c = json.loads(run("select", "next", s, "--json"))["candidate"]
    out = json.loads(run("select", "tell", s, "--candidate", str(c), "--returns", "%d,%d" % (10 + k, 12 + k),
                         "--transitions", "200", "--json"))
    assert out["recorded"] and out["candidate"] == c
    told.append(c)
run("select", "tell", s, "--candidate", str(told[-1]), "--returns", "12,14", "--transitions", "200", rc=3)
st = json.loads(run("select", "status", s, "--json"))
assert st["tells"] == 3 and st["episodes"] == 6 and st["transitions"] == 600, st
assert len(st["posterior"]) == 4
rows = [l for l in open(os.path.join(s, "journal.jsonl")) if '"type":"tell"' in l]
assert any('"row":' in l for l in rows)  # rows computed from the models were journaled
best = json.loads(run("select", "best", s, "--json"))
assert best["candidate"] in told and best["observed_mean"] == max(11.0, 12.0, 13.0), best
assert json.loads(run("select", "status", s, "--json")) == st  # reopening gives the same state
# preset tuned takes its validation covariate from the manifest: minus each
# candidate's holdout MSE, kept in the init record.
st = os.path.join(tmp, "session-tuned")
run("select", "init", st, "--candidates", manifest, "--profile", "tiny", "--preset", "tuned", "--seed", "5")
init = json.loads(open(os.path.join(st, "journal.jsonl")).readline())
mses = [c["holdout_mse"] for c in json.load(open(manifest))["candidates"]]
assert init["scores"] == [-m for m in mses], (init["scores"], mses)
assert "holdout MSE" in init["provenance"]["scores_source"], init["provenance"]
c = json.loads(run("select", "next", st, "--json"))["candidate"]
run("select", "tell", st, "--candidate", str(c), "--returns", "10,12", "--transitions", "200")
print("select CLI on model distances: %d candidates, told %s, best %d" % (4, told, best["candidate"]))
