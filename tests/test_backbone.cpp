// Backbones against torchvision: a randomly initialised ResNet (random batch norms too) written
// by Debian's python3-torchvision as ONNX (OpenCV DNN) or as its safetensors state dict
// (libtorch), run by both on the same images. This is the guard on preprocessing (channel order,
// scaling, normalisation and layout all show in the features) and on the libtorch ResNet itself.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/dnn.hpp>
#include <opencv2/imgcodecs.hpp>

#include "navforge/features/feature_store.h"
#include "navforge/features/hdf5_features.h"
#include "navforge/featurize/backbone.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/shard.h"
#include "test_util.h"

namespace navforge {
namespace {
namespace fs = std::filesystem;

// Random-texture images (noise plus a gradient) of size w×h, written as PNG.
std::vector<std::string> write_images(const test::TempDir& dir, int count, int w, int h) {
  std::mt19937 rng(7);
  std::vector<std::string> paths;
  for (int i = 0; i < count; ++i) {
    cv::Mat m(h, w, CV_8UC3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        m.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(rng() % 256), uint8_t((x * 255) / w), uint8_t((rng() % 128) + y));
    paths.push_back(dir.file("img" + std::to_string(i) + ".png"));
    cv::imwrite(paths.back(), m);
  }
  return paths;
}

std::vector<float> read_floats(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<float> out(bytes.size() / 4);
  std::memcpy(out.data(), bytes.data(), out.size() * 4);
  return out;
}

// Exports the model (`format` onnx or safetensors) into dir as *model and computes torchvision's
// features of `images`.
std::vector<float> torchvision_features(const test::TempDir& dir, const std::string& arch,
                                        const std::vector<std::string>& images, std::string* model,
                                        const std::string& extra = "", const std::string& format = "onnx") {
  *model = dir.file(arch + "." + format);
  std::string cmd = "/usr/bin/python3 " + std::string(NAVFORGE_SOURCE_DIR) + "/tests/reference/export_resnet.py --arch " +
                    arch + " --seed 3 --" + format + " " + *model + " --features " + dir.file("ref.bin") + " " + extra + " --images";
  for (auto& p : images) cmd += " " + p;
  test::RunResult r = test::run(cmd);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return read_floats(dir.file("ref.bin"));
}

double max_relative_error(const std::vector<float>& got, const std::vector<float>& want, int dim) {
  double worst = 0;
  for (size_t i = 0; i * dim < want.size(); ++i) {
    double num = 0, den = 0;
    for (int k = 0; k < dim; ++k) {
      const double d = got[i * dim + k] - want[i * dim + k];
      num += d * d;
      den += double(want[i * dim + k]) * want[i * dim + k];
    }
    worst = std::max(worst, std::sqrt(num / den));
  }
  return worst;
}

// The image files as BGR views, as featurize reads them.
std::vector<cv::Mat> read_views(const std::vector<std::string>& images) {
  std::vector<cv::Mat> views;
  for (const std::string& p : images) views.push_back(cv::imread(p, cv::IMREAD_COLOR));
  return views;
}

// A ResNet-18/34 with the torchvision preset's logits through Backbone: its features [n, 512]
// and logits [n, 1000] for the images (already the network's input size).
std::pair<std::vector<float>, std::vector<float>> features_and_logits(BackboneOptions o, int size,
                                                                      const std::vector<std::string>& images) {
  o.input_w = o.input_h = size;
  Backbone net(o, size, size);
  EXPECT_EQ(net.dim(), 512);
  EXPECT_EQ(net.logits_dim(), 1000);
  std::vector<float> got(images.size() * 512), logits(images.size() * 1000);
  net.extract(read_views(images), got.data(), logits.data());
  return {got, logits};
}

// OpenCV DNN reads the ONNX export to 1e-3; libtorch runs the state dict to 1e-4 (its batch
// norms folded into the convolutions, in double, then float32).
void check_against_torchvision(const std::string& arch, int expected_dim, int count, int size,
                               const std::string& format = "onnx") {
  test::TempDir dir;
  const std::vector<std::string> images = write_images(dir, count, size, size);
  std::string model;
  const std::vector<float> want = torchvision_features(dir, arch, images, &model, "", format);
  ASSERT_EQ(want.size(), size_t(count) * expected_dim);
  const double tolerance = format == "onnx" ? 1e-3 : 1e-4;

  BackboneOptions o;
  o.model = model;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o));
  o.input_w = o.input_h = size;  // the images are already the network's input size
  o.batch = 2;
  o.threads = 2;
  Backbone net(o, size, size);
  ASSERT_EQ(net.dim(), expected_dim);
  const std::vector<cv::Mat> views = read_views(images);
  std::vector<float> got(want.size());
  net.extract(views, got.data());
  const double err = max_relative_error(got, want, expected_dim);
  std::printf("%s (%s): max relative error %.3g over %d images\n", arch.c_str(), format.c_str(), err, count);
  EXPECT_LT(err, tolerance);

  // The same features whatever the thread count and however the views are split between calls,
  // to the bit; with OpenCV DNN whatever the batch size too (libtorch records its batch size).
  if (format == "onnx") o.batch = 1;
  o.threads = 1;
  Backbone one(o, size, size);
  std::vector<float> again(want.size());
  one.extract({views.begin(), views.begin() + 1}, again.data());
  one.extract({views.begin() + 1, views.end()}, again.data() + expected_dim);
  EXPECT_EQ(std::memcmp(again.data(), got.data(), got.size() * 4), 0) << "batch/threads changed the features";

  // Swapping the channel order must show: the guard is not blind to it.
  o.rgb = false;
  std::swap(o.mean[0], o.mean[2]);
  std::swap(o.std[0], o.std[2]);
  Backbone bgr(o, size, size);
  std::vector<float> wrong(want.size());
  bgr.extract(views, wrong.data());
  EXPECT_GT(max_relative_error(wrong, want, expected_dim), 1e-2);
}

TEST(Backbone, ResNet18FeaturesEqualTorchvision) { check_against_torchvision("resnet18", 512, 5, 64); }
TEST(Backbone, ResNet152FeaturesEqualTorchvision) { check_against_torchvision("resnet152", 2048, 2, 64); }
TEST(Backbone, LibtorchResNet18FeaturesEqualTorchvision) { check_against_torchvision("resnet18", 512, 5, 64, "safetensors"); }
// Bottleneck blocks, a stride-1 downsample in layer1; ResNet-152 is the same code with more blocks.
TEST(Backbone, LibtorchResNet50FeaturesEqualTorchvision) { check_against_torchvision("resnet50", 2048, 3, 64, "safetensors"); }
TEST(Backbone, LibtorchResNet152FeaturesEqualTorchvision) { check_against_torchvision("resnet152", 2048, 2, 64, "safetensors"); }
// Grouped convolutions, read from conv2's shape.
TEST(Backbone, LibtorchResNeXtFeaturesEqualTorchvision) { check_against_torchvision("resnext50_32x4d", 2048, 2, 64, "safetensors"); }

// The libtorch ResNet's logits (fc on the pooled trunk) against torch's, through the preset's names.
TEST(Backbone, LibtorchLogitsEqualTorchvision) {
  test::TempDir dir;
  const int size = 48, count = 4;
  const std::vector<std::string> images = write_images(dir, count, size, size);
  std::string model;
  const std::vector<float> want = torchvision_features(dir, "resnet34", images, &model, "--logits " + dir.file("logits.bin"),
                                                       "safetensors");
  const std::vector<float> want_logits = read_floats(dir.file("logits.bin"));
  BackboneOptions o;
  o.model = model;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o, /*logits=*/true));
  const auto [got, logits] = features_and_logits(o, size, images);
  EXPECT_LT(max_relative_error(got, want, 512), 1e-4);
  EXPECT_LT(max_relative_error(logits, want_logits, 1000), 1e-4);
}

// --precision bf16: the convolutions in bfloat16 (8 bits of mantissa), the pooling and fc in
// float32. Where the CPU multiplies bfloat16 (AVX512-BF16) the features are torchvision's float32
// ones to a few per cent (measured here: docs/featurize.md); elsewhere bf16 is refused, naming
// the option, rather than emulated slower than float32.
TEST(Backbone, LibtorchBf16IsCloseToFloat32OrRefused) {
  test::TempDir dir;
  const int size = 64, count = 4;
  const std::vector<std::string> images = write_images(dir, count, size, size);
  std::string model;
  const std::vector<float> want = torchvision_features(dir, "resnet18", images, &model, "", "safetensors");
  BackboneOptions o;
  o.model = model;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o));
  o.input_w = o.input_h = size;
  o.precision = "bf16";
  if (!__builtin_cpu_supports("avx512bf16")) {
    try {
      Backbone b(o, size, size);
      ADD_FAILURE() << "bf16 accepted on a CPU without AVX512-BF16";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("precision: ", 0), 0u) << e.what();  // the option, not a tool's flag
    }
    std::printf("this CPU has no AVX512-BF16: bf16 is refused (checked)\n");
    return;
  }
  Backbone net(o, size, size);
  const std::vector<cv::Mat> views = read_views(images);
  std::vector<float> got(want.size());
  net.extract(views, got.data());
  const double err = max_relative_error(got, want, 512);
  std::printf("resnet18 bf16: max relative error %.3g against float32 torchvision\n", err);
  EXPECT_LT(err, 5e-2);
  EXPECT_GT(err, 1e-5) << "bf16 gave float32's features: the precision was not applied";
  EXPECT_NE(describe_backbone(o).find("precision=bf16"), std::string::npos);
}

// A state dict that is not a ResNet's, or options libtorch's ResNet does not have: named.
TEST(Backbone, BadLibtorchModelsAreNamed) {
  test::TempDir dir;
  std::string model;
  const std::vector<std::string> images = write_images(dir, 1, 32, 32);
  torchvision_features(dir, "resnet18", images, &model, "", "safetensors");
  auto expect_error = [&](const BackboneOptions& o, const std::string& words) {
    try {
      Backbone b(o, 32, 32);
      ADD_FAILURE() << "accepted: " << words;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  BackboneOptions o;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o));
  o.model = model;
  o.output_layer = "pool5";
  expect_error(o, "'features'");
  o.output_layer = "";
  o.device = "tpu";
  expect_error(o, "device: ");  // the library names its option; a tool's error names its flag
  o.device = "cpu";
  o.precision = "fp8";
  expect_error(o, "precision: ");
  o.precision = "float32";
  // A state dict without layer3: the missing tensor is named with the file.
  const std::string cut = dir.file("cut.safetensors");
  {
    const ShardReader full(model);
    ShardWriter w;
    for (const std::string& name : full.names())
      if (name.rfind("layer3", 0) != 0) {
        const TensorView& t = full.tensor(name);
        w.add(name, t.dtype, t.shape, t.data, t.bytes);
      }
    w.write(cut);
  }
  o.model = cut;
  expect_error(o, "layer3.0.conv1.weight");
  expect_error(o, "cut.safetensors");
}

// A torchvision ResNet exported with its classifier: featurize's --logits layer (the torchvision
// preset's "features" and "logits" outputs) equals torch's logits, and HAMT's MRC rows
// [36, D + 1000] carry them: read back by h5py, and through import --logits / export unchanged.
TEST(Backbone, LogitsEqualTorchvisionAndTravelInHdf5Rows) {
  test::TempDir dir;
  const int size = 48, views_per_vp = 36;
  const std::vector<std::string> images = write_images(dir, views_per_vp, size, size);
  std::string onnx;
  const std::vector<float> want = torchvision_features(dir, "resnet18", images, &onnx,
                                                       "--with-logits --logits " + dir.file("logits.bin"));
  const std::vector<float> want_logits = read_floats(dir.file("logits.bin"));
  ASSERT_EQ(want_logits.size(), size_t(views_per_vp) * 1000);

  BackboneOptions o;
  o.model = onnx;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o, /*logits=*/true));
  EXPECT_EQ(o.output_layer, "features");
  EXPECT_EQ(o.logits_layer, "logits");
  o.threads = 2;
  const auto [got, logits] = features_and_logits(o, size, images);
  EXPECT_LT(max_relative_error(got, want, 512), 1e-3);
  const double err = max_relative_error(logits, want_logits, 1000);
  std::printf("resnet18 logits: max relative error %.3g over %d views\n", err, views_per_vp);
  EXPECT_LT(err, 1e-3);

  // A store of two viewpoints keeping the logits, then HAMT's rows.
  FeatureStoreInfo info;
  info.dim = 512;
  info.logits = 1000;
  info.model = "resnet18-logits";
  {
    FeatureStoreWriter w(dir.file("store"), info, 1);
    w.add("scanA", "vp0", got.data(), logits.data());
    w.add("scanA", "vp1", got.data(), logits.data());
    w.finish({});
  }
  const FeatureStore store(dir.file("store"), true);
  ASSERT_EQ(store.info().logits, 1000);
  Hdf5ExportOptions h5o;
  h5o.logits = true;
  export_hdf5(store, dir.file("mrc.h5"), h5o);
  test::write_text(dir.file("check.py"), R"(
import sys
import h5py, numpy as np
ref = np.fromfile(sys.argv[2], dtype='<f4').reshape(36, 1000)
with h5py.File(sys.argv[1], 'r') as f:
    for key in ('scanA_vp0', 'scanA_vp1'):
        row = f[key][...]
        assert row.shape == (36, 1512), row.shape
        err = np.linalg.norm(row[:, 512:] - ref, axis=1) / np.linalg.norm(ref, axis=1)
        assert err.max() < 1e-3, err.max()
print('ok')
)");
  auto r = test::run("/usr/bin/python3 " + dir.file("check.py") + " " + dir.file("mrc.h5") + " " + dir.file("logits.bin"));
  EXPECT_EQ(r.exit_code, 0) << r.output;

  import_hdf5(dir.file("mrc.h5"), dir.file("back"), DType::F32, "resnet18-logits", 2048, 1000);
  const FeatureStore back(dir.file("back"));
  ASSERT_EQ(back.info().dim, 512);
  ASSERT_EQ(back.info().logits, 1000);
  std::vector<float> a(36 * 1000), b(36 * 1000);
  store.get_logits(1, a.data());
  back.get_logits(1, b.data());
  EXPECT_EQ(a, b);
  export_hdf5(back, dir.file("again.h5"), h5o);
  EXPECT_EQ(read_file(dir.file("mrc.h5")), read_file(dir.file("again.h5")));

  // A store without logits cannot be exported for MRC: named, and nothing left behind.
  import_hdf5(dir.file("mrc.h5"), dir.file("plain"), DType::F32, "no-logits");
  const FeatureStore plain(dir.file("plain"));
  EXPECT_EQ(plain.info().dim, 1512);
  try {
    export_hdf5(plain, dir.file("never.h5"), h5o);
    ADD_FAILURE() << "exported MRC rows from a store without logits";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("keeps no logits"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir.file("never.h5")));
}

TEST(Backbone, CentreCropMatchesTorchvision) {
  // 72x69 views cropped to 64x64: offsets (4, 2.5 -> 2 by torchvision's rounding) must agree.
  test::TempDir dir;
  const std::vector<std::string> images = write_images(dir, 2, 72, 69);
  std::string onnx;
  const std::vector<float> want = torchvision_features(dir, "resnet18", images, &onnx, "--center-crop 64 64");
  BackboneOptions o;
  o.model = onnx;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o));
  o.input_w = 72;
  o.input_h = 69;
  o.crop_w = o.crop_h = 64;
  Backbone net(o, 72, 69);
  const std::vector<cv::Mat> views = read_views(images);
  std::vector<float> got(want.size());
  net.extract(views, got.data());
  EXPECT_LT(max_relative_error(got, want, 512), 1e-3);
}

TEST(Backbone, AFourDimensionalOutputLayerIsAveragedOverSpace) {
  // The caffe-resnet152 preset reads pool5, which at 640x480 is not global: a named 4-D layer
  // is averaged over its positions. Here the last ReLU of a ResNet-18 ([N, 512, 2, 2] at 64x64),
  // averaged, must equal the network's own global pool.
  test::TempDir dir;
  const std::vector<std::string> images = write_images(dir, 3, 64, 64);
  std::string onnx;
  torchvision_features(dir, "resnet18", images, &onnx);
  cv::dnn::Net raw = cv::dnn::readNet(onnx);
  const std::vector<std::string> names = raw.getLayerNames();
  std::string last_relu;
  for (const std::string& n : names)
    if (raw.getLayer(raw.getLayerId(n))->type == "ReLU") last_relu = n;
  ASSERT_FALSE(last_relu.empty());
  BackboneOptions o;
  o.model = onnx;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &o));
  o.input_w = o.input_h = 64;
  Backbone pooled(o, 64, 64);
  o.output_layer = last_relu;
  Backbone spatial(o, 64, 64);
  EXPECT_EQ(spatial.dim(), 512);
  const std::vector<cv::Mat> views = read_views(images);
  std::vector<float> a(3 * 512), b(3 * 512);
  pooled.extract(views, a.data());
  spatial.extract(views, b.data());
  EXPECT_LT(max_relative_error(b, a, 512), 1e-5);
  o.output_layer = "no-such-layer";
  EXPECT_THROW(Backbone(o, 64, 64), InputError);
}

TEST(Backbone, PresetsAndPreprocessing) {
  BackboneOptions o;
  ASSERT_TRUE(apply_backbone_preset("caffe-resnet152", &o));
  EXPECT_EQ(o.output_layer, "pool5");
  EXPECT_FALSE(o.rgb);
  EXPECT_DOUBLE_EQ(o.mean[0], 103.1);
  EXPECT_FALSE(apply_backbone_preset("resnet-9000", &o));
  BackboneOptions t;
  ASSERT_TRUE(apply_backbone_preset("torchvision", &t));
  EXPECT_EQ(t.input_w, 224);
  EXPECT_NE(describe_backbone(o), describe_backbone(t));
}

TEST(Backbone, BadModelsAreNamed) {
  test::TempDir dir;
  BackboneOptions o;
  o.model = dir.file("missing.onnx");
  EXPECT_THROW(Backbone(o, 64, 64), InputError);
  test::write_text(dir.file("junk.onnx"), "this is not a protobuf");
  o.model = dir.file("junk.onnx");
  try {
    Backbone b(o, 64, 64);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("junk.onnx"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace navforge
