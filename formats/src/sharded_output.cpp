#include "navforge/formats/sharded_output.h"

#include <cstdio>
#include <filesystem>

#include "navforge/formats/parallel.h"

namespace navforge {

std::string numbered_shard_name(const char* kind, size_t s) {
  char name[96];
  std::snprintf(name, sizeof name, "%s-%05zu.safetensors", kind, s);
  return name;
}

namespace fs = std::filesystem;

ShardedOutput::ShardedOutput(std::string dir, std::string run, int shard, int num_shards, size_t count,
                             std::function<std::string(size_t s)> name)
    : out_(std::move(dir), std::move(run), shard, num_shards), count_(count), name_(std::move(name)) {
  for (size_t s = 0; s < count_; ++s) {
    if (!out_.mine(int64_t(s))) continue;
    // A finished dataset's shards are all there; in the partial folder, a shard of this run is
    // kept, and anything else under its name (a damaged file) is overwritten when it is made.
    if (out_.finished() || out_.have(name_(s))) {
      ++reused_;
      continue;
    }
    todo_.push_back(s);
    if (fs::exists(fs::path(out_.tmp()) / name_(s))) damaged_.push_back(s);
  }
}

void ShardedOutput::write_shard(size_t s, int64_t records, const std::function<void(const std::string& path)>& write) {
  std::call_once(prepared_, [&] { out_.prepare(); });
  const std::string name = name_(s);
  write((fs::path(out_.tmp()) / name).string());
  const ShardEntry e = describe_shard(out_.tmp(), name, records);
  std::lock_guard<std::mutex> lock(written_mutex_);
  written_[s] = e;
}

bool ShardedOutput::finish(int threads, const std::function<int64_t(size_t s, const std::string& path)>& records_of,
                           const std::function<void(const std::string& tmp, const std::vector<ShardEntry>& entries)>& fill) {
  if (out_.finished()) return true;
  std::vector<std::string> names;
  for (size_t s = 0; s < count_; ++s) names.push_back(name_(s));
  return out_.finish(names, [&](const std::string& tmp) {
    std::vector<ShardEntry> entries(count_);
    parallel_for(count_, threads, [&](size_t s) {
      auto it = written_.find(s);
      entries[s] = it != written_.end() ? it->second
                                        : describe_shard(tmp, names[s], records_of(s, (fs::path(tmp) / names[s]).string()));
    });
    fill(tmp, entries);
  });
}

}  // namespace navforge
