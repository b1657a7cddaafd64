#!/usr/bin/env python3
"""What PREVALENT's action head could reach by knowing one fact of the step and nothing else.

  action_baselines.py TRAIN_SHARDS HELD_OUT_SHARDS

Reads two pretrain-shards folders (navforge.pretrain_data) and prints, on the held-out records, the
accuracy of predicting `teacher_action` (PREVALENT's candidate index, 0 = STOP) by the most common
training action given: nothing (the majority rate the encoder must beat), the number of candidates,
whether the step is the last one (STOP), the step index, and both of the last two. The encoder sees
the instruction and the step's panorama but neither the step index nor the candidates, so the
rows say how much of the task is knowing where along the path the agent is (for STOP: recognising
the goal in the panorama) and how much is the candidates' layout.
"""
import collections
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "python"))
import navforge_data  # noqa: E402

COLUMNS = ("teacher_action", "num_candidates", "step", "num_steps")


def load(folder):
    reader = navforge_data.PretrainReader(folder)
    return {c: np.asarray(reader.column(c)) for c in COLUMNS}


def accuracy(train, held_out, key):
    table = collections.defaultdict(collections.Counter)
    for i in range(len(train["teacher_action"])):
        table[key(train, i)][int(train["teacher_action"][i])] += 1
    overall = collections.Counter(int(a) for a in train["teacher_action"]).most_common(1)[0][0]
    right = 0
    for i in range(len(held_out["teacher_action"])):
        k = key(held_out, i)
        guess = table[k].most_common(1)[0][0] if k in table else overall
        right += guess == held_out["teacher_action"][i]
    return right / len(held_out["teacher_action"])


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    train, held_out = load(sys.argv[1]), load(sys.argv[2])
    last = lambda d, i: bool(d["step"][i] == d["num_steps"][i] - 1)  # noqa: E731
    rows = [
        ("nothing (the majority action)", lambda d, i: 0),
        ("the number of candidates", lambda d, i: int(d["num_candidates"][i])),
        ("whether it is the last step (STOP)", last),
        ("the step index", lambda d, i: int(d["step"][i])),
        ("the step index and the number of candidates", lambda d, i: (int(d["step"][i]), int(d["num_candidates"][i]))),
        ("the last step and the number of candidates", lambda d, i: (last(d, i), int(d["num_candidates"][i]))),
    ]
    print(f"held-out records: {len(held_out['teacher_action'])} (training: {len(train['teacher_action'])}); "
          f"actions: {np.bincount(held_out['teacher_action']).tolist()}")
    print("| knowing | held-out action accuracy |")
    print("| --- | --- |")
    for name, key in rows:
        print(f"| {name} | {accuracy(train, held_out, key):.4f} |")


if __name__ == "__main__":
    main()
