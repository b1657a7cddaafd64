#!/usr/bin/python3
"""The demo's pre-training (examples/demo.sh, section 11: the tiny PREVALENT encoder trained with
both losses and with MLM alone, 150 steps each at lr 3e-3), read from its output. On the held-out
houses:
  - both runs predict masked words at least 0.01 better than always answering the held-out
    instructions' most common word piece (a unigram predictor, 0.141 here: "the"; chance is 1 in
    30,522). Measured: 0.165 and 0.167. At lr 1e-3 they were 0.1413, a hair above it, and this
    margin would have failed them.
  - the action head (the candidates head, which scores each candidate's view: docs/pretrain.md)
    trained with both losses does 0.02 better than always answering the held-out set's most common
    action (0.494 against 0.459; the release's head, which sees no candidates, stays at the
    majority);
  - and 0.05 better than the MLM-only run's head, which is never trained (the paper's ablation).
    That head's accuracy is whatever its random weights make of what the shared layers learned:
    0.134 at lr 1e-3 and 0.414 at 3e-3 on the held-out houses, 0.096 on a val-seen split of the
    train houses. The majority action is the claim's baseline; this one only says that the
    action loss is what lifts it.

    pretrain_demo.py DEMO_OUT
"""
import json
import os
import struct
import sys

import numpy as np


def final_validation(log):
    """The last row of a pretrain train_log.tsv that has validation columns."""
    lines = open(log).read().splitlines()
    header = lines[0].split("\t")
    rows = [dict(zip(header, line.split("\t"))) for line in lines[1:]]
    rows = [r for r in rows if r["val_mlm_acc"]]
    return rows[-1]


def column(folder, name, dtype):
    """One column of every shard of a navforge dataset, read with the safetensors layout by hand."""
    manifest = json.load(open(os.path.join(folder, "manifest.json")))
    parts = []
    for shard in manifest["shards"]:
        blob = open(os.path.join(folder, shard["file"]), "rb").read()
        n = struct.unpack("<Q", blob[:8])[0]
        t = json.loads(blob[8:8 + n])[name]
        a, b = t["data_offsets"]
        parts.append(np.frombuffer(blob[8 + n + a:8 + n + b], dtype=dtype))
    return np.concatenate(parts)


def main():
    out = sys.argv[1]
    both = final_validation(os.path.join(out, "prevalent_both", "train_log.tsv"))
    mlm = final_validation(os.path.join(out, "prevalent_mlm", "train_log.tsv"))
    held_out = os.path.join(out, "pretrain_unseen")
    actions = column(held_out, "teacher_action", "<i2")
    majority = np.bincount(actions).max() / len(actions)
    ids = column(held_out, "input_ids", "<u2")
    words = ids[(ids != 0) & (ids != 101) & (ids != 102)]  # not [PAD], [CLS], [SEP]
    unigram = np.bincount(words).max() / len(words)
    for name, r in (("both", both), ("mlm-only", mlm)):
        print(f"{name:8s} step {r['step']}: held-out MLM accuracy {float(r['val_mlm_acc']):.4f}, "
              f"action accuracy {float(r['val_action_acc']):.4f}")
    print(f"held-out records: {len(actions)}; majority action {majority:.4f}; "
          f"most common word piece {unigram:.4f} of {len(words)}")
    checks = [
        (float(both["val_mlm_acc"]) > unigram + 0.01,
         "both losses: MLM accuracy not 0.01 above the unigram predictor's"),
        (float(mlm["val_mlm_acc"]) > unigram + 0.01,
         "MLM only: MLM accuracy not 0.01 above the unigram predictor's"),
        (float(both["val_action_acc"]) > majority + 0.02,
         "both losses: action accuracy not 0.02 above the majority action's"),
        (float(both["val_action_acc"]) > float(mlm["val_action_acc"]) + 0.05,
         "the action loss does not lift the action accuracy 0.05 above the untrained head's"),
    ]
    failed = [message for ok, message in checks if not ok]
    for message in failed:
        print(f"pretrain_demo: {message}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
