// train-backbone on a small generated world: it learns (the loss falls), the same seed gives the
// same bytes, the file it writes is one featurize's libtorch ResNet reads with the trainer's own
// features (an independent forward pass: the trainable module in eval mode, against featurize's
// batch-norm-folded one), and bad input is named.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <regex>

#include <torch/torch.h>

#include "navforge/featurize/backbone.h"
#include "navforge/featurize/train_backbone.h"
#include "navforge/features/feature_store.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/shard.h"
#include "navforge/mesh/mesh.h"
#include "navforge/nn/resnet.h"
#include "navforge/nn/torch_io.h"
#include "navforge/views/skybox.h"
#include "navforge/world/house.h"
#include "navforge/world/view_labels.h"
#include "test_util.h"

using namespace navforge;
using navforge::test::run;
using navforge::test::TempDir;

namespace {
struct World {
  TempDir dir;
  std::string houses, graphs, images, train, val;
  World() {
    houses = dir.file("houses"), graphs = dir.file("graphs"), images = dir.file("images");
    auto ok = [](const std::string& cmd) {
      const auto r = run(cmd);
      EXPECT_EQ(r.exit_code, 0) << cmd << "\n" << r.output;
    };
    ok(test::tool("make-houses") + " --houses 2 --floors 1 --rooms 3 --seed 2 -o " + houses);
    ok(test::tool("mesh-graph") + " --meshes " + houses + " --seed 1 --threads 2 -o " + graphs);
    ok(test::tool("render-skyboxes") + " --connectivity " + graphs + " --meshes " + houses + " --face-size 32 --threads 2 -o " + images);
    train = dir.file("train.txt"), val = dir.file("val.txt");
    write_file_atomic(train, "house000\n");
    write_file_atomic(val, "house001\n");
  }
  std::string command(const std::string& out, const std::string& extra = "") const {
    return test::tool("train-backbone") + " --connectivity " + graphs + " --images " + images + " --houses " + houses +
           " --scans-file " + train + " --val-scans-file " + val +
           " --width 64 --height 48 --input-size 32x24 --views 12 --epochs 2 --batch 16 --seed 1 --threads 2 " + extra +
           " -o " + out;
  }
};
const World& world() {
  static const World w;
  return w;
}
double epoch_loss(const std::string& log, int epoch) {
  const std::regex re("epoch " + std::to_string(epoch) + "/\\d+ loss ([0-9.]+)");
  std::smatch m;
  return std::regex_search(log, m, re) ? std::stod(m[1]) : -1;
}
}  // namespace

TEST(TrainBackbone, LearnsAndIsReproducible) {
  const World& w = world();
  const std::string a = w.dir.file("a.safetensors"), b = w.dir.file("b.safetensors");
  auto r = run(w.command(a));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const double first = epoch_loss(r.output, 1), second = epoch_loss(r.output, 2);
  ASSERT_GT(first, 0) << r.output;
  EXPECT_LT(second, first) << r.output;
  EXPECT_NE(r.output.find("held-out"), std::string::npos) << r.output;
  r = run(w.command(b));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(a), read_file(b)) << "the same seed and threads give the same bytes";
  // A linear probe of the trained trunk: its heads alone retrained on frozen features.
  r = run(w.command(w.dir.file("probe.safetensors"), "--freeze-trunk --init " + a));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}

// --lr-schedule cosine and --hflip: still learning, the same bytes from the same seed, other bytes
// than the constant schedule's without flips, and both recorded in the file's backbone record.
TEST(TrainBackbone, CosineScheduleAndFlipsAreReproducibleAndRecorded) {
  const World& w = world();
  const std::string plain = w.dir.file("plain.safetensors"), a = w.dir.file("cos_a.safetensors"), b = w.dir.file("cos_b.safetensors");
  auto r = run(w.command(plain));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(w.command(a, "--lr-schedule cosine --hflip"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_LT(epoch_loss(r.output, 2), epoch_loss(r.output, 1)) << r.output;
  r = run(w.command(b, "--lr-schedule cosine --hflip"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string bytes = read_file(a);
  EXPECT_EQ(bytes, read_file(b));
  EXPECT_NE(bytes, read_file(plain));
  uint64_t header_bytes = 0;  // safetensors: a little-endian u64, then that many bytes of JSON
  std::memcpy(&header_bytes, bytes.data(), 8);
  const std::string header = bytes.substr(8, size_t(header_bytes));
  EXPECT_NE(header.find(R"(\"lr_schedule\":\"cosine\")"), std::string::npos) << header;
  EXPECT_NE(header.find(R"(\"hflip\":true)"), std::string::npos) << header;
  r = run(w.command(w.dir.file("z.safetensors"), "--lr-schedule step"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("lr-schedule"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(w.dir.file("z.safetensors")));
}

TEST(TrainBackbone, FeaturizeRunsTheTrainedTrunkAsTheTrainerDoes) {
  const World& w = world();
  const std::string model = w.dir.file("model.safetensors");
  auto r = run(w.command(model));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // Views of one viewpoint, rendered as featurize renders them.
  const Connectivity c = read_connectivity(connectivity_file(w.graphs, "house001"), "house001");
  const Skybox sky = load_skybox(skybox_dir(w.images, "house001"), c.viewpoints[0].image_id, SkyboxLayout::kAuto);
  const std::vector<cv::Mat> views = ViewRenderer(ViewGeometry{64, 48, 60}).render_views(sky, c.viewpoints[0].pose);
  BackboneOptions o;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o));
  o.model = model;
  o.input_w = 32, o.input_h = 24, o.crop_w = o.crop_h = 0;
  Backbone net(o, 64, 48);
  ASSERT_EQ(net.dim(), 512);
  std::vector<float> got(views.size() * 512);
  net.extract(views, got.data());
  // The trainer's module, loaded from the same file, in eval mode.
  ResNetTrunk trunk(18);
  load_resnet(model, trunk);
  trunk->eval();
  torch::Tensor x = torch::empty({int64_t(views.size()), 3, 24, 32});
  for (size_t i = 0; i < views.size(); ++i) normalize_view(o, resize_and_crop_view(o, views[i]), x[int64_t(i)].data_ptr<float>());
  torch::NoGradGuard no_grad;
  const torch::Tensor want = trunk->forward(x).contiguous();
  double worst = 0, largest = 0;  // the largest difference against the largest feature
  for (int64_t i = 0; i < want.numel(); ++i) {
    worst = std::max(worst, std::abs(double(got[size_t(i)]) - want.data_ptr<float>()[i]));
    largest = std::max(largest, std::abs(double(want.data_ptr<float>()[i])));
  }
  EXPECT_GT(largest, 0);
  EXPECT_LT(worst / largest, 1e-4) << "featurize's folded batch norms against the module's";
}

TEST(TrainBackbone, BadInputIsNamed) {
  const World& w = world();
  auto r = run(test::tool("train-backbone") + " --connectivity " + w.graphs + " --images " + w.images + " --houses " + w.houses +
               " --scans-file " + w.dir.file("missing.txt") + " -o " + w.dir.file("x.safetensors"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("missing.txt"), std::string::npos) << r.output;
  r = run(w.command(w.dir.file("y.safetensors"), "--arch resnet50"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("--arch"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(w.dir.file("y.safetensors")));
}

// A store of every viewpoint of the world by a random ResNet-18 (a probe's heads on its random trunk).
const std::string& random_store() {
  static const std::string store = [] {
    const World& w = world();
    const std::string model = w.dir.file("random18.safetensors"), out = w.dir.file("probe_store");
    auto r = run(test::tool("train-backbone") + " --connectivity " + w.graphs + " --images " + w.images + " --houses " +
                 w.houses + " --scans-file " + w.train + " --width 64 --height 48 --input-size 32x24 --views 1 --epochs 1 " +
                 "--freeze-trunk --seed 3 -o " + model);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    r = run(test::tool("featurize") + " --connectivity " + w.graphs + " --images " + w.images + " --model " + model +
            " --preset torchvision --width 64 --height 48 --input-size 32x24 --threads 2 -o " + out);
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return out;
  }();
  return store;
}
double room_rate(const std::string& out, const std::string& split) {
  const std::regex re(split + " [0-9]+ views: room type ([0-9.]+)");
  std::smatch m;
  return std::regex_search(out, m, re) ? std::stod(m[1]) : -1;
}

// probe-features on a store featurize wrote with a random ResNet-18 and on the orientation
// features: both run, the same seed prints the same scores, the 512-d features fit the training
// house's room types better than the 36 orientations can (they see what each view shows; the
// orientations are the same at every viewpoint), and a missing store is named.
TEST(ProbeFeatures, ProbesAStoreAndTheOrientationBaseline) {
  const World& w = world();
  const std::string store = random_store();
  test::RunResult r;
  const std::string probe = test::tool("probe-features") + " --connectivity " + w.graphs + " --houses " + w.houses +
                            " --features " + store + " --scans-file " + w.train + " --val-scans-file " + w.val +
                            " --epochs 40 --batch 64 --seed 1 --threads 2";
  const auto seeing = run(probe), again = run(probe), blind = run(probe + " --orientation-only");
  ASSERT_EQ(seeing.exit_code, 0) << seeing.output;
  ASSERT_EQ(blind.exit_code, 0) << blind.output;
  EXPECT_EQ(seeing.output, again.output);
  const double seen = room_rate(seeing.output, "train"), oriented = room_rate(blind.output, "train");
  ASSERT_GE(seen, 0) << seeing.output;
  ASSERT_GE(room_rate(seeing.output, "held-out"), 0) << seeing.output;
  EXPECT_GT(seen, oriented + 0.1) << seeing.output << blind.output;
  EXPECT_NE(blind.output.find("(128-d)"), std::string::npos) << blind.output;
  r = run(test::tool("probe-features") + " --connectivity " + w.graphs + " --houses " + w.houses + " --features " +
          w.dir.file("no_store") + " --scans-file " + w.train);
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no_store"), std::string::npos) << r.output;
}

// label-features writes, for each of the store's viewpoints in its order, the labeller's labels of
// each view at the store's geometry as one-hot room type and wall pattern and multi-hot categories;
// the same bytes whatever the threads; a linear probe reads the room types back;
// with --predict-with, a backbone's heads' predictions from the stored features instead; with
// --pool-room-types, each view's viewpoint's room types after its labels; a missing
// store and a file without heads are named, and nothing is written.
TEST(LabelFeatures, AreEachViewsLabelsInTheStoresOrder) {
  const World& w = world();
  const std::string like = random_store(), out1 = w.dir.file("labels1"), out2 = w.dir.file("labels2");
  const std::string cmd = test::tool("label-features") + " --connectivity " + w.graphs + " --houses " + w.houses + " --like " + like;
  auto r = run(cmd + " --threads 1 -o " + out1);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(cmd + " --threads 2 -o " + out2);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  for (const auto& f : std::filesystem::directory_iterator(out1))
    EXPECT_EQ(read_file(f.path().string()), read_file(out2 + "/" + f.path().filename().string())) << f.path();

  const FeatureStore from(like), labels(out1);
  const int n_room = int(view_room_types().size()), n_wall = int(view_wall_patterns().size());
  ASSERT_EQ(labels.info().dim, n_room + n_wall + int(view_categories().size()));
  EXPECT_EQ(labels.info().image_w, from.info().image_w);
  EXPECT_EQ(labels.info().vfov, from.info().vfov);
  ASSERT_EQ(labels.keys(), from.keys());
  std::vector<float> row(size_t(36 * labels.info().dim));
  int rooms_seen = 0;
  for (const std::string scan : {"house000", "house001"}) {
    const House house = read_house(house_file(w.houses, scan));
    const TriangleMesh mesh = load_mesh(find_scan_mesh(w.houses, scan));
    const ViewLabeller labeller(house, mesh);
    for (const Viewpoint& v : read_connectivity(connectivity_file(w.graphs, scan), scan).viewpoints) {
      if (!v.included) continue;
      labels.get(feature_key(scan, v.image_id), row.data());
      const auto expected = labeller.label(v.pose, from.info().vfov, double(from.info().image_w) / from.info().image_h);
      for (int view = 0; view < 36; ++view) {
        const float* f = &row[size_t(view * labels.info().dim)];
        const ViewLabels& l = expected[size_t(view)];
        for (int k = 0; k < n_room; ++k) EXPECT_EQ(f[k], k == l.room_type ? 1.f : 0.f) << v.image_id << " view " << view;
        for (int k = 0; k < n_wall; ++k) EXPECT_EQ(f[n_room + k], k == l.wall_pattern ? 1.f : 0.f);
        for (size_t k = 0; k < l.categories.size(); ++k) EXPECT_EQ(f[n_room + n_wall + int(k)], float(l.categories[k]));
        rooms_seen += l.room_type >= 0;
      }
    }
  }
  EXPECT_GT(rooms_seen, 100);
  r = run(test::tool("probe-features") + " --connectivity " + w.graphs + " --houses " + w.houses + " --features " + out1 +
          " --scans-file " + w.train + " --val-scans-file " + w.val + " --epochs 40 --batch 64 --seed 1 --threads 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // On the training house (the held-out one has room types the single training house lacks).
  EXPECT_GT(room_rate(r.output, "train"), 0.95) << r.output;

  // --predict-with: the backbone's heads on each stored view, against torch's own linear, softmax and sigmoid.
  const std::string model = w.dir.file("random18.safetensors"), predicted = w.dir.file("predicted");
  r = run(test::tool("label-features") + " --like " + like + " --predict-with " + model + " -o " + predicted);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const FeatureStore guesses(predicted);
  ASSERT_EQ(guesses.keys(), from.keys());
  const ShardReader heads(model);
  auto head = [&](const std::string& name) {
    const TensorView& t = heads.tensor(name);
    return torch::from_blob(const_cast<uint8_t*>(t.data), t.shape, torch::kFloat32).clone();
  };
  std::vector<float> stored(size_t(36 * from.info().dim));
  double worst = 0;
  for (size_t i = 0; i < from.size(); ++i) {
    from.get(i, stored.data());
    guesses.get(i, row.data());
    const torch::Tensor x = torch::from_blob(stored.data(), {36, from.info().dim}, torch::kFloat32);
    auto apply = [&](const std::string& name) {
      return torch::addmm(head("head." + name + ".bias"), x, head("head." + name + ".weight").t());
    };
    const torch::Tensor want = torch::cat({torch::softmax(apply("room"), 1), torch::softmax(apply("wall"), 1),
                                           torch::sigmoid(apply("categories"))}, 1);
    const torch::Tensor got = torch::from_blob(row.data(), {36, labels.info().dim}, torch::kFloat32);
    worst = std::max(worst, (got - want).abs().max().item<double>());
  }
  EXPECT_LT(worst, 1e-5);

  // --pool-room-types: the same numbers, then each view's viewpoint's room types (the mean of its
  // views' room-type blocks, from the generator's labels: the share of views whose centre ray lands
  // in each room type; from the predictions: torch's mean of them).
  const std::string pooled = w.dir.file("pooled"), pooled_guesses = w.dir.file("pooled_predicted");
  r = run(cmd + " --pool-room-types --threads 2 -o " + pooled);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(test::tool("label-features") + " --like " + like + " --predict-with " + model + " --pool-room-types -o " + pooled_guesses);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const int dim = labels.info().dim;
  for (const std::string& store : {pooled, pooled_guesses}) {
    const FeatureStore with(store), without(store == pooled ? out1 : predicted);
    ASSERT_EQ(with.info().dim, dim + n_room) << store;
    ASSERT_EQ(with.keys(), from.keys());
    std::vector<float> wide(size_t(36 * (dim + n_room)));
    for (size_t i = 0; i < from.size(); ++i) {
      with.get(i, wide.data());
      without.get(i, row.data());
      const torch::Tensor narrow = torch::from_blob(row.data(), {36, dim}, torch::kFloat32);
      const torch::Tensor got = torch::from_blob(wide.data(), {36, dim + n_room}, torch::kFloat32);
      EXPECT_TRUE(torch::equal(got.slice(1, 0, dim), narrow)) << store << " record " << i;
      const torch::Tensor share = narrow.slice(1, 0, n_room).to(torch::kFloat64).mean(0).to(torch::kFloat32);
      EXPECT_LT((got.slice(1, dim) - share.expand({36, n_room})).abs().max().item<double>(), 1e-6) << store << " record " << i;
      EXPECT_LE(share.sum().item<double>(), 1 + 1e-6);  // a share, or a mean of softmaxes
    }
  }
  r = run(test::tool("label-features") + " --like " + like + " --predict-with " + out1 + "/" + feature_shard_name(0) +
          " -o " + w.dir.file("labels4"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("head.room.weight"), std::string::npos) << r.output;

  r = run(test::tool("label-features") + " --connectivity " + w.graphs + " --houses " + w.houses + " --like " +
          w.dir.file("no_store") + " -o " + w.dir.file("labels3"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("no_store"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(w.dir.file("labels3")));
}
