#!/usr/bin/python3
"""ReadmeCommands.FastBlocksRun: every fenced block of README.md (and
docs/GUIDE.md) whose info string ends in "fast" runs as written, in a fresh
temporary folder holding D.txt (a 30 x 30 distance matrix, the examples'
input), with `boms` first on PATH and boms_select importable: `sh fast`
blocks under `sh -e`, `python fast` blocks under /usr/bin/python3.

usage: readme_commands.py BOMS_BINARY SOURCE_DIR BUILD_DIR
"""
import os
import re
import subprocess
import sys
import tempfile


def blocks(path):
    text = open(path).read()
    return re.findall(r"```(\w+) fast\n(.*?)```", text, re.S)


def main():
    boms, source, build = (os.path.abspath(a) for a in sys.argv[1:4])
    env = dict(os.environ, PATH=os.path.dirname(boms) + os.pathsep + os.environ.get("PATH", ""),
               PYTHONPATH=os.path.join(build, "python"))
    failed, ran = 0, 0
    for doc in ("README.md", os.path.join("docs", "GUIDE.md")):
        for lang, code in blocks(os.path.join(source, doc)):
            with tempfile.TemporaryDirectory() as tmp:
                with open(os.path.join(tmp, "D.txt"), "w") as f:
                    for i in range(30):
                        f.write(" ".join(f"{abs(i - j) / 30:.4f}" for j in range(30)) + "\n")
                cmd = ["sh", "-e", "-c", code] if lang == "sh" else ["/usr/bin/python3", "-c", code]
                r = subprocess.run(cmd, cwd=tmp, env=env, capture_output=True, text=True, timeout=300)
                ran += 1
                ok = r.returncode == 0
                failed += not ok
                print(("ok  " if ok else "FAIL") + f" {doc} {lang} block starting {code.splitlines()[0]!r}")
                if not ok:
                    print(r.stdout[-2000:], r.stderr[-2000:])
    print(f"{ran} fast blocks, {failed} failed")
    return 1 if failed or ran == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
