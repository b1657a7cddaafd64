#pragma once
// The one open/index core of every navforge dataset — a folder of `manifest.json` and safetensors
// shards (docs/formats.md): feature stores, triplet sets, pre-training shards. Opening one reads
// the manifest, checks its schema and version, verifies every shard (size; sha256 on request)
// and maps it, and indexes the rows of all shards as one sequence. The typed readers
// (FeatureStore, TripletSet, PretrainReader) stand on it and add their own columns and checks.
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "navforge/formats/manifest.h"
#include "navforge/formats/shard.h"

namespace navforge {

// What a typed reader accepts: its schema, the versions it reads, and what to call the dataset
// when a folder holds another ("'navforge.pretrain' is not a triplet set").
struct DatasetKind {
  const char* schema;
  int min_version, max_version;
  const char* noun;
};

class DatasetReader {
 public:
  // InputError naming the manifest (schema, schema_version) or the shard (size, sha256, format).
  DatasetReader(const std::string& dir, const DatasetKind& kind, bool verify_hashes = false);
  ~DatasetReader();
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;

  const std::string& dir() const { return dir_; }
  const std::string& manifest_path() const { return manifest_path_; }
  const Manifest& manifest() const { return manifest_; }
  // A file of the folder that the manifest names beside the shards (instructions.safetensors).
  std::string file(const std::string& name) const;

  int64_t size() const { return total_; }
  size_t shard_count() const { return shards_.size(); }
  const ShardReader& shard(size_t s) const { return *shards_[s]; }
  int64_t shard_start(size_t s) const { return starts_[s]; }
  int64_t shard_records(size_t s) const { return manifest_.shards[s].records; }
  // The shard holding global row `row` and the row's index there; std::out_of_range outside
  // [0, size()).
  std::pair<size_t, int64_t> locate(int64_t row) const;

 private:
  std::string dir_, manifest_path_;
  Manifest manifest_;
  std::vector<std::unique_ptr<ShardReader>> shards_;
  std::vector<int64_t> starts_;  // the first global row of each shard
  int64_t total_ = 0;
};

}  // namespace navforge
