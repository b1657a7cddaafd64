#!/usr/bin/env python3
"""Benchmark of sample-paths at PREVALENT's scale: 178,300 paths over the 61 R2R train scans
(R2R's constraints: 4-6 edges, >= 5 m), beside a Python peer doing the same job the way the
Python tools do it (json + networkx all_pairs_dijkstra + random sampling + json.dump), in the
same script on the same machine. Prints both times and the ratio.

    bench_sample_paths.py --bin build/bin --shared ../shared [--repeat 3]
"""
import argparse
import json
import math
import os
import random
import re
import subprocess
import tempfile
import time

import networkx as nx


def python_peer(conn_dir, scans, n_paths, seed, out_path):
    """The reference: what a Python user writes today. Returns (qualifying pairs, phase times)."""
    rng = random.Random(seed)
    t0 = time.perf_counter()
    nx_graphs = {}
    for scan in scans:
        with open(os.path.join(conn_dir, scan + "_connectivity.json")) as f:
            data = json.load(f)
        g = nx.Graph()
        for i, item in enumerate(data):
            if not item["included"]:
                continue
            for j, conn in enumerate(item["unobstructed"]):
                if conn and data[j]["included"]:
                    p, q = item["pose"], data[j]["pose"]
                    d = math.sqrt((p[3] - q[3]) ** 2 + (p[7] - q[7]) ** 2 + (p[11] - q[11]) ** 2)
                    g.add_edge(item["image_id"], data[j]["image_id"], weight=d)
        nx_graphs[scan] = g
    t1 = time.perf_counter()
    pairs = []
    graphs = {}
    for scan, g in nx_graphs.items():
        apsp = dict(nx.all_pairs_dijkstra(g))
        graphs[scan] = apsp
        for a, (dist, paths) in apsp.items():
            for b, path in paths.items():
                if a != b and 4 <= len(path) - 1 <= 6 and dist[b] >= 5.0:
                    pairs.append((scan, a, b))
    chosen = rng.sample(pairs, n_paths)
    t2 = time.perf_counter()
    out = []
    for k, (scan, a, b) in enumerate(chosen):
        dist, paths = graphs[scan][a]
        out.append({"distance": round(dist[b], 2), "scan": scan, "path_id": 1000000 + k, "path": paths[b],
                    "heading": round(rng.uniform(0, 2 * math.pi), 3), "instructions": []})
    with open(out_path, "w") as f:
        json.dump(out, f)
    t3 = time.perf_counter()
    return len(pairs), (t1 - t0, t2 - t1, t3 - t2)


PHASES = re.compile(r"load ([0-9.]+) s, sample ([0-9.]+) s, write ([0-9.]+) s")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--shared", default="../shared")
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--threads", type=int, default=2)
    args = ap.parse_args()
    conn_dir = os.path.join(args.shared, "data/matterport/connectivity")
    with open(os.path.join(args.shared, "data/r2r/R2R_train.json")) as f:
        scans = sorted({p["scan"] for p in json.load(f)})
    n_paths = 178300
    tmp = tempfile.mkdtemp(prefix="navforge-bench-")
    scans_file = os.path.join(tmp, "train_scans.txt")
    with open(scans_file, "w") as f:
        f.write("\n".join(scans) + "\n")

    def run_tool(threads):
        """Best of --repeat runs: whole-process wall time and the tool's own phase times."""
        cmd = [os.path.join(args.bin, "sample-paths"), "--connectivity", conn_dir, "--scans-file", scans_file,
               "-n", str(n_paths), "--seed", "0", "--threads", str(threads), "-o", os.path.join(tmp, "nf.json")]
        best = (float("inf"), None)
        for _ in range(args.repeat):
            t = time.perf_counter()
            proc = subprocess.run(cmd, check=True, stderr=subprocess.PIPE, text=True)
            wall = time.perf_counter() - t
            phases = tuple(float(x) for x in PHASES.search(proc.stderr).groups())
            best = min(best, (wall, phases))
        return best

    t_nf1, ph1 = run_tool(1)
    t_nf, ph = run_tool(args.threads)
    t = time.perf_counter()
    qualifying, ph_py = python_peer(conn_dir, scans, n_paths, 0, os.path.join(tmp, "py.json"))
    t_py = time.perf_counter() - t
    with open(os.path.join(tmp, "nf.json"), "rb") as f:
        data = f.read()
    ours = json.loads(data)
    # The floor of the write phase: the same bytes, already formatted, written to a new file in
    # the same folder in one write, then fsync'd as navforge's outputs are before their rename
    # (formats/atomic_file.h), best of --repeat.
    t_copy = float("inf")
    for _ in range(args.repeat):
        t = time.perf_counter()
        with open(os.path.join(tmp, "copy.json"), "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        t_copy = min(t_copy, time.perf_counter() - t)
        os.remove(os.path.join(tmp, "copy.json"))

    print("sample-paths benchmark: %d paths over %d R2R train scans (4-6 edges, >= 5 m)" % (n_paths, len(scans)))
    print("  qualifying pairs: python %d, navforge %d" % (qualifying, len(ours)))
    print("  %-34s %8s %8s %8s %8s" % ("", "total s", "load", "sample", "write"))
    print("  %-34s %8.3f %8.3f %8.3f %8.3f" % ("navforge, 1 thread (process wall)", t_nf1, *ph1))
    print("  %-34s %8.3f %8.3f %8.3f %8.3f" % ("navforge, %d threads (process wall)" % args.threads, t_nf, *ph))
    print("  %-34s %8.3f %8.3f %8.3f %8.3f" % ("python json + networkx (in-process)", t_py, *ph_py))
    print("  ratio python / navforge %d threads: total %.1fx, load %.1fx, sample %.1fx, write %.1fx"
          % (args.threads, t_py / t_nf, ph_py[0] / ph[0], ph_py[1] / ph[1], ph_py[2] / ph[2]))
    print("  ratio python / navforge 1 thread:  total %.1fx" % (t_py / t_nf1))
    print("  navforge throughput: %.0f paths/s end to end (%d threads)" % (n_paths / t_nf, args.threads))
    print("  writing the %.1f MB of output, already formatted, to a new file and fsync: %.3f s (navforge's write phase: %.3f s)"
          % (len(data) / 1e6, t_copy, ph[2]))
    for name in os.listdir(tmp):
        os.remove(os.path.join(tmp, name))
    os.rmdir(tmp)


if __name__ == "__main__":
    main()
