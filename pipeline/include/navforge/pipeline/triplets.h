#pragma once
// make-triplets: PREVALENT's image-text-action triplets, one per (instruction, step of its
// trajectory), written as a triplet set (navforge/corpus/triplet_set.h reads it; docs/formats.md).
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/corpus/triplet_set.h"
#include "navforge/formats/manifest.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

struct TripletOptions {
  bool recorded_path = false;   // the file's path instead of the shortest path start -> goal
  AgentModel agent = AgentModel::kDiscretized;
  bool unique = false;          // drop an instruction text already given for the same path_id
  int64_t per_shard = 1 << 20;  // triplets per shard
  int threads = 1;
  int max_listed = 10;          // offenders listed in an error
  int shard = 0, num_shards = 1;  // this process makes the shards s with s % num_shards == shard
  bool finish = true;           // write the table and manifest when every shard is there (false: rank != 0)
};

struct TripletStats {
  int64_t paths = 0, instructions = 0, triplets = 0, duplicates_dropped = 0;
  int max_candidates = 0;
  int64_t shards_written = 0, shards_reused = 0;  // by this process; reused: there from an earlier try
  bool complete = false;                          // the folder is in place (else other shards are to come)
};

// Reads and merges the instruction files (records with the same path_id are one path: their
// instructions are concatenated in file order, and scan and path must agree), builds every
// trajectory, and writes the triplet set into out_dir (which must not exist; it appears whole
// or not at all, built in <out_dir>.partial: a rerun of a killed or failed run keeps the shards
// already made, and --shard/--num-shards or MPI ranks split the shards: PartialDataset). InputError for an unknown scan or viewpoint, a start and goal that are not
// connected, or a viewpoint without features, naming the file and the first offenders.
TripletStats make_triplets(const std::vector<std::string>& instruction_files, const std::string& connectivity_dir,
                           const std::string& feature_store, const std::string& out_dir, const TripletOptions& options,
                           Provenance provenance);

}  // namespace navforge
