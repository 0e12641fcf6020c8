#!/usr/bin/python3
"""Lists functions longer than a limit (default 80 lines) in C++ files: a
function starts at a line at column 0 with a '(' that is not a namespace,
class, struct or enum, may wrap its signature over several lines, and runs
from there to the '}' that closes the body its '{' opens (the length counts
the signature). Rough, but enough for the guide's rule.
Exits 1 when one is found (CTest Hygiene.NoFunctionOver80Lines runs it on src, apps and python).
  /usr/bin/python3 scripts/long_functions.py [--limit 80] src/loop apps
"""
import os
import re
import sys


SKIP = re.compile(r"^(namespace|class|struct|enum|union|extern|template)\b")


def body_end(lines, i):
    """The index after the '}' that closes the body opened on line i."""
    depth = lines[i].count("{") - lines[i].count("}")
    j = i + 1
    while j < len(lines) and depth > 0:
        depth += lines[j].count("{") - lines[j].count("}")
        j += 1
    return j


def functions(path):
    """(first line, length, head) of each function: its signature starts at
    column 0 and may wrap over several lines before the '{' that opens the body."""
    lines = open(path, encoding="utf-8").read().split("\n")
    out = []
    i = 0
    while i < len(lines):
        l = lines[i]
        if re.match(r"^\S", l) and not SKIP.match(l) and not l.startswith(("#", "//", "}")) and "(" in l \
                and "=" not in l.split("(")[0]:
            # Follow a wrapped signature to the line that opens its body (or ends a declaration).
            k = i
            while k < len(lines) and k < i + 12 and not lines[k].rstrip().endswith(("{", ";", "}")):
                k += 1
            if k < len(lines) and lines[k].rstrip().endswith("{") and "{" not in "".join(lines[i:k]):
                j = body_end(lines, k)
                out.append((i + 1, j - i, l.strip()[:80]))
                i = j
                continue
        i += 1
    return out


def main():
    args = sys.argv[1:]
    limit = 80
    if args[:1] == ["--limit"]:
        limit = int(args[1])
        args = args[2:]
    bad = 0
    for root in args:
        for d, _, files in os.walk(root):
            for f in sorted(files):
                if f.endswith(".cpp"):
                    p = os.path.join(d, f)
                    for line, n, head in functions(p):
                        if n > limit:
                            bad += 1
                            print(f"{p}:{line}: {n} lines: {head}")
    print(f"{bad} function(s) over {limit} lines")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
