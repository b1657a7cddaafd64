#!/usr/bin/env python3
"""Scaling benchmark: featurize and synth-instructions under `mpirun -np 1` and `-np 2`, each rank
on one thread, on a synthetic world made here. Prints throughput (views/s, instructions/s) and
the parallel efficiency  rate(2 ranks) / (2 * rate(1 rank)), and checks the outputs are equal.

    bench_scaling.py --bin build/bin [--houses 10] [--paths 2000] [--work /tmp/navforge-bench-scaling]
"""
import argparse
import filecmp
import os
import resource
import shutil
import subprocess
import sys
import time

ENV = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")


def run(cmd, **kw):
    subprocess.run(cmd, check=True, env=ENV, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, **kw)


def timed(cmd):
    """Wall seconds and the CPU seconds the command's processes used (user + system)."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    run(cmd)
    wall = time.perf_counter() - t0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def best_of(runs, make_cmd):
    """The fastest of `runs` tries for 1 and for 2 ranks, interleaved (1, 2, 1, 2, ...) so that
    a noisy stretch of the shared machine does not fall on one side only."""
    best = {}
    for _ in range(runs):
        for n in (1, 2):
            out = make_cmd(n)
            wall, cpu = timed(out[0])
            if n not in best or wall < best[n][0]:
                best[n] = (wall, cpu)
            out[1]()
    return best


def mpirun(n, cmd):
    return ["mpirun", "-np", str(n), "--oversubscribe", "--mca", "btl", "self,vader", "--bind-to", "none"] + cmd


def same_tree(a, b):
    c = filecmp.dircmp(a, b)
    return not (c.left_only or c.right_only or c.diff_files) and all(
        same_tree(os.path.join(a, d), os.path.join(b, d)) for d in c.common_dirs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--houses", type=int, default=4)
    ap.add_argument("--paths", type=int, default=1000)
    ap.add_argument("--runs", type=int, default=2, help="tries per configuration; the fastest counts")
    ap.add_argument("--work", default="/tmp/navforge-bench-scaling")
    a = ap.parse_args()
    b = os.path.abspath(a.bin)
    src = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    shutil.rmtree(a.work, ignore_errors=True)
    os.makedirs(a.work)
    os.chdir(a.work)
    run([f"{b}/make-houses", "--houses", str(a.houses), "--seed", "1", "-o", "houses"])
    run([f"{b}/mesh-graph", "--meshes", "houses", "--seed", "1", "--threads", "2", "-o", "graphs"])
    run([f"{b}/render-skyboxes", "--connectivity", "graphs", "--meshes", "houses", "--face-size", "128", "--threads", "2",
         "-o", "images"])
    run(["/usr/bin/python3", f"{src}/tests/reference/export_resnet.py", "--arch", "resnet18", "--seed", "0",
         "--onnx", "resnet18.onnx"])
    viewpoints = sum(open(f"graphs/{s}_connectivity.json").read().count('"image_id"')
                     for s in open("graphs/scans.txt").read().split())

    print(f"bench_scaling: {a.houses} synthetic houses, {viewpoints} viewpoints; every rank on 1 thread; "
          f"{os.cpu_count()} cores")
    feat = [f"{b}/featurize", "--connectivity", "graphs", "--images", "images", "--model", "resnet18.onnx", "--preset",
            "torchvision", "--width", "160", "--height", "120", "--input-size", "128x96", "--per-shard", "16",
            "--threads", "1"]
    def feat_cmd(n):
        shutil.rmtree(f"features.{n}", ignore_errors=True)
        return mpirun(n, feat + ["-o", f"features.{n}"]), lambda: None
    best = best_of(a.runs, feat_cmd)
    rates = {}
    for n in (1, 2):
        wall, cpu = best[n]
        rates[n] = viewpoints * 36 / wall
        print(f"featurize, {n} rank(s): {wall:.1f} s ({cpu / wall:.2f} cores busy), {rates[n]:.1f} views/s")
    print(f"featurize: speed-up {rates[2] / rates[1]:.2f}x, efficiency {rates[2] / (2 * rates[1]):.2f}; "
          f"outputs equal: {same_tree('features.1', 'features.2')}")

    run([f"{b}/sample-paths", "--connectivity", "graphs", "-n", str(a.paths), "--seed", "2", "-o", "paths.json"])
    run([f"{b}/make-house-instructions", "--houses", "houses", "--connectivity", "graphs", "--paths", "paths.json",
         "-k", "1", "--seed", "1", "-o", "templates.json"])
    run([f"{b}/train-speaker", "--connectivity", "graphs", "--features", "features.1", "--train", "templates.json",
         "--min-count", "1", "--iterations", "5", "--batch", "32", "--threads", "2", "--seed", "1", "-o", "speaker"])
    synth = [f"{b}/synth-instructions", "--speaker", "speaker/last.safetensors", "--connectivity", "graphs", "--features",
             "features.1", "--paths", "paths.json", "--mode", "beam", "--beam", "3", "--threads", "1"]
    best = best_of(a.runs, lambda n: (mpirun(n, synth + ["-o", f"synth.{n}.json"]), lambda: None))
    for n in (1, 2):
        wall, cpu = best[n]
        rates[n] = a.paths / wall
        print(f"synth-instructions (beam 3), {n} rank(s): {wall:.1f} s ({cpu / wall:.2f} cores busy), "
              f"{rates[n]:.1f} instructions/s")
    print(f"synth-instructions: speed-up {rates[2] / rates[1]:.2f}x, efficiency {rates[2] / (2 * rates[1]):.2f}; "
          f"outputs equal: {filecmp.cmp('synth.1.json', 'synth.2.json', shallow=False)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
