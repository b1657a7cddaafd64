#pragma once
// R2R-style trajectory sampling: shortest paths between (start, goal) pairs of house graphs
// under constraints on edges and geodesic distance.
//
// Determinism: every qualifying pair gets a key = hash(seed, scan, start, goal) and from it a
// rank, uniform in [0, 1) (or -log(u) / weight when matching a reference histogram). A sample
// of N paths is the N pairs of smallest rank (a sample without replacement), in rank order,
// and path i of that order gets path_id = path_id_base + i. Nothing depends on threads or on
// the order work is done in; shard I of K writes the contiguous slice [I*N/K, (I+1)*N/K), so
// the shards' records, concatenated in order, are the unsharded output record for record.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "navforge/formats/r2r.h"
#include "navforge/sampler/house_graph.h"

namespace navforge {

struct SampleOptions {
  int min_edges = 4, max_edges = 6;  // R2R: 5-7 viewpoints
  double min_distance = 5.0;         // metres, R2R's lower bound
  double max_distance = std::numeric_limits<double>::infinity();
  int64_t num_paths = 0;             // ignored with enumerate_all
  bool enumerate_all = false;        // every qualifying pair, in scan, start, goal order
  uint64_t seed = 0;
  std::optional<double> fixed_heading;  // else uniform in [0, 2 pi), 3 decimals like R2R
  // When set, pairs are drawn with weights that make the sample's joint histogram of
  // (edges, whole metres of distance) follow this one (fractions by bin), instead of
  // uniformly: weighted sampling without replacement (Efraimidis & Spirakis), so the match is
  // close while the sample is small beside the pairs available. See reference_histogram().
  std::map<std::pair<int, int>, double> target_histogram;
  int64_t path_id_base = 1'000'000;     // R2R's path_ids are below 8,000
  // (scan, start id, goal id) never to be sampled; with exclude_reversed (goal, start) too.
  std::set<std::tuple<std::string, std::string, std::string>> excluded_pairs;
  bool exclude_reversed = false;
  int threads = 1;
  int shard = 0, num_shards = 1;
};

// One sampled trajectory, compactly: viewpoint indices instead of strings.
struct SampledPath {
  int32_t scan;  // index into the graphs given to sample_paths
  int32_t start, goal;
  int64_t path_id;
  double distance;  // geodesic, rounded to 2 decimals like R2R
  double heading;
};

struct SampleResult {
  std::vector<SampledPath> paths;  // this shard's slice
  int64_t qualifying_pairs = 0;
  int64_t selected = 0;            // over all shards

  // The shortest path of paths[i], start first, as viewpoint indices of its scan's graph.
  std::span<const int32_t> walk(size_t i) const {
    return {walk_nodes.data() + walk_offsets[i], walk_nodes.data() + walk_offsets[i + 1]};
  }
  std::vector<R2RPath> to_r2r(const std::vector<HouseGraph>& graphs) const;
  // The R2R file of this slice; the same bytes as r2r_to_json(to_r2r(graphs)), formatted on
  // `threads` threads without building the records.
  std::string to_json(const std::vector<HouseGraph>& graphs, int threads = 1) const;
  // The same bytes written atomically to `file`, block by block.
  void write_json(const std::string& file, const std::vector<HouseGraph>& graphs, int threads = 1) const;

  std::vector<size_t> walk_offsets;  // paths.size() + 1 entries into walk_nodes
  std::vector<int32_t> walk_nodes;

 private:
  // Hands the file to `sink` as consecutive pieces: kR2RFileStart, blocks of records
  // formatted on `threads` workers into reused buffers (ordered_pipeline), kR2RFileEnd.
  void stream_json(const std::vector<HouseGraph>& graphs, int threads,
                   const std::function<void(std::string_view)>& sink) const;
};

// The (edges, floor(distance)) histogram of a set of paths, as fractions.
std::map<std::pair<int, int>, double> reference_histogram(const std::vector<R2RPath>& paths);

// Throws InputError for impossible constraints (bad ranges, more paths than qualifying pairs).
void check_sample_options(const SampleOptions& o);
SampleResult sample_paths(const std::vector<HouseGraph>& graphs, const SampleOptions& o);

// Adds the (scan, start, goal) pairs of an R2R file to `pairs`. Records in scans outside
// `graphs` are ignored; a viewpoint unknown to its scan's graph is an InputError naming the
// file and the record.
void add_excluded_pairs(const std::string& r2r_file, const std::vector<HouseGraph>& graphs,
                        std::set<std::tuple<std::string, std::string, std::string>>* pairs);

// Text histograms of edges and geodesic distance, side by side with a reference file's.
std::string path_statistics(const std::vector<R2RPath>& paths, const std::vector<R2RPath>* reference,
                            const std::string& reference_name);

}  // namespace navforge
