#!/usr/bin/python3
"""navforge_sim benchmark: makeAction + getState steps/s through the Python module, beside the same
walk on the C++ core (bench-sim) and on the pure-Python statement of MatterSim
(tests/reference/mattersim_reference.py), in one run.

  bench_sim.py --bin build/bin --python build/python --shared ../shared [--batch 64] [--steps 200] [--rounds 3]
  bench_sim.py ... --threads [1,2,8]   # N simulators in N Python threads: steps/s and the speed-up over 1

Rendering off: the 90 Matterport graphs. Rendering on (640x480): a generated grid world with
skyboxes (every viewpoint has one). With --threads, each thread walks its own simulator (batch 1,
rendering on and off); the speed-up should follow the cores while rendering dominates.
"""
import argparse
import math
import os
import re
import subprocess
import sys
import tempfile
import threading
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "tests", "reference"))
import mattersim_reference  # noqa: E402


def starts(conn, batch):
    scans = sorted(f[:-len("_connectivity.json")] for f in os.listdir(conn) if f.endswith("_connectivity.json"))
    import json
    included = []
    for s in scans:
        with open(os.path.join(conn, f"{s}_connectivity.json")) as f:
            included.append([v["image_id"] for v in json.load(f) if v["included"]])
    return ([scans[b % len(scans)] for b in range(batch)],
            [included[b % len(scans)][(b // len(scans)) % len(included[b % len(scans)])] for b in range(batch)])


def simulator(MatterSim, conn, images, render, batch, w, h):
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(conn)
    if images:
        sim.setDatasetPath(images)
    sim.setRenderingEnabled(render)
    sim.setDiscretizedViewingAngles(True)
    sim.setCameraResolution(w, h)
    sim.setCameraVFOV(math.radians(60))
    sim.setBatchSize(batch)
    sim.initialize()
    return sim


def module_rate(MatterSim, conn, images, render, batch, steps, w, h):
    sim = simulator(MatterSim, conn, images, render, batch, w, h)
    scan, vp = starts(conn, batch)
    sim.newEpisode(scan, vp, [0.0] * batch, [0.0] * batch)
    t0 = time.perf_counter()
    for t in range(steps):
        index, heading = [], []
        for s in sim.getState():
            n = len(s.navigableLocations)
            index.append(1 + t % (n - 1) if n > 1 else 0)
            heading.append(0.0 if n > 1 else 1.0)
        sim.makeAction(index, heading, [0.0] * batch)
    return batch * steps / (time.perf_counter() - t0)


def threaded_rate(MatterSim, conn, images, render, threads, steps, w, h):
    """Steps/s of `threads` simulators (batch 1), each walked by its own Python thread: all the
    steps over the time from the first thread's start to the last one's end (each thread clocks
    itself: with the GIL kept, a walk may be over before the main thread runs again)."""
    start = threading.Barrier(threads)
    spans = []

    def walk(k):
        sim = simulator(MatterSim, conn, images, render, 1, w, h)
        scan, vp = starts(conn, k + 1)
        sim.newEpisode([scan[k]], [vp[k]], [0.0], [0.0])
        start.wait()
        t0 = time.perf_counter()
        for t in range(steps):
            n = len(sim.getState()[0].navigableLocations)
            sim.makeAction([1 + t % (n - 1) if n > 1 else 0], [0.0 if n > 1 else 1.0], [0.0])
        spans.append((t0, time.perf_counter()))

    pool = [threading.Thread(target=walk, args=(k,)) for k in range(threads)]
    for t in pool:
        t.start()
    for t in pool:
        t.join()
    return threads * steps / (max(e for _, e in spans) - min(b for b, _ in spans))


def reference_rate(conn, batch, steps):
    sims = [mattersim_reference.Simulator(conn) for _ in range(batch)]
    scan, vp = starts(conn, batch)
    for s, a, b in zip(sims, scan, vp):
        s.newEpisode(a, b, 0.0, 0.0)
    t0 = time.perf_counter()
    for t in range(steps):
        for s in sims:
            n = len(s.getState().navigableLocations)
            s.makeAction(1 + t % (n - 1) if n > 1 else 0, 0.0 if n > 1 else 1.0, 0.0)
    return batch * steps / (time.perf_counter() - t0)


def core_rate(args, conn, images, render, w, h):
    cmd = [os.path.join(args.bin, "bench-sim"), "--connectivity", conn, "--batch", str(args.batch), "--steps",
           str(args.steps), "--width", str(w), "--height", str(h)]
    if render:
        cmd += ["--images", images, "--render"]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
    return float(re.search(r"([0-9.]+) steps/s", out).group(1))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--python", default="build/python")
    ap.add_argument("--shared", default="../shared")
    ap.add_argument("--batch", type=int, default=64)
    ap.add_argument("--steps", type=int, default=200)
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--threads", nargs="?", const="1,2,8", default=None,
                    help="N simulators in N threads instead (a comma list; default 1,2,8)")
    args = ap.parse_args()
    sys.path.insert(0, args.python)
    import navforge_sim as MatterSim
    conn = os.path.join(args.shared, "data", "matterport", "connectivity")
    with tempfile.TemporaryDirectory(prefix="navforge-bench-sim-") as tmp:
        world = os.path.join(tmp, "world")
        subprocess.run([os.path.join(args.bin, "make-grid-world"), "--houses", "4", "--min-side", "4", "--max-side", "5",
                        "--seed", "1", "--skyboxes", "256", "-o", world],
                       check=True, capture_output=True)
        images = os.path.join(world, "images")
        if args.threads:
            counts = [int(n) for n in args.threads.split(",")]
            for label, render in (("rendering 640x480", True), ("no rendering", False)):
                steps = args.steps if render else 20 * args.steps
                rates = {n: 0.0 for n in counts}
                for _ in range(args.rounds):  # interleaved rounds, best of each
                    for n in counts:
                        rates[n] = max(rates[n], threaded_rate(MatterSim, world, images, render, n, steps, 640, 480))
                print(f"{label}, grid world, {os.cpu_count()} cores: " + "   ".join(
                    f"{n} thread{'s' if n > 1 else ''} {rates[n]:8.0f} steps/s ({rates[n] / rates[counts[0]]:.2f}x)"
                    for n in counts), flush=True)
            return
        for label, c, im, render, w, h in (("no rendering, 90 Matterport graphs", conn, None, False, 640, 480),
                                           ("rendering 640x480, grid world skyboxes", world, images, True, 640, 480)):
            mod = core = 0.0
            for _ in range(args.rounds):  # interleaved rounds, best of each: the machine's speed drifts
                mod = max(mod, module_rate(MatterSim, c, im, render, args.batch, args.steps, w, h))
                core = max(core, core_rate(args, c, im, render, w, h))
            line = f"{label}: navforge_sim {mod:9.0f} steps/s   C++ core {core:9.0f}   module/core {mod / core:.2f}"
            if not render:
                peer = max(reference_rate(c, args.batch, args.steps // 4) for _ in range(args.rounds))
                line += f"   pure-Python MatterSim statement {peer:7.0f}   module/python {mod / peer:.1f}x"
            print(line, flush=True)


if __name__ == "__main__":
    main()
