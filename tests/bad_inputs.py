#!/usr/bin/python3
"""Runs every case of tests/data/bad/*.case against the boms binary: each bad
input must give a clear error (the expected text on stderr) and the expected
non-zero exit code (2 for bad input, 3 for a duplicate tell), never a crash.

A case file holds lines `key: value`:
  args:     the boms command line ({here} = this corpus, {tmp} = a fresh temp
            folder, {root} = the source tree, {file} = the prepared file)
  expect:   text that must appear in the output
  rc:       the exit code (default 2)
  before:   a boms command that must succeed first (repeatable)
  session:  a journal copied to {tmp}/s/journal.jsonl first
  truncate: SRC BYTES -> {file} is SRC cut to BYTES
  corrupt:  SRC OFFSET -> {file} is SRC with 16 bytes flipped at OFFSET
Usage: bad_inputs.py BOMS_BINARY SOURCE_DIR"""
import os, shlex, shutil, subprocess, sys, tempfile

def main():
    boms, root = sys.argv[1], sys.argv[2]
    here = os.path.join(root, "tests", "data", "bad")
    cases = sorted(f for f in os.listdir(here) if f.endswith(".case"))
    failed = []
    for name in cases:
        spec = {"before": []}
        for line in open(os.path.join(here, name)):
            if not line.strip() or line.startswith("#"):
                continue
            key, _, value = line.partition(":")
            value = value.strip()
            if key == "before":
                spec["before"].append(value)
            else:
                spec[key.strip()] = value
        tmp = tempfile.mkdtemp(prefix="boms-bad-")
        try:
            subst = {"here": here, "tmp": tmp, "root": root, "file": os.path.join(tmp, "prepared")}
            if "session" in spec:
                os.makedirs(os.path.join(tmp, "s"))
                shutil.copy(os.path.join(here, spec["session"]), os.path.join(tmp, "s", "journal.jsonl"))
            for op in ("truncate", "corrupt"):
                if op in spec:
                    src, n = spec[op].split()
                    data = bytearray(open(os.path.join(root, src), "rb").read())
                    n = int(n)
                    if op == "truncate":
                        data = data[:n]
                    else:
                        for k in range(n, n + 16):
                            data[k] ^= 0x5A
                    open(subst["file"], "wb").write(bytes(data))
            env = dict(os.environ, BOMS_LOCK_TIMEOUT="5")
            def run(cmd):
                argv = [boms, "--quiet"] + [a.format(**subst) for a in shlex.split(cmd)]
                return subprocess.run(argv, capture_output=True, text=True, env=env, timeout=300)
            for b in spec["before"]:
                r = run(b)
                if r.returncode != 0:
                    raise AssertionError("setup command failed (%d): %s\n%s" % (r.returncode, b, r.stderr))
            r = run(spec["args"])
            out = r.stdout + r.stderr
            want_rc = int(spec.get("rc", "2"))
            expect = spec["expect"].format(**subst)
            problems = []
            if r.returncode != want_rc:
                problems.append("exit code %d, expected %d" % (r.returncode, want_rc))
            if expect not in out:
                problems.append("output lacks %r" % expect)
            for bad in ("terminate called", "Segmentation", "AddressSanitizer", "runtime error:", "Traceback"):
                if bad in out:
                    problems.append("crash marker %r in output" % bad)
            if problems:
                failed.append(name)
                print("FAIL %s: %s\n  command: %s\n  output: %s" % (name, "; ".join(problems), spec["args"], out.strip()))
            else:
                first = [l for l in out.splitlines() if l.strip()][-1] if out.strip() else ""
                print("ok   %-32s %s" % (name[:-5], first[:150]))
        except Exception as e:  # a broken case is a failure too
            failed.append(name)
            print("FAIL %s: %s" % (name, e))
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
    print("%d cases, %d failed" % (len(cases), len(failed)))
    return 1 if failed else 0

if __name__ == "__main__":
    sys.exit(main())
