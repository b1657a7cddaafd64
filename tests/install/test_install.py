"""navforge installed the ordinary ways and used from outside the source tree (docs/install.md):

- `cmake --install` into a scratch prefix: every tool, the libraries and headers, the CMake
  package, the Python module and reader package, the make fragment, the docs;
- the tools run from that prefix on a small grid world (corpus, follower, eval-nav), every file
  they touch recorded by strace: none is under the source or the build tree;
- a C++ project built against the install tree with find_package(navforge), its shortest paths
  against networkx's;
- `pip install ./python` into a fresh virtual environment, then navforge_data's PretrainDataset
  batches against the C++ reader's and navforge_sim as MatterSim, from outside the source tree;
- `cpack -G DEB`, unpacked with `dpkg -x` into a scratch root, a tool and the module run there.

    python3 tests/install/test_install.py BUILD_DIR        (NAVFORGE_SHARED for the BERT vocabulary)
"""
import glob
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import unittest

import networkx as nx
import numpy as np

SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BUILD = os.path.abspath(sys.argv.pop(1) if len(sys.argv) > 1 else os.path.join(SRC, "build"))
sys.path.insert(0, os.path.join(SRC, "tests", "python"))
from test_pipeline import included_keys, scans_of, write_feature_tsv  # noqa: E402

PYTHON_DIR = "lib/python%d.%d/dist-packages" % sys.version_info[:2]
# Executables of build/bin that are not installed tools.
NOT_TOOLS = re.compile(r"^(navforge_tests|bench-.*|fuzz_.*)$")
# The environment of a user's shell with nothing of navforge's in it.
CLEAN_ENV = {"PATH": "/usr/bin:/bin", "HOME": os.environ.get("HOME", "/root"), "LANG": "C.UTF-8"}


def run(cmd, cwd, env=None, expect=0):
    p = subprocess.run([str(c) for c in cmd], cwd=cwd, env=env or CLEAN_ENV, capture_output=True, text=True)
    if p.returncode != expect:
        raise AssertionError(f"{' '.join(map(str, cmd))}: exit {p.returncode}\n{p.stdout[-2000:]}\n{p.stderr[-4000:]}")
    return p


def read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


def strace_works():
    return shutil.which("strace") is not None and subprocess.run(
        ["strace", "-f", "-o", os.devnull, "true"], capture_output=True).returncode == 0


def built_tools():
    return sorted(os.path.basename(p) for p in glob.glob(os.path.join(BUILD, "bin", "*"))
                  if os.access(p, os.X_OK) and not NOT_TOOLS.match(os.path.basename(p)))


class Installed(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.work = tempfile.mkdtemp(prefix="navforge-install-")
        cls.prefix = os.path.join(cls.work, "prefix")
        cls.run_dir = os.path.join(cls.work, "run")  # every command runs here, outside the trees
        os.makedirs(cls.run_dir)
        run(["cmake", "--install", BUILD, "--prefix", cls.prefix], cls.run_dir, env=dict(os.environ))
        cls.bin = os.path.join(cls.prefix, "bin")
        cls.trace = strace_works()
        cls.traces = []
        cls.make_corpus()

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.work, ignore_errors=True)

    @classmethod
    def tool(cls, name, *args):
        """An installed tool run as a user runs it; under strace, its file accesses are logged."""
        cmd = [os.path.join(cls.bin, name), *args]
        if cls.trace:
            log = os.path.join(cls.work, f"strace-{len(cls.traces)}.log")
            cls.traces.append(log)
            cmd = ["strace", "-f", "-qq", "-e", "trace=%file", "-o", log, *cmd]
        return run(cmd, cls.run_dir)

    @classmethod
    def make_corpus(cls):
        """A grid world through the corpus stages, a follower trained a few steps, its run scored."""
        w = cls.work
        cls.world = os.path.join(w, "world")
        cls.tool("make-grid-world", "--houses", 3, "--min-side", 4, "--max-side", 5, "--seed", 3, "--skyboxes", 8,
                 "-o", cls.world)
        write_feature_tsv(os.path.join(w, "f.tsv"), included_keys(cls.world, scans_of(cls.world)), 8, 1)
        cls.store = os.path.join(w, "features")
        cls.tool("feature-store", "import-tsv", os.path.join(w, "f.tsv"), "-o", cls.store)
        cls.tool("sample-paths", "--connectivity", cls.world, "-n", 60, "--seed", 1, "-o", os.path.join(w, "paths.json"))
        cls.instructions = os.path.join(w, "instructions.json")
        cls.tool("make-grid-instructions", "--world", cls.world, "--paths", os.path.join(w, "paths.json"),
                 "-k", 2, "--seed", 1, "-o", cls.instructions)
        cls.tool("make-triplets", "--instructions", cls.instructions, "--connectivity", cls.world,
                 "--features", cls.store, "-o", os.path.join(w, "triplets"))
        cls.bert = os.path.join(cls.prefix, "share", "navforge", "data", "bert-base-uncased-vocab.txt")
        cls.pretrain = os.path.join(w, "pretrain")
        cls.tool("pretrain-shards", "--triplets", os.path.join(w, "triplets"), "--bert-vocab", cls.bert,
                 "--seed", 7, "-o", cls.pretrain)
        cls.batches = os.path.join(w, "batches.safetensors")
        cls.tool("pretrain-batches", "--data", cls.pretrain, "--features", cls.store, "--batch", 16, "--batches", 0,
                 "--seed", 5, "-o", cls.batches)
        cls.tool("train-follower", "--connectivity", cls.world, "--features", cls.store, "--train", cls.instructions,
                 "--min-count", 1, "--iterations", 4, "--batch", 8, "--hidden", 32, "--threads", 1,
                 "-o", os.path.join(w, "follower"))
        cls.tool("run-follower", "--connectivity", cls.world, "--features", cls.store, "--split", cls.instructions,
                 "--follower", os.path.join(w, "follower", "last.safetensors"), "-o", os.path.join(w, "submission.json"))
        cls.tool("eval-nav", "--connectivity", cls.world, "--split", cls.instructions,
                 "--trajectories", os.path.join(w, "submission.json"), "-o", os.path.join(w, "metrics.json"))

    def test_the_tree_has_every_tool_library_header_package_and_module(self):
        counts = {}
        for root, _, files in os.walk(self.prefix):
            rel = os.path.relpath(root, self.prefix).split(os.sep)
            counts["/".join(rel[:2])] = counts.get("/".join(rel[:2]), 0) + len(files)
        print("install tree (files per folder):", json.dumps(dict(sorted(counts.items()))), file=sys.stderr)
        self.assertEqual(sorted(os.listdir(self.bin)), built_tools())
        libraries = glob.glob(os.path.join(self.prefix, "lib", "libnavforge_*.a"))
        targets = read(os.path.join(self.prefix, "lib", "cmake", "navforge", "navforgeTargets.cmake"))
        self.assertGreaterEqual(len(libraries), 15)
        for lib in libraries:  # each library an imported target of the package
            name = os.path.basename(lib)[len("libnavforge_"):-2]
            self.assertIn(f"add_library(navforge::{name} STATIC IMPORTED)", targets)
        for header in ("formats/version.h", "formats/manifest.h", "sampler/house_graph.h", "features/feature_store.h",
                       "follower/follower.h", "pretrain/model.h"):
            self.assertTrue(os.path.isfile(os.path.join(self.prefix, "include", "navforge", header)), header)
        py = os.path.join(self.prefix, PYTHON_DIR)
        self.assertTrue(glob.glob(os.path.join(py, "navforge_sim*.so")))
        self.assertTrue(os.path.isfile(os.path.join(py, "navforge_data", "__init__.py")))
        for f in ("share/navforge/mk/stages.mk", "share/navforge/mk/world.mk", "share/doc/navforge/README.md",
                  "share/doc/navforge/install.md"):
            self.assertTrue(os.path.isfile(os.path.join(self.prefix, f)), f)

    def test_no_installed_file_names_the_source_or_build_tree(self):
        for root, _, files in os.walk(self.prefix):
            for name in files:
                path = os.path.join(root, name)
                data = read(path, "rb")
                for tree in (SRC, BUILD):
                    self.assertNotIn(tree.encode(), data, f"{path} names {tree}")

    def test_tools_touch_no_file_of_the_source_or_build_tree(self):
        for name in sorted(os.listdir(self.bin)):  # every tool starts from the prefix
            p = self.tool(name, "--version")
            self.assertIn("0.1.0", p.stdout + p.stderr, name)
        metrics = json.loads(read(os.path.join(self.work, "metrics.json")))
        self.assertIn("total", metrics)
        if not self.trace:
            self.skipTest("strace cannot trace here (ptrace not permitted): file accesses unchecked")
        touched = 0
        for log in self.traces:
            for line in read(log).splitlines():
                touched += 1
                for tree in (SRC, BUILD):
                    self.assertNotIn(f'"{tree}', line, f"{log}: a tool touched the {tree} tree:\n{line}")
        self.assertGreater(touched, 100)

    def test_the_installed_make_fragment_runs_the_installed_tools(self):
        p = run(["make", "-s", "-f", os.path.join(self.prefix, "share", "navforge", "mk", "stages.mk"),
                 "--eval", "print-bin: ; @echo $(NAVFORGE_BIN)", "print-bin"], self.run_dir)
        self.assertEqual(p.stdout.strip(), self.bin)

    def test_a_cmake_project_builds_against_the_package(self):
        build = os.path.join(self.work, "consumer")
        env = dict(CLEAN_ENV)
        run(["cmake", "-S", os.path.join(SRC, "tests", "install", "consumer"), "-B", build, "-G", "Ninja",
             "-DCMAKE_BUILD_TYPE=Release", f"-DCMAKE_PREFIX_PATH={self.prefix}"], self.run_dir, env=env)
        run(["cmake", "--build", build], self.run_dir, env=env)
        scans = scans_of(self.world)
        out = run([os.path.join(build, "graph-diameter"), self.world, *scans], self.run_dir).stdout.split("\n")
        self.assertEqual(out[0], "navforge 0.1.0")
        for scan, line in zip(scans, out[1:]):
            # networkx on the JSON: included, unobstructed pairs weighted by 3D distance.
            vps = json.loads(read(os.path.join(self.world, f"{scan}_connectivity.json")))
            g = nx.Graph()
            pos = {v["image_id"]: np.array(v["pose"])[[3, 7, 11]] for v in vps}
            for i, v in enumerate(vps):
                for j, u in enumerate(vps):
                    if j > i and v["included"] and u["included"] and v["unobstructed"][j]:
                        g.add_edge(v["image_id"], u["image_id"], weight=float(np.linalg.norm(pos[v["image_id"]] - pos[u["image_id"]])))
            diameter = max(max(d.values()) for _, d in nx.all_pairs_dijkstra_path_length(g))
            name, n, edges, got = line.split()
            self.assertEqual((name, int(n), int(edges)), (scan, len(vps), g.number_of_edges()))
            self.assertAlmostEqual(float(got), diameter, places=5)

    def test_pip_installs_both_packages_into_a_fresh_virtual_environment(self):
        venv = os.path.join(self.work, "venv")
        run(["/usr/bin/python3", "-m", "venv", "--system-site-packages", venv], self.run_dir)
        run([os.path.join(venv, "bin", "pip"), "install", "--quiet", "--no-build-isolation", "--no-index",
             os.path.join(SRC, "python")], self.run_dir, env=dict(CLEAN_ENV, NAVFORGE_BUILD=BUILD))
        program = f"""
import json, sys, numpy as np, torch
import navforge_data as nd, navforge_sim as MatterSim
venv = {venv!r}
assert nd.__file__.startswith(venv) and MatterSim.__file__.startswith(venv), (nd.__file__, MatterSim.__file__)
# PretrainDataset batches under a DataLoader against the C++ reader's (pretrain-batches).
ds = nd.PretrainDataset({self.pretrain!r}, {self.store!r}, seed=5)
want = nd.open_safetensors({self.batches!r})[1]
for b, got in enumerate(torch.utils.data.DataLoader(ds, batch_size=16, shuffle=False)):
    for k, v in got.items():
        assert np.array_equal(v.numpy(), want[k][b * 16:(b + 1) * 16]), (b, k)
    checked = b + 1
# The simulator over the grid world: every candidate of the first viewpoint reached by makeAction.
sim = MatterSim.Simulator()
sim.setNavGraphPath({self.world!r}); sim.setRenderingEnabled(False); sim.setDiscretizedViewingAngles(True)
sim.initialize()
scan = open({self.world!r} + "/scans.txt").read().split()[0]
vp = [v["image_id"] for v in json.load(open({self.world!r} + "/" + scan + "_connectivity.json")) if v["included"]][0]
sim.newEpisode([scan], [vp], [0.0], [0.0])
locations = sim.getState()[0].navigableLocations
for i in range(1, len(locations)):
    sim.newEpisode([scan], [vp], [0.0], [0.0])
    sim.makeAction([i], [0.0], [0.0])
    assert sim.getState()[0].location.viewpointId == locations[i].viewpointId
print(checked, len(locations) - 1)
"""
        out = run([os.path.join(venv, "bin", "python"), "-c", program], self.run_dir).stdout.split()
        self.assertGreater(int(out[0]), 0)
        self.assertGreater(int(out[1]), 0)
        print(f"venv: {out[0]} PretrainDataset batches equal the C++ reader's; {out[1]} moves by MatterSim's API",
              file=sys.stderr)

    def test_the_install_trees_python_directory_serves_both(self):
        env = dict(CLEAN_ENV, PYTHONPATH=os.path.join(self.prefix, PYTHON_DIR))
        out = run(["/usr/bin/python3", "-c", "import navforge_data, navforge_sim; print(navforge_data.__file__); "
                   "print(navforge_sim.__file__)"], self.run_dir, env=env).stdout.split()
        for f in out:
            self.assertTrue(f.startswith(self.prefix), f)

    def test_the_deb_unpacks_and_runs(self):
        deb_dir = os.path.join(self.work, "deb")
        run(["cpack", "-G", "DEB", "-B", deb_dir], BUILD, env=dict(os.environ))
        debs = glob.glob(os.path.join(deb_dir, "navforge_*.deb"))
        self.assertEqual(len(debs), 1)
        depends = run(["dpkg-deb", "-f", debs[0], "Depends"], self.run_dir).stdout.strip()
        print(f"{os.path.basename(debs[0])}: {os.path.getsize(debs[0]) / 1e6:.1f} MB; Depends: {depends}", file=sys.stderr)
        packages = [d.split()[0] for d in depends.split(", ")]
        for needed in ("libtorch", "libopencv-core", "libopenblas0-pthread", "python3-numpy"):
            self.assertTrue(any(p.startswith(needed) for p in packages), (needed, depends))
        for p in packages:  # every dependency is a package this machine has (scripts/setup.sh's)
            status = run(["dpkg-query", "-W", "-f=${Status}", p], self.run_dir).stdout
            self.assertEqual(status, "install ok installed", p)
        root = os.path.join(self.work, "root")
        run(["dpkg", "-x", debs[0], root], self.run_dir)
        out = os.path.join(self.work, "deb-paths.json")
        run([os.path.join(root, "usr", "bin", "sample-paths"), "--connectivity", self.world, "-n", 10, "--seed", 1,
             "-o", out], self.run_dir)
        self.assertEqual(len(json.loads(read(out))), 10)
        env = dict(CLEAN_ENV, PYTHONPATH=os.path.join(root, "usr", PYTHON_DIR))
        self.assertTrue(run(["/usr/bin/python3", "-c", "import navforge_sim; print(navforge_sim.__file__)"],
                            self.run_dir, env=env).stdout.startswith(root))


if __name__ == "__main__":
    unittest.main(verbosity=2)
