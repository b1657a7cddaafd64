"""navforge_sim, the MatterSim-compatible module, from Python as EnvDrop and HAMT use it.

- A sweep of every included viewpoint of the 90 graphs, 36 discretized views each, gives the
  navigable locations (order, ids, angles) of an independent Python statement of MatterSim
  (tests/reference/mattersim_reference.py), and the candidate views export-candviews writes.
- With rendering on, `rgb` is featurize --dump-views' view of the same skybox, pixel for pixel.
- An R2R val_seen episode loop written as EnvDrop's environment is written (single-episode
  API, discretized, rendering off, features from a store) reaches every goal with the teacher.
- Bad calls raise MatterSim's exceptions and messages; the interpreter survives them.

    PYTHONPATH=build/python NAVFORGE_BIN=build/bin NAVFORGE_SHARED=../shared python3 tests/python/test_sim.py
"""
import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(ROOT, "tests", "reference"))
import mattersim_reference as ref  # noqa: E402
from test_pipeline import (CONN, HAVE_SHARED, REQUIRE_SHARED, SHARED, included_keys, load_json, run,  # noqa: E402
                           scans_of, write_feature_tsv)

sys.path.insert(0, os.environ.get("NAVFORGE_PYTHON", os.path.join(ROOT, "build", "python")))
import navforge_sim as MatterSim  # noqa: E402

TOL = 1e-9


def discretized_sim(conn, batch=1, rendering=False, width=640, height=480, vfov=60, images=None, features=None):
    sim = MatterSim.Simulator()
    sim.setNavGraphPath(conn)
    if images:
        sim.setDatasetPath(images)
    if features:
        sim.setFeaturesPath(features)
    sim.setCameraResolution(width, height)
    sim.setCameraVFOV(math.radians(vfov))
    sim.setRenderingEnabled(rendering)
    sim.setDiscretizedViewingAngles(True)
    sim.setBatchSize(batch)
    sim.initialize()
    return sim


@unittest.skipUnless(HAVE_SHARED or REQUIRE_SHARED, "reference data not found: set NAVFORGE_SHARED")
class SweepOfTheNinetyGraphs(unittest.TestCase):
    def test_navigable_locations_and_candidate_views(self):
        tmp = tempfile.mkdtemp(prefix="navforge-sim-")
        try:
            out = os.path.join(tmp, "candviews.json")
            run("export-candviews", "--connectivity", CONN, "-o", out)
            want = load_json(out)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)
        reference = ref.Simulator(CONN)
        got, views_checked = {}, 0
        for scan in scans_of(CONN):
            vps = [k.split("_", 1)[1] for k in included_keys(CONN, [scan])]
            # the whole scan as one batch, swept as EnvDrop sweeps: view 0, then right, and up every 12
            sim = discretized_sim(CONN, batch=len(vps))
            best = [dict() for _ in vps]
            for ix in range(36):
                if ix == 0:
                    sim.newEpisode([scan] * len(vps), vps, [0.0] * len(vps), [math.radians(-30)] * len(vps))
                else:
                    up = 1.0 if ix % 12 == 0 else 0.0
                    sim.makeAction([0] * len(vps), [1.0] * len(vps), [up] * len(vps))
                for b, state in enumerate(sim.getState()):
                    self.assertEqual(state.viewIndex, ix)
                    self.assertEqual(state.location.viewpointId, vps[b])
                    locs = state.navigableLocations
                    # the independent statement at the same pose
                    reference.newEpisode(scan, vps[b], state.heading, state.elevation)
                    rlocs = reference.getState().navigableLocations
                    self.assertEqual([l.viewpointId for l in locs], [l.viewpointId for l in rlocs], (scan, vps[b], ix))
                    for a, r in zip(locs[1:], rlocs[1:]):
                        self.assertAlmostEqual(a.rel_heading, r.rel_heading, delta=TOL)
                        self.assertAlmostEqual(a.rel_elevation, r.rel_elevation, delta=TOL)
                        self.assertAlmostEqual(a.rel_distance, r.rel_distance, delta=TOL)
                        self.assertEqual(a.point, [a.x, a.y, a.z])
                    views_checked += 1
                    for loc in locs[1:]:
                        d = math.sqrt(loc.rel_heading ** 2 + loc.rel_elevation ** 2)
                        if loc.viewpointId not in best[b] or d < best[b][loc.viewpointId][1]:
                            best[b][loc.viewpointId] = [ix, d, loc.rel_heading, loc.rel_elevation]
            sim.close()
            for b, vp in enumerate(vps):
                got[f"{scan}_{vp}"] = best[b]
        self.assertEqual(views_checked, 10567 * 36)
        self.assertEqual(set(got), set(want))
        entries = 0
        for key, cands in want.items():
            self.assertEqual(set(got[key]), set(cands), key)
            for nb, w in cands.items():
                g = got[key][nb]
                self.assertEqual(g[0], w[0], (key, nb))
                for x, y in zip(g[1:], w[1:]):
                    self.assertAlmostEqual(x, y, delta=1e-6)
                entries += 1
        self.assertEqual(entries, 42936)


@unittest.skipUnless(HAVE_SHARED or REQUIRE_SHARED, "reference data not found: set NAVFORGE_SHARED")
class EnvDropEpisodeLoop(unittest.TestCase):
    """R2R val_seen through the single-episode API, the way EnvDrop's R2RBatch drives it."""

    @classmethod
    def setUpClass(cls):
        import networkx as nx
        cls.tmp = tempfile.mkdtemp(prefix="navforge-sim-envdrop-")
        cls.data = load_json(os.path.join(SHARED, "data", "r2r", "R2R_val_seen.json"))
        scans = sorted({p["scan"] for p in cls.data})
        write_feature_tsv(os.path.join(cls.tmp, "f.tsv"), included_keys(CONN, scans), 4, 0)
        cls.store = os.path.join(cls.tmp, "features")
        run("feature-store", "import-tsv", os.path.join(cls.tmp, "f.tsv"), "-o", cls.store)
        cls.graphs = {}
        for scan in scans:
            g = ref.Graph(os.path.join(CONN, f"{scan}_connectivity.json"))
            G = nx.Graph()
            for i, nbs in enumerate(g.adjacent):
                if g.included[i]:
                    for j in nbs:
                        G.add_edge(g.ids[i], g.ids[j], weight=math.dist(g.pos[i], g.pos[j]))
            cls.graphs[scan] = dict(nx.all_pairs_dijkstra_path(G))

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def make_sim(self):
        sim = MatterSim.Simulator()
        sim.setRenderingEnabled(False)
        sim.setDiscretizedViewingAngles(True)
        sim.setCameraResolution(640, 480)
        sim.setCameraVFOV(math.radians(60))
        sim.setNavGraphPath(CONN)
        sim.setFeaturesPath(self.store)
        sim.init()
        return sim

    def candidates(self, sweep, scan, vp):
        """EnvDrop's make_candidate: the sweep from view 0, each neighbour's closest view."""
        adj = {}
        for ix in range(36):
            if ix == 0:
                sweep.newEpisode(scan, vp, 0, math.radians(-30))
            elif ix % 12 == 0:
                sweep.makeAction(0, 1.0, 1.0)
            else:
                sweep.makeAction(0, 1.0, 0)
            state = sweep.getState()
            self.assertEqual(state.viewIndex, ix)
            for j, loc in enumerate(state.navigableLocations[1:]):
                d = math.sqrt(loc.rel_heading ** 2 + loc.rel_elevation ** 2)
                if loc.viewpointId not in adj or d < adj[loc.viewpointId]["distance"]:
                    adj[loc.viewpointId] = {"viewpointId": loc.viewpointId, "pointId": ix, "idx": j + 1, "distance": d}
        return list(adj.values())

    def test_teacher_reaches_every_goal(self):
        batch = 8
        sims = [self.make_sim() for _ in range(batch)]
        sweep = self.make_sim()
        reached = steps = 0
        for start in range(0, len(self.data), batch):
            items = self.data[start:start + batch]
            for sim, item in zip(sims, items):
                sim.newEpisode(item["scan"], item["path"][0], item["heading"], 0)
            for sim, item in zip(sims, items):
                goal = item["path"][-1]
                for _ in range(20):  # EnvDrop's episode limit is larger; R2R paths have at most 6 hops
                    state = sim.getState()
                    self.assertEqual(state.features.shape, (36, 4))
                    here = state.location.viewpointId
                    if here == goal:
                        break
                    nxt = self.graphs[item["scan"]][here][goal][1]
                    cand = next(c for c in self.candidates(sweep, item["scan"], here) if c["viewpointId"] == nxt)
                    # make_equiv_action: tilt to the candidate's level, turn right to its heading, move
                    src, trg = state.viewIndex, cand["pointId"]
                    while src // 12 < trg // 12:
                        sim.makeAction(0, 0, 1)
                        src = sim.getState().viewIndex
                    while src // 12 > trg // 12:
                        sim.makeAction(0, 0, -1)
                        src = sim.getState().viewIndex
                    while sim.getState().viewIndex != trg:
                        sim.makeAction(0, 1, 0)
                    state = sim.getState()
                    self.assertEqual(state.navigableLocations[cand["idx"]].viewpointId, nxt)
                    sim.makeAction(cand["idx"], 0, 0)
                    steps += 1
                reached += sim.getState().location.viewpointId == goal
        self.assertEqual(reached, len(self.data))
        self.assertGreater(steps, 1300)


class SyntheticHouse(unittest.TestCase):
    """navforge's own world as the source: a generated house, its graph built from the mesh, its
    skyboxes ray cast; the module's sweep gives export-candviews' file and featurize's pixels."""

    def test_mesh_graph_and_rendered_skyboxes(self):
        from PIL import Image
        tmp = tempfile.mkdtemp(prefix="navforge-sim-house-")
        try:
            houses, graphs, images = (os.path.join(tmp, d) for d in ("houses", "graphs", "images"))
            run("make-houses", "--houses", 1, "--seed", 3, "-o", houses)
            run("mesh-graph", "--meshes", houses, "--seed", 1, "-o", graphs)
            run("render-skyboxes", "--connectivity", graphs, "--meshes", houses, "--face-size", 64, "-o", images)
            run("export-candviews", "--connectivity", graphs, "-o", os.path.join(tmp, "cand.json"))
            want = load_json(os.path.join(tmp, "cand.json"))
            scan = scans_of(graphs)[0]
            vps = [k.split("_", 1)[1] for k in included_keys(graphs, [scan])]
            self.assertGreater(len(vps), 10)
            sim = discretized_sim(graphs, batch=len(vps), rendering=True, images=images, width=80, height=60)
            best = [dict() for _ in vps]
            for ix in range(36):
                if ix == 0:
                    sim.newEpisode([scan] * len(vps), vps, [0.0] * len(vps), [math.radians(-30)] * len(vps))
                else:
                    sim.makeAction([0] * len(vps), [1.0] * len(vps), [1.0 if ix % 12 == 0 else 0.0] * len(vps))
                states = sim.getState()
                for b, state in enumerate(states):
                    for loc in state.navigableLocations[1:]:
                        d = math.sqrt(loc.rel_heading ** 2 + loc.rel_elevation ** 2)
                        if loc.viewpointId not in best[b] or d < best[b][loc.viewpointId][1]:
                            best[b][loc.viewpointId] = [ix, d, loc.rel_heading, loc.rel_elevation]
                if ix in (0, 13, 35):  # the first viewpoint's view, against featurize's
                    dump = os.path.join(tmp, "views") + "/"
                    if ix == 0:
                        run("featurize", "--connectivity", graphs, "--images", images, "--width", 80, "--height", 60,
                            "--dump-views", f"{scan}:{vps[0]}", "-o", dump)
                    got = np.array(states[0].rgb, copy=False)
                    ref_view = np.asarray(Image.open(dump + f"{ix}.png").convert("RGB"))[:, :, ::-1]
                    self.assertTrue(np.array_equal(got, ref_view), ix)
            for b, vp in enumerate(vps):
                w = want[f"{scan}_{vp}"]
                self.assertEqual(set(best[b]), set(w))
                for nb, v in w.items():
                    self.assertEqual(best[b][nb][0], v[0])
                    for x, y in zip(best[b][nb][1:], v[1:]):
                        self.assertAlmostEqual(x, y, delta=1e-6)
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


    def test_three_floor_house_against_the_reference(self):
        """A three-floor house: every floor reached through the stairs, the climbing edges on the
        flights, and at every viewpoint and every one of the 36 views the candidates (ids, relative
        headings and elevations) of the independent MatterSim statement."""
        tmp = tempfile.mkdtemp(prefix="navforge-sim-floors-")
        try:
            houses, graphs = (os.path.join(tmp, d) for d in ("houses", "graphs"))
            run("make-houses", "--houses", 1, "--floors", 3, "--rooms", "3-4", "--seed", 5, "-o", houses)
            run("mesh-graph", "--meshes", houses, "--seed", 1, "-o", graphs)
            scan = scans_of(graphs)[0]
            house = load_json(os.path.join(houses, scan, f"{scan}_house.json"))
            self.assertEqual(house["floors"], 3)
            storey = house["ceiling"] + house["slab"]
            data = load_json(os.path.join(graphs, f"{scan}_connectivity.json"))
            floor = [v["pose"][11] - v["height"] for v in data]
            levels = {round(z / storey) for z in floor if abs(z / storey - round(z / storey)) < 0.05}
            self.assertEqual(levels, {0, 1, 2})
            on_flights = sum(abs(z / storey - round(z / storey)) > 0.05 for z in floor)
            self.assertGreater(on_flights, 1)
            # one component, and the climbing edges
            seen, todo = {0}, [0]
            while todo:
                i = todo.pop()
                for j, u in enumerate(data[i]["unobstructed"]):
                    if u and j not in seen:
                        seen.add(j)
                        todo.append(j)
            self.assertEqual(len(seen), len(data))
            climbing = [(i, j) for i in range(len(data)) for j in range(i + 1, len(data))
                        if data[i]["unobstructed"][j] and abs(floor[i] - floor[j]) > 0.3]
            self.assertGreater(len(climbing), 2)
            vps = [k.split("_", 1)[1] for k in included_keys(graphs, [scan])]
            reference = ref.Simulator(graphs)
            sim = discretized_sim(graphs, batch=len(vps))
            steep = 0
            for ix in range(36):
                if ix == 0:
                    sim.newEpisode([scan] * len(vps), vps, [0.0] * len(vps), [math.radians(-30)] * len(vps))
                else:
                    sim.makeAction([0] * len(vps), [1.0] * len(vps), [1.0 if ix % 12 == 0 else 0.0] * len(vps))
                for b, state in enumerate(sim.getState()):
                    self.assertEqual(state.viewIndex, ix)
                    reference.newEpisode(scan, vps[b], state.heading, state.elevation)
                    rlocs = reference.getState().navigableLocations
                    locs = state.navigableLocations
                    self.assertEqual([l.viewpointId for l in locs], [l.viewpointId for l in rlocs], (vps[b], ix))
                    for a, r in zip(locs[1:], rlocs[1:]):
                        self.assertAlmostEqual(a.rel_heading, r.rel_heading, delta=TOL)
                        self.assertAlmostEqual(a.rel_elevation, r.rel_elevation, delta=TOL)
                        steep += ix // 12 == 1 and abs(a.rel_elevation) > math.radians(10)
            sim.close()
            self.assertGreater(steep, 0)  # neighbours up or down a flight, seen from the horizon views
        finally:
            shutil.rmtree(tmp, ignore_errors=True)


class BadCalls(unittest.TestCase):
    """MatterSim's exception types and messages; nothing takes the interpreter down."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="navforge-sim-bad-")
        cls.world = os.path.join(cls.tmp, "world")
        run("make-grid-world", "--houses", 2, "--min-side", 3, "--max-side", 3, "--exclude-fraction", 0.2,
            "--seed", 5, "--skyboxes", 16, "-o", cls.world)
        cls.scan = scans_of(cls.world)[0]
        with open(os.path.join(cls.world, f"{cls.scan}_connectivity.json")) as f:
            cls.vps = json.load(f)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def sim(self, **kw):
        return discretized_sim(self.world, **kw)

    def first(self, included=True):
        return next(v["image_id"] for v in self.vps if v["included"] == included)

    def test_messages(self):
        s = self.sim()
        with self.assertRaisesRegex(RuntimeError, "MatterSim: newEpisode must be called before makeAction"):
            s.makeAction([0], [0], [0])
        with self.assertRaisesRegex(ValueError, "MatterSim: Could not find viewpointId: nope, is viewpoint id valid"):
            s.newEpisode([self.scan], ["nope"], [0], [0])
        if any(not v["included"] for v in self.vps):
            with self.assertRaisesRegex(ValueError, "is excluded from the connectivity graph"):
                s.newEpisode([self.scan], [self.first(False)], [0], [0])
        with self.assertRaises(IndexError):
            s.newEpisode(["noscan"], [self.first()], [0], [0])
        with self.assertRaises(IndexError):
            s.newEpisode([self.scan, self.scan], [self.first()] * 2, [0, 0], [0, 0])  # batch of 1
        s.newEpisode([self.scan], [self.first()], [0], [0])
        with self.assertRaisesRegex(ValueError, r"MatterSim: Invalid action index: 99 in environment 0 of 1"):
            s.makeAction([99], [0], [0])
        with self.assertRaisesRegex(ValueError, r"Invalid action index: -1"):
            s.makeAction([-1], [0], [0])
        with self.assertRaises(TypeError):
            s.makeAction("x", 0, 0)
        self.assertEqual(s.getState()[0].location.viewpointId, self.first())  # the failed calls changed nothing
        with self.assertRaisesRegex(ValueError, "Could not open list of scans"):
            discretized_sim(os.path.join(self.tmp, "nowhere"))
        d = MatterSim.Simulator()
        d.setNavGraphPath(self.world)
        d.setDepthEnabled(True)
        with self.assertRaisesRegex(ValueError, "depth images are not supported"):
            d.initialize()
        r = self.sim(rendering=True, images=os.path.join(self.tmp, "no-images"), width=32, height=24)
        with self.assertRaisesRegex(ValueError, "MatterSim: Could not open skybox RGB files"):
            r.newEpisode([self.scan], [self.first()], [0], [0])

    def test_single_episode_api_and_free_angles(self):
        s = MatterSim.Simulator()
        s.setNavGraphPath(self.world)
        s.setRenderingEnabled(False)
        s.setElevationLimits(-0.5, 0.5)
        self.assertFalse(s.setElevationLimits(-2, 0.5))
        s.init()
        s.newEpisode(self.scan, self.first(), 0.25, 0.1)
        st = s.getState()  # one state, not a list, in the single-episode API
        self.assertAlmostEqual(st.heading, 0.25)
        self.assertAlmostEqual(st.elevation, 0.1)
        s.makeAction(0, -0.5, 1.0)
        st = s.getState()
        self.assertAlmostEqual(st.heading, 0.25 - 0.5 + 2 * math.pi)
        self.assertAlmostEqual(st.elevation, 0.5)  # clamped to the limits
        self.assertEqual(st.step, 1)
        s.setRestrictedNavigation(False)  # ignored after init, as MatterSim ignores it
        u = MatterSim.Simulator()
        u.setNavGraphPath(self.world)
        u.setRenderingEnabled(False)
        u.setRestrictedNavigation(False)
        u.initialize()
        u.newEpisode([self.scan], [self.first()], [0], [0])
        g = ref.Graph(os.path.join(self.world, f"{self.scan}_connectivity.json"))
        self.assertEqual(len(u.getState()[0].navigableLocations) - 1, len(g.adjacent[g.index[self.first()]]))
        a = self.sim()
        a.newRandomEpisode([self.scan])
        b = self.sim()
        b.newRandomEpisode([self.scan])
        self.assertEqual(a.getState()[0].location.viewpointId, b.getState()[0].location.viewpointId)
        self.assertEqual(a.getState()[0].heading, b.getState()[0].heading)

    def test_rgb_is_featurize_view(self):
        from PIL import Image
        vp = next(v["image_id"] for v in self.vps if v["included"] and os.path.exists(os.path.join(
            self.world, "images", self.scan, "matterport_skybox_images", v["image_id"] + "_skybox_small.jpg")))
        dump = os.path.join(self.tmp, "views") + "/"
        run("featurize", "--connectivity", self.world, "--images", os.path.join(self.world, "images"),
            "--width", 64, "--height", 48, "--dump-views", f"{self.scan}:{vp}", "-o", dump)
        s = self.sim(rendering=True, images=os.path.join(self.world, "images"), width=64, height=48)
        for ix in range(36):
            if ix == 0:
                s.newEpisode([self.scan], [vp], [0], [math.radians(-30)])
            else:
                s.makeAction([0], [1], [1 if ix % 12 == 0 else 0])
            rgb = np.array(s.getState()[0].rgb, copy=False)
            self.assertEqual(rgb.shape, (48, 64, 3))
            want = np.asarray(Image.open(dump + f"{ix}.png").convert("RGB"))[:, :, ::-1]  # BGR, as MatterSim's
            self.assertTrue(np.array_equal(rgb, want), ix)
            self.assertGreater(rgb.std(), 1.0)


if __name__ == "__main__":
    unittest.main(verbosity=2)
