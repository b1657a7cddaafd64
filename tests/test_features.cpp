// Orientation features, the feature store, and the R2R release TSV.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <thread>

#include "navforge/features/feature_store.h"
#include "navforge/features/orientation.h"
#include "navforge/features/r2r_tsv.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/base64.h"
#include "navforge/formats/error.h"
#include "navforge/formats/half.h"
#include "navforge/sampler/geometry.h"
#include "test_util.h"

using namespace navforge;
using navforge::test::run;
using navforge::test::TempDir;

TEST(Base64, MatchesRfc4648Vectors) {
  const std::pair<std::string, std::string> cases[] = {
      {"", ""}, {"f", "Zg=="}, {"fo", "Zm8="}, {"foo", "Zm9v"}, {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (auto& [plain, coded] : cases) {
    EXPECT_EQ(base64_encode(plain.data(), plain.size()), coded);
    std::vector<unsigned char> back;
    ASSERT_TRUE(base64_decode(coded, &back));
    EXPECT_EQ(std::string(back.begin(), back.end()), plain);
  }
  std::vector<unsigned char> junk;
  EXPECT_FALSE(base64_decode("Zm9", &junk));
  EXPECT_FALSE(base64_decode("Zm$v", &junk));
  EXPECT_FALSE(base64_decode("Zg==Zm9v", &junk));
}

TEST(Orientation, BothLayouts) {
  float b[kOrientationDim], i[kOrientationDim];
  const double h = 0.7, e = -0.3;
  orientation_feature(h, e, AngleLayout::kBlocked, b);
  orientation_feature(h, e, AngleLayout::kInterleaved, i);
  for (int r = 0; r < 32; ++r) {
    EXPECT_FLOAT_EQ(b[r], std::sin(h));
    EXPECT_FLOAT_EQ(b[32 + r], std::cos(h));
    EXPECT_FLOAT_EQ(b[64 + r], std::sin(e));
    EXPECT_FLOAT_EQ(b[96 + r], std::cos(e));
    EXPECT_FLOAT_EQ(i[4 * r], std::sin(h));
    EXPECT_FLOAT_EQ(i[4 * r + 1], std::cos(h));
    EXPECT_FLOAT_EQ(i[4 * r + 2], std::sin(e));
    EXPECT_FLOAT_EQ(i[4 * r + 3], std::cos(e));
  }
  // Relative to a reference heading of 30 degrees, view 13 (30 deg, level) looks straight ahead.
  auto views = view_orientation_features(kPi / 6, AngleLayout::kBlocked);
  ASSERT_EQ(views.size(), 36u * 128u);
  EXPECT_NEAR(views[13 * 128 + 0], 0, 1e-7);
  EXPECT_NEAR(views[13 * 128 + 32], 1, 1e-7);
  EXPECT_NEAR(views[0 * 128 + 64], std::sin(-kPi / 6), 1e-7);  // view 0 looks 30 deg down
}

namespace {
FeatureStoreInfo info_of(int dim, DType dtype = DType::F32) {
  FeatureStoreInfo info;
  info.dim = dim;
  info.dtype = dtype;
  return info;
}

std::vector<float> pattern(int views, int dim, int seed) {
  std::vector<float> v(size_t(views) * size_t(dim));
  for (size_t k = 0; k < v.size(); ++k) v[k] = float(std::sin(0.001 * double(k) + seed)) * float(seed + 1);
  return v;
}
}  // namespace

TEST(FeatureStore, RoundTripsInBothPrecisions) {
  TempDir dir;
  for (DType t : {DType::F32, DType::F16}) {
    std::string path = dir.file(t == DType::F32 ? "f32" : "f16");
    FeatureStoreInfo info;
    info.dim = 64;
    info.dtype = t;
    info.model = "test";
    FeatureStoreWriter w(path, info, 3);  // several shards
    for (int k = 0; k < 8; ++k) w.add("scan" + std::to_string(k % 2), "vp" + std::to_string(k), pattern(36, 64, k).data());
    EXPECT_THROW(w.add("scan0", "vp0", pattern(36, 64, 0).data()), InputError);     // twice
    EXPECT_THROW(w.add("my_scan", "vp9", pattern(36, 64, 0).data()), InputError);   // '_' in a scan id
    w.finish({});
    FeatureStore s(path, true);
    EXPECT_EQ(s.size(), 8u);
    EXPECT_EQ(s.info().dim, 64);
    EXPECT_EQ(s.keys()[5], "scan1_vp5");
    for (int k = 0; k < 8; ++k) {
      auto got = s.get(feature_key("scan" + std::to_string(k % 2), "vp" + std::to_string(k)));
      auto want = pattern(36, 64, k);
      for (size_t i = 0; i < want.size(); ++i) {
        if (t == DType::F32) ASSERT_EQ(got[i], want[i]);
        else ASSERT_NEAR(got[i], want[i], std::abs(want[i]) * 1e-3 + 1e-6);
      }
      // One view alone (get_view) is that view's slice of the whole record, to the bit.
      const size_t record = s.index_of(feature_key("scan" + std::to_string(k % 2), "vp" + std::to_string(k)));
      std::vector<float> one(64);
      for (int view : {0, 17, 35}) {
        s.get_view(record, view, one.data());
        EXPECT_TRUE(std::equal(one.begin(), one.end(), got.begin() + view * 64)) << "view " << view;
      }
      EXPECT_THROW(s.get_view(record, 36, one.data()), std::out_of_range);
    }
    EXPECT_THROW(s.index_of("scan0_nowhere"), InputError);
    try {
      s.get("scan0_nowhere");
      FAIL();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("scan0_nowhere: no features"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(FeatureStoreWriter(dir.file("f32"), info_of(8)), InputError);  // exists already
}

// One store opened once and read from several threads at once (the follower's, the speaker's and
// the reader's workers do this): every read is what the same read gives on one thread.
TEST(FeatureStore, ReadsFromManyThreadsAtOnceGiveTheOneThreadValues) {
  TempDir dir;
  const int n = 64, dim = 32;
  {
    FeatureStoreWriter w(dir.file("store"), info_of(dim, DType::F16), 7);
    for (int k = 0; k < n; ++k) w.add("scan" + std::to_string(k % 3), "vp" + std::to_string(k), pattern(36, dim, k).data());
    w.finish({});
  }
  const FeatureStore s(dir.file("store"));
  std::vector<std::vector<float>> want(n);
  for (int k = 0; k < n; ++k) want[size_t(k)] = s.get(s.keys()[size_t(k)]);
  std::atomic<int> wrong{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t)
    threads.emplace_back([&, t] {
      std::vector<float> one(dim), all(size_t(36) * dim);
      for (int round = 0; round < 200; ++round)
        for (int i = 0; i < n; ++i) {
          const int k = (i * (2 * t + 1) + round) % n;  // each thread its own order
          const std::string& key = s.keys()[size_t(k)];
          const int64_t index = s.find(key);
          if (index != k) ++wrong;
          s.get(size_t(index), all.data());
          if (all != want[size_t(k)]) ++wrong;
          const int view = (k + round) % 36;
          s.get_view(size_t(index), view, one.data());
          if (!std::equal(one.begin(), one.end(), want[size_t(k)].begin() + view * dim)) ++wrong;
          if (s.get(key) != want[size_t(k)]) ++wrong;
        }
    });
  for (auto& th : threads) th.join();
  EXPECT_EQ(wrong.load(), 0);
}

TEST(FeatureStore, AbandonedWriterLeavesNothing) {
  TempDir dir;
  {
    FeatureStoreWriter w(dir.file("store"), info_of(4), 1);
    w.add("s", "a", pattern(36, 4, 1).data());
    w.add("s", "b", pattern(36, 4, 2).data());
  }
  EXPECT_EQ(test::count_files(dir.path()), 0);
}

TEST(FeatureStore, ReadableByNumpyAlone) {
  TempDir dir;
  FeatureStoreWriter w(dir.file("store"), info_of(16, DType::F16), 10);
  w.add("17DRP5sb8fy", "10c252c90fa24ef3b698c6f54d984c5c", pattern(36, 16, 3).data());
  w.finish({});
  test::write_text(dir.file("read.py"), R"(
import json, struct, sys
import numpy as np
d = sys.argv[1]
m = json.load(open(d + '/manifest.json'))
raw = open(d + '/' + m['shards'][0]['file'], 'rb').read()
n = struct.unpack('<Q', raw[:8])[0]
h = json.loads(raw[8:8 + n])
def tensor(name, dt):
    b, e = h[name]['data_offsets']
    return np.frombuffer(raw[8 + n + b:8 + n + e], dtype=dt).reshape(h[name]['shape'])
f = tensor('features', '<f2'); k = tensor('keys', 'u1')
print(bytes(k[0]).rstrip(b'\0').decode(), f.shape, '%.3f' % float(f[0, 35, 15]))
)");
  auto r = run("/usr/bin/python3 " + dir.file("read.py") + " " + dir.file("store"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  char want[128];
  std::snprintf(want, sizeof want, "17DRP5sb8fy_10c252c90fa24ef3b698c6f54d984c5c (1, 36, 16) %.3f\n",
                double(static_cast<float>(static_cast<_Float16>(pattern(36, 16, 3)[35 * 16 + 15]))));
  EXPECT_EQ(r.output, want);
}

namespace {
// A TSV written the way the R2R release was: Python's csv module (tab, "\r\n") and
// base64 of numpy float32 bytes.
void write_python_tsv(const TempDir& dir, const std::string& out, int rows, int dim) {
  test::write_text(dir.file("make_tsv.py"), R"(
import base64, csv, sys
import numpy as np
out, rows, dim = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rng = np.random.RandomState(0)
with open(out, 'w', newline='') as f:
    w = csv.DictWriter(f, delimiter='\t', fieldnames=['scanId', 'viewpointId', 'image_w', 'image_h', 'vfov', 'features'])
    for i in range(rows):
        feat = rng.rand(36, dim).astype(np.float32)
        w.writerow({'scanId': 'scan%02d' % (i % 3), 'viewpointId': '%032x' % (i * 7919), 'image_w': 640,
                    'image_h': 480, 'vfov': 60, 'features': base64.b64encode(feat.tobytes()).decode('ascii')})
)");
  auto r = run("/usr/bin/python3 " + dir.file("make_tsv.py") + " " + out + " " + std::to_string(rows) + " " + std::to_string(dim));
  ASSERT_EQ(r.exit_code, 0) << r.output;
}
}  // namespace

TEST(R2RTsv, ImportThenExportGivesTheSameBytes) {
  TempDir dir;
  write_python_tsv(dir, dir.file("in.tsv"), 25, 2048);
  auto r = run(test::tool("feature-store") + " import-tsv " + dir.file("in.tsv") + " -o " + dir.file("store") +
               " --records-per-shard 10");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  FeatureStore s(dir.file("store"));
  EXPECT_EQ(s.size(), 25u);
  EXPECT_EQ(s.info().dim, 2048);
  EXPECT_EQ(s.info().vfov, 60);
  r = run(test::tool("feature-store") + " export-tsv " + dir.file("store") + " -o " + dir.file("out.tsv"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(dir.file("out.tsv")), read_file(dir.file("in.tsv")));
  r = run(test::tool("feature-store") + " info " + dir.file("store") + " --hash");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.output.find("25 viewpoints, [36, 2048] F32"), std::string::npos) << r.output;
}

TEST(R2RTsv, BadRowsAreNamedAndLeaveNoStore) {
  TempDir dir;
  write_python_tsv(dir, dir.file("good.tsv"), 4, 8);
  auto lines = read_lines(dir.file("good.tsv"));
  auto expect_bad = [&](const std::string& text, const std::string& needle) {
    test::write_text(dir.file("bad.tsv"), text);
    auto r = run(test::tool("feature-store") + " import-tsv " + dir.file("bad.tsv") + " -o " + dir.file("store"));
    EXPECT_EQ(r.exit_code, 1) << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << "expected '" << needle << "' in: " << r.output;
    EXPECT_FALSE(std::filesystem::exists(dir.file("store")));
  };
  std::string two = lines[0] + "\n" + lines[1] + "\n";
  expect_bad(two + "scan\tvp\t640\t480\n", "bad.tsv: line 3: expected 6 tab-separated fields");
  expect_bad(two + "scan\tvp\t640\t480\t60\tnot base64!\n", "line 3: features are not valid base64");
  expect_bad(two + "scan\tvp\t640\t480\t60\tAAAA\n", "line 3: features hold 3 bytes");
  expect_bad(two + lines[0] + "\n", "bad.tsv: line 3: scan00_00000000000000000000000000000000: the same viewpoint was added twice");
  expect_bad("", "no feature rows");
  EXPECT_EQ(test::count_files(dir.path()), 3);  // make_tsv.py, good.tsv, bad.tsv
}

TEST(Half, FastAndScalarConversionsAgreeWithTheCompiler) {
  // Every half value, and floats around rounding boundaries, against _Float16 casts.
  std::vector<uint16_t> all(65536);
  for (size_t i = 0; i < all.size(); ++i) all[i] = uint16_t(i);
  std::vector<float> f(all.size());
  half_to_float(all.data(), f.data(), f.size());
  for (size_t i = 0; i < all.size(); ++i) {
    _Float16 h;
    std::memcpy(&h, &all[i], 2);
    float want = static_cast<float>(h);
    if (std::isnan(want)) ASSERT_TRUE(std::isnan(f[i]));
    else ASSERT_EQ(f[i], want) << i;
  }
  std::vector<float> in;
  for (int i = -2000; i < 2000; ++i) in.push_back(float(i) * 0.0007f + 1e-4f * float(i % 7));
  in.push_back(70000.f);  // overflows to infinity
  in.push_back(1e-8f);    // subnormal
  std::vector<uint16_t> out(in.size());
  float_to_half(in.data(), out.data(), in.size());
  for (size_t i = 0; i < in.size(); ++i) {
    _Float16 h = static_cast<_Float16>(in[i]);
    uint16_t want;
    std::memcpy(&want, &h, 2);
    ASSERT_EQ(out[i], want) << in[i];
  }
}
