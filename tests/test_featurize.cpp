// The featurize stage end to end: painted grid-world skyboxes → views → a random ResNet-18 →
// a feature store; checked against torchvision on the same views, across shardings, threads,
// resumes and bad images.
#include <algorithm>
#include <filesystem>
#include <fstream>

#include <opencv2/imgcodecs.hpp>

#include "navforge/features/feature_store.h"
#include "navforge/featurize/featurize.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/manifest.h"
#include "test_util.h"

namespace navforge {
namespace {
namespace fs = std::filesystem;

const std::string kPy = "/usr/bin/python3 " + std::string(NAVFORGE_SOURCE_DIR) + "/tests/reference/export_resnet.py";

// A world of two small grid houses with painted skyboxes and a random ResNet-18, made once per
// test: as ONNX (OpenCV DNN) or as its safetensors state dict (libtorch).
struct World {
  test::TempDir dir;
  std::string world, images, model, format;
  explicit World(const std::string& layout = "strip", const std::string& model_format = "onnx") : format(model_format) {
    world = dir.file("world");
    images = world + "/images";
    model = dir.file("resnet18." + format);
    test::RunResult r = test::run(test::tool("make-grid-world") + " --houses 2 --min-side 2 --max-side 3 --seed 4" +
                                  " --skyboxes 48 --skybox-layout " + layout + " -o " + world);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    r = test::run(kPy + " --arch resnet18 --seed 1 --" + format + " " + model);
    EXPECT_EQ(r.exit_code, 0) << r.output;
  }
  std::string featurize(const std::string& out, const std::string& extra = "") const {
    return test::tool("featurize") + " --connectivity " + world + " --images " + images + " --model " + model +
           " --preset torchvision --width 64 --height 48 --input-size 64x48 --per-shard 3 -o " + out + " " + extra;
  }
};

std::map<std::string, std::string> folder_bytes(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (auto& e : fs::directory_iterator(dir)) out[e.path().filename().string()] = read_file(e.path().string());
  return out;
}

int64_t included_viewpoints(const std::string& world) {
  int64_t n = 0;
  for (auto& scan : list_scans(world))
    for (auto& v : read_connectivity(connectivity_file(world, scan), scan).viewpoints) n += v.included;
  return n;
}

void check_features_equal_torchvision(const World& w) {
  const std::string store = w.dir.file("store");
  test::RunResult r = test::run(w.featurize(store, "--dtype f32 --threads 2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  FeatureStore fs_(store, true);
  EXPECT_EQ(int64_t(fs_.size()), included_viewpoints(w.world));
  EXPECT_EQ(fs_.info().dim, 512);
  EXPECT_EQ(fs_.info().image_w, 64);

  // One viewpoint's 36 views, rendered and written as PNG, through torchvision in Python.
  const std::string scan = "grid001";
  const Connectivity c = read_connectivity(connectivity_file(w.world, scan), scan);
  const Viewpoint& v = c.viewpoints.back();
  ASSERT_TRUE(v.included);
  const Skybox sky = load_skybox(skybox_dir(w.images, scan), v.image_id, SkyboxLayout::kAuto);
  const std::vector<cv::Mat> views = ViewRenderer({64, 48, 60}).render_views(sky, v.pose);
  std::string cmd = kPy + " --arch resnet18 --seed 1 --onnx " + w.dir.file("again.onnx") + " --features " +
                    w.dir.file("ref.bin") + " --images";
  for (int ix = 0; ix < 36; ++ix) {
    const std::string png = w.dir.file("view" + std::to_string(ix) + ".png");
    cv::imwrite(png, views[ix]);
    cmd += " " + png;
  }
  r = test::run(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string ref_bytes = read_file(w.dir.file("ref.bin"));
  ASSERT_EQ(ref_bytes.size(), 36u * 512 * 4);
  const float* ref = reinterpret_cast<const float*>(ref_bytes.data());
  const std::vector<float> got = fs_.get(feature_key(scan, v.image_id));
  double num = 0, den = 0;
  for (size_t i = 0; i < got.size(); ++i) {
    num += (got[i] - ref[i]) * (got[i] - ref[i]);
    den += ref[i] * ref[i];
  }
  // The store keeps float32 here; OpenCV DNN's convolutions are within 1e-3 of torch's, libtorch's within 1e-4.
  EXPECT_LT(std::sqrt(num / den), w.format == "onnx" ? 1e-3 : 1e-4);
  // Views differ from one another (the painting is not uniform), so the order above is checked.
  double diff = 0;
  for (int k = 0; k < 512; ++k) diff += std::abs(got[k] - got[512 * 18 + k]);
  EXPECT_GT(diff, 1e-3);
}

TEST(Featurize, FeaturesEqualTorchvisionOnTheSameViews) { check_features_equal_torchvision(World()); }
TEST(Featurize, LibtorchFeaturesEqualTorchvisionOnTheSameViews) { check_features_equal_torchvision(World("strip", "safetensors")); }

// featurize --logits through the tools: the store keeps the classifier's 1000 outputs per view
// beside the same features, and export-hdf5 --logits / import-hdf5 --logits carry them.
TEST(Featurize, LogitsAreKeptBesideTheFeatures) {
  World w;
  w.model = w.dir.file("classifier.onnx");
  test::RunResult r = test::run(kPy + " --arch resnet18 --seed 1 --with-logits --onnx " + w.model);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string with = w.dir.file("with"), without = w.dir.file("without");
  r = test::run(w.featurize(with, "--dtype f32 --logits"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(w.featurize(without, "--dtype f32 --output-layer features"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const FeatureStore a(with, true), b(without, true);
  ASSERT_EQ(a.info().logits, 1000);
  EXPECT_EQ(b.info().logits, 0);
  ASSERT_EQ(a.keys(), b.keys());
  for (size_t i = 0; i < a.size(); i += 7) EXPECT_EQ(a.get(a.keys()[i]), b.get(b.keys()[i]));
  std::vector<float> logits(36 * 1000);
  a.get_logits(0, logits.data());
  EXPECT_GT(*std::max_element(logits.begin(), logits.end()) - *std::min_element(logits.begin(), logits.end()), 1e-3);

  r = test::run(test::tool("feature-store") + " export-hdf5 --logits " + with + " -o " + w.dir.file("mrc.h5"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(test::tool("feature-store") + " import-hdf5 --logits 1000 " + w.dir.file("mrc.h5") + " -o " +
                w.dir.file("back"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const FeatureStore back(w.dir.file("back"));
  EXPECT_EQ(back.info().dim, 512);
  std::vector<float> again(36 * 1000);
  back.get_logits(size_t(back.find(a.keys()[0])), again.data());
  EXPECT_EQ(again, logits);
  r = test::run(test::tool("feature-store") + " export-hdf5 --logits " + without + " -o " + w.dir.file("never.h5"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("keeps no logits"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(w.dir.file("never.h5")));
}

void check_same_bytes_whatever_the_shards_and_threads(const World& w) {
  const std::string one = w.dir.file("one"), split = w.dir.file("split");
  test::RunResult r = test::run(w.featurize(one, "--threads 1"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run(w.featurize(split, "--threads 2 --shard 1 --num-shards 2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(fs::exists(split + "/manifest.json")) << "half the shards are not a store";
  EXPECT_THROW(FeatureStore{split}, InputError);
  r = test::run(w.featurize(split, "--threads 2 --shard 0 --num-shards 2"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("store complete"), std::string::npos) << r.output;
  EXPECT_EQ(folder_bytes(one), folder_bytes(split));
}

TEST(Featurize, SameBytesWhateverTheShardsAndThreads) { check_same_bytes_whatever_the_shards_and_threads(World()); }
TEST(Featurize, LibtorchSameBytesWhateverTheShardsAndThreads) {
  check_same_bytes_whatever_the_shards_and_threads(World("strip", "safetensors"));
}

TEST(Featurize, ResumesFromTheShardsAlreadyWritten) {
  World w("faces");
  const std::string store = w.dir.file("store");
  test::RunResult r = test::run(w.featurize(store));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const auto first = folder_bytes(store);
  ASSERT_GE(first.size(), 4u);  // manifest + at least 3 shards
  // A run killed midway: its shards in <store>.partial, no manifest, one shard never written, one torn.
  fs::rename(store, store + ".partial");
  fs::remove(store + ".partial/manifest.json");
  fs::remove(store + ".partial/features-00000.safetensors");
  fs::resize_file(store + ".partial/features-00001.safetensors", 100);
  r = test::run(w.featurize(store));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 written now"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("damaged or incomplete"), std::string::npos) << r.output;
  EXPECT_EQ(folder_bytes(store), first);
  EXPECT_FALSE(fs::exists(store + ".partial"));
  // Finished: a rerun does nothing; other options on the same folder are refused.
  r = test::run(w.featurize(store));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("0 written now"), std::string::npos) << r.output;
  r = test::run(w.featurize(store, "--dtype f32"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("other options"), std::string::npos) << r.output;
}

TEST(Featurize, MissingAndCorruptImagesAreNamedOrSkipped) {
  World w;
  const std::string dir = skybox_dir(w.images, "grid000");
  const std::string missing = dir + "/grid000_r00_c01_skybox_small.jpg", corrupt = dir + "/grid000_r01_c00_skybox_small.jpg";
  fs::remove(missing);
  test::RunResult r = test::run(w.featurize(w.dir.file("store")));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("grid000_r00_c01_skybox"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(w.dir.file("store") + "/manifest.json"));
  test::write_text(corrupt, "\xff\xd8 not really a jpeg");
  r = test::run(w.featurize(w.dir.file("skipping"), "--skip-missing"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  FeatureStore s(w.dir.file("skipping"));
  EXPECT_EQ(int64_t(s.size()), included_viewpoints(w.world) - 2);
  ASSERT_EQ(s.skipped().size(), 2u);
  EXPECT_EQ(s.skipped()[0]["key"], "grid000_grid000_r00_c01");
  EXPECT_EQ(s.skipped()[1]["key"], "grid000_grid000_r01_c00");
  EXPECT_NE(s.skipped()[1]["reason"].get<std::string>().find("not a readable image"), std::string::npos);
  EXPECT_FALSE(s.contains("grid000_grid000_r00_c01"));
}

TEST(Featurize, DumpViewsWritesAContactSheet) {
  World w;
  const std::string png = w.dir.file("sheet.png");
  test::RunResult r = test::run(test::tool("featurize") + " --connectivity " + w.world + " --images " + w.images +
                                " --dump-views grid000:grid000_r00_c00 --width 64 --height 48 --sheet-cell 64 -o " + png);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  cv::Mat sheet = cv::imread(png);
  EXPECT_EQ(sheet.cols, 12 * 66 + 2);
  EXPECT_EQ(sheet.rows, 3 * 50 + 2);
  r = test::run(test::tool("featurize") + " --connectivity " + w.world + " --images " + w.images +
                " --dump-views grid000:nope -o " + png);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_NE(r.output.find("nope"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace navforge
