#pragma once
// The one sequence every sharded dataset writer follows (make-triplets, pretrain-shards,
// featurize), over PartialDataset: which of this process's shards are still to make, each shard
// written into the partial folder and its manifest entry kept, and the finish, where whoever finds
// every shard present gets all the entries in shard order, writes the files beside them (the
// manifest among them) and the folder is renamed into place.
//
// A stage supplies what only it knows: how many shards and their names, each shard's bytes (its
// writer tags them with run()), how many records a shard holds, and the files the finish adds.
// The MPI rank mapping (which shard and num_shards a process is, and whether it finishes) is
// dist's sharded_stage_main, above this.
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "navforge/formats/manifest.h"
#include "navforge/formats/partial_dataset.h"

namespace navforge {

// A dataset's shard s: "<kind>-%05zu.safetensors" ("triplets-00003.safetensors").
std::string numbered_shard_name(const char* kind, size_t s);

class ShardedOutput {
 public:
  // count shards named name(0) ... name(count - 1); this process makes those with
  // s % num_shards == shard. The errors are PartialDataset's (another run's output or shards).
  ShardedOutput(std::string dir, std::string run, int shard, int num_shards, size_t count,
                std::function<std::string(size_t s)> name);

  // <dir> is there, made by this very run: nothing is left to do.
  bool finished() const { return out_.finished(); }
  const std::string& run() const { return out_.run(); }
  size_t count() const { return count_; }
  std::string name(size_t s) const { return name_(s); }
  std::string tmp() const { return out_.tmp(); }
  // This process's shards still to make, ascending; and how many of its shards a killed run left
  // whole (kept, not made again).
  const std::vector<size_t>& todo() const { return todo_; }
  int64_t reused() const { return reused_; }
  // Those of todo() whose file is there but not a whole shard of this run (a torn write): made
  // again, the file overwritten. A tool may say so.
  const std::vector<size_t>& damaged() const { return damaged_; }

  // Writes shard s: write(path) makes the file (atomically, tagged with run()); its entry, of
  // `records` records, is kept for the manifest. The partial folder is created by the first call,
  // so bad input met before any shard is made leaves nothing behind. Safe to call from several
  // threads at once, for different shards.
  void write_shard(size_t s, int64_t records, const std::function<void(const std::string& path)>& write);

  // When every shard is present: the entries of all of them in shard order (this process's as
  // written, the others' hashed here; records_of(s, path) gives a shard's record count), then
  // fill(tmp, entries) writes the rest and the folder is renamed to <dir>; true. When shards are
  // still to come from other processes: false, and nothing changes.
  bool finish(int threads, const std::function<int64_t(size_t s, const std::string& path)>& records_of,
              const std::function<void(const std::string& tmp, const std::vector<ShardEntry>& entries)>& fill);

 private:
  PartialDataset out_;
  size_t count_;
  std::function<std::string(size_t)> name_;
  std::vector<size_t> todo_, damaged_;
  int64_t reused_ = 0;
  std::once_flag prepared_;
  std::mutex written_mutex_;
  std::map<size_t, ShardEntry> written_;
};

}  // namespace navforge
