#!/usr/bin/python3
"""The demo's navigation results (examples/demo.sh, section 12: examples/finetune.mk with one seed),
read from its output: the follower trained from scratch on the train houses reaches at least twice
the random walk's SR on the held-out houses, and the shortest-path oracle scores SR = SPL = nDTW = 1
(eval-nav's sanity bound); every trained follower stops: its mean trajectory length on the
held-out houses is within 1.5 times the reference paths' (the oracle's TL), for each --feedback
the demo trains (teacher forcing, `scratch`, and EnvDrop's imitation + A2C, `sample`) and for the
augmented, PREVALENT and blind followers; the follower that sees beats the same follower blind
(features read as zeros), the direction examples/experiment.mk shows over 3 seeds; the table the
report shows lists every run with those numbers.

    follower_demo.py DEMO_OUT
"""
import json
import os
import sys


def main():
    nav = os.path.join(sys.argv[1], "navigation")
    runs = ("scratch", "sample", "aug", "finetune", "blind", "random", "shortest")
    m = {run: json.load(open(os.path.join(nav, run, "seed1", "unseen.metrics.json")))["total"] for run in runs}
    for run, s in m.items():
        print(f"{run:9s} SR {s['SR']:.3f} SPL {s['SPL']:.3f} nDTW {s['nDTW']:.3f} TL {s['TL']:.2f} ({s['episodes']} episodes)")
    ok = True
    if not m["scratch"]["SR"] >= 2 * m["random"]["SR"] or m["scratch"]["SR"] <= 0:
        print("follower_demo: the follower's SR is not twice the random walk's", file=sys.stderr)
        ok = False
    if not m["scratch"]["SR"] > m["blind"]["SR"]:
        print(f"follower_demo: the follower that sees ({m['scratch']['SR']:.3f}) does not beat the blind one "
              f"({m['blind']['SR']:.3f})", file=sys.stderr)
        ok = False
    for run in ("scratch", "sample", "aug", "finetune", "blind"):
        if not m[run]["TL"] <= 1.5 * m["shortest"]["TL"]:
            print(f"follower_demo: {run} does not stop: TL {m[run]['TL']:.2f} m against the reference paths' "
                  f"{m['shortest']['TL']:.2f} m (more than 1.5x)", file=sys.stderr)
            ok = False
    if any(abs(m["shortest"][k] - 1) > 1e-12 for k in ("SR", "SPL", "nDTW")):
        print("follower_demo: the shortest-path oracle does not score 1", file=sys.stderr)
        ok = False
    table = open(os.path.join(nav, "experiment.tsv")).read().splitlines()
    rows = {r.split("\t")[0]: r.split("\t") for r in table[2:]}
    for label, run in (("random walk (5 moves)", "random"), ("shortest-path oracle", "shortest"),
                       ("follower from scratch, templates", "scratch"),
                       ("from scratch, EnvDrop's feedback (imitation + A2C)", "sample"),
                       ("from scratch, templates + speaker aug", "aug"),
                       ("PREVALENT fine-tuned, + aug", "finetune"),
                       ("follower from scratch, templates, all-zero image features", "blind")):
        if label not in rows or abs(float(rows[label][3]) - m[run]["SR"]) > 5e-5 or rows[label][1] != "1":
            print(f"follower_demo: the table's row '{label}' is not {run}'s SR", file=sys.stderr)
            ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
