"""eval-nav against an independent statement of the metrics (tests/reference/nav_metrics_reference.py)
on thousands of random and shortest-path trajectories over the shared graphs, on hand-made
trajectories with known values, and on bad submissions.

    NAVFORGE_BIN=build/bin NAVFORGE_SHARED=../shared python3 tests/python/test_eval_nav.py
"""
import json
import math
import os
import random
import shutil
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "reference"))
import nav_metrics_reference as ref  # noqa: E402
from test_pipeline import CONN, HAVE_SHARED, REQUIRE_SHARED, SHARED, load_json, run  # noqa: E402

KEYS = ("TL", "NE", "SR", "OSR", "SPL", "nDTW", "SDTW", "CLS", "steps", "shortest")


def write_json(path, obj):
    with open(path, "w") as f:
        json.dump(obj, f)


def submission(trajs):
    return [{"instr_id": i, "trajectory": [[v, 0.0, 0.0] for v in t]} for i, t in trajs.items()]


class HandMade(unittest.TestCase):
    """A line A-B-C-D-E, 2 m apart, and F 1 m off C; the episode is A -> D (6 m)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="navforge-evalnav-")
        pos = {"A": (0, 0), "B": (2, 0), "C": (4, 0), "D": (6, 0), "E": (8, 0), "F": (4, 1)}
        edges = {("A", "B"), ("B", "C"), ("C", "D"), ("D", "E"), ("C", "F")}
        names = list(pos)
        conn = []
        for a in names:
            x, y = pos[a]
            conn.append({"image_id": a, "pose": [1, 0, 0, x, 0, 1, 0, y, 0, 0, 1, 1.5, 0, 0, 0, 1], "included": True,
                         "visible": [(a, b) in edges or (b, a) in edges for b in names],
                         "unobstructed": [(a, b) in edges or (b, a) in edges for b in names], "height": 1.5})
        cls.conn = os.path.join(cls.tmp, "conn")
        os.makedirs(cls.conn)
        write_json(os.path.join(cls.conn, "line_connectivity.json"), conn)
        cls.split = os.path.join(cls.tmp, "split.json")
        write_json(cls.split, [{"distance": 6.0, "scan": "line", "path_id": 7, "path": ["A", "B", "C", "D"],
                                "heading": 0.0, "instructions": ["walk", "go", "again", "once more", "stop"]}])

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def evaluate(self, trajs, expect=0):
        sub = os.path.join(self.tmp, "sub.json")
        write_json(sub, submission(trajs))
        out, per = os.path.join(self.tmp, "m.json"), os.path.join(self.tmp, "per.json")
        for f in (out, per):
            if os.path.exists(f):
                os.remove(f)
        p = run("eval-nav", "--connectivity", self.conn, "--split", f"hand={self.split}", "--trajectories", sub,
                "-o", out, "--per-episode", per, expect=expect)
        if expect:
            self.assertFalse(os.path.exists(out))
            return p.stderr
        return load_json(out), load_json(per)

    def test_known_values(self):
        m, per = self.evaluate({"7_0": "ABCD", "7_1": "ABC", "7_2": "ABCDED", "7_3": "A", "7_4": "AABBCCD"})
        e = per["7_0"]
        for k, v in (("TL", 6), ("NE", 0), ("SR", 1), ("OSR", 1), ("SPL", 1), ("nDTW", 1), ("SDTW", 1), ("CLS", 1)):
            self.assertAlmostEqual(e[k], v, places=12, msg=k)
        e = per["7_1"]  # two metres short: still a success
        self.assertAlmostEqual(e["TL"], 4)
        self.assertAlmostEqual(e["NE"], 2)
        self.assertEqual((e["SR"], e["SPL"]), (1.0, 1.0))
        self.assertAlmostEqual(e["nDTW"], math.exp(-2 / 12), places=12)
        pc = (3 + math.exp(-2 / 3)) / 4
        epl = pc * 6
        self.assertAlmostEqual(e["CLS"], pc * epl / (epl + abs(epl - 4)), places=12)
        e = per["7_2"]  # past the goal and back
        self.assertAlmostEqual(e["TL"], 10)
        self.assertAlmostEqual(e["SPL"], 0.6)
        self.assertAlmostEqual(e["nDTW"], math.exp(-2 / 12), places=12)
        e = per["7_3"]  # never moved
        self.assertEqual((e["TL"], e["NE"], e["SR"], e["OSR"], e["SPL"]), (0.0, 6.0, 0.0, 0.0, 0.0))
        e = per["7_4"]  # turns in place change nothing but the steps
        self.assertEqual(e["steps"], 6)
        for k in ("TL", "NE", "SR", "SPL", "nDTW", "CLS"):
            self.assertAlmostEqual(e[k], per["7_0"][k], places=12)
        self.assertEqual(m["splits"]["hand"]["episodes"], 5)
        self.assertAlmostEqual(m["total"]["SR"], 0.8)

    def test_bad_submissions_are_named(self):
        good = {"7_0": "ABCD", "7_1": "ABC", "7_2": "A", "7_3": "A", "7_4": "A"}
        err = self.evaluate({**good, "7_1": "AC"}, expect=1)
        self.assertIn("instr_id 7_1", err)
        self.assertIn("not neighbours", err)
        err = self.evaluate({**good, "9_0": "A"}, expect=1)
        self.assertIn("instr_id 9_0 is in none of the splits", err)
        err = self.evaluate({k: v for k, v in good.items() if k != "7_3"}, expect=1)
        self.assertIn("1 of 5 instructions have no trajectory, the first instr_id 7_3", err)
        err = self.evaluate({**good, "7_2": "BCD"}, expect=1)
        self.assertIn("not at the episode's start A", err)
        err = self.evaluate({**good, "7_2": "AZ"}, expect=1)
        self.assertIn("viewpoint Z is not in scan line", err)
        sub = os.path.join(self.tmp, "dup.json")
        write_json(sub, submission(good) + submission({"7_0": "A"}))
        p = run("eval-nav", "--connectivity", self.conn, "--split", self.split, "--trajectories", sub, expect=1)
        self.assertIn("instr_id 7_0 is given twice", p.stderr)
        write_json(sub, [{"instr_id": "7_0", "trajectory": [["A", "north", 0]]}])
        p = run("eval-nav", "--connectivity", self.conn, "--split", self.split, "--trajectories", sub, expect=1)
        self.assertIn("non-numeric angle", p.stderr)


@unittest.skipUnless(HAVE_SHARED or REQUIRE_SHARED, "reference data not found: set NAVFORGE_SHARED")
class SharedGraphs(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="navforge-evalnav-shared-")

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_shortest_path_oracle_on_train(self):
        split = os.path.join(SHARED, "data", "r2r", "R2R_train.json")
        data = load_json(split)
        trajs = {f"{p['path_id']}_{j}": p["path"] for p in data for j in range(len(p["instructions"]))}
        sub = os.path.join(self.tmp, "oracle.json")
        write_json(sub, submission(trajs))
        out = os.path.join(self.tmp, "oracle-metrics.json")
        run("eval-nav", "--connectivity", CONN, "--split", f"train={split}", "--trajectories", sub, "-o", out)
        m = load_json(out)["splits"]["train"]
        self.assertEqual(m["episodes"], 14039)
        for k in ("SR", "OSR", "SPL", "nDTW", "SDTW", "CLS"):
            self.assertAlmostEqual(m[k], 1.0, places=12, msg=k)
        self.assertAlmostEqual(m["NE"], 0.0, places=12)

    def test_random_and_shortest_trajectories_match_the_reference(self):
        rng = random.Random(5)
        splits = {name: os.path.join(SHARED, "data", "r2r", f"R2R_{name}.json") for name in ("val_seen", "train")}
        episodes = []  # (instr_id, scan, gold path)
        for name, f in splits.items():
            data = load_json(f)
            if name == "train":
                data = data[:700]
                write_json(os.path.join(self.tmp, "train_part.json"), data)
                splits[name] = os.path.join(self.tmp, "train_part.json")
            episodes += [(f"{p['path_id']}_{j}", p["scan"], p["path"]) for p in data for j in range(len(p["instructions"]))]
        graphs, dist = {}, {}
        trajs = {}
        for k, (iid, scan, gold) in enumerate(episodes):
            if scan not in graphs:
                graphs[scan] = ref.load_graph(CONN, scan)
                dist[scan] = ref.distances(graphs[scan])
            g = graphs[scan]
            if k % 2 == 0:  # a random walk with turns in place
                t = [gold[0]]
                for _ in range(rng.randint(0, 12)):
                    t.append(t[-1] if rng.random() < 0.2 else rng.choice(sorted(g.neighbors(t[-1]))))
            else:  # the shortest path to a random viewpoint of the scan
                goal = rng.choice(sorted(dist[scan][gold[0]]))
                t = ref.nx.dijkstra_path(g, gold[0], goal)
            trajs[iid] = t
        self.assertGreater(len(trajs), 3000)
        sub = os.path.join(self.tmp, "random.json")
        write_json(sub, submission(trajs))
        per = os.path.join(self.tmp, "per.json")
        out = os.path.join(self.tmp, "metrics.json")
        run("eval-nav", "--connectivity", CONN, *[f"--split={n}={f}" for n, f in splits.items()], "--trajectories", sub,
            "-o", out, "--per-episode", per, "--threads", 2)
        got = load_json(per)
        sums = {k: 0.0 for k in KEYS}
        for iid, scan, gold in episodes:
            want = ref.score(dist[scan], trajs[iid], gold)
            for k in KEYS:
                self.assertAlmostEqual(got[iid][k], want[k], delta=1e-9, msg=(iid, k))
                sums[k] += want[k]
        total = load_json(out)["total"]
        self.assertEqual(total["episodes"], len(episodes))
        for k in KEYS:
            self.assertAlmostEqual(total[k], sums[k] / len(episodes), delta=1e-9)
        self.assertGreater(total["SR"], 0.05)  # the mix has successes and failures
        self.assertLess(total["SR"], 0.9)


if __name__ == "__main__":
    unittest.main(verbosity=2)
