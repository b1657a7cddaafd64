#pragma once
// A dataset is a folder of shards plus manifest.json (docs/formats.md): the schema and its
// version, every shard with its record count, size and sha256, and the provenance of the run.
// Readers check what they open against it.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace navforge {

struct ShardEntry {
  std::string file;  // relative to the dataset folder
  int64_t records = 0;
  uint64_t bytes = 0;
  std::string sha256;
};

struct InputEntry {
  std::string path;
  std::string sha256;
};

struct Provenance {
  std::string tool;
  std::string version;
  // The options that determine the output. Execution-only options (--threads, --shard,
  // --num-shards) are left out, so the manifest is the same however the work was split.
  nlohmann::ordered_json arguments = nlohmann::ordered_json::object();
  uint64_t seed = 0;
  std::vector<InputEntry> inputs;
};

struct Manifest {
  static constexpr int kManifestVersion = 1;  // of manifest.json itself
  std::string schema;                          // what the shards hold, e.g. "navforge.triplets"
  int schema_version = 0;
  std::vector<ShardEntry> shards;
  Provenance provenance;
  nlohmann::ordered_json extra = nlohmann::ordered_json::object();  // schema-specific fields

  int64_t total_records() const;
};

std::string manifest_path(const std::string& dir);
// Deterministic text: same manifest, same bytes.
std::string manifest_to_json(const Manifest& m);
void write_manifest(const std::string& dir, const Manifest& m);
// Validates every field; InputError naming the manifest and the field.
Manifest read_manifest(const std::string& dir);
// Describes one shard file as it is on disk (size and sha256).
ShardEntry describe_shard(const std::string& dir, const std::string& file, int64_t records);
// Checks that a shard exists with the manifest's size, and with check_hash its sha256 too.
void verify_shard(const std::string& dir, const ShardEntry& e, bool check_hash);
// Every file the manifest names: each shard (its size, its sha256 with check_hash, and every
// tensor's leading dimension equal to the shard's records) and the files `extra` lists with their
// size and sha256 (the triplet set's and the pre-training data's `instruction_table`). Returns the
// manifest; InputError naming the file and what differs.
Manifest verify_dataset(const std::string& dir, bool check_hash);
InputEntry describe_input(const std::string& path);

}  // namespace navforge
