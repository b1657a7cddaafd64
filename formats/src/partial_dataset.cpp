#include "navforge/formats/partial_dataset.h"

#include <filesystem>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/sha256.h"
#include "navforge/formats/shard.h"

namespace navforge {

namespace fs = std::filesystem;

std::string run_digest(const Provenance& p, RunDigest what) {
  nlohmann::ordered_json determining = p.arguments;
  if (what == RunDigest::kWithToolAndSeed) {
    determining["tool"] = p.tool;
    determining["seed"] = p.seed;
  }
  for (auto& in : p.inputs) determining["input:" + in.path] = in.sha256;
  return sha256_hex(determining.dump());
}

PartialDataset::PartialDataset(std::string dir, std::string run, int shard, int num_shards)
    : dir_(std::move(dir)), run_(std::move(run)), shard_(shard), num_shards_(num_shards) {
  if (num_shards_ < 1 || shard_ < 0 || shard_ >= num_shards_)
    throw OptionError("shard", "need 0 <= shard < num_shards");
  if (fs::exists(dir_)) {
    std::string theirs;  // the run a finished dataset names in its manifest, if any
    try {
      const Manifest m = read_manifest(dir_);
      if (m.extra.contains("run") && m.extra["run"].is_string()) theirs = m.extra["run"].get<std::string>();
    } catch (const InputError&) {
    }
    if (!run_.empty() && theirs == run_) {
      finished_ = true;
      return;
    }
    if (!theirs.empty())
      throw InputError(dir_, "", "holds a finished dataset of a run with other options or inputs; "
                                 "remove it or choose another -o");
    throw InputError(dir_, "", "output folder exists already");
  }
  if (run_.empty()) {  // a writer that does not resume: a killed one's leftovers are of no use
    std::error_code ec;
    fs::remove_all(tmp(), ec);
    return;
  }
  if (!fs::is_directory(tmp())) return;
  // Another run's shards would be mixed into ours: refuse.
  for (auto& e : fs::directory_iterator(tmp())) {
    if (e.path().extension() != ".safetensors" || e.path().filename() == "instructions.safetensors") continue;
    std::string theirs;
    try {
      theirs = ShardReader(e.path().string()).metadata("run");
    } catch (const InputError&) {
      continue;  // unreadable: made again when it is ours
    }
    if (theirs != run_)
      throw InputError(tmp(), e.path().filename().string(),
                       "holds a shard of a run with other options or inputs; remove " + tmp() + " or choose another -o");
  }
}

void PartialDataset::prepare() const {
  std::error_code ec;
  fs::create_directories(tmp(), ec);
  if (ec) throw InputError(tmp(), "", "cannot create the output folder: " + ec.message());
}

void PartialDataset::abandon() const {
  std::error_code ec;
  fs::remove_all(tmp(), ec);
}

bool PartialDataset::have(const std::string& name) const {
  const std::string path = (fs::path(tmp()) / name).string();
  if (!fs::exists(path)) return false;
  try {
    return ShardReader(path).metadata("run") == run_;
  } catch (const InputError&) {
    return false;
  }
}

bool PartialDataset::finish(const std::vector<std::string>& shard_names,
                            const std::function<void(const std::string& tmp)>& fill) {
  for (auto& n : shard_names)
    if (!have(n)) return false;
  prepare();
  remove_stale_temporaries(tmp());  // shard writes that a killed process left half-done
  fill(tmp());
  std::error_code ec;
  fs::rename(tmp(), dir_, ec);
  if (ec) {
    if (fs::exists(dir_)) return true;  // another process of the same run finished first
    throw InputError(dir_, "", "cannot rename " + tmp() + " into place: " + ec.message());
  }
  return true;
}

}  // namespace navforge
