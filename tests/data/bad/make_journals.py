#!/usr/bin/python3
"""Writes the journal cases of this corpus (records need valid CRC-32s).
Run from this folder: /usr/bin/python3 make_journals.py"""
import json, zlib

def line(body):
    text = json.dumps(body, separators=(",", ":"), sort_keys=True)
    return text[:-1] + ',"crc32":"%08x"}\n' % (zlib.crc32(text.encode()) & 0xFFFFFFFF)

def init(seq=0, fmt="boms-select-1", n=3):
    return {"seq": seq, "type": "init", "format": fmt, "n": n, "preset": "paper", "config_toml": "",
            "seed": 1, "created": "2026-12-13T00:00:00Z", "provenance": {}, "distances": None}

def tell(seq, c, returns, ident, row=None):
    b = {"seq": seq, "type": "tell", "candidate": c, "id": ident, "returns": returns, "transitions": 0}
    if row is not None:
        b["row"] = row
    return b

good = [init(), tell(1, 0, [1.0, 2.0], "a", [0, 1, 2]), tell(2, 1, [3.0], "b", [1, 0, 1])]

def write(name, lines):
    with open(name, "w") as f:
        f.write("".join(lines))

lines = [line(b) for b in good]
mid = lines[1].replace('"returns":[1.0,2.0]', '"returns":[1.0,9.0]')  # flipped digit, stale checksum
write("journal_corrupt_middle.jsonl", [lines[0], mid, lines[2]])
write("journal_no_init.jsonl", [line(dict(good[1], seq=0))])
write("journal_torn_init.jsonl", [line(good[0])[:40]])
write("journal_wrong_format.jsonl", [line(init(fmt="boms-select-9"))])
write("journal_seq_gap.jsonl", [lines[0], line(dict(good[2], seq=2)), line(dict(good[1], seq=3))])
write("journal_unknown_type.jsonl", [lines[0], line({"seq": 1, "type": "undo", "candidate": 0})])
write("journal_tell_out_of_range.jsonl", [lines[0], line(tell(1, 7, [1.0], "x", [0, 0, 0]))])
write("journal_tell_nan_row.jsonl", [lines[0], '{"seq":1,"type":"tell","candidate":0,"id":"n","returns":[1.0],'
      '"transitions":0,"row":[0,NaN,1]}\n'])
write("journal_not_json.jsonl", ["this is not a journal\n", "second line\n"])
# Batch asks (select next --batch): a candidate twice, a candidate out of range.
batch = lambda seq, cs: {"seq": seq, "type": "ask", "candidates": cs, "q": len(cs), "time": "2026-12-14T00:00:00Z"}
write("journal_batch_duplicate.jsonl", [lines[0], line(batch(1, [1, 1]))])
write("journal_batch_out_of_range.jsonl", [lines[0], line(batch(1, [0, 7]))])
