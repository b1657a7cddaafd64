#include "navforge/formats/manifest.h"

#include <filesystem>
#include <set>
#include <stdexcept>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/sha256.h"
#include "navforge/formats/shard.h"

namespace navforge {
namespace fs = std::filesystem;

int64_t Manifest::total_records() const {
  int64_t n = 0;
  for (auto& s : shards)
    if (__builtin_add_overflow(n, s.records, &n)) throw std::overflow_error("the manifest's records overflow 64 bits");
  return n;
}

std::string manifest_path(const std::string& dir) { return (fs::path(dir) / "manifest.json").string(); }

std::string manifest_to_json(const Manifest& m) {
  nlohmann::ordered_json j;
  j["manifest_version"] = Manifest::kManifestVersion;
  j["schema"] = m.schema;
  j["schema_version"] = m.schema_version;
  j["total_records"] = m.total_records();
  j["shards"] = nlohmann::ordered_json::array();
  for (auto& s : m.shards)
    j["shards"].push_back({{"file", s.file}, {"records", s.records}, {"bytes", s.bytes}, {"sha256", s.sha256}});
  auto& p = j["provenance"];
  p["tool"] = m.provenance.tool;
  p["version"] = m.provenance.version;
  p["arguments"] = m.provenance.arguments;
  p["seed"] = m.provenance.seed;
  p["inputs"] = nlohmann::ordered_json::array();
  for (auto& in : m.provenance.inputs) p["inputs"].push_back({{"path", in.path}, {"sha256", in.sha256}});
  if (!m.extra.empty()) j["extra"] = m.extra;
  return j.dump(2) + "\n";
}

void write_manifest(const std::string& dir, const Manifest& m) { write_file_atomic(manifest_path(dir), manifest_to_json(m)); }

Manifest read_manifest(const std::string& dir) {
  std::string path = manifest_path(dir);
  nlohmann::json j = parse_json_file(path);
  RecordReader top(path, "", j);
  Manifest m;
  if (top.integer("manifest_version") != Manifest::kManifestVersion)
    top.fail("manifest_version " + std::to_string(top.integer("manifest_version")) + " is not supported (expected " +
             std::to_string(Manifest::kManifestVersion) + ")");
  m.schema = top.string("schema");
  if (m.schema.empty()) top.fail("schema is empty");
  m.schema_version = int(top.integer_in("schema_version", 1, 1000000));
  const auto& shards = top.array("shards");
  std::set<std::string> files;
  int64_t total = 0;
  for (size_t i = 0; i < shards.size(); ++i) {
    RecordReader r(path, "shards[" + std::to_string(i) + "]", shards[i]);
    ShardEntry s;
    s.file = r.string("file");
    if (s.file.empty() || fs::path(s.file).is_absolute() || s.file.find("..") != std::string::npos)
      r.fail("shard file must be a plain name inside the dataset folder");
    if (!files.insert(s.file).second) r.fail("shard '" + s.file + "' is listed twice");
    // A record count past 2^53 is no real dataset, and keeps every sum exact and far from overflow.
    s.records = r.integer_in("records", 0, int64_t(1) << 53);
    if (__builtin_add_overflow(total, s.records, &total) || total > (int64_t(1) << 53))
      r.fail("the records of the shards so far add up past 2^53");
    s.bytes = uint64_t(r.integer_in("bytes", 0, INT64_MAX));
    s.sha256 = r.string("sha256");
    if (s.sha256.size() != 64) r.fail("sha256 must be 64 hex digits");
    m.shards.push_back(s);
  }
  if (top.has("total_records") && top.integer("total_records") != m.total_records())
    top.fail("total_records disagrees with the sum over shards");
  RecordReader p(path, "provenance", top.field("provenance"));
  m.provenance.tool = p.string("tool");
  m.provenance.version = p.string("version");
  m.provenance.arguments = p.field("arguments");
  m.provenance.seed = uint64_t(p.integer("seed"));
  const auto& inputs = p.array("inputs");
  for (size_t i = 0; i < inputs.size(); ++i) {
    RecordReader r(path, "provenance.inputs[" + std::to_string(i) + "]", inputs[i]);
    m.provenance.inputs.push_back({r.string("path"), r.string("sha256")});
  }
  if (top.has("extra")) m.extra = top.field("extra");
  return m;
}

ShardEntry describe_shard(const std::string& dir, const std::string& file, int64_t records) {
  std::string p = (fs::path(dir) / file).string();
  std::error_code ec;
  auto size = fs::file_size(p, ec);
  if (ec) throw InputError(p, "", "shard missing");
  return {file, records, uint64_t(size), sha256_file(p)};
}

void verify_shard(const std::string& dir, const ShardEntry& e, bool check_hash) {
  std::string p = (fs::path(dir) / e.file).string();
  std::error_code ec;
  auto size = fs::file_size(p, ec);
  if (ec) throw InputError(p, "", "shard listed in " + manifest_path(dir) + " is missing");
  if (size != e.bytes)
    throw InputError(p, "", "size " + std::to_string(size) + " differs from the manifest's " + std::to_string(e.bytes));
  if (check_hash && sha256_file(p) != e.sha256) throw InputError(p, "", "sha256 differs from the manifest's");
}

Manifest verify_dataset(const std::string& dir, bool check_hash) {
  Manifest m = read_manifest(dir);
  for (const ShardEntry& s : m.shards) {
    verify_shard(dir, s, check_hash);
    const ShardReader r((fs::path(dir) / s.file).string());
    for (const std::string& name : r.names())
      if (r.tensor(name).rows() != s.records)
        throw InputError(r.path(), "tensor '" + name + "'", "has " + std::to_string(r.tensor(name).rows()) +
                                                               " rows, the manifest lists " + std::to_string(s.records) +
                                                               " records");
  }
  // Files beside the shards that the manifest names with their hash.
  const std::string mpath = manifest_path(dir);
  for (auto it = m.extra.begin(); it != m.extra.end(); ++it) {
    if (!it->is_object() || !it->contains("file") || !it->contains("sha256") || !it->contains("bytes")) continue;
    const nlohmann::json entry = *it;
    RecordReader r(mpath, "extra." + it.key(), entry);
    ShardEntry e{r.string("file"), 0, uint64_t(r.integer_in("bytes", 0, INT64_MAX)), r.string("sha256")};
    if (e.file.empty() || fs::path(e.file).is_absolute() || e.file.find("..") != std::string::npos)
      r.fail("file must be a plain name inside the dataset folder");
    verify_shard(dir, e, check_hash);
  }
  return m;
}

InputEntry describe_input(const std::string& path) { return {path, sha256_file(path)}; }

}  // namespace navforge
