#pragma once
// HAMT/DUET/ScaleVLN feature files (HDF5): one dataset per viewpoint, named "<scan>_<viewpoint>",
// shape [36, D], with attributes scanId, viewpointId, image_w, image_h, vfov, as their
// precompute_img_features scripts write them with h5py (strings as variable-length UTF-8,
// integers as 64-bit; dtype 'float' there is float64, and readers cast to float32).
#include <string>

#include "navforge/features/feature_store.h"

namespace navforge {

// Reads every dataset of the file's root group (in name order) into a new store. Any float
// dtype is accepted. With logits = C > 0 each row's last C values are the classifier's output
// ([views, D + C], as HAMT's feature script writes them for MRC) and go to the store's logits.
// InputError names the file and the dataset of any that is not [views, D (+ C)] floats or whose
// attributes contradict its name; nothing is left behind on failure.
void import_hdf5(const std::string& h5, const std::string& store_dir, DType dtype, const std::string& model,
                 int64_t records_per_shard = 2048, int logits = 0);

struct Hdf5ExportOptions {
  bool f64 = false;     // float64 as HAMT's scripts write (dtype='float'); default float32
  int gzip = 0;         // deflate level 1..9, 0 = uncompressed (HAMT uses gzip, i.e. level 4)
  bool logits = false;  // rows [views, D + C]: the features, then the store's logits (InputError if it has none)
};
// Writes the store atomically, datasets in store order. The same store gives the same bytes
// (object timestamps are not recorded).
void export_hdf5(const FeatureStore& store, const std::string& h5, const Hdf5ExportOptions& o = {});

}  // namespace navforge
