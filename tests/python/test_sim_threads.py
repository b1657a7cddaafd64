"""navforge_sim under Python threads (docs/simulator.md, "Threads").

Each program runs in a fresh interpreter with a time limit, so that a deadlock fails the test
instead of hanging it, and so that the module's first use happens on the threads themselves:

- two simulators in two threads, rendering off, with no call on the main thread first (the
  pattern of a threaded data loader; it used to deadlock in the first getState);
- one simulator shared by two threads calling getState/makeAction at random (it used to crash):
  every state each thread sees is valid for the graph;
- eight simulators in eight threads with rendering on and features from a store: each thread's
  observations (viewpoints, views, image bytes, features) equal those of the same walk replayed
  on one thread afterwards, so no simulator disturbs another;
- a random state machine of every entry point (settings, initialize, episodes, actions, states,
  close; valid and invalid arguments) from two threads on one simulator: only MatterSim's
  exceptions, never a crash.

With NAVFORGE_SIM_PRELOAD set (the sanitized build's runtime: tests/CMakeLists.txt), the same
programs run against the AddressSanitizer/UBSan build of the module.

    PYTHONPATH=build/python NAVFORGE_BIN=build/bin python3 tests/python/test_sim_threads.py
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from test_pipeline import included_keys, run, scans_of, write_feature_tsv  # noqa: E402

MODULE_DIR = os.environ.get("NAVFORGE_PYTHON", os.path.join(ROOT, "build", "python"))
STEPS = int(os.environ.get("NAVFORGE_THREAD_STEPS", "2000"))
TIMEOUT = int(os.environ.get("NAVFORGE_THREAD_TIMEOUT", "240"))

# What every program starts with: the module, the world, and a check of one state against the graph.
PRELUDE = r"""
import json, math, os, random, sys, threading, zlib
sys.path.insert(0, os.environ["MODULE_DIR"])
import navforge_sim as MatterSim
world, store, steps = os.environ["WORLD"], os.environ["STORE"], int(os.environ["STEPS"])
graph = {}
for f in sorted(os.listdir(world)):
    if f.endswith("_connectivity.json"):
        scan = f[:-len("_connectivity.json")]
        vps = json.load(open(os.path.join(world, f)))
        ids = [v["image_id"] for v in vps]
        graph[scan] = {v["image_id"]: {ids[j] for j, u in enumerate(v["unobstructed"]) if u and vps[j]["included"]}
                       for v in vps if v["included"]}
scans = sorted(graph)

def simulator(rendering=False, features=False, batch=1):
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(world)
    sim.setDatasetPath(os.path.join(world, "images"))
    if features:
        sim.setFeaturesPath(store)
    sim.setCameraResolution(32, 24)
    sim.setCameraVFOV(math.radians(60))
    sim.setRenderingEnabled(rendering)
    sim.setDiscretizedViewingAngles(True)
    sim.setBatchSize(batch)
    sim.initialize()
    return sim

def start(k):
    scan = scans[k % len(scans)]
    return scan, sorted(graph[scan])[k % len(graph[scan])]

def check(s, rendering=False):
    here = s.location.viewpointId
    assert here in graph[s.scanId], (s.scanId, here)
    assert s.navigableLocations[0].viewpointId == here
    for loc in s.navigableLocations[1:]:
        assert loc.viewpointId in graph[s.scanId][here], (here, loc.viewpointId)
    assert 0 <= s.viewIndex < 36
    assert s.rgb.shape == (24, 32, 3), s.rgb.shape

def run_threads(target, n):
    # target(k) on n threads at once; a thread still running near the time limit is a deadlock, and
    # any exception a thread raised fails the program.
    errors = []
    def guarded(k):
        try:
            target(k)
        except BaseException as e:
            errors.append(repr(e))
    threads = [threading.Thread(target=guarded, args=(k,)) for k in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=float(os.environ["TIMEOUT"]) - 10)
    if any(t.is_alive() for t in threads):
        print("threads still running: a deadlock", flush=True)
        os._exit(3)
    if errors:
        print("errors in the threads:", errors[:3], flush=True)
        sys.exit(4)
"""

# Two simulators, two threads, nothing called on the main thread first.
TWO_SIMULATORS = PRELUDE + r"""
def walk(k):
    sim = simulator()
    scan, vp = start(k)
    sim.newEpisode([scan], [vp], [0.0], [0.0])
    rng = random.Random(k)
    for _ in range(steps):
        s = sim.getState()[0]
        check(s)
        n = len(s.navigableLocations)
        sim.makeAction([rng.randrange(n)], [rng.choice([-1.0, 0.0, 1.0])], [rng.choice([-1.0, 0.0, 1.0])])
run_threads(walk, 2)
print("ok", 2 * steps, flush=True)
"""

# One simulator, two threads. An index read by one thread may be stale when it acts (the other
# thread moved the agent): MatterSim answers that with ValueError, and so must we.
ONE_SIMULATOR = PRELUDE + r"""
sim = simulator(rendering=True, features=True)
scan, vp = start(0)
sim.newEpisode([scan], [vp], [0.0], [0.0])
check(sim.getState()[0], True)
stale = [0]
def walk(k):
    rng = random.Random(k)
    for _ in range(steps):
        s = sim.getState()[0]
        check(s, True)
        assert s.features.shape == (36, 4)
        try:
            sim.makeAction([rng.randrange(len(s.navigableLocations))], [rng.choice([-1.0, 0.0, 1.0])], [0.0])
        except ValueError as e:
            assert "Invalid action index" in str(e), e
            stale[0] += 1
run_threads(walk, 2)
assert sim.getState()[0].step + stale[0] == 2 * steps, (sim.getState()[0].step, stale[0])
print("ok", 2 * steps, "stale", stale[0], flush=True)
"""

# Eight simulators in eight threads, rendering and features on; then the same walks on one thread.
EIGHT_SIMULATORS = PRELUDE + r"""
def walk(k, out):
    sim = simulator(rendering=True, features=True, batch=2)
    (s0, v0), (s1, v1) = start(k), start(k + 3)
    sim.newEpisode([s0, s1], [v0, v1], [0.5 * k, 1.0], [0.0, 0.0])
    rng = random.Random(100 + k)
    for _ in range(steps // 2):
        states = sim.getState()
        for s in states:
            check(s, True)
            out.append((s.scanId, s.location.viewpointId, s.viewIndex, zlib.crc32(s.rgb.tobytes()),
                        zlib.crc32(s.features.tobytes())))
        sim.makeAction([rng.randrange(len(s.navigableLocations)) for s in states],
                       [rng.choice([-1.0, 0.0, 1.0]) for _ in states], [rng.choice([-1.0, 0.0, 1.0]) for _ in states])

threaded = [[] for _ in range(8)]
run_threads(lambda k: walk(k, threaded[k]), 8)
for k in range(8):
    alone = []
    walk(k, alone)
    assert alone == threaded[k], "simulator %d saw other observations in threads" % k
print("ok", 8 * steps, flush=True)
"""

# Every entry point in random order from two threads on one simulator.
STATE_MACHINE = PRELUDE + r"""
allowed = (ValueError, IndexError, RuntimeError, TypeError)
sim = MatterSim.Simulator()
calls = [0]
def one_call(rng):
    c = rng.randrange(14)
    scan, vp = start(rng.randrange(50))
    b = rng.choice([1, 2])
    if c == 0: sim.setNavGraphPath(rng.choice([world, world + "/nowhere"]))
    elif c == 1: sim.setDatasetPath(os.path.join(world, "images"))
    elif c == 2: sim.setRenderingEnabled(rng.random() < 0.5)
    elif c == 3: sim.setCameraResolution(rng.choice([0, 8, 32]), rng.choice([6, 24]))
    elif c == 4: sim.setDiscretizedViewingAngles(rng.random() < 0.5)
    elif c == 5: sim.setBatchSize(rng.choice([0, 1, 2]))
    elif c == 6: sim.setFeaturesPath(rng.choice([store, world]))
    elif c == 7: sim.initialize()
    elif c == 8: sim.newEpisode([scan] * b, [rng.choice([vp, "nowhere"])] * b, [rng.uniform(-7, 7)] * b, [0.0] * b)
    elif c == 9: sim.newEpisode(scan, vp, rng.uniform(-7, 7), rng.uniform(-1, 1))
    elif c == 10: sim.makeAction([rng.randrange(-1, 6)] * b, [rng.uniform(-2, 2)] * b, [rng.uniform(-2, 2)] * b)
    elif c == 11:
        st = sim.getState()
        for s in (st if isinstance(st, list) else [st]):
            assert s.location.viewpointId in graph[s.scanId]
    elif c == 12: sim.setElevationLimits(rng.uniform(-2, 0.5), rng.uniform(-0.5, 2))
    else: sim.close()
def fuzz(k):
    rng = random.Random(7 + k)
    for _ in range(steps):
        try:
            one_call(rng)
        except allowed:
            pass
        calls[0] += 1
run_threads(fuzz, 2)
print("ok", calls[0], flush=True)
"""


class SimulatorThreads(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="navforge-sim-threads-")
        cls.world = os.path.join(cls.tmp, "world")
        run("make-grid-world", "--houses", 3, "--min-side", 3, "--max-side", 4, "--exclude-fraction", 0.1,
            "--seed", 9, "--skyboxes", 16, "-o", cls.world)
        write_feature_tsv(os.path.join(cls.tmp, "f.tsv"), included_keys(cls.world, scans_of(cls.world)), 4, 1)
        cls.store = os.path.join(cls.tmp, "features")
        run("feature-store", "import-tsv", os.path.join(cls.tmp, "f.tsv"), "-o", cls.store)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def program(self, code, steps=STEPS):
        env = dict(os.environ, MODULE_DIR=MODULE_DIR, WORLD=self.world, STORE=self.store, STEPS=str(steps),
                   TIMEOUT=str(TIMEOUT))
        if os.environ.get("NAVFORGE_SIM_PRELOAD"):
            env["LD_PRELOAD"] = os.environ["NAVFORGE_SIM_PRELOAD"]
            # The interpreter is not instrumented: its own allocations are not leaks of ours.
            env.setdefault("ASAN_OPTIONS", "detect_leaks=0:abort_on_error=1")
            env.setdefault("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1")
        try:
            p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=TIMEOUT)
        except subprocess.TimeoutExpired:
            p = None
        if p is None:
            self.fail(f"the program did not finish in {TIMEOUT} s: a deadlock")
        self.assertEqual(p.returncode, 0, f"exit {p.returncode}\n{p.stdout}\n{p.stderr[-4000:]}")
        self.assertIn("ok", p.stdout)
        print(self.id().rsplit(".", 1)[-1], p.stdout.strip(), file=sys.stderr)

    def test_two_simulators_in_two_threads_without_warm_up(self):
        self.program(TWO_SIMULATORS)

    def test_one_simulator_shared_by_two_threads(self):
        self.program(ONE_SIMULATOR)

    def test_eight_simulators_rendering_in_eight_threads(self):
        self.program(EIGHT_SIMULATORS)

    def test_every_entry_point_in_random_order_from_two_threads(self):
        self.program(STATE_MACHINE)


if __name__ == "__main__":
    unittest.main()
