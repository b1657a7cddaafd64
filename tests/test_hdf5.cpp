// HAMT/DUET HDF5 features, both ways, against h5py (Debian's python3-h5py) as the independent
// writer and reader: a file written the way HAMT's precompute_img_features_vit.py writes it
// (dtype 'float', gzip, attributes) imports exactly, and navforge's export reads back in h5py
// with the same keys, shapes, attributes and values.
#include <filesystem>

#include "navforge/features/feature_store.h"
#include "navforge/features/hdf5_features.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "test_util.h"

namespace navforge {
namespace {
namespace fs = std::filesystem;

const char* kMakeHamt = R"(
import sys
import h5py, numpy as np
out, rows, dim = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
rng = np.random.RandomState(1)
with h5py.File(out, 'w') as outf:
    for i in range(rows):
        scan_id, viewpoint_id = 'scan%d' % (i % 3), '%032x' % (i * 104729)
        key = '%s_%s' % (scan_id, viewpoint_id)
        data = rng.randn(36, dim).astype(np.float32)
        outf.create_dataset(key, data.shape, dtype='float', compression='gzip')
        outf[key][...] = data
        outf[key].attrs['scanId'] = scan_id
        outf[key].attrs['viewpointId'] = viewpoint_id
        outf[key].attrs['image_w'] = 640
        outf[key].attrs['image_h'] = 480
        outf[key].attrs['vfov'] = 60
        np.save(out + '.%s.npy' % key, data)
)";

// Prints, per dataset in name order: key, dtype, shape, attributes, and the float32 sum.
const char* kReadBack = R"(
import sys
import h5py, numpy as np
with h5py.File(sys.argv[1], 'r') as f:
    for key in sorted(f.keys()):
        d = f[key]
        a = d.attrs
        print(key, d.dtype, d.shape, a['scanId'], a['viewpointId'], int(a['image_w']), int(a['image_h']), a['vfov'],
              '%.4f' % d[...].astype(np.float32).sum())
)";

TEST(Hdf5, ImportsAFileWrittenLikeHamtsScriptExactly) {
  test::TempDir dir;
  test::write_text(dir.file("make.py"), kMakeHamt);
  const std::string h5 = dir.file("feats.hdf5");
  auto r = test::run("/usr/bin/python3 " + dir.file("make.py") + " " + h5 + " 7 24");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  import_hdf5(h5, dir.file("store"), DType::F32, "vit", 3);
  FeatureStore s(dir.file("store"), true);
  ASSERT_EQ(s.size(), 7u);
  EXPECT_EQ(s.info().dim, 24);
  EXPECT_EQ(s.info().image_w, 640);
  EXPECT_EQ(s.info().vfov, 60);
  // Values equal numpy's own copy of what went in (float32 → float64 in the file → float32).
  test::write_text(dir.file("dump.py"), R"(
import sys, glob, numpy as np
for p in sorted(glob.glob(sys.argv[1] + '.*.npy')):
    key = p[len(sys.argv[1]) + 1:-4]
    np.load(p).astype('<f4').tofile(sys.argv[2] + '/' + key + '.bin')
)");
  fs::create_directories(dir.file("bins"));
  r = test::run("/usr/bin/python3 " + dir.file("dump.py") + " " + h5 + " " + dir.file("bins"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  int compared = 0;
  for (auto& key : s.keys()) {
    const std::string want = read_file(dir.file("bins/" + key + ".bin"));
    const std::vector<float> got = s.get(key);
    ASSERT_EQ(want.size(), got.size() * 4);
    EXPECT_EQ(std::memcmp(want.data(), got.data(), want.size()), 0) << key;
    ++compared;
  }
  EXPECT_EQ(compared, 7);
}

TEST(Hdf5, ExportReadsBackInH5pyAndRoundTrips) {
  test::TempDir dir;
  test::write_text(dir.file("make.py"), kMakeHamt);
  test::write_text(dir.file("read.py"), kReadBack);
  const std::string h5 = dir.file("hamt.hdf5");
  ASSERT_EQ(test::run("/usr/bin/python3 " + dir.file("make.py") + " " + h5 + " 5 16").exit_code, 0);
  import_hdf5(h5, dir.file("store"), DType::F32, "vit");
  FeatureStore s(dir.file("store"));
  for (bool f64 : {false, true}) {
    const std::string out = dir.file(f64 ? "ours64.hdf5" : "ours32.hdf5");
    export_hdf5(s, out, {f64, f64 ? 4 : 0});
    auto theirs = test::run("/usr/bin/python3 " + dir.file("read.py") + " " + h5);
    auto ours = test::run("/usr/bin/python3 " + dir.file("read.py") + " " + out);
    ASSERT_EQ(ours.exit_code, 0) << ours.output;
    std::string want = theirs.output;
    if (!f64) {  // the same but for the dtype
      for (size_t at; (at = want.find("float64")) != std::string::npos;) want.replace(at, 7, "float32");
    }
    EXPECT_EQ(ours.output, want);
    // Deterministic: the same store exports to the same bytes; and it imports back exactly.
    export_hdf5(s, out + ".again", {f64, f64 ? 4 : 0});
    EXPECT_EQ(read_file(out), read_file(out + ".again"));
    import_hdf5(out, dir.file(f64 ? "back64" : "back32"), DType::F32, "vit");
    FeatureStore b(dir.file(f64 ? "back64" : "back32"));
    ASSERT_EQ(b.keys(), s.keys());
    for (auto& k : s.keys()) EXPECT_EQ(b.get(k), s.get(k)) << k;
  }
  for (auto& e : fs::directory_iterator(dir.path()))
    EXPECT_TRUE(e.path().string().find(".tmp-") == std::string::npos && e.path().extension() != ".partial")
        << "temporary file left: " << e.path();
}

TEST(Hdf5, BadFilesAreNamedAndLeaveNoStore) {
  test::TempDir dir;
  test::write_text(dir.file("bad.py"), R"(
import sys
import h5py, numpy as np
with h5py.File(sys.argv[1], 'w') as f:
    f.create_dataset('scanA_vp1', data=np.zeros((36, 8), np.float32))
    f.create_dataset('scanA_vp2', data=np.zeros((36, 9), np.float32))
with h5py.File(sys.argv[2], 'w') as f:
    d = f.create_dataset('scanA_vp1', data=np.zeros((36, 8), np.float32))
    d.attrs['viewpointId'] = 'other'
with h5py.File(sys.argv[3], 'w') as f:
    f.create_dataset('scanA_vp1', data=np.zeros((36, 8), np.int32))
with h5py.File(sys.argv[4], 'w') as f:  # found by fuzz_hdf5: an image size past int was narrowed (UB)
    d = f.create_dataset('scanA_vp1', data=np.zeros((36, 8), np.float32))
    d.attrs['image_w'] = 3472883712
)");
  ASSERT_EQ(test::run("/usr/bin/python3 " + dir.file("bad.py") + " " + dir.file("shape.h5") + " " + dir.file("attr.h5") +
                      " " + dir.file("int.h5") + " " + dir.file("width.h5")).exit_code, 0);
  test::write_text(dir.file("junk.h5"), "not hdf5");
  const std::pair<const char*, const char*> cases[] = {{"shape.h5", "scanA_vp2: shape [36, 9] differs"},
                                                       {"attr.h5", "contradict the name"},
                                                       {"int.h5", "must be floats"},
                                                       {"width.h5", "scanA_vp1.image_w"},
                                                       {"junk.h5", "not an HDF5 file"},
                                                       {"nothing.h5", "does not exist"}};
  for (auto& [file, want] : cases) {
    try {
      import_hdf5(dir.file(file), dir.file("store"), DType::F32, "x");
      ADD_FAILURE() << file;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(file), std::string::npos) << e.what();
    }
    EXPECT_FALSE(fs::exists(dir.file("store")));
  }
}

}  // namespace
}  // namespace navforge
