#!/usr/bin/env python3
"""Writes tests/data/wordpiece_cases.json: a fixed set of R2R instructions and hand-made edge
cases with the ids wordpiece_reference.py gives them. Rerun by hand only when the set changes:
    make_wordpiece_cases.py SHARED_DIR"""
import json
import os
import subprocess
import sys

shared = sys.argv[1]
here = os.path.dirname(os.path.abspath(__file__))
train = json.load(open(os.path.join(shared, "data/r2r/R2R_train.json")))
texts = [p["instructions"][0] for p in train[:150:3]]  # 50 real instructions, fixed
texts += [
    "Walk past the café and the naïve señor's piñata.",  # accents stripped
    "ÀÉÎÕÜ Ångström CAFÉ",                                # upper-case accents
    "Go up 2 flights of stairs, then turn 90 degrees; stop at door #3.",
    "Take the 2nd left (not the 1st!) -- then wait...",
    "Stop by the \"bathroom\" door/entrance & the sink's edge.",
    "turn right\tthen\nleft\r\nthen stop",                  # control whitespace
    "a" * 101,                                             # over 100 characters -> [UNK]
    "b" * 100,                                             # exactly 100: WordPiece pieces
    "antidisestablishmentarianism hallways staircases",   # long words split into ##pieces
    "Walk\u00a0through the\u2003door",                     # no-break and em space
    "go to the 卧室 bedroom",                               # CJK characters isolated
    "It’s the “living room” — go there…",                  # Unicode punctuation
    "zero\u200bwidth and soft\u00adhyphen",                # format characters (Cf) removed
    "",
]
proc = subprocess.run([sys.executable, os.path.join(here, "wordpiece_reference.py"),
                       os.path.join(shared, "data/bert/bert-base-uncased-vocab.txt")],
                      input="".join(json.dumps(t) + "\n" for t in texts), capture_output=True, text=True, check=True)
ids = [json.loads(l) for l in proc.stdout.splitlines()]
with open(os.path.join(here, "..", "data", "wordpiece_cases.json"), "w", encoding="utf-8") as f:
    json.dump([{"text": t, "ids": i} for t, i in zip(texts, ids)], f, ensure_ascii=False, indent=1)
    f.write("\n")
