"""make-triplets, pretrain-shards, the readers and the exporters, checked from outside: the tools
are run as a user runs them, their files read with the Python package (python/navforge_data),
and the results compared with independent computations (networkx shortest paths on the R2R
graphs, the C++ reader's batches, the masking rates).

    NAVFORGE_BIN=build/bin NAVFORGE_SHARED=../shared python3 tests/python/test_pipeline.py
"""
import base64
import glob
import json
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "python"))
import navforge_data as nd  # noqa: E402

BIN = os.environ.get("NAVFORGE_BIN", os.path.join(ROOT, "build", "bin"))
SHARED = os.environ.get("NAVFORGE_SHARED", os.path.join(ROOT, "..", "shared"))
CONN = os.path.join(SHARED, "data", "matterport", "connectivity")
BERT = os.path.join(SHARED, "data", "bert", "bert-base-uncased-vocab.txt")
HAVE_SHARED = os.path.isdir(CONN)
REQUIRE_SHARED = os.environ.get("NAVFORGE_REQUIRE_SHARED") == "1"


def load_json(path):
    with open(path) as f:
        return json.load(f)


def load_jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f]


def bert_vocab():
    with open(BERT) as f:
        return [line.rstrip("\n") for line in f]


def run(tool, *args, expect=0):
    p = subprocess.run([os.path.join(BIN, tool), *map(str, args)], capture_output=True, text=True)
    if p.returncode != expect:
        raise AssertionError(f"{tool} {' '.join(map(str, args))}: exit {p.returncode}\n{p.stderr}")
    return p


def write_feature_tsv(path, keys, dim, seed):
    """R2R release TSV rows (scan, viewpoint, w, h, vfov, base64 float32 [36, dim])."""
    rng = np.random.default_rng(seed)
    with open(path, "w") as f:
        for key in keys:
            scan, vp = key.split("_", 1)
            x = rng.standard_normal((36, dim)).astype(np.float32)
            f.write(f"{scan}\t{vp}\t640\t480\t60\t{base64.b64encode(x.tobytes()).decode()}\n")


def included_keys(conn_dir, scans):
    keys = []
    for scan in scans:
        with open(os.path.join(conn_dir, f"{scan}_connectivity.json")) as f:
            viewpoints = json.load(f)
        for v in viewpoints:
            if v["included"]:
                keys.append(f"{scan}_{v['image_id']}")
    return keys


def scans_of(conn_dir):
    return sorted(os.path.basename(p)[:-len("_connectivity.json")]
                  for p in glob.glob(os.path.join(conn_dir, "*_connectivity.json")))


@unittest.skipUnless(HAVE_SHARED or REQUIRE_SHARED, "reference data (the BERT vocabulary) not found: set NAVFORGE_SHARED")
class GridCorpus(unittest.TestCase):
    """A small grid world with template instructions, made fresh for these tests."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.mkdtemp(prefix="navforge-pipeline-")
        t = cls.tmp
        cls.world = os.path.join(t, "world")
        run("make-grid-world", "--houses", 4, "--min-side", 4, "--max-side", 6, "--exclude-fraction", 0.05,
            "--seed", 3, "--skyboxes", 8, "-o", cls.world)
        keys = included_keys(cls.world, scans_of(cls.world))
        write_feature_tsv(os.path.join(t, "f.tsv"), keys, 8, 1)
        cls.store = os.path.join(t, "features")
        run("feature-store", "import-tsv", os.path.join(t, "f.tsv"), "--fp16", "--records-per-shard", 40,
            "-o", cls.store)
        run("sample-paths", "--connectivity", cls.world, "-n", 150, "--seed", 1, "-o", os.path.join(t, "paths.json"))
        for k, seed in ((0, 1), (1, 2)):  # two instruction files for the same paths: merged per path_id
            run("make-grid-instructions", "--world", cls.world, "--paths", os.path.join(t, "paths.json"),
                "-k", 2, "--seed", seed, "-o", os.path.join(t, f"instr{k}.json"))
        cls.instr_files = [os.path.join(t, "instr0.json"), os.path.join(t, "instr1.json")]
        cls.triplets = os.path.join(t, "triplets")
        run("make-triplets", "--instructions", *cls.instr_files, "--connectivity", cls.world,
            "--features", cls.store, "--per-shard", 500, "--threads", 2, "-o", cls.triplets)
        cls.pretrain = os.path.join(t, "pretrain")
        run("pretrain-shards", "--triplets", cls.triplets, "--bert-vocab", BERT, "--per-shard", 300,
            "--seed", 7, "--threads", 2, "-o", cls.pretrain)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def cpp_batches(self, batch, epoch, seed, *extra):
        out = os.path.join(self.tmp, f"batches-{batch}-{epoch}-{seed}.safetensors")
        run("pretrain-batches", "--data", self.pretrain, "--features", self.store, "--batch", batch, "--epoch", epoch,
            "--batches", 0, "--seed", seed, "--threads", 2, "-o", out, *extra)
        return nd.open_safetensors(out)[1]

    def python_batches(self, reader, batch, epoch):
        order = reader.epoch_order(epoch)
        parts = [reader.batch(order, epoch, b, batch) for b in range((len(order) + batch - 1) // batch)]
        return {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}

    def test_merged_files_give_every_instruction_its_steps(self):
        paths = {p["path_id"]: p for p in load_json(os.path.join(self.tmp, "paths.json"))}
        ts = nd.TripletSet(self.triplets)
        table = ts.instructions
        self.assertEqual(len(table), 4 * len(paths))  # 2 files x 2 instructions per path
        texts = {}
        for f in self.instr_files:
            for r in load_json(f):
                texts.setdefault(r["path_id"], []).extend(r["instructions"])
        steps = ts.column("step")
        self.assertEqual(len(ts), int(table.num_steps.sum()))
        for i in range(len(table)):
            pid = int(table.path_id[i])
            self.assertEqual(table.text(i), texts[pid][int(table.number[i])])
            first, n = int(table.first_triplet[i]), int(table.num_steps[i])
            np.testing.assert_array_equal(steps[first:first + n], np.arange(n))
            # grid paths are shortest paths of a unique length: same number of steps
            self.assertEqual(n, len(paths[pid]["path"]))

    def test_threads_and_shard_size_do_not_change_the_records(self):
        one = os.path.join(self.tmp, "triplets-1-thread")
        run("make-triplets", "--instructions", *self.instr_files, "--connectivity", self.world,
            "--features", self.store, "--per-shard", 500, "--threads", 1, "-o", one)
        shas = lambda d: [s["sha256"] for s in nd.read_manifest(d)["shards"]]
        self.assertEqual(shas(one), shas(self.triplets))
        with open(os.path.join(one, "manifest.json")) as a, open(os.path.join(self.triplets, "manifest.json")) as b:
            self.assertEqual(a.read().replace(one, self.triplets), b.read())
        big = os.path.join(self.tmp, "triplets-big-shards")
        run("make-triplets", "--instructions", *self.instr_files, "--connectivity", self.world,
            "--features", self.store, "--per-shard", 100000, "-o", big)
        a, b = nd.TripletSet(big), nd.TripletSet(self.triplets)
        for name in a.columns:
            self.assertTrue(np.array_equal(a.column(name), b.column(name)), name)

    def test_cpp_and_python_readers_give_identical_batches(self):
        for batch, epoch, seed, layout, shuffle in ((7, 0, 3, "blocked", False), (16, 2, 5, "interleaved", True)):
            extra = ["--layout", layout] + (["--shuffle-epochs"] if shuffle else [])
            cpp = self.cpp_batches(batch, epoch, seed, *extra)
            reader = nd.PretrainReader(self.pretrain, self.store, seed=seed, layout=layout, shuffle_epochs=shuffle)
            py = self.python_batches(reader, batch, epoch)
            self.assertEqual(set(cpp), set(py))
            for k in py:
                self.assertEqual(cpp[k].shape, py[k].shape, k)
                self.assertTrue(np.array_equal(np.asarray(cpp[k]), py[k]), f"{k} differs (epoch {epoch})")
            if shuffle:
                self.assertFalse(np.array_equal(py["sample"], np.arange(len(reader))))
                self.assertTrue(np.array_equal(np.sort(py["sample"]), np.arange(len(reader))))

    def test_torch_dataset_gives_the_reader_batches(self):
        try:
            import torch
            from navforge_data import PretrainDataset
        except ImportError:
            self.skipTest("torch is not importable")
        ds = PretrainDataset(self.pretrain, self.store, seed=4, shuffle_epochs=True)
        ds.set_epoch(1)
        order = ds.reader.epoch_order(1)
        # In the main process, and in two worker processes (each reads the shards it inherited).
        for workers in (0, 2):
            loader = torch.utils.data.DataLoader(ds, batch_size=32, shuffle=False, num_workers=workers)
            for b, got in enumerate(loader):
                want = ds.reader.batch(order, 1, b, 32)
                for k in want:
                    self.assertTrue(np.array_equal(got[k].numpy(), want[k]), (workers, k))
                if b == 2:
                    break

    def test_reader_batches_from_several_threads_are_the_one_thread_batches(self):
        from concurrent.futures import ThreadPoolExecutor
        reader = nd.PretrainReader(self.pretrain, self.store, seed=4)
        order = reader.epoch_order(0)
        n = min(8, len(order) // 16)
        want = [reader.batch(order, 0, b, 16) for b in range(n)]
        with ThreadPoolExecutor(4) as pool:
            got = list(pool.map(lambda b: reader.batch(order, 0, b % n, 16), range(4 * n)))
        for i, g in enumerate(got):
            for k in want[i % n]:
                self.assertTrue(np.array_equal(g[k], want[i % n][k]), (i, k))

    def test_masking_rates_and_epochs(self):
        reader = nd.PretrainReader(self.pretrain, None, seed=11)
        n = len(reader)
        ids = reader.column("input_ids").astype(np.int64)
        lengths = reader.column("num_tokens").astype(np.int64)
        masked_ids, labels = reader.mask(ids, lengths, np.arange(n), 0)
        eligible = (np.arange(ids.shape[1])[None, :] < lengths[:, None]) & ~np.isin(ids, reader.special_ids)
        m = labels >= 0
        self.assertFalse((m & ~eligible).any())
        self.assertTrue(np.array_equal(labels[m], ids[m]))
        rate = m.sum() / eligible.sum()
        self.assertAlmostEqual(rate, 0.15, delta=0.01)
        as_mask = (masked_ids[m] == reader.mask_id).mean()
        kept = (masked_ids[m] == ids[m]).mean()
        self.assertAlmostEqual(as_mask, 0.8, delta=0.03)
        self.assertAlmostEqual(kept, 0.1 + 0.1 / reader.vocab_size, delta=0.03)
        self.assertTrue(np.array_equal(masked_ids[~m], ids[~m]))
        _, labels1 = reader.mask(ids, lengths, np.arange(n), 1)
        self.assertFalse(np.array_equal(labels, labels1))  # another epoch, other masks

    def test_shards_are_a_seeded_permutation_of_the_triplets(self):
        ts = nd.TripletSet(self.triplets)
        pr = nd.PretrainReader(self.pretrain)
        key = lambda s: s.column("instruction").astype(np.int64) * 100 + s.column("step")
        a, b = key(ts), key(pr)
        self.assertFalse(np.array_equal(a, b))
        self.assertTrue(np.array_equal(np.sort(a), np.sort(b)))
        # every column travels with its row
        pos = {int(k): i for i, k in enumerate(a)}
        rows = [pos[int(k)] for k in b]
        self.assertEqual(sorted(pr.columns), sorted(ts.columns))
        for name in ts.columns:
            self.assertTrue(np.array_equal(ts.column(name)[rows], pr.column(name)), name)
        # a tiny memory budget (many passes) and more threads give the same bytes; another seed does not
        small = os.path.join(self.tmp, "pretrain-small-memory")
        p = run("pretrain-shards", "--triplets", self.triplets, "--bert-vocab", BERT, "--per-shard", 300,
                "--seed", 7, "--memory-mb", 0.05, "--threads", 1, "-o", small)
        self.assertIn("pass(es)", p.stderr)
        self.assertNotIn(" 1 pass(es)", p.stderr)
        shas = lambda d: [s["sha256"] for s in nd.read_manifest(d)["shards"]]
        self.assertEqual(shas(small), shas(self.pretrain))
        other = os.path.join(self.tmp, "pretrain-seed8")
        run("pretrain-shards", "--triplets", self.triplets, "--bert-vocab", BERT, "--per-shard", 300,
            "--seed", 8, "-o", other)
        self.assertNotEqual(shas(other), shas(self.pretrain))

    def test_tokens_are_cls_sentences_sep_padded(self):
        vocab = bert_vocab()
        pr = nd.PretrainReader(self.pretrain)
        table = pr.instructions
        ids, lengths, instr = pr.column("input_ids"), pr.column("num_tokens"), pr.column("instruction")
        for r in range(0, len(pr), 97):
            row, n = ids[r].astype(int), int(lengths[r])
            self.assertEqual(vocab[row[0]], "[CLS]")
            self.assertEqual(vocab[row[n - 1]], "[SEP]")
            self.assertTrue((row[n:] == 0).all())
            text = table.text(int(instr[r]))
            sentences = [s for s in text.replace("!", ".").split(". ") if s.strip()]
            self.assertEqual(sum(vocab[i] == "[SEP]" for i in row[:n]), len(sentences), text)
            words = "".join(vocab[i][2:] if vocab[i].startswith("##") else " " + vocab[i] for i in row[1:n]
                            if vocab[i] != "[SEP]")
            self.assertEqual(words.split(), [w for w in text.lower().replace(".", " .").replace(",", " ,").split()])

    def test_exporters_describe_the_same_trajectories(self):
        ts = nd.TripletSet(self.triplets)
        table = ts.instructions
        cols = {name: ts.column(name) for name in ts.columns}
        pr = nd.PretrainReader(self.pretrain)
        pr_instr, pr_ids = pr.column("instruction"), pr.column("input_ids")
        enc_of = {int(i): pr_ids[r].astype(int).tolist() for r, i in enumerate(pr_instr)}

        def steps(i):
            first, n = int(table.first_triplet[i]), int(table.num_steps[i])
            return range(first, first + n)

        out = {}
        for fmt in ("prevalent", "enc", "duet", "hamt"):
            out[fmt] = os.path.join(self.tmp, f"export.{fmt}")
            run("export-pretrain", "--triplets", self.triplets, "--bert-vocab", BERT, "--format", fmt, "-o", out[fmt])
        prevalent = load_json(out["prevalent"])
        self.assertEqual(len(prevalent), len(table))
        for i, rec in enumerate(prevalent):
            self.assertEqual(rec["instr_id"], table.instr_id(i))
            self.assertEqual(rec["instr_encoding"], enc_of[i])  # same encoding as the shards
            t = list(steps(i))
            self.assertEqual([p[1] for p in rec["path"]], [table.viewpoint(cols["feature_index"][k]) for k in t])
            self.assertEqual(rec["teacher_actions"], [int(cols["teacher_action"][k]) for k in t])
            self.assertEqual(rec["teacher_action_emd"][-1], [-1, 90, 90])
            self.assertEqual([e[0] for e in rec["teacher_action_emd"][:-1]],
                             [int(cols["teacher_view"][k]) for k in t[:-1]])
        duet = load_jsonl(out["duet"])
        self.assertEqual([d["instr_id"] for d in duet], [table.instr_id(i) for i in range(len(table))])
        vocab = bert_vocab()
        for d in duet:
            self.assertEqual(vocab[d["instr_encoding"][0]], "[CLS]")
            self.assertEqual(vocab[d["instr_encoding"][-1]], "[SEP]")
            self.assertNotIn(0, d["instr_encoding"])
        enc = load_json(out["enc"])
        hamt = load_jsonl(out["hamt"])
        self.assertEqual(len(enc), len(set(int(p) for p in table.path_id)))
        self.assertEqual(len(hamt), len(enc))
        by_id = {d["instr_id"]: d for d in duet}
        for e, h in zip(enc, hamt):
            self.assertEqual(len(e["instructions"]), 4)
            self.assertEqual(len(e["instr_encodings"]), 4)
            ids = [f"{e['path_id']}_{j}" for j in range(4)]
            self.assertEqual(h["instr_ids"], ids)
            self.assertEqual(h["path"], e["path"])
            self.assertEqual(e["instr_encodings"], [by_id[x]["instr_encoding"] for x in ids])
            self.assertEqual(h["action_viewindex"][-1], -1)
            self.assertEqual(len(h["path_viewindex"]), len(h["path"]))
            self.assertEqual(len(h["rel_act_angles"]), len(h["path"]))

    def test_bad_input_is_named_and_leaves_nothing(self):
        bad = load_json(self.instr_files[0])
        bad[3]["path"][1] = "no_such_viewpoint"
        bad_file = os.path.join(self.tmp, "bad.json")
        with open(bad_file, "w") as f:
            json.dump(bad, f)
        out = os.path.join(self.tmp, "bad-triplets")
        p = run("make-triplets", "--instructions", bad_file, "--connectivity", self.world, "--features", self.store,
                "--recorded-path", "-o", out, expect=1)
        self.assertIn("bad.json", p.stderr)
        self.assertIn(f"record 3 (path_id {bad[3]['path_id']})", p.stderr)
        self.assertIn("no_such_viewpoint", p.stderr)
        self.assertFalse(os.path.exists(out))
        self.assertEqual(glob.glob(out + "*"), [])
        # a viewpoint the feature store lacks
        keys = included_keys(self.world, scans_of(self.world))
        used = load_json(self.instr_files[0])[0]
        missing = f"{used['scan']}_{used['path'][0]}"
        write_feature_tsv(os.path.join(self.tmp, "g.tsv"), [k for k in keys if k != missing], 8, 2)
        partial = os.path.join(self.tmp, "partial-store")
        run("feature-store", "import-tsv", os.path.join(self.tmp, "g.tsv"), "-o", partial)
        p = run("make-triplets", "--instructions", self.instr_files[0], "--connectivity", self.world,
                "--features", partial, "-o", out, expect=1)
        self.assertIn(missing, p.stderr)
        self.assertIn("has no features", p.stderr)
        self.assertFalse(os.path.exists(out))
        # an unknown scan, and a start cut off from its goal (its edges removed from a copy of the graphs)
        records = load_json(self.instr_files[0])
        records[0]["scan"] = "no_such_scan"
        cut = os.path.join(self.tmp, "cut-world")
        shutil.copytree(self.world, cut, ignore=shutil.ignore_patterns("images"))
        scan, start = records[5]["scan"], records[5]["path"][0]
        graph = load_json(os.path.join(cut, f"{scan}_connectivity.json"))
        k = [v["image_id"] for v in graph].index(start)
        for i, v in enumerate(graph):
            v["unobstructed"][k] = False
            if i == k:
                v["unobstructed"] = [False] * len(graph)
        with open(os.path.join(cut, f"{scan}_connectivity.json"), "w") as f:
            json.dump(graph, f)
        with open(bad_file, "w") as f:
            json.dump(records, f)
        p = run("make-triplets", "--instructions", bad_file, "--connectivity", cut, "--features", self.store,
                "-o", out, expect=1)
        self.assertIn("unknown scan 'no_such_scan'", p.stderr)
        records[0] = load_json(self.instr_files[0])[0]
        with open(bad_file, "w") as f:
            json.dump(records, f)
        p = run("make-triplets", "--instructions", bad_file, "--connectivity", cut, "--features", self.store,
                "--max-listed", 2, "-o", out, expect=1)
        self.assertIn(f"record 5 (path_id {records[5]['path_id']})", p.stderr)
        self.assertIn(f"start {start} and goal", p.stderr)
        self.assertIn("are not connected", p.stderr)
        self.assertFalse(os.path.exists(out))
        # another store than the triplets were made with
        p = run("pretrain-batches", "--data", self.pretrain, "--features", partial, expect=1)
        self.assertIn("not those the triplets were made with", p.stderr)


@unittest.skipUnless(HAVE_SHARED or REQUIRE_SHARED, "reference data not found: set NAVFORGE_SHARED")
class R2RTrain(unittest.TestCase):
    """R2R train's human instructions over the 90 Matterport3D graphs."""

    @classmethod
    def setUpClass(cls):
        import networkx as nx
        cls.tmp = tempfile.mkdtemp(prefix="navforge-r2r-triplets-")
        scans = scans_of(CONN)
        write_feature_tsv(os.path.join(cls.tmp, "f.tsv"), included_keys(CONN, scans), 1, 0)
        cls.store = os.path.join(cls.tmp, "features")
        run("feature-store", "import-tsv", os.path.join(cls.tmp, "f.tsv"), "--fp16", "-o", cls.store)
        cls.r2r = load_json(os.path.join(SHARED, "data", "r2r", "R2R_train.json"))
        # The navigation graphs, independently: included ends, unobstructed, 3D distance.
        cls.graphs = {}
        for scan in {p["scan"] for p in cls.r2r}:
            with open(os.path.join(CONN, f"{scan}_connectivity.json")) as f:
                data = json.load(f)
            g = nx.Graph()
            for i, a in enumerate(data):
                for j, b in enumerate(data):
                    if j > i and a["included"] and b["included"] and a["unobstructed"][j]:
                        pa = np.array([a["pose"][3], a["pose"][7], a["pose"][11]])
                        pb = np.array([b["pose"][3], b["pose"][7], b["pose"][11]])
                        g.add_edge(a["image_id"], b["image_id"], weight=float(np.linalg.norm(pa - pb)))
            cls.graphs[scan] = g

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    def check(self, trajectory):
        import networkx as nx
        out = os.path.join(self.tmp, f"triplets-{trajectory}")
        args = ["--recorded-path"] if trajectory == "recorded" else []
        run("make-triplets", "--instructions", os.path.join(SHARED, "data", "r2r", "R2R_train.json"),
            "--connectivity", CONN, "--features", self.store, "--threads", 2, "-o", out, *args)
        ts = nd.TripletSet(out)
        table = ts.instructions
        self.assertEqual(len(table), 14039)
        self.assertEqual(len(ts), int(table.num_steps.sum()))
        c = {name: ts.column(name) for name in ts.columns}
        by_id = {p["path_id"]: p for p in self.r2r}
        dist_cache = {}
        checked = 0
        for i in range(len(table)):
            p = by_id[int(table.path_id[i])]
            g = self.graphs[p["scan"]]
            goal = p["path"][-1]
            if goal not in dist_cache:
                dist_cache[goal] = nx.single_source_dijkstra_path_length(g, goal)
            dist = dist_cache[goal]
            first, n = int(table.first_triplet[i]), int(table.num_steps[i])
            vps = [table.viewpoint(c["feature_index"][k]) for k in range(first, first + n)]
            if trajectory == "recorded":
                self.assertEqual(vps, p["path"])
            self.assertEqual(vps[0], p["path"][0])
            self.assertEqual(vps[-1], goal)
            for t in range(n):
                k = first + t
                a = int(c["teacher_action"][k])
                if t == n - 1:
                    self.assertEqual(a, 0)
                    self.assertEqual(int(c["teacher_view"][k]), -1)
                    continue
                self.assertGreaterEqual(a, 1)
                self.assertLessEqual(a, int(c["num_candidates"][k]))
                nxt = table.viewpoint(c["cand_feature_index"][k][a - 1])
                self.assertEqual(nxt, vps[t + 1])
                # the teacher's hop is on a shortest path to the goal
                self.assertAlmostEqual(dist[vps[t]], g[vps[t]][nxt]["weight"] + dist[nxt], places=6)
                # candidates are the neighbours sorted by |rel_heading|
                m = int(c["num_candidates"][k])
                cand = {table.viewpoint(x) for x in c["cand_feature_index"][k][:m]}
                self.assertEqual(cand, set(g.neighbors(vps[t])))
                rel = np.abs(c["cand_rel_heading"][k][:m].astype(np.float64))
                self.assertTrue(np.all(np.diff(rel) >= -1e-6))
                checked += 1
        self.assertGreater(checked, 60000)
        return len(ts)

    def test_recorded_paths(self):
        n = self.check("recorded")
        self.assertEqual(n, sum(len(p["path"]) * len(p["instructions"]) for p in self.r2r))

    def test_shortest_paths(self):
        self.check("shortest")


if __name__ == "__main__":
    unittest.main(verbosity=2)
