#!/usr/bin/python3
"""The demo's navigation results (examples/demo.sh, section 12), read from its output: the follower
trained on the train houses reaches at least twice the random walk's SR on the held-out houses,
and the shortest-path oracle scores SR = SPL = nDTW = 1 (eval-nav's sanity bound).

    follower_demo.py DEMO_OUT
"""
import json
import os
import sys


def main():
    nav = os.path.join(sys.argv[1], "navigation")
    m = {run: json.load(open(os.path.join(nav, f"{run}.metrics.json")))["total"] for run in ("follower", "random", "shortest")}
    for run, s in m.items():
        print(f"{run:9s} SR {s['SR']:.3f} SPL {s['SPL']:.3f} nDTW {s['nDTW']:.3f} ({s['episodes']} episodes)")
    ok = True
    if not m["follower"]["SR"] >= 2 * m["random"]["SR"] or m["follower"]["SR"] <= 0:
        print("follower_demo: the follower's SR is not twice the random walk's", file=sys.stderr)
        ok = False
    if any(abs(m["shortest"][k] - 1) > 1e-12 for k in ("SR", "SPL", "nDTW")):
        print("follower_demo: the shortest-path oracle does not score 1", file=sys.stderr)
        ok = False
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
