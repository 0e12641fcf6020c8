#!/usr/bin/python3
"""Every C++ source of the tree is formatted as the committed .clang-format
says: lists the files clang-format would change and exits 1 if there are
any. Reformat with `clang-format -i FILE`.

Usage: /usr/bin/python3 scripts/check_format.py [CLANG_FORMAT] (from the source root)
"""
import os
import subprocess
import sys

FOLDERS = ["src", "apps", "tests", "bench", "python", "fuzz"]


def sources():
    for top in FOLDERS:
        for root, dirs, files in os.walk(top):
            dirs[:] = sorted(d for d in dirs if d not in ("corpus", "data"))
            for f in sorted(files):
                if f.endswith((".cpp", ".hpp")):
                    yield os.path.join(root, f)


def main():
    exe = sys.argv[1] if len(sys.argv) > 1 else "clang-format"
    files = list(sources())
    bad = []
    for f in files:
        r = subprocess.run([exe, "--dry-run", "--Werror", "--style=file", f], capture_output=True, text=True)
        if r.returncode != 0:
            bad.append(f)
    for f in bad:
        print(f"{f}: not formatted (clang-format -i {f})")
    print(f"{len(files) - len(bad)} of {len(files)} files formatted as .clang-format says")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
