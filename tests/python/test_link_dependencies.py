#!/usr/bin/env python3
"""No executable links a heavy dependency it does not use (docs/README's library layers): only the
CNN stages (featurize, train-backbone, probe-features, label-features) link OpenCV DNN, only the
HDF5 format links libhdf5, the model and corpus stages link no OpenCV at all, and the readers of
navforge's corpus (the report, pretrain, encode, the follower) link corpus/, not the stages that
write it (pipeline/). Read from the link lines ninja runs (the build's build.ninja).

    test_link_dependencies.py BUILD_DIR
"""
import os
import re
import sys
import unittest

BUILD = sys.argv.pop(1) if len(sys.argv) > 1 else "build"

# Who may link what; every other output of the build must link none of it.
OPENCV_DNN = {"bin/featurize", "bin/train-backbone", "bin/probe-features", "bin/label-features", "bin/bench-featurize", "bin/navforge_tests"}
HDF5 = {"bin/feature-store", "bin/navforge_tests"}
# The stages that read features and train or run models: no OpenCV of any kind.
NO_OPENCV = {"bin/" + t for t in ["sample-paths", "train-speaker", "synth-instructions", "eval-speaker", "make-triplets",
                                  "pretrain-shards", "pretrain-batches", "export-pretrain", "pretrain", "encode",
                                  "train-follower", "run-follower", "eval-nav", "feature-store", "shard-info"]}

# Read navforge's corpus through corpus/ alone: no stage library.
NO_STAGES = {"bin/" + t for t in ["navforge", "pretrain", "encode", "train-follower", "run-follower"]}


def link_lines(build_ninja):
    out = {}
    with open(build_ninja) as f:
        text = f.read()
    for block in re.split(r"\n(?=build )", text):
        m = re.match(r"build ((?:bin|python)/\S+?)\s*:\s*CXX_\w*LINKER", block)
        if m:
            libs = re.search(r"^\s*LINK_LIBRARIES = (.*)$", block, re.M)
            out[m.group(1)] = libs.group(1) if libs else ""
    return out


class LinkDependencies(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        path = os.path.join(BUILD, "build.ninja")
        if not os.path.exists(path):
            raise unittest.SkipTest(f"{path}: not a ninja build")
        cls.links = link_lines(path)

    def test_outputs_found(self):
        for t in OPENCV_DNN | HDF5 | NO_OPENCV:
            if t.startswith("bin/bench-") or t == "bin/navforge_tests":
                continue  # benchmarks are built by `make bench` only; the tests may be absent
            self.assertIn(t, self.links)

    def test_only_featurize_links_opencv_dnn(self):
        for t, libs in self.links.items():
            if t not in OPENCV_DNN:
                self.assertNotIn("opencv_dnn", libs, t)

    def test_only_the_hdf5_format_links_hdf5(self):
        for t, libs in self.links.items():
            if t not in HDF5:
                self.assertIsNone(re.search(r"libhdf5|-lhdf5", libs), t)

    def test_model_and_corpus_stages_link_no_opencv(self):
        for t in NO_OPENCV:
            self.assertNotIn("opencv", self.links.get(t, ""), t)

    def test_corpus_readers_link_no_stage_library(self):
        for t in NO_STAGES:
            self.assertIn(t, self.links)
            self.assertNotIn("navforge_pipeline", self.links[t], t)
            self.assertIn("navforge_corpus", self.links[t], t)


if __name__ == "__main__":
    unittest.main()
