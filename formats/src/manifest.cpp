#include "navforge/formats/manifest.h"

#include <filesystem>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/sha256.h"

namespace navforge {
namespace fs = std::filesystem;

int64_t Manifest::total_records() const {
  int64_t n = 0;
  for (auto& s : shards) n += s.records;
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
  m.schema_version = int(top.integer("schema_version"));
  const auto& shards = top.array("shards");
  for (size_t i = 0; i < shards.size(); ++i) {
    RecordReader r(path, "shards[" + std::to_string(i) + "]", shards[i]);
    ShardEntry s;
    s.file = r.string("file");
    if (s.file.empty() || fs::path(s.file).is_absolute() || s.file.find("..") != std::string::npos)
      r.fail("shard file must be a plain name inside the dataset folder");
    s.records = r.integer("records");
    if (s.records < 0) r.fail("records must be non-negative");
    s.bytes = uint64_t(r.integer("bytes"));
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

InputEntry describe_input(const std::string& path) { return {path, sha256_file(path)}; }

}  // namespace navforge
