#include "navforge/formats/dataset.h"

#include <algorithm>
#include <filesystem>
#include <stdexcept>

#include "navforge/formats/error.h"

namespace navforge {

DatasetReader::DatasetReader(const std::string& dir, const DatasetKind& kind, bool verify_hashes)
    : dir_(dir), manifest_path_(navforge::manifest_path(dir)), manifest_(read_manifest(dir)) {
  if (manifest_.schema != kind.schema)
    throw InputError(manifest_path_, "schema", "'" + manifest_.schema + "' is not " + kind.noun);
  if (manifest_.schema_version < kind.min_version || manifest_.schema_version > kind.max_version)
    throw InputError(manifest_path_, "schema_version",
                     "version " + std::to_string(manifest_.schema_version) + " is not supported");
  for (const ShardEntry& e : manifest_.shards) {
    verify_shard(dir, e, verify_hashes);
    shards_.push_back(std::make_unique<ShardReader>(file(e.file)));
    starts_.push_back(total_);
    total_ += e.records;
  }
}

DatasetReader::~DatasetReader() = default;

std::string DatasetReader::file(const std::string& name) const { return (std::filesystem::path(dir_) / name).string(); }

std::pair<size_t, int64_t> DatasetReader::locate(int64_t row) const {
  if (row < 0 || row >= total_) throw std::out_of_range("row " + std::to_string(row) + " of " + std::to_string(total_));
  const size_t s = size_t(std::upper_bound(starts_.begin(), starts_.end(), row) - starts_.begin()) - 1;
  return {s, row - starts_[s]};
}

}  // namespace navforge
