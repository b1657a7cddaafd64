// HDF5 feature files (HAMT/DUET/ScaleVLN) imported into a store. The input does not feed
// libhdf5's own parser (not navforge's code): it describes a well-formed file — up to 4 datasets
// with names, ranks, shapes, float or integer types, values and scanId/viewpointId/image_w
// attributes taken from the bytes — which is written with the HDF5 API and then imported.
#include <hdf5.h>

#include <cmath>
#include <filesystem>

#include "fuzz_util.h"
#include "navforge/features/hdf5_features.h"

namespace {
void string_attribute(hid_t obj, const char* name, const std::string& value) {
  hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  hid_t s = H5Screate(H5S_SCALAR);
  hid_t a = H5Acreate2(obj, name, t, s, H5P_DEFAULT, H5P_DEFAULT);
  const char* p = value.c_str();
  H5Awrite(a, t, &p);
  H5Aclose(a);
  H5Sclose(s);
  H5Tclose(t);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // libhdf5's own error printing
  fuzz::Bytes in(data, size);
  const std::string h5 = fuzz::scratch_dir() + "/features.h5", store = fuzz::scratch_dir() + "/store";
  std::filesystem::remove(h5);
  std::filesystem::remove_all(store);
  hid_t file = H5Fcreate(h5.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const int datasets = 1 + in.byte() % 4;
  for (int d = 0; d < datasets && !in.empty(); ++d) {
    std::string name = in.str(24);
    if (name.empty() || name.find('/') != std::string::npos || name.find('\0') != std::string::npos || name == ".")
      name = "scan_vp" + std::to_string(d);
    const int rank = 1 + in.byte() % 3;
    hsize_t dims[3] = {1, 1, 1};
    hsize_t n = 1;
    for (int k = 0; k < rank; ++k) n *= (dims[k] = in.byte() % 40);
    const uint8_t type = in.byte() % 3;
    hid_t t = type == 0 ? H5T_NATIVE_FLOAT : type == 1 ? H5T_NATIVE_DOUBLE : H5T_NATIVE_INT;
    hid_t space = H5Screate_simple(rank, dims, nullptr);
    hid_t ds = H5Dcreate2(file, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (ds < 0) {
      H5Sclose(space);
      continue;
    }
    std::vector<double> values(n);
    for (auto& v : values) v = (in.byte() % 16 == 0) ? in.f64() : double(in.byte()) / 7.0;
    // The harness's own conversions stay defined (a double past float's or int's range is UB).
    std::vector<float> f(n);
    std::vector<int> i(n);
    for (size_t k = 0; k < n; ++k) {
      const double v = values[k];
      f[k] = std::isfinite(v) && std::abs(v) > 3e38 ? std::copysign(INFINITY, float(v > 0 ? 1 : -1)) : float(v);
      i[k] = std::isfinite(v) && std::abs(v) < 2e9 ? int(v) : 0;
    }
    const void* buf = type == 0 ? static_cast<const void*>(f.data()) : type == 1 ? static_cast<const void*>(values.data())
                                                                                 : static_cast<const void*>(i.data());
    if (n) H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf);
    const uint8_t attrs = in.byte();
    if (attrs & 1) string_attribute(ds, "scanId", in.str(16));
    if (attrs & 2) string_attribute(ds, "viewpointId", in.str(16));
    if (attrs & 4) {
      hid_t s = H5Screate(H5S_SCALAR);
      hid_t a = H5Acreate2(ds, "image_w", H5T_NATIVE_LLONG, s, H5P_DEFAULT, H5P_DEFAULT);
      long long w = (long long)in.u32() - 1000;
      H5Awrite(a, H5T_NATIVE_LLONG, &w);
      H5Aclose(a);
      H5Sclose(s);
    }
    H5Dclose(ds);
    H5Sclose(space);
  }
  H5Fclose(file);
  const int logits = in.byte() % 3;
  fuzz::refusals_are_input_errors([&] {
    import_hdf5(h5, store, DType::F32, "fuzz", 2, logits);
    FeatureStore s(store, true);
    std::vector<float> row(size_t(s.info().views) * size_t(s.info().dim));
    for (size_t k = 0; k < s.size(); ++k) s.get(k, row.data());
  });
  return 0;
}
