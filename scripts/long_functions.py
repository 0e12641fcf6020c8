#!/usr/bin/python3
"""Lists functions longer than a limit (default 80 lines) in C++ files: a
function is a line at column 0 (or indented inside a namespace) that opens a
body with '{' and is not a namespace, class, struct or enum, up to its
matching '}' at the same indentation. Rough, but enough for the guide's rule.
  /usr/bin/python3 scripts/long_functions.py [--limit 80] src/loop apps
"""
import os
import re
import sys


def functions(path):
    lines = open(path, encoding="utf-8").read().split("\n")
    out = []
    i = 0
    while i < len(lines):
        l = lines[i]
        m = re.match(r"^(\S.*)\{\s*$", l)
        if m and not re.match(r"^(namespace|class|struct|enum|union|extern|template)\b", l) and "=" not in l.split("(")[0] \
                and "(" in "".join(lines[max(0, i - 3):i + 1]):
            depth = l.count("{") - l.count("}")
            j = i + 1
            while j < len(lines) and depth > 0:
                depth += lines[j].count("{") - lines[j].count("}")
                j += 1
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


if __name__ == "__main__":
    main()
