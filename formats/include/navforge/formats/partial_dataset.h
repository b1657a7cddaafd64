#pragma once
// A dataset folder written by one process or many (--shard I --num-shards N, or the ranks of an
// MPI run), resumably. Shards land in "<dir>.partial/" as they are made, each written atomically
// and tagged (safetensors metadata "run") with the digest of everything that determines the
// output's bytes. Process I makes the shards s with s % N == I, keeping any already there from
// the same run, so a killed or failed run is finished by rerunning it: only missing shards are
// made again. finish() — by rank 0 once every rank is done, or by the process that finds every
// shard present — writes the remaining files and the manifest and renames the folder to <dir>:
// <dir> appears whole or not at all, and is the same bytes however the work was split.
//
// Every navforge dataset writer stands on it: make-triplets, pretrain-shards and featurize
// resume through it; FeatureStoreWriter (an import streamed by one process) uses it without a run,
// as a temporary folder that a failure removes.
#include <cstdint>
#include <functional>
#include <string>

#include "navforge/formats/manifest.h"

namespace navforge {

// What a run digest covers: always the provenance arguments and the inputs' sha256s
// (execution-only options are not in the provenance). featurize's digest leaves out the tool and
// the seed, as it did before the other stages shared this function: the stores it makes keep
// their bytes and a rerun still recognises their shards.
enum class RunDigest { kWithToolAndSeed, kArgumentsAndInputs };
std::string run_digest(const Provenance& p, RunDigest what = RunDigest::kWithToolAndSeed);

class PartialDataset {
 public:
  // InputError when <dir> exists already (unless finished(): this run's finished dataset, known by
  // its manifest's extra "run"), or <dir>.partial holds another run's shards. An empty run: a
  // writer that does not resume; a <dir>.partial left by a killed one is removed here.
  PartialDataset(std::string dir, std::string run, int shard = 0, int num_shards = 1);
  // <dir> is there, made by this very run: nothing is left to do.
  bool finished() const { return finished_; }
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
  // Removes <dir>.partial: a writer that does not resume, failing, leaves nothing behind.
  void abandon() const;

 private:
  std::string dir_, run_;
  int shard_, num_shards_;
  bool finished_ = false;
};

}  // namespace navforge
