#!/usr/bin/python3
"""The option tables of docs/GUIDE.md ("Options of every command"), made from
the binary's own --help texts, and the check that keeps them in step.

usage: guide_options.py BOMS_BINARY [--write GUIDE.md | --check GUIDE.md]

--write replaces the section between the markers with tables made from
`boms ... --help` for every command; --check (CTest
GuideOptions.EveryOptionDocumented) fails when a command has an option the
guide's tables lack, or the tables name an option the command no longer has.
"""
import os
import re
import subprocess
import sys

BEGIN = "<!-- options: made by scripts/guide_options.py; do not edit by hand -->"
END = "<!-- end of options -->"


def help_text(boms, path):
    r = subprocess.run([boms] + path + ["--help"], stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       timeout=60)
    if r.returncode != 0:
        sys.exit("%s --help exited with %d:\n%s" % (" ".join([boms] + path), r.returncode, r.stdout))
    return r.stdout


def sections(text):
    """{section name: [(name column, description)]} of a CLI11 help text."""
    out, cur, items = {}, None, None
    for line in text.splitlines():
        m = re.match(r"^([A-Z][A-Za-z ]*):$", line)
        if m:
            cur = m.group(1)
            items = out.setdefault(cur, [])
            continue
        if cur is None or not line.strip():
            continue
        if line.startswith("  ") and not line.startswith("      "):
            parts = re.split(r"\s{2,}", line.strip(), maxsplit=1)
            if len(parts) == 1 and len(line) > 30 and line[29] == " ":
                parts = [line[:30].strip(), line[30:].strip()]  # a name that fills CLI11's 30-column field
            items.append([parts[0], parts[1] if len(parts) > 1 else ""])
        elif items:
            items[-1][1] = (items[-1][1] + " " + line.strip()).strip()
    return out


def walk(boms, path=()):
    """(command path, its sections) for the root and every subcommand."""
    s = sections(help_text(boms, list(path)))
    yield list(path), s
    for name, _ in s.get("Subcommands", []):
        yield from walk(boms, tuple(path) + (name.split()[0],))


def option_names(column):
    """'-q,--quiet' -> ['--quiet']; '--size INT:INT in [1 - 2]=5' -> ['--size']."""
    first = column.split(" ")[0]
    longs = [p for p in first.split(",") if p.startswith("--")]
    return longs or [p for p in first.split(",") if p.startswith("-")]


def portable(text):
    home = os.path.expanduser("~")
    if home and home != "/":
        text = text.replace(home, "~")
    return text.replace("|", "\\|")


def tables(boms):
    lines = [BEGIN, ""]
    for path, s in walk(boms):
        opts = [(c, d) for c, d in s.get("Options", []) if "--help" not in c]
        pos = s.get("Positionals", [])
        if not opts and not pos:
            continue
        lines.append("### `boms%s`" % "".join(" " + p for p in path))
        lines.append("")
        lines.append("| option | meaning |")
        lines.append("|---|---|")
        for c, d in pos:
            lines.append("| `%s` | %s |" % (portable(c), portable(d)))
        for c, d in opts:
            lines.append("| `%s` | %s |" % (portable(c), portable(d)))
        lines.append("")
    lines.append(END)
    return "\n".join(lines)


def documented(guide_text):
    """{command: set of options} from the guide's generated section."""
    if BEGIN not in guide_text or END not in guide_text:
        sys.exit("docs/GUIDE.md: expected the option tables between %r and %r, found no such markers" % (BEGIN, END))
    part = guide_text.split(BEGIN, 1)[1].split(END, 1)[0]
    out, cur = {}, None
    for line in part.splitlines():
        m = re.match(r"^### `(boms[^`]*)`", line)
        if m:
            cur = m.group(1)
            out[cur] = set()
        elif cur and line.startswith("| `"):
            out[cur].update(option_names(line[3:].split("`", 1)[0]))
    return out


def main():
    if len(sys.argv) != 4 or sys.argv[2] not in ("--write", "--check"):
        sys.exit(__doc__)
    boms, mode, guide = sys.argv[1], sys.argv[2], sys.argv[3]
    text = open(guide).read()
    if mode == "--write":
        new = tables(boms)
        if BEGIN in text:
            head, rest = text.split(BEGIN, 1)
            text = head + new + rest.split(END, 1)[1]
        else:
            text = text.rstrip("\n") + "\n\n## Options of every command\n\n" + new + "\n"
        open(guide, "w").write(text)
        print("wrote the option tables into", guide)
        return
    doc = documented(text)
    problems, count = [], 0
    commands = list(walk(boms))  # every --help once
    for path, s in commands:
        name = "boms" + "".join(" " + p for p in path)
        have = set()
        for c, _ in s.get("Options", []):
            if "--help" not in c:
                have.update(option_names(c))
        if not have and not s.get("Positionals"):
            continue
        count += len(have)
        if name not in doc:
            problems.append("%s: no table in the guide (options %s)" % (name, ", ".join(sorted(have))))
            continue
        for o in sorted(have - doc[name]):
            problems.append("%s %s: in --help, not in the guide" % (name, o))
        for o in sorted(doc[name] - have):
            problems.append("%s %s: in the guide, not in --help" % (name, o))
    for name in sorted(set(doc) - {"boms" + "".join(" " + p for p in path) for path, _ in commands}):
        problems.append("%s: a table in the guide for a command that does not exist" % name)
    if problems:
        print("\n".join(problems))
        sys.exit("%d option(s) out of step; rerun: /usr/bin/python3 scripts/guide_options.py build/bin/boms --write docs/GUIDE.md"
                 % len(problems))
    print("%d options of %d commands, each in the guide's tables" % (count, len(doc)))


if __name__ == "__main__":
    main()
