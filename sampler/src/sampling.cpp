#include "navforge/sampler/sampling.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <queue>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace {
struct Pair {
  uint64_t key;
  double rank;  // selection order: smallest first
  int32_t scan, start, goal;
  uint32_t walk;  // offset of its shortest path in its scan's walk array
  int32_t hops;
  double distance;
  bool operator<(const Pair& o) const {
    return std::tie(rank, scan, start, goal) < std::tie(o.rank, o.scan, o.start, o.goal);
  }
};

std::pair<int, int> histogram_bin(int edges, double distance) { return {edges, int(std::floor(distance))}; }

double round_to(double x, double scale) { return std::round(x * scale) / scale; }
}  // namespace

void check_sample_options(const SampleOptions& o) {
  auto bad = [](const std::string& what) { throw InputError("", "options", what); };
  if (o.min_edges < 1) bad("--min-edges must be at least 1");
  if (o.max_edges < o.min_edges) bad("--max-edges is smaller than --min-edges");
  if (o.max_edges > 1000) bad("--max-edges above 1000");
  if (!(o.min_distance >= 0)) bad("--min-distance must be non-negative");
  if (!(o.max_distance >= o.min_distance)) bad("--max-distance is smaller than --min-distance");
  if (!o.enumerate_all && o.num_paths <= 0) bad("give --num-paths N (N > 0) or --all");
  if (o.num_shards < 1 || o.shard < 0 || o.shard >= o.num_shards) bad("--shard must be in [0, --num-shards)");
  if (o.path_id_base < 0) bad("--path-id-base must be non-negative");
}

namespace {

// Every qualifying (start, goal) pair of every scan, each scan on a thread, with its shortest path
// traced into the scan's walk array while the start's tree is in cache (so the N x N tables can
// be reused for the next house instead of kept). With sort_each, each scan's pairs are sorted on
// its thread.
struct QualifyingPairs {
  std::vector<std::vector<Pair>> per_scan;
  std::vector<std::vector<int32_t>> walks;  // per scan: hops + 1 nodes per pair
};

QualifyingPairs qualifying_pairs(const std::vector<HouseGraph>& graphs, const SampleOptions& o, bool sort_each) {
  QualifyingPairs q;
  q.per_scan.resize(graphs.size());
  q.walks.resize(graphs.size());
  parallel_for(graphs.size(), o.threads, [&](size_t s) {
    const HouseGraph& g = graphs[s];
    thread_local AllPairs ap;
    ap.compute(g);
    std::vector<int> w;
    // key(start, goal) = hash(goal id, hash(start id, hash(scan, seed))): one string hash per
    // viewpoint, then a mix per pair.
    const uint64_t scan_hash = hash_string(g.scan(), o.seed);
    std::vector<uint64_t> id_hash(size_t(g.size()));
    for (int v = 0; v < g.size(); ++v) id_hash[size_t(v)] = hash_string(g.id(v));
    for (int a = 0; a < g.size(); ++a) {
      if (!g.included(a)) continue;
      const uint64_t start_hash = hash_combine(scan_hash, id_hash[size_t(a)]);
      for (int b = 0; b < g.size(); ++b) {
        if (a == b || !ap.reachable(a, b)) continue;
        int h = ap.hops(a, b);
        double d = ap.distance(a, b);
        if (h < o.min_edges || h > o.max_edges || d < o.min_distance || d > o.max_distance) continue;
        if (!o.excluded_pairs.empty() &&
            (o.excluded_pairs.count({g.scan(), g.id(a), g.id(b)}) ||
             (o.exclude_reversed && o.excluded_pairs.count({g.scan(), g.id(b), g.id(a)}))))
          continue;
        auto& walks = q.walks[s];
        uint64_t key = hash_combine(start_hash, id_hash[size_t(b)]);
        q.per_scan[s].push_back({key, unit_double(key), int32_t(s), a, b, uint32_t(walks.size()), h, d});
        ap.path(a, b, &w);
        walks.insert(walks.end(), w.begin(), w.end());
      }
    }
    if (sort_each) std::sort(q.per_scan[s].begin(), q.per_scan[s].end());
  });
  return q;
}

// --num-paths beyond the pairs there are to draw from (after the histogram's bins, if any).
void check_enough(const SampleOptions& o, size_t available) {
  if (o.num_paths > int64_t(available))
    throw InputError("", "options",
                     "asked for " + std::to_string(o.num_paths) + " paths but only " + std::to_string(available) +
                         " (start, goal) pairs meet the constraints" +
                         (o.target_histogram.empty() ? "" : " and fall in the reference histogram's bins"));
}

// The first num_paths pairs of the scans' sorted runs, merged: what sorting all pairs and keeping
// that many gives.
std::vector<Pair> merge_sorted_runs(const std::vector<std::vector<Pair>>& per_scan, int64_t num_paths) {
  using Head = std::pair<const Pair*, const Pair*>;  // the run's next pair, its end
  auto later = [](const Head& x, const Head& y) { return *y.first < *x.first; };
  std::priority_queue<Head, std::vector<Head>, decltype(later)> heads(later);
  for (auto& v : per_scan)
    if (!v.empty()) heads.push({v.data(), v.data() + v.size()});
  std::vector<Pair> pairs;
  pairs.reserve(size_t(num_paths));
  while (int64_t(pairs.size()) < num_paths) {
    Head h = heads.top();
    heads.pop();
    pairs.push_back(*h.first);
    if (++h.first != h.second) heads.push(h);
  }
  return pairs;
}

// Re-ranks the pairs to follow the target histogram: weight = target fraction / population
// fraction of the pair's bin (Efraimidis-Spirakis keys); a bin the target lacks gets weight 0 and
// its pairs are dropped.
void weight_by_histogram(std::vector<Pair>& pairs, const SampleOptions& o) {
  std::map<std::pair<int, int>, int64_t> population;
  for (auto& p : pairs) ++population[histogram_bin(p.hops, p.distance)];
  std::vector<Pair> kept;
  for (auto& p : pairs) {
    auto bin = histogram_bin(p.hops, p.distance);
    auto it = o.target_histogram.find(bin);
    if (it == o.target_histogram.end() || it->second <= 0) continue;
    double weight = it->second * double(pairs.size()) / double(population[bin]);
    p.rank = -std::log1p(-p.rank) / weight;  // -log(1 - u) / w, u in [0, 1)
    kept.push_back(p);
  }
  pairs.swap(kept);
}

// This process's slice [lo, hi) of the selected pairs as paths: the walk offsets first (a prefix
// sum of the walks' lengths), then every path and walk filled in place, blocks of paths on the
// threads.
void fill_paths(const std::vector<Pair>& pairs, const std::vector<std::vector<int32_t>>& walks, int64_t lo, int64_t hi,
                const SampleOptions& o, SampleResult& result) {
  const size_t count = size_t(hi - lo);
  result.walk_offsets.resize(count + 1);
  result.walk_offsets[0] = 0;
  for (size_t i = 0; i < count; ++i)
    result.walk_offsets[i + 1] = result.walk_offsets[i] + size_t(pairs[size_t(lo) + i].hops) + 1;
  result.paths.resize(count);
  result.walk_nodes.resize(result.walk_offsets[count]);
  constexpr size_t kBlock = 8192;
  parallel_for((count + kBlock - 1) / kBlock, o.threads, [&](size_t b) {
    for (size_t i = b * kBlock; i < std::min(count, (b + 1) * kBlock); ++i) {
      const Pair& p = pairs[size_t(lo) + i];
      double heading = o.fixed_heading ? *o.fixed_heading : round_to(2 * kPi * unit_double(splitmix64(p.key)), 1000);
      if (heading >= 2 * kPi) heading = 0;
      result.paths[i] = {p.scan, p.start, p.goal, o.path_id_base + lo + int64_t(i), round_to(p.distance, 100), heading};
      const int32_t* w = walks[size_t(p.scan)].data() + p.walk;
      std::copy(w, w + p.hops + 1, result.walk_nodes.begin() + long(result.walk_offsets[i]));
    }
  });
}

}  // namespace

SampleResult sample_paths(const std::vector<HouseGraph>& graphs, const SampleOptions& o) {
  check_sample_options(o);
  SampleResult result;
  // Selecting by rank without a target histogram, each scan's pairs are sorted on the scan's
  // thread and the sorted runs merged, instead of one sort of all pairs after the parallel part.
  const bool merge_sorted_scans = !o.enumerate_all && o.target_histogram.empty();
  QualifyingPairs q = qualifying_pairs(graphs, o, merge_sorted_scans);
  size_t qualifying = 0;
  for (auto& v : q.per_scan) qualifying += v.size();
  result.qualifying_pairs = int64_t(qualifying);

  std::vector<Pair> pairs;
  if (merge_sorted_scans) {
    check_enough(o, qualifying);
    pairs = merge_sorted_runs(q.per_scan, o.num_paths);
  } else {
    pairs.reserve(qualifying);
    for (auto& v : q.per_scan) pairs.insert(pairs.end(), v.begin(), v.end());
  }
  q.per_scan.clear();
  if (!o.target_histogram.empty()) weight_by_histogram(pairs, o);
  if (!o.enumerate_all && !merge_sorted_scans) {
    check_enough(o, pairs.size());
    auto nth = pairs.begin() + o.num_paths;
    std::nth_element(pairs.begin(), nth, pairs.end());
    pairs.resize(size_t(o.num_paths));
    std::sort(pairs.begin(), pairs.end());
  }
  if (pairs.empty()) throw InputError("", "options", "no (start, goal) pair meets the constraints");
  result.selected = int64_t(pairs.size());

  const int64_t n = result.selected;
  fill_paths(pairs, q.walks, n * o.shard / o.num_shards, n * (o.shard + 1) / o.num_shards, o, result);
  return result;
}

std::vector<R2RPath> SampleResult::to_r2r(const std::vector<HouseGraph>& graphs) const {
  std::vector<R2RPath> out(paths.size());
  for (size_t i = 0; i < paths.size(); ++i) {
    const SampledPath& p = paths[i];
    const HouseGraph& g = graphs[size_t(p.scan)];
    R2RPath& r = out[i];
    r.scan = g.scan();
    r.path_id = p.path_id;
    for (int32_t v : walk(i)) r.path.push_back(g.id(v));
    r.distance = p.distance;
    r.heading = p.heading;
  }
  return out;
}

void SampleResult::stream_json(const std::vector<HouseGraph>& graphs, int threads,
                               const std::function<void(std::string_view)>& sink) const {
  // Blocks of records are formatted in parallel into buffers that are reused (fresh memory for
  // all ~55 MB of a PREVALENT-size file would cost more in page faults than the formatting
  // itself) and written in order while the next blocks are formatted.
  constexpr size_t kBlock = 2048;
  const size_t blocks = (paths.size() + kBlock - 1) / kBlock;
  const std::vector<std::string> no_instructions;
  // Every viewpoint id quoted once (a few thousand), copied into the records (~1.3M ids).
  std::vector<std::vector<std::string>> quoted_ids(graphs.size());
  std::vector<char> used(graphs.size(), 0);
  for (const SampledPath& p : paths) used[size_t(p.scan)] = 1;
  for (size_t s = 0; s < graphs.size(); ++s) {
    if (!used[s]) continue;
    quoted_ids[s].resize(size_t(graphs[s].size()));
    for (int v = 0; v < graphs[s].size(); ++v) append_json_string(quoted_ids[s][size_t(v)], graphs[s].id(v));
  }
  sink(kR2RFileStart);
  ordered_pipeline(
      blocks, threads,
      [&](size_t b, std::string& out) {
        for (size_t i = b * kBlock; i < std::min(paths.size(), (b + 1) * kBlock); ++i) {
          const SampledPath& p = paths[i];
          const HouseGraph& g = graphs[size_t(p.scan)];
          std::span<const int32_t> w = walk(i);
          out += r2r_separator(i);
          append_r2r_record(out, p.distance, g.scan(), p.path_id, w.size(),
                            [&](size_t k) { return JsonText{quoted_ids[size_t(p.scan)][size_t(w[k])]}; }, p.heading,
                            no_instructions);
        }
      },
      [&](size_t, const std::string& block) { sink(block); });
  sink(kR2RFileEnd);
}

std::string SampleResult::to_json(const std::vector<HouseGraph>& graphs, int threads) const {
  std::string out;
  stream_json(graphs, threads, [&](std::string_view piece) { out += piece; });
  return out;
}

void SampleResult::write_json(const std::string& file, const std::vector<HouseGraph>& graphs, int threads) const {
  AtomicFile out(file);
  stream_json(graphs, threads, [&](std::string_view piece) { out.write(piece); });
  out.commit();
}

std::map<std::pair<int, int>, double> reference_histogram(const std::vector<R2RPath>& paths) {
  std::map<std::pair<int, int>, double> h;
  for (auto& p : paths) h[histogram_bin(int(p.path.size()) - 1, p.distance)] += 1.0 / double(paths.size());
  return h;
}

void add_excluded_pairs(const std::string& file, const std::vector<HouseGraph>& graphs,
                        std::set<std::tuple<std::string, std::string, std::string>>* pairs) {
  std::map<std::string, const HouseGraph*> by_scan;
  for (auto& g : graphs) by_scan[g.scan()] = &g;
  auto records = read_r2r(file);
  for (size_t i = 0; i < records.size(); ++i) {
    const R2RPath& r = records[i];
    auto it = by_scan.find(r.scan);
    if (it == by_scan.end()) continue;
    for (size_t k = 0; k < r.path.size(); ++k)
      if (it->second->index(r.path[k]) < 0)
        throw InputError(file, "record " + std::to_string(i) + " (path_id " + std::to_string(r.path_id) + ")",
                         "viewpoint '" + r.path[k] + "' (path[" + std::to_string(k) + "]) is not in scan " + r.scan);
    pairs->insert({r.scan, r.path.front(), r.path.back()});
  }
}

std::string path_statistics(const std::vector<R2RPath>& paths, const std::vector<R2RPath>* ref,
                            const std::string& ref_name) {
  auto histograms = [](const std::vector<R2RPath>& ps, std::map<int, int64_t>* edges, std::map<int, int64_t>* dist,
                       double* mean_edges, double* mean_dist) {
    double se = 0, sd = 0;
    for (auto& p : ps) {
      int e = int(p.path.size()) - 1;
      ++(*edges)[e];
      ++(*dist)[std::min(int(std::floor(p.distance)), 30)];
      se += e;
      sd += p.distance;
    }
    *mean_edges = ps.empty() ? 0 : se / double(ps.size());
    *mean_dist = ps.empty() ? 0 : sd / double(ps.size());
  };
  std::map<int, int64_t> e1, d1, e2, d2;
  double me1, md1, me2 = 0, md2 = 0;
  histograms(paths, &e1, &d1, &me1, &md1);
  if (ref) histograms(*ref, &e2, &d2, &me2, &md2);
  std::string out;
  char line[256];
  auto pct = [](int64_t k, size_t n) { return n ? 100.0 * double(k) / double(n) : 0.0; };
  auto table = [&](const char* title, std::map<int, int64_t>& a, std::map<int, int64_t>& b, bool metres) {
    std::snprintf(line, sizeof line, "%-12s %10s %7s", title, "sampled", "%");
    out += line;
    if (ref) { std::snprintf(line, sizeof line, " %10s %7s", ref_name.substr(0, 10).c_str(), "%"); out += line; }
    out += "\n";
    std::set<int> keys;
    for (auto& kv : a) keys.insert(kv.first);
    for (auto& kv : b) keys.insert(kv.first);
    for (int k : keys) {
      char label[32];
      if (metres) std::snprintf(label, sizeof label, k >= 30 ? "%d+ m" : "%d-%d m", k, k + 1);
      else std::snprintf(label, sizeof label, "%d", k);
      std::snprintf(line, sizeof line, "%-12s %10lld %6.1f%%", label, (long long)a[k], pct(a[k], paths.size()));
      out += line;
      if (ref) { std::snprintf(line, sizeof line, " %10lld %6.1f%%", (long long)b[k], pct(b[k], ref->size())); out += line; }
      out += "\n";
    }
  };
  table("edges", e1, e2, false);
  table("distance", d1, d2, true);
  std::snprintf(line, sizeof line, "%-12s %10zu %7s", "paths", paths.size(), "");
  out += line;
  if (ref) { std::snprintf(line, sizeof line, " %10zu", ref->size()); out += line; }
  out += "\n";
  std::snprintf(line, sizeof line, "%-12s %10.2f %7s", "mean edges", me1, "");
  out += line;
  if (ref) { std::snprintf(line, sizeof line, " %10.2f", me2); out += line; }
  out += "\n";
  std::snprintf(line, sizeof line, "%-12s %10.2f %7s", "mean metres", md1, "");
  out += line;
  if (ref) { std::snprintf(line, sizeof line, " %10.2f", md2); out += line; }
  return out + "\n";
}

}  // namespace navforge
