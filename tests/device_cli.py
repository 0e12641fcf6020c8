#!/usr/bin/python3
"""--device from the command line: `--device cpu` gives the same run as the
default, byte for byte apart from timings and paths; a device this LibTorch
cannot run on is a clear error (exit 2) before anything is written; a
profile's [run] device yields to --device.
Usage: device_cli.py BOMS_BINARY SOURCE_DIR"""
import json
import os
import re
import sys
import tempfile

from cli_util import runner

run = runner(sys.argv[1])
root = sys.argv[2]


def iterations(folder):
    (name,) = os.listdir(folder)
    with open(os.path.join(folder, name, "iterations.jsonl")) as f:
        return [re.sub(r'"seconds":[0-9.e+-]+', "", line) for line in f]


with tempfile.TemporaryDirectory() as tmp:
    common = ["--threads", "1", "--seed", "5", "run", "--profile", "tiny", "--data-dir", os.path.join(tmp, "data")]
    run(*common, "--runs-dir", os.path.join(tmp, "default"))
    run("--device", "cpu", *common, "--runs-dir", os.path.join(tmp, "cpu"))
    a, b = iterations(os.path.join(tmp, "default")), iterations(os.path.join(tmp, "cpu"))
    assert len(a) > 0 and a == b, (a, b)
    print(f"--device cpu: the same {len(a)} iterations as the default")

    err = run("--device", "gpu", *common, "--runs-dir", os.path.join(tmp, "bad"), rc=2, stderr_too=True)
    assert "--device" in err and "cpu, cuda or cuda:N" in err, err
    assert not os.path.exists(os.path.join(tmp, "bad")), "a refused device wrote a run folder"
    print("--device gpu: refused, exit 2, nothing written")
    prof = os.path.join(tmp, "cuda.toml")
    with open(os.path.join(root, "configs", "profiles", "tiny.toml")) as f:
        text = f.read()
    with open(prof, "w") as f:
        f.write(text.replace("[run]", '[run]\ndevice = "cuda:63"', 1))
    err = run("--threads", "1", "run", "--profile", prof, "--data-dir", os.path.join(tmp, "data"), "--runs-dir",
              os.path.join(tmp, "bad2"), rc=2, stderr_too=True)
    assert "run.device" in err and "cuda:63" in err, err
    print("a profile's [run] device = cuda:63 without --device: refused, naming the profile's key")
    # --device wins over the profile's [run] device: the run goes on on the CPU.
    run("--device", "cpu", "--threads", "1", "--seed", "5", "run", "--profile", prof, "--data-dir",
        os.path.join(tmp, "data"), "--runs-dir", os.path.join(tmp, "override"))
    assert iterations(os.path.join(tmp, "override")) == a
    print("--device cpu over a profile's [run] device = cuda:63: the CPU run")
