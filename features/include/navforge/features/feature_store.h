#pragma once
// The feature store (schema navforge.features, docs/formats.md): a dataset folder of shards,
// each holding `features` [n, views, dim] (F32 or F16), optionally `logits` [n, views, C] in the
// same dtype (the network's classifier output, the MRC targets of HAMT and DUET), and `keys`
// [n, width] (U8, the "<scan>_<viewpoint>" key, zero-padded), plus manifest.json. Opening maps the shards and reads
// only the keys to build the index: a lookup is O(1) and touches only that record's pages.
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "navforge/formats/conventions.h"
#include "navforge/formats/dataset.h"
#include "navforge/formats/error.h"
#include "navforge/formats/manifest.h"
#include "navforge/formats/partial_dataset.h"
#include "navforge/formats/shard.h"

namespace navforge {

struct FeatureStoreInfo {
  int views = 36;
  int dim = 0;
  DType dtype = DType::F32;  // F32 or F16
  int image_w = 640, image_h = 480;
  double vfov = 60;          // degrees
  std::string model;         // what made the features (a preset name, an ONNX file, "r2r-tsv")
  int logits = 0;            // classifier outputs per view (C), 0 = none
};

// Version 2 added the manifest's "skipped" list (viewpoints featurize --skip-missing left out);
// version 3 the optional `logits` tensor (manifest "logits": C). Versions 1 and 2 are still read.
constexpr int kFeatureStoreSchemaVersion = 3;
// A viewpoint's key, "<scan>_<viewpoint>": feature_key, split_feature_key and valid_scan_id in
// formats/conventions.h.
// "features-00012.safetensors"
std::string feature_shard_name(size_t index);
// Row `row` of a shard's `keys` tensor (zero-padded ASCII) as a string.
std::string shard_key(const TensorView& keys, int64_t row);

// The building blocks of a store, for writers that make shards out of order (featurize) as
// well as FeatureStoreWriter.
//
// A shard's records in the store's dtype. Allocated once and not zero-filled, so memory is
// touched only as records arrive, and the same pages serve the next shard: first-touch page
// faults, not copying, were what made writing slow.
class FeatureShardBuffer {
 public:
  FeatureShardBuffer(const FeatureStoreInfo& info, size_t capacity_records);
  // views · dim floats, and views · logits floats when the store keeps logits.
  void add(const float* features, const float* logits = nullptr);
  size_t records() const { return records_; }
  bool full() const { return records_ == capacity_; }
  const unsigned char* data() const { return data_.get(); }
  size_t bytes() const { return records_ * record_bytes_; }
  const unsigned char* logits_data() const { return logits_.get(); }
  size_t logits_bytes() const { return records_ * logits_record_bytes_; }
  void clear() { records_ = 0; }

 private:
  FeatureStoreInfo info_;
  size_t capacity_, record_bytes_, logits_record_bytes_, records_ = 0;
  std::unique_ptr<unsigned char[]> data_, logits_;
};
// One shard, written atomically; data holds keys.size() records.
void write_feature_shard(const std::string& path, const FeatureStoreInfo& info, const std::vector<std::string>& keys,
                         const FeatureShardBuffer& data, const std::map<std::string, std::string>& metadata = {});
// manifest.json of a store whose shards are already in dir. extra: further manifest fields,
// such as "skipped": [{key, reason}] (an empty list when not given).
void write_feature_manifest(const std::string& dir, const FeatureStoreInfo& info, const std::vector<ShardEntry>& shards,
                            Provenance provenance, const nlohmann::ordered_json& extra = nlohmann::ordered_json::object());

// Writes a store into "<dir>.partial" (a PartialDataset without a run: nothing to resume) and
// renames it to <dir> on finish(): a failed run leaves nothing behind. <dir> must not exist yet.
// Records keep the order they are added in.
class FeatureStoreWriter {
 public:
  FeatureStoreWriter(std::string dir, FeatureStoreInfo info, int64_t records_per_shard = 2048);
  ~FeatureStoreWriter();
  // features: views * dim floats, view-major; logits: views * info.logits floats when the store keeps them.
  void add(const std::string& scan, const std::string& viewpoint, const float* features, const float* logits = nullptr);
  void finish(Provenance provenance);
  int64_t records() const { return int64_t(seen_.size()); }

 private:
  void flush();
  PartialDataset out_;  // <dir>.partial, renamed to <dir> by finish()
  FeatureStoreInfo info_;
  int64_t per_shard_;
  std::vector<std::string> keys_;
  FeatureShardBuffer data_;  // the pending shard's features
  std::vector<ShardEntry> shards_;
  std::unordered_set<std::string> seen_;  // every key added, for the duplicate check
  bool finished_ = false;
};

class FeatureStore {
 public:
  // Checks the manifest and every shard's size (and with verify_hashes, sha256).
  explicit FeatureStore(const std::string& dir, bool verify_hashes = false);
  const FeatureStoreInfo& info() const { return info_; }
  // InputError naming the store unless it holds MatterSim's 36 views per viewpoint, which
  // `who` ("the speaker", "pre-training") needs.
  void require_panoramas(const std::string& who) const {
    if (info_.views != kNumViews)
      throw InputError(dir_, "manifest.json", who + " needs " + std::to_string(kNumViews) +
                                                   " views per viewpoint, the store has " + std::to_string(info_.views));
  }
  size_t size() const { return index_.size(); }
  bool contains(const std::string& key) const { return index_.count(key) != 0; }
  // views * dim floats into out; InputError naming the store and the key when absent.
  void get(const std::string& key, float* out) const;
  std::vector<float> get(const std::string& key) const;
  // Record `index`'s classifier outputs, views * info().logits floats; InputError when the store has none.
  void get_logits(size_t index, float* out) const;
  // The record's position in keys() (what triplets and pre-training shards reference), -1 when absent.
  int64_t find(const std::string& key) const;
  // The same, with an InputError naming the store and the key when absent.
  size_t index_of(const std::string& key) const;
  // Record `index` of keys() as views * dim floats; std::out_of_range past the end.
  void get(size_t index, float* out) const;
  // One view of record `index`: dim floats (what an action or a candidate needs of a panorama).
  void get_view(size_t index, int view, float* out) const;
  // Keys in store order (shard by shard, row by row).
  const std::vector<std::string>& keys() const { return keys_; }
  const std::string& dir() const { return dir_; }
  // Viewpoints the writer left out, as [{key, reason}] (featurize --skip-missing).
  const nlohmann::ordered_json& skipped() const { return skipped_; }

 private:
  std::string dir_;
  std::unique_ptr<DatasetReader> data_;  // the manifest, the mapped shards
  FeatureStoreInfo info_;
  std::vector<const TensorView*> features_, logits_;  // each shard's `features` (`logits`), looked up once at open
  std::vector<std::string> keys_;
  std::unordered_map<std::string, uint32_t> index_;     // key -> position in keys_
  std::vector<std::pair<uint32_t, uint32_t>> location_;  // position -> (shard, row)
  nlohmann::ordered_json skipped_ = nlohmann::ordered_json::array();
};

}  // namespace navforge
