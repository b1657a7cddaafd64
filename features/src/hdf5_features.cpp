#include "navforge/features/hdf5_features.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <vector>

#include <hdf5.h>

#include "navforge/formats/error.h"

namespace navforge {
namespace fs = std::filesystem;

namespace {
// Closes an HDF5 handle when it goes out of scope.
struct Handle {
  hid_t id = -1;
  herr_t (*close)(hid_t) = nullptr;
  Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
  ~Handle() {
    if (id >= 0 && close) close(id);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  operator hid_t() const { return id; }
};

// HDF5 prints its own error stack to stderr by default; navforge reports errors itself.
void quiet_hdf5() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

herr_t collect_name(hid_t, const char* name, const H5L_info_t*, void* out) {
  static_cast<std::vector<std::string>*>(out)->push_back(name);
  return 0;
}

// A string attribute (fixed or variable length), or "" when absent.
std::string read_string_attr(hid_t obj, const char* name, const std::string& file, const std::string& key) {
  if (H5Aexists(obj, name) <= 0) return "";
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  Handle t(H5Aget_type(a), H5Tclose);
  if (H5Tget_class(t) != H5T_STRING) throw InputError(file, key, std::string("attribute ") + name + " is not a string");
  if (H5Tis_variable_str(t) > 0) {
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem, H5T_VARIABLE);
    H5Tset_cset(mem, H5Tget_cset(t));
    char* value = nullptr;
    if (H5Aread(a, mem, &value) < 0) throw InputError(file, key, std::string("cannot read attribute ") + name);
    std::string s = value ? value : "";
    H5free_memory(value);
    return s;
  }
  std::vector<char> buf(H5Tget_size(t) + 1, 0);
  if (H5Aread(a, t, buf.data()) < 0) throw InputError(file, key, std::string("cannot read attribute ") + name);
  return std::string(buf.data());
}

bool read_number_attr(hid_t obj, const char* name, double* out) {
  if (H5Aexists(obj, name) <= 0) return false;
  Handle a(H5Aopen(obj, name, H5P_DEFAULT), H5Aclose);
  return H5Aread(a, H5T_NATIVE_DOUBLE, out) >= 0;
}

void write_string_attr(hid_t obj, const char* name, const std::string& value) {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t, H5T_VARIABLE);
  H5Tset_cset(t, H5T_CSET_UTF8);
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj, name, t, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  const char* p = value.c_str();
  if (a < 0 || H5Awrite(a, t, &p) < 0) throw std::runtime_error(std::string("HDF5: cannot write attribute ") + name);
}

void write_int_attr(hid_t obj, const char* name, int64_t value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj, name, H5T_STD_I64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a < 0 || H5Awrite(a, H5T_NATIVE_INT64, &value) < 0)
    throw std::runtime_error(std::string("HDF5: cannot write attribute ") + name);
}

void write_double_attr(hid_t obj, const char* name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a(H5Acreate2(obj, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (a < 0 || H5Awrite(a, H5T_NATIVE_DOUBLE, &value) < 0)
    throw std::runtime_error(std::string("HDF5: cannot write attribute ") + name);
}
}  // namespace

void import_hdf5(const std::string& h5, const std::string& store_dir, DType dtype, const std::string& model,
                 int64_t records_per_shard, int logits) {
  quiet_hdf5();
  if (logits < 0) throw OptionError("logits", "the number of logits cannot be negative");
  if (!fs::exists(h5)) throw InputError(h5, "", "file does not exist");
  if (H5Fis_hdf5(h5.c_str()) <= 0) throw InputError(h5, "", "not an HDF5 file");
  Handle f(H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (f < 0) throw InputError(h5, "", "cannot open the HDF5 file");
  std::vector<std::string> names;
  hsize_t idx = 0;
  if (H5Literate(f, H5_INDEX_NAME, H5_ITER_INC, &idx, collect_name, &names) < 0)
    throw InputError(h5, "", "cannot list the root group");
  if (names.empty()) throw InputError(h5, "", "the file holds no datasets");

  std::unique_ptr<FeatureStoreWriter> writer;
  FeatureStoreInfo info;
  std::vector<float> buf, features, classes;
  for (const std::string& key : names) {
    H5O_info_t oi;
    if (H5Oget_info_by_name2(f, key.c_str(), &oi, H5O_INFO_BASIC, H5P_DEFAULT) < 0 || oi.type != H5O_TYPE_DATASET)
      throw InputError(h5, key, "is not a dataset (HAMT/DUET files hold one dataset per viewpoint)");
    Handle d(H5Dopen2(f, key.c_str(), H5P_DEFAULT), H5Dclose);
    Handle t(H5Dget_type(d), H5Tclose);
    if (H5Tget_class(t) != H5T_FLOAT) throw InputError(h5, key, "features must be floats");
    Handle space(H5Dget_space(d), H5Sclose);
    hsize_t dims[2] = {0, 0};
    if (H5Sget_simple_extent_ndims(space) != 2) throw InputError(h5, key, "features must be [views, D]");
    H5Sget_simple_extent_dims(space, dims, nullptr);
    // The key is "<scan>_<viewpoint>" (scan ids have no '_'); attributes, when present, agree.
    std::string scan, vp;
    if (!split_feature_key(key, &scan, &vp)) throw InputError(h5, key, "a dataset name must be <scan>_<viewpoint>");
    const std::string a_scan = read_string_attr(d, "scanId", h5, key), a_vp = read_string_attr(d, "viewpointId", h5, key);
    if ((!a_scan.empty() && a_scan != scan) || (!a_vp.empty() && a_vp != vp))
      throw InputError(h5, key, "attributes scanId/viewpointId (" + a_scan + ", " + a_vp + ") contradict the name");
    if (dims[1] <= hsize_t(logits))
      throw InputError(h5, key, "rows of " + std::to_string(dims[1]) + " values cannot hold " + std::to_string(logits) +
                                    " logits and a feature");
    if (!writer) {
      info.views = int(dims[0]);
      info.dim = int(dims[1]) - logits;
      info.logits = logits;
      info.dtype = dtype;
      info.model = model;
      // The attributes are checked as a manifest's fields are (json_io.h): no silent narrowing.
      double v = 0;
      for (auto [name, out] : {std::pair{"image_w", &info.image_w}, std::pair{"image_h", &info.image_h}})
        if (read_number_attr(d, name, &v)) {
          if (!(v >= 1 && v <= 65536 && v == std::floor(v)))
            throw InputError(h5, key + "." + name, "attribute " + std::to_string(v) + " is not an image size in 1..65536");
          *out = int(v);
        }
      if (read_number_attr(d, "vfov", &v)) {
        if (!(v >= 1e-3 && v <= 179.9)) throw InputError(h5, key + ".vfov", "attribute " + std::to_string(v) + " is not a field of view in degrees");
        info.vfov = v;
      }
      writer = std::make_unique<FeatureStoreWriter>(store_dir, info, records_per_shard);
      buf.resize(dims[0] * dims[1]);
      features.resize(dims[0] * size_t(info.dim));
      classes.resize(dims[0] * size_t(logits));
    } else if (int(dims[0]) != info.views || int(dims[1]) != info.dim + logits) {
      throw InputError(h5, key, "shape [" + std::to_string(dims[0]) + ", " + std::to_string(dims[1]) + "] differs from [" +
                                    std::to_string(info.views) + ", " + std::to_string(info.dim + logits) +
                                    "] of the first dataset");
    }
    if (H5Dread(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      throw InputError(h5, key, "cannot read the features (corrupt file?)");
    for (float x : buf)
      if (!std::isfinite(x)) throw InputError(h5, key, "features hold a NaN or infinity");
    if (logits == 0) {
      writer->add(scan, vp, buf.data());
      continue;
    }
    const size_t row = size_t(info.dim) + size_t(logits);
    for (size_t v = 0; v < size_t(info.views); ++v) {
      std::copy_n(&buf[v * row], info.dim, &features[v * size_t(info.dim)]);
      std::copy_n(&buf[v * row + size_t(info.dim)], logits, &classes[v * size_t(logits)]);
    }
    writer->add(scan, vp, features.data(), classes.data());
  }
  Provenance p;
  p.tool = "feature-store import-hdf5";
  p.inputs.push_back(describe_input(h5));
  writer->finish(p);
}

void export_hdf5(const FeatureStore& store, const std::string& h5, const Hdf5ExportOptions& o) {
  quiet_hdf5();
  if (o.gzip < 0 || o.gzip > 9) throw OptionError("gzip", "the deflate level is 0..9");
  const std::string tmp = h5 + ".tmp-" + std::to_string(::getpid());
  const auto& info = store.info();
  if (o.logits && info.logits == 0)
    throw InputError(store.dir(), "logits", "the store keeps no logits, so its rows cannot carry MRC targets "
                                            "(featurize --logits, or import-hdf5 --logits C, makes a store with them)");
  const int C = o.logits ? info.logits : 0;
  try {
    {
      Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
      Handle f(H5Fcreate(tmp.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), H5Fclose);
      if (f < 0) throw InputError(h5, "", "cannot create the file");
      Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
      H5Pset_obj_track_times(dcpl, false);  // no timestamps: the same store gives the same bytes
      const hsize_t dims[2] = {hsize_t(info.views), hsize_t(info.dim + C)};
      if (o.gzip > 0) {
        H5Pset_chunk(dcpl, 2, dims);
        H5Pset_deflate(dcpl, unsigned(o.gzip));
      }
      Handle space(H5Screate_simple(2, dims, nullptr), H5Sclose);
      const bool whole_degrees = info.vfov == std::floor(info.vfov);
      std::vector<float> buf(size_t(info.views) * info.dim), classes(size_t(info.views) * C),
          row(size_t(info.views) * (info.dim + C));
      for (size_t index = 0; index < store.keys().size(); ++index) {
        const std::string& key = store.keys()[index];
        Handle d(H5Dcreate2(f, key.c_str(), o.f64 ? H5T_IEEE_F64LE : H5T_IEEE_F32LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                 H5Dclose);
        if (d < 0) throw std::runtime_error("HDF5: cannot create dataset " + key);
        store.get(index, buf.data());
        const float* data = buf.data();
        if (C > 0) {
          store.get_logits(index, classes.data());
          for (size_t v = 0; v < size_t(info.views); ++v) {
            std::copy_n(&buf[v * size_t(info.dim)], info.dim, &row[v * size_t(info.dim + C)]);
            std::copy_n(&classes[v * size_t(C)], C, &row[v * size_t(info.dim + C) + size_t(info.dim)]);
          }
          data = row.data();
        }
        if (H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
          throw std::runtime_error("HDF5: cannot write dataset " + key);
        std::string scan, vp;
        split_feature_key(key, &scan, &vp);  // a store's keys always split
        write_string_attr(d, "scanId", scan);
        write_string_attr(d, "viewpointId", vp);
        write_int_attr(d, "image_w", info.image_w);
        write_int_attr(d, "image_h", info.image_h);
        if (whole_degrees) write_int_attr(d, "vfov", int64_t(info.vfov));
        else write_double_attr(d, "vfov", info.vfov);
      }
      if (H5Fflush(f, H5F_SCOPE_GLOBAL) < 0) throw std::runtime_error("HDF5: flush failed");
    }
    fs::rename(tmp, h5);
  } catch (...) {
    std::error_code ec;
    fs::remove(tmp, ec);
    throw;
  }
}

}  // namespace navforge
