#!/usr/bin/python3
"""Layers.AppsAreTorchFree: no source file of the command line (apps/) includes
LibTorch, directly or through a library header. For each apps/ translation
unit in compile_commands.json, the compiler lists its header dependencies
(-M with the unit's own flags); any header under a torch/ or ATen/ folder is
a failure.

usage: apps_torch_free.py BUILD_DIR SOURCE_DIR
"""
import json
import os
import shlex
import subprocess
import sys


def main():
    build, source = sys.argv[1], os.path.realpath(sys.argv[2])
    apps = os.path.join(source, "apps") + os.sep
    with open(os.path.join(build, "compile_commands.json")) as f:
        units = [u for u in json.load(f) if os.path.realpath(u["file"]).startswith(apps)]
    if not units:
        print("no apps/ translation units in compile_commands.json")
        return 1
    bad, seen = [], set()
    for u in units:
        if u["file"] in seen:
            continue
        seen.add(u["file"])
        args = shlex.split(u["command"]) if "command" in u else list(u["arguments"])
        cmd, skip = [], False
        for a in args:  # drop the output and precompiled-header options: we only want the dependencies
            if skip:
                skip = False
                continue
            if a in ("-o", "-MF", "-MT", "-MQ"):
                skip = True
                continue
            if a in ("-c", "-MD", "-MMD") or a.startswith("-include") or "cmake_pch" in a or a.endswith(".gch"):
                continue
            cmd.append(a)
        deps = subprocess.run(cmd + ["-M", "-MG"], cwd=u["directory"], capture_output=True, text=True)
        if deps.returncode != 0:
            bad.append("%s: the dependency scan failed: %s" % (u["file"], deps.stderr.strip()[:300]))
            continue
        torch = [d for d in deps.stdout.replace("\\\n", " ").split() if "/torch/" in d or "/ATen/" in d]
        if torch:
            bad.append("%s includes LibTorch (%d headers, e.g. %s)" % (os.path.relpath(u["file"], source), len(torch), torch[0]))
    for b in bad:
        print("FAIL", b)
    print("%d apps/ translation units, %d include LibTorch" % (len(seen), len(bad)))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
