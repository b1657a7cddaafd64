#pragma once
// A dataset folder written by one process or many (--shard I --num-shards N, or the ranks of an
// MPI run), resumably. Shards land in "<dir>.partial/" as they are made, each written atomically
// and tagged (safetensors metadata "run") with the digest of everything that determines the
// output's bytes. Process I makes the shards s with s % N == I, keeping any already there from
// the same run, so a killed or failed run is finished by rerunning it: only missing shards are
// made again. finish() — by rank 0 once every rank is done, or by the process that finds every
// shard present — writes the remaining files and the manifest and renames the folder to <dir>:
// <dir> appears whole or not at all, and is the same bytes however the work was split.
#include <cstdint>
#include <functional>
#include <string>

#include "navforge/formats/manifest.h"

namespace navforge {

// The digest of the options and inputs that determine a dataset's bytes (provenance arguments and
// input sha256s; execution-only options are not in the provenance).
std::string run_digest(const Provenance& p);

class PartialDataset {
 public:
  // InputError when <dir> exists already, or <dir>.partial holds another run's shards.
  PartialDataset(std::string dir, std::string run, int shard = 0, int num_shards = 1);
  const std::string& dir() const { return dir_; }
  const std::string& run() const { return run_; }
  std::string tmp() const { return dir_ + ".partial"; }
  bool mine(int64_t s) const { return s % num_shards_ == shard_; }
  // Creates <dir>.partial: call once the input is known good, just before the first shard is
  // written, so that bad input leaves nothing behind.
  void prepare() const;
  // Whether <tmp>/<name> is a shard of this run (whole: shards are written atomically).
  bool have(const std::string& name) const;
  // When every named shard is present: writes the rest by fill(tmp), renames tmp to dir, true.
  // Otherwise (another process's shards are still to come) false, and nothing changes.
  bool finish(const std::vector<std::string>& shard_names, const std::function<void(const std::string& tmp)>& fill);

 private:
  std::string dir_, run_;
  int shard_, num_shards_;
};

}  // namespace navforge
