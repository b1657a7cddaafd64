"""MatterSim's discretized agent, checked on every step of R2R train (14,039 instructions on the
shared graphs): make-triplets and its PREVALENT, HAMT and DUET exports against an independent
Python statement of the simulator and of the writers that run it (tests/reference/
mattersim_reference.py, written from docs/conventions.md). Also: --agent continuous keeps
navforge's earlier steps (the direction of each hop).

    NAVFORGE_BIN=build/bin NAVFORGE_SHARED=../shared python3 tests/python/test_conventions.py
"""
import json
import math
import os
import shutil
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "reference"))
import mattersim_reference as ms  # noqa: E402
from test_pipeline import (BERT, CONN, HAVE_SHARED, REQUIRE_SHARED, SHARED, included_keys, load_json,  # noqa: E402
                           load_jsonl, nd, run, scans_of, write_feature_tsv)

ANGLE_TOL = 2e-6  # the triplets store float32 angles


def same_angle(a, b):
    return abs(math.remainder(a - b, 2 * math.pi)) < ANGLE_TOL


@unittest.skipUnless(HAVE_SHARED or REQUIRE_SHARED, "reference data not found: set NAVFORGE_SHARED")
class DiscretizedAgentOnR2RTrain(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="navforge-conventions-")
        t = cls.tmp
        cls.r2r_file = os.path.join(SHARED, "data", "r2r", "R2R_train.json")
        cls.r2r = {p["path_id"]: p for p in load_json(cls.r2r_file)}
        scans = sorted({p["scan"] for p in cls.r2r.values()})
        write_feature_tsv(os.path.join(t, "f.tsv"), included_keys(CONN, scans), 1, 0)
        cls.store = os.path.join(t, "features")
        run("feature-store", "import-tsv", os.path.join(t, "f.tsv"), "-o", cls.store)
        cls.triplets = os.path.join(t, "triplets")
        run("make-triplets", "--instructions", cls.r2r_file, "--connectivity", CONN, "--features", cls.store,
            "--threads", 2, "-o", cls.triplets)
        cls.exports = {}
        for fmt in ("prevalent", "hamt", "duet"):
            cls.exports[fmt] = os.path.join(t, f"export.{fmt}")
            run("export-pretrain", "--triplets", cls.triplets, "--bert-vocab", BERT, "--format", fmt,
                "--threads", 2, "-o", cls.exports[fmt])
        # The reference, once per path: PREVALENT's writer and HAMT's fields on the triplets' walk.
        cls.ts = nd.TripletSet(cls.triplets)
        cls.table = cls.ts.instructions
        cls.cols = {name: cls.ts.column(name) for name in cls.ts.columns}
        sim = ms.Simulator(CONN)
        cand_cache = {}
        cls.walk, cls.ref, cls.hamt_ref = {}, {}, {}
        for i in range(len(cls.table)):
            pid = int(cls.table.path_id[i])
            if pid in cls.ref:
                continue
            p = cls.r2r[pid]
            first, n = int(cls.table.first_triplet[i]), int(cls.table.num_steps[i])
            walk = [cls.table.viewpoint(cls.cols["feature_index"][k]) for k in range(first, first + n)]
            cls.walk[pid] = walk
            cls.ref[pid] = ms.prevalent_trajectory(sim, p["scan"], walk, p["heading"])
            cls.hamt_ref[pid] = ms.hamt_record(sim, p["scan"], walk, p["heading"], cand_cache)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def test_manifest_names_the_agent(self):
        m = load_json(os.path.join(self.triplets, "manifest.json"))
        self.assertEqual(m["schema_version"], 2)
        self.assertEqual(m["extra"]["agent"], "discretized")
        self.assertEqual(m["provenance"]["arguments"]["agent"], "discretized")

    def test_start_headings_are_mattersims_snap(self):
        snapped = 0
        for i in range(len(self.table)):
            p = self.r2r[int(self.table.path_id[i])]
            k = int(self.table.first_triplet[i])
            h = float(self.cols["heading"][k])
            step = round(h / math.radians(30))
            self.assertAlmostEqual(h, step * math.radians(30), places=6)
            # MatterSim: heading mod 2 pi, lround(h / 30 deg), step 12 is 0; elevation 0
            want = math.floor(math.fmod(p["heading"], 2 * math.pi) / (math.pi / 6) + 0.5) % 12
            self.assertEqual(step % 12, want)
            self.assertEqual(int(self.cols["view_index"][k]), want + 12)
            self.assertEqual(float(self.cols["elevation"][k]), 0.0)
            snapped += 1
        self.assertEqual(snapped, 14039)

    def test_triplets_follow_the_discretized_teacher(self):
        steps = 0
        for i in range(len(self.table)):
            pid = int(self.table.path_id[i])
            ref = self.ref[pid]
            first, n = int(self.table.first_triplet[i]), int(self.table.num_steps[i])
            self.assertEqual(n, len(ref))
            for t in range(n):
                k, r = first + t, ref[t]
                c = self.cols
                self.assertEqual(int(c["view_index"][k]), r["view"], (pid, t))
                self.assertAlmostEqual(float(c["heading"][k]), r["heading"], delta=ANGLE_TOL)
                self.assertAlmostEqual(float(c["elevation"][k]), r["elevation"], delta=ANGLE_TOL)
                m = int(c["num_candidates"][k])
                self.assertEqual([self.table.viewpoint(x) for x in c["cand_feature_index"][k][:m]],
                                 [x["viewpoint"] for x in r["candidates"]], (pid, t))
                self.assertEqual(c["cand_view_index"][k][:m].tolist(), [x["view"] for x in r["candidates"]])
                for x, want in zip(c["cand_rel_heading"][k][:m], r["candidates"]):
                    self.assertAlmostEqual(float(x), want["rel_heading"], delta=ANGLE_TOL)
                for x, want in zip(c["cand_rel_elevation"][k][:m], r["candidates"]):
                    self.assertAlmostEqual(float(x), want["rel_elevation"], delta=ANGLE_TOL)
                self.assertEqual(int(c["teacher_action"][k]), r["action"])
                if r["action"]:
                    self.assertEqual(int(c["teacher_view"][k]), r["emd"][0])
                    self.assertAlmostEqual(float(c["teacher_rel_heading"][k]), r["emd"][1], delta=ANGLE_TOL)
                    self.assertAlmostEqual(float(c["teacher_rel_elevation"][k]), r["emd"][2], delta=ANGLE_TOL)
                steps += 1
        self.assertEqual(steps, len(self.ts))
        self.assertGreater(steps, 80000)

    def test_prevalent_export_is_what_its_writer_gives(self):
        records = load_json(self.exports["prevalent"])
        self.assertEqual(len(records), 14039)
        multiples = 0
        for rec in records:
            pid = int(rec["instr_id"].split("_")[0])
            ref, walk = self.ref[pid], self.walk[pid]
            self.assertEqual([p[1] for p in rec["path"]], walk)
            self.assertEqual([p[2] for p in rec["path"]], [r["view"] for r in ref])
            for p, r in zip(rec["path"], ref):
                self.assertAlmostEqual(p[3], r["heading"], delta=ANGLE_TOL)
                self.assertAlmostEqual(p[4], r["elevation"], delta=ANGLE_TOL)
                multiples += abs(p[3] / math.radians(30) - round(p[3] / math.radians(30))) < 1e-5
            self.assertEqual(rec["teacher_actions"], [r["action"] for r in ref])
            for e, r in zip(rec["teacher_action_emd"], ref):
                self.assertEqual(e[0], r["emd"][0])
                self.assertAlmostEqual(e[1], r["emd"][1], delta=ANGLE_TOL)
                self.assertAlmostEqual(e[2], r["emd"][2], delta=ANGLE_TOL)
        self.assertEqual(multiples, sum(len(r["path"]) for r in records))  # every heading is a view's

    def test_hamt_export_is_what_its_loader_computes(self):
        lines = load_jsonl(self.exports["hamt"])
        self.assertEqual(len(lines), len(self.r2r))
        steps = 0
        for h in lines:
            pid = int(h["instr_ids"][0].split("_")[0])
            ref = self.hamt_ref[pid]
            self.assertEqual(h["path"], self.walk[pid])
            self.assertEqual(h["path_viewindex"], ref["path_viewindex"])
            self.assertEqual(h["action_viewindex"], ref["action_viewindex"])
            for got, want in zip(h["abs_pos_angles"], ref["abs_pos_angles"]):
                self.assertAlmostEqual(got[0], want[0], delta=ANGLE_TOL)
                self.assertAlmostEqual(got[1], want[1], delta=ANGLE_TOL)
            for got, want in zip(h["rel_act_angles"], ref["rel_act_angles"]):  # the STOP entry has none
                self.assertTrue(same_angle(got[0], want[0]), (pid, got, want))
                self.assertAlmostEqual(got[1], want[1], delta=ANGLE_TOL)
                steps += 1
        self.assertGreater(steps, 18000)

    def test_duet_export_keeps_the_file_heading(self):
        # DUET's loader snaps nothing itself: it reads the file's heading and the candidate views.
        lines = load_jsonl(self.exports["duet"])
        self.assertEqual(len(lines), 14039)
        for d in lines:
            pid = int(d["instr_id"].split("_")[0])
            self.assertEqual(d["path"], self.walk[pid])
            self.assertAlmostEqual(d["heading"], self.r2r[pid]["heading"], places=12)

    def test_continuous_agent_is_the_direction_of_each_hop(self):
        out = os.path.join(self.tmp, "triplets-continuous")
        run("make-triplets", "--instructions", self.r2r_file, "--connectivity", CONN, "--features", self.store,
            "--agent", "continuous", "--threads", 2, "-o", out)
        m = load_json(os.path.join(out, "manifest.json"))
        self.assertEqual(m["extra"]["agent"], "continuous")
        ts = nd.TripletSet(out)
        heading, elevation = ts.column("heading"), ts.column("elevation")
        graphs = {}
        for i in range(0, len(ts.instructions), 7):
            p = self.r2r[int(ts.instructions.path_id[i])]
            if p["scan"] not in graphs:
                graphs[p["scan"]] = ms.Graph(os.path.join(CONN, f"{p['scan']}_connectivity.json"))
            g = graphs[p["scan"]]
            first = int(ts.instructions.first_triplet[i])
            walk = self.walk[p["path_id"]]
            want = math.fmod(p["heading"], 2 * math.pi) % (2 * math.pi)
            for t, vp in enumerate(walk):
                self.assertTrue(same_angle(float(heading[first + t]), want), (p["path_id"], t))
                self.assertEqual(float(elevation[first + t]), 0.0)
                if t + 1 < len(walk):
                    a, b = g.pos[g.index[vp]], g.pos[g.index[walk[t + 1]]]
                    want = math.atan2(b[0] - a[0], b[1] - a[1])
        p = run("make-triplets", "--instructions", self.r2r_file, "--connectivity", CONN, "--features", self.store,
                "--agent", "snapped", "-o", os.path.join(self.tmp, "never"), expect=1)
        self.assertIn("--agent", p.stderr)
        self.assertFalse(os.path.exists(os.path.join(self.tmp, "never")))


if __name__ == "__main__":
    unittest.main(verbosity=2)
