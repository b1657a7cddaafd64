#pragma once
// The feature file of the R2R release (ResNet-152-imagenet.tsv): tab-separated, no header,
// `scanId, viewpointId, image_w, image_h, vfov, features` with features the base64 of float32
// [views, dim], one row per viewpoint, rows ending "\r\n" as Python's csv module writes them.
#include <string>

#include "navforge/features/feature_store.h"

namespace navforge {

// Streams the TSV into a new store (dim inferred from the first row). InputError names the
// file and the line of any bad row; nothing is left behind on failure.
void import_r2r_tsv(const std::string& tsv, const std::string& store_dir, DType dtype, const std::string& model,
                    int views = 36, int64_t records_per_shard = 2048);
// Writes the store as such a TSV, atomically, rows in store order.
void export_r2r_tsv(const FeatureStore& store, const std::string& tsv);

}  // namespace navforge
