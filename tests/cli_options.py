#!/usr/bin/python3
"""Global options work before and after the subcommand, with the same effect.
Usage: cli_options.py BOMS_BINARY SOURCE_DIR"""
import sys

from cli_util import runner

run = runner(sys.argv[1])
before = run("--seed", "3", "env", "rollout", "hopper", "--episodes", "2")
after = run("env", "rollout", "hopper", "--episodes", "2", "--seed", "3")
other = run("--seed", "4", "env", "rollout", "hopper", "--episodes", "2")
assert before == after, (before, after)
assert before != other, "the seed changes nothing: the test would pass trivially"
mixed = run("env", "rollout", "hopper", "--threads", "1", "--episodes", "2", "--seed", "3")
assert mixed == before, (mixed, before)
err = run("env", "rollout", "hopper", "--episodes", "2", "--seed", "-1", rc=2, stderr_too=True)
assert "--seed" in err, err
print("global options after the subcommand: same output as before it; --seed -1 refused")

# `select init --distances D` takes N from the matrix; --n is not needed.
import json, os, tempfile
with tempfile.TemporaryDirectory() as tmp:
    s = os.path.join(tmp, "s")
    dist = os.path.join(sys.argv[2], "tests", "data", "bad", "dist_good.txt")
    out = json.loads(run("select", "init", s, "--distances", dist, "--json"))
    assert out["candidates"] == 3, out
print("select init --distances without --n: N = 3 from the matrix")

# A session whose complete last record is damaged: refused (exit 2), repaired, then usable.
import shutil
with tempfile.TemporaryDirectory() as tmp:
    s = os.path.join(tmp, "s")
    os.makedirs(s)
    shutil.copy(os.path.join(sys.argv[2], "tests", "data", "bad", "journal_tell_nan_row.jsonl"),
                os.path.join(s, "journal.jsonl"))
    err = run("select", "status", s, rc=2, stderr_too=True)
    assert "boms select repair" in err, err
    out = run("select", "repair", s)
    assert "moved to" in out and "1 bad record(s)" in out, out
    assert any(f.startswith("journal.jsonl.bad-") for f in os.listdir(s)), os.listdir(s)
    run("select", "status", s)
    out = run("select", "repair", s)
    assert "nothing to repair" in out, out
print("select repair: a damaged last record is refused, moved aside by repair, the session opens again")

# `env info` names each task's dataset kinds (the --kind help points there);
# the manipulation tasks roll out with their success rates.
info = json.loads(run("env", "info", "door", "--json"))
assert info["dataset_kinds"] == ["medium-expert", "medium", "expert"], info["dataset_kinds"]
assert json.loads(run("env", "info", "inverted_pendulum", "--json"))["dataset_kinds"] == []
roll = json.loads(run("env", "rollout", "door", "--policy", "scripted", "--episodes", "2", "--json"))
assert roll["success_rate"] == 1.0 and len(roll["successes"]) == 2, roll
err = run("env", "rollout", "hopper", "--policy", "scripted", rc=2, stderr_too=True)
assert "scripted controller" in err, err
print("env info lists dataset kinds; door's scripted rollout succeeds; hopper has no scripted policy")
