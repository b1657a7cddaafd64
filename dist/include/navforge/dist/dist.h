#pragma once
// Scale-out over MPI (Open MPI; optional at build time, NAVFORGE_WITH_MPI). Under `mpirun -np N`
// a stage's rank r does the work `--shard r --num-shards N` would, writes its own shards, and
// rank 0 writes what joins them (the manifest, the merged file). Without MPI, or outside
// mpirun, there is one rank and nothing here communicates.
//
// Errors: every rank runs its part to the end or to its first error, then all ranks compare
// notes (one collective call), so a failure on any rank fails the whole run on every rank —
// naming the rank and its error — instead of leaving the others waiting.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "navforge/formats/r2r.h"

namespace navforge {

struct Ranks {
  int rank = 0, size = 1;
  bool mpi = false;  // launched by mpirun and built with MPI
  bool root() const { return rank == 0; }
};

// Whether this build has MPI.
bool built_with_mpi();

// tool_main for the stages that scale out: initialises MPI when launched by mpirun (and
// finalises it), parses, runs work(ranks) on every rank, agrees on failure across ranks, then
// runs finish(ranks) on rank 0 alone (joining the ranks' outputs) and agrees again. An error on
// any rank: exit 1 (2 for internal errors) on every rank, the message naming the failed rank.
// With one rank: work, then finish.
int stage_main(CLI::App& app, int argc, char** argv, const std::function<void(const Ranks&)>& work,
               const std::function<void(const Ranks&)>& finish = {});

// The shape of the stages that make a sharded dataset (featurize, make-triplets, pretrain-shards):
// run(ranks, finish) makes this process's shards and, with finish, the manifest once every shard
// is there. Alone it is called once with finish = true; under mpirun every rank calls it with
// false, then rank 0 once more with true (finding its shards made, it only joins them).
int sharded_stage_main(CLI::App& app, int argc, char** argv, const std::function<void(const Ranks&, bool finish)>& run);

// The line a sharded stage prints for this process's part, to stderr: "<tool>: shard I of N: W
// shards written, R kept from an earlier run; set complete" (or "; waiting for the other shards").
void print_shard_progress(const char* tool, int shard, int num_shards, int64_t written, int64_t reused, bool complete);

// --shard I --num-shards N, the same partition as the ranks of an mpirun: `share` says what
// process I does ("the shards s with s % N == I").
void add_shard_options(CLI::App& app, int* shard, int* num_shards, const std::string& share);

// Under mpirun (size > 1) the ranks give the shard partition: *shard = rank, *num_shards = size.
// InputError when --shard/--num-shards were also given and disagree.
void apply_ranks(const Ranks& r, int* shard, int* num_shards);

// Blocks until every rank has called it.
void barrier(const Ranks& r);
// Every rank's string, in rank order, on every rank.
std::vector<std::string> all_gather(const Ranks& r, const std::string& mine);

// Stages whose output is one R2R JSON file write one part per rank, joined by rank 0:
// "<out>.part-<rank>-of-<size>.json".
std::string rank_part(const std::string& out, const Ranks& r);
// Whether rank r's part is there from an earlier try of the same run (its "<part>.run" holds
// `run`), so a rerun can keep it.
bool have_rank_part(const std::string& out, const Ranks& r, const std::string& run);
// Writes rank r's part (and its .run tag) atomically.
void write_rank_part(const std::string& out, const Ranks& r, const std::string& run, const std::vector<R2RPath>& paths);
// Rank 0, after every rank wrote its part: the parts' records in rank order into `out` (the same
// bytes one process writes), then the parts removed.
void join_rank_parts(const std::string& out, const Ranks& r);

}  // namespace navforge
