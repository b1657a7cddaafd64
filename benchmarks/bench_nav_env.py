#!/usr/bin/python3
"""Navigation environment benchmark: navforge's NavEnv (bench-nav-env) beside a Python peer that
does what EnvDrop's R2RBatch does without rendering, on the same episodes, features and batch:
per step the [36, D] features of the viewpoint joined with the 36 orientation features of the
agent's view, every candidate's view feature joined with its angle feature, the shortest-path
teacher's candidate, and the move. The peer's candidate geometry is cached per (viewpoint,
heading step) before timing, as EnvDrop caches it (buffered_state_dict); the candidates come from
the independent MatterSim statement (tests/reference/mattersim_reference.py).

  bench_nav_env.py --bin build/bin --shared ../shared [--dim 512] [--batch 64] [--rounds 3]
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "reference"))
sys.path.insert(0, os.path.join(HERE, "..", "python"))
import mattersim_reference as ms  # noqa: E402
import nav_metrics_reference as nm  # noqa: E402
import navforge_data as nd  # noqa: E402


def angle_feature(h, e):
    return np.array([math.sin(h), math.cos(h), math.sin(e), math.cos(e)] * 32, dtype=np.float32)


def peer_rate(conn, episodes, store, batch, rounds):
    sim = ms.Simulator(conn)
    view_angles = [np.stack([angle_feature((ix % 12) * math.pi / 6 - (base % 12) * math.pi / 6, (ix // 12 - 1) * math.pi / 6)
                             for ix in range(36)]) for base in range(12)]
    paths = {}
    cache = {}

    def candidates(scan, vp, step):
        key = (scan, vp, step)
        if key not in cache:
            sim.newEpisode(scan, vp, step * math.pi / 6, 0.0)
            cache[key] = ms.panorama_candidates(sim)[1:]
        return cache[key]

    def run_all():
        steps = 0
        for first in range(0, len(episodes), batch):
            part = episodes[first:first + batch]
            state = []
            for p in part:
                if p["scan"] not in paths:
                    paths[p["scan"]] = nm.nx.shortest_path(nm.load_graph(conn, p["scan"]), weight="weight")
                sim.newEpisode(p["scan"], p["path"][0], p["heading"], 0.0)
                state.append([p["path"][0], sim.getState().viewIndex, False, p])
            while not all(s[2] for s in state):
                for s in state:
                    vp, view, done, p = s
                    if done:
                        continue
                    feature = store[f"{p['scan']}_{vp}"]
                    obs = np.concatenate((feature, view_angles[view % 12]), -1)
                    cands = candidates(p["scan"], vp, view % 12)
                    cand_feat = np.stack([np.concatenate((feature[c["view"]], angle_feature(c["rel_heading"], c["rel_elevation"])))
                                          for c in cands])
                    steps += 1
                    goal = p["path"][-1]
                    if vp == goal:
                        s[2] = True
                        continue
                    nxt = paths[p["scan"]][vp][goal][1]
                    c = next(c for c in cands if c["viewpoint"] == nxt)
                    s[0], s[1] = nxt, c["view"]
                    assert obs.shape[0] == 36 and cand_feat.shape[0] == len(cands)
        return steps

    run_all()  # fills the candidate cache and the shortest paths, as EnvDrop's buffers are filled
    best = 0.0
    for _ in range(rounds):
        t0 = time.perf_counter()
        n = run_all()
        best = max(best, n / (time.perf_counter() - t0))
    return best


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--shared", default="../shared")
    ap.add_argument("--dim", type=int, default=512)
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--rounds", type=int, default=3)
    args = ap.parse_args()
    conn = os.path.join(args.shared, "data", "matterport", "connectivity")
    split = os.path.join(args.shared, "data", "r2r", "R2R_val_seen.json")
    import json
    with open(split) as f:
        episodes = json.load(f)
    with tempfile.TemporaryDirectory(prefix="navforge-bench-env-") as tmp:
        store_dir = os.path.join(tmp, "store")
        subprocess.run([os.path.join(args.bin, "bench-nav-env"), "--connectivity", conn, "--episodes", split,
                        "--make-store", store_dir, "--dim", str(args.dim)], check=True)
        out = subprocess.run([os.path.join(args.bin, "bench-nav-env"), "--connectivity", conn, "--episodes", split,
                              "--features", store_dir, "--batch", str(args.batch), "--rounds", str(args.rounds)],
                             check=True, capture_output=True, text=True).stdout
        nav = float(re.search(r"([0-9.]+) steps/s", out).group(1))
        store = nd.FeatureStore(store_dir)
        peer = peer_rate(conn, episodes, store, args.batch, args.rounds)
        print(out.strip())
        print(f"R2R val_seen, {len(episodes)} episodes, D = {args.dim}: NavEnv {nav:.0f} steps/s, "
              f"EnvDrop-style Python peer {peer:.0f} steps/s, ratio {nav / peer:.1f}x", flush=True)


if __name__ == "__main__":
    main()
