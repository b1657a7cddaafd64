#!/usr/bin/env python3
"""Benchmark of make-triplets and pretrain-shards at PREVALENT's scale, and of the readers.

1,020,000 instructions over 178,300 sampled R2R-like paths in the 61 R2R train scans (R2R train's
human instructions replicated onto the sampled paths, in two files merged per path_id the way
PREVALENT merged its speaker runs) -> make-triplets -> pretrain-shards, with a Matterport-size
feature store (10,567 x [36, 2048] float16) for the reader. Prints each stage's time and beside
them references measured in this script on this machine:

  - make-triplets vs a Python peer doing the per-step work (networkx shortest path, candidates
    sorted by |relative heading|, the teacher's candidate index) on a 20,000-instruction subset;
  - pretrain-shards' output rate vs this disk's sequential write rate (the same bytes, fsync'd);
  - the C++ reader's PREVALENT batches (batch 96, visual [96, 36, 2176]) vs the Python reader's,
    and vs what one pre-training step of the paper's setup consumes (8 GPUs x 96 = 768 samples).

    bench_pretrain.py --bin build/bin --shared ../shared [--work /tmp/navforge-bench-pretrain]
"""
import argparse
import json
import math
import os
import shutil
import subprocess
import sys
import time

import networkx as nx
import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "python"))
import navforge_data as nd  # noqa: E402


def timed(cmd):
    t = time.perf_counter()
    p = subprocess.run(cmd, check=True, stderr=subprocess.PIPE, text=True)
    return time.perf_counter() - t, p.stderr.strip()


def du(path):
    return sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(path) for f in fs)


def python_triplets_peer(conn_dir, records):
    """Triplets the way a Python script would make them: per path a networkx shortest path, per
    step the neighbours' headings relative to the agent's, sorted by |rel_heading|, and the
    teacher's candidate index. (Less than make-triplets does: no 36-view choice per candidate.)"""
    t0 = time.perf_counter()
    graphs, pos = {}, {}
    for scan in sorted({r["scan"] for r in records}):
        with open(os.path.join(conn_dir, f"{scan}_connectivity.json")) as f:
            data = json.load(f)
        g = nx.Graph()
        for i, a in enumerate(data):
            pos[(scan, a["image_id"])] = (a["pose"][3], a["pose"][7], a["pose"][11])
            for j, b in enumerate(data):
                if j > i and a["included"] and b["included"] and a["unobstructed"][j]:
                    pa, pb = a["pose"], b["pose"]
                    w = math.dist((pa[3], pa[7], pa[11]), (pb[3], pb[7], pb[11]))
                    g.add_edge(a["image_id"], b["image_id"], weight=w)
        graphs[scan] = g
    t_graphs = time.perf_counter() - t0
    t0 = time.perf_counter()
    triplets = []
    for r in records:
        g, scan = graphs[r["scan"]], r["scan"]
        walk = nx.dijkstra_path(g, r["path"][0], r["path"][-1])
        heading = r["heading"]
        for t, vp in enumerate(walk):
            x0, y0, _ = pos[(scan, vp)]
            cands = []
            for nb in g.neighbors(vp):
                x1, y1, _ = pos[(scan, nb)]
                h = math.atan2(x1 - x0, y1 - y0)
                rel = (h - heading + math.pi) % (2 * math.pi) - math.pi
                cands.append((abs(rel), nb, rel, h))
            cands.sort()
            action = 0
            if t + 1 < len(walk):
                action = 1 + [c[1] for c in cands].index(walk[t + 1])
            for instr in r["instructions"]:
                triplets.append((instr, scan, vp, heading, action, [(c[1], c[2]) for c in cands]))
            if action:
                heading = cands[action - 1][3]
    return len(triplets), t_graphs, time.perf_counter() - t0


def write_rate(path, nbytes):
    """Sequential write of nbytes (1 MB writes, fsync at the end): the disk's rate here."""
    buf = os.urandom(1 << 20)
    t = time.perf_counter()
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    left = nbytes
    while left > 0:
        left -= os.write(fd, buf[:min(left, len(buf))])
    os.fsync(fd)
    os.close(fd)
    dt = time.perf_counter() - t
    os.remove(path)
    return nbytes / dt


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--shared", default="../shared")
    ap.add_argument("--work", default="/tmp/navforge-bench-pretrain")
    ap.add_argument("--threads", type=int, default=os.cpu_count())
    ap.add_argument("--instructions", type=int, default=1020000)
    ap.add_argument("--paths", type=int, default=178300)
    ap.add_argument("--keep", action="store_true", help="keep the work folder")
    args = ap.parse_args()
    b = lambda tool: os.path.join(args.bin, tool)
    conn = os.path.join(args.shared, "data/matterport/connectivity")
    bert = os.path.join(args.shared, "data/bert/bert-base-uncased-vocab.txt")
    w = lambda name: os.path.join(args.work, name)
    shutil.rmtree(args.work, ignore_errors=True)
    os.makedirs(args.work)
    T = str(args.threads)

    # Inputs (not timed as stages): the feature store, sampled paths, replicated instructions.
    subprocess.run([b("bench-feature-store"), "--connectivity", conn, "--keep", "--dir", w("features")], check=True,
                   stdout=subprocess.DEVNULL)
    with open(os.path.join(args.shared, "data/r2r/R2R_train.json")) as f:
        r2r = json.load(f)
    with open(w("scans.txt"), "w") as f:
        f.write("\n".join(sorted({p["scan"] for p in r2r})) + "\n")
    t_sample, _ = timed([b("sample-paths"), "--connectivity", conn, "--scans-file", w("scans.txt"), "-n",
                         str(args.paths), "--seed", "1", "--threads", T, "-o", w("paths.json")])
    with open(w("paths.json")) as f:
        paths = json.load(f)
    texts = [s for p in r2r for s in p["instructions"]]
    per_path_a = 3
    n_b = (args.instructions - per_path_a * len(paths)) // 3  # paths that get 3 more in the second file
    k = 0
    files = []
    for name, subset in (("instructions_a.json", paths), ("instructions_b.json", paths[:max(0, n_b)])):
        out = []
        for p in subset:
            q = dict(p)
            q["instructions"] = [texts[(k + j) % len(texts)] for j in range(3)]
            k += 3
            out.append(q)
        with open(w(name), "w") as f:
            json.dump(out, f)
        files.append(w(name))
    n_instr = k

    t_trip, log_trip = timed([b("make-triplets"), "--instructions", *files, "--connectivity", conn, "--features",
                              w("features"), "--threads", T, "-o", w("triplets")])
    ts = nd.TripletSet(w("triplets"))
    n_trip = len(ts)
    t_shards, log_shards = timed([b("pretrain-shards"), "--triplets", w("triplets"), "--bert-vocab", bert,
                                  "--threads", T, "-o", w("pretrain")])
    shard_bytes = du(w("pretrain"))

    # Readers: the C++ one through pretrain-batches (no output file), the Python one in-process.
    n_batches = 400
    t_cpp, log_cpp = timed([b("pretrain-batches"), "--data", w("pretrain"), "--features", w("features"), "--batch",
                            "96", "--batches", str(n_batches), "--threads", T])
    cpp_rate = float(log_cpp.split("samples in ")[1].split(" s")[0])
    cpp_samples_s = n_batches * 96 / cpp_rate
    reader = nd.PretrainReader(w("pretrain"), w("features"), seed=0)
    order = reader.epoch_order(0)
    t = time.perf_counter()
    py_batches = 10
    for i in range(py_batches):
        reader.batch(order, 0, i, 96)
    py_samples_s = py_batches * 96 / (time.perf_counter() - t)

    # References.
    sub = []
    for p in paths[:20000 // 3 + 1]:
        q = dict(p)
        q["instructions"] = [texts[j % len(texts)] for j in range(3)]
        sub.append(q)
    py_trip, py_graph_s, py_trip_s = python_triplets_peer(conn, sub)
    disk = write_rate(w("write-test.bin"), min(shard_bytes, 2 << 30))

    total = t_trip + t_shards
    print(f"PREVALENT-scale corpus on {os.cpu_count()} cores, --threads {T}")
    print(f"  inputs: {len(paths):,} sampled paths (sample-paths {t_sample:.2f} s), {n_instr:,} instructions in 2 "
          f"files merged per path_id, a {du(w('features')) / 1e9:.2f} GB feature store")
    print(f"  make-triplets:   {t_trip:6.2f} s  {n_instr:,} instructions -> {n_trip:,} triplets "
          f"({n_trip / n_instr:.2f} per instruction), {n_trip / t_trip:,.0f} triplets/s")
    print(f"                   Python peer (networkx, less work): {py_trip / py_trip_s:,.0f} triplets/s "
          f"(+{py_graph_s:.1f} s building graphs) -> make-triplets = {n_trip / t_trip / (py_trip / py_trip_s):.1f}x")
    print(f"  pretrain-shards: {t_shards:6.2f} s  {shard_bytes / 1e9:.2f} GB of shards, {n_trip / t_shards:,.0f} records/s,"
          f" {shard_bytes / t_shards / 1e9:.2f} GB/s = {shard_bytes / t_shards / disk:.2f} of this disk's sequential "
          f"write ({disk / 1e9:.2f} GB/s)")
    print(f"  both stages:     {total:6.2f} s (aim: under 120 s)")
    print(f"  reader (C++):    {cpp_samples_s:,.0f} samples/s = {cpp_samples_s / 96:.1f} batches of 96/s "
          f"(masked tokens, labels, visual [96, 36, 2176] float32) = {cpp_samples_s / 768:.2f} steps/s of the "
          f"paper's 8 GPUs x 96")
    print(f"  reader (Python): {py_samples_s:,.0f} samples/s (numpy) -> C++ = {cpp_samples_s / py_samples_s:.1f}x")
    print("  logs:")
    for log in (log_trip, log_shards, log_cpp):
        print("    " + log.splitlines()[-1])
    if not args.keep:
        shutil.rmtree(args.work, ignore_errors=True)


if __name__ == "__main__":
    main()
