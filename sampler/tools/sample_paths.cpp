// sample-paths: R2R-style shortest-path trajectories on house graphs.
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/dist/dist.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/sampler/sampling.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Sample R2R-style shortest-path trajectories on house graphs (Matterport connectivity JSON).\n"
               "Output: an R2R-format JSON file with empty instructions.",
               "sample-paths"};
  std::string conn_dir, output, scans_csv, scans_file, exclude_csv, exclude_file, stats_ref, heading = "random";
  std::vector<std::string> exclude_pairs;
  bool stats = false;
  SampleOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  add_connectivity_option(app, &conn_dir);
  app.add_option("-o,--output", output, "output R2R JSON")->required();
  app.add_option("--scans", scans_csv, "comma-separated scans (default: all of the folder, scans.txt if present)");
  app.add_option("--scans-file", scans_file, "file of scan ids, one per line (a split)");
  app.add_option("--exclude-scans", exclude_csv, "comma-separated scans to leave out");
  app.add_option("--exclude-scans-file", exclude_file, "file of scan ids to leave out");
  app.add_option("--exclude-pairs", exclude_pairs, "R2R files whose (start, goal) pairs are not sampled");
  app.add_flag("--exclude-reversed", o.exclude_reversed, "with --exclude-pairs, also leave out (goal, start)");
  app.add_option("--min-edges", o.min_edges, "fewest edges on a path")->capture_default_str();
  app.add_option("--max-edges", o.max_edges, "most edges on a path")->capture_default_str();
  app.add_option("--min-distance", o.min_distance, "shortest geodesic distance, metres")->capture_default_str();
  app.add_option("--max-distance", o.max_distance, "longest geodesic distance, metres (default: none)");
  auto* n_opt = app.add_option("-n,--num-paths", o.num_paths, "paths to sample, uniformly without replacement");
  auto* all_opt = app.add_flag("--all", o.enumerate_all, "every qualifying (start, goal) pair instead");
  n_opt->excludes(all_opt);
  std::string match;
  app.add_option("--match", match,
                 "R2R file whose joint (edges, metres) histogram the sample should follow, e.g. R2R_train.json")
      ->excludes(all_opt);
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  app.add_option("--heading", heading, "start heading: 'random' (uniform, 3 decimals) or radians")->capture_default_str();
  app.add_option("--path-id-base", o.path_id_base, "first path_id (R2R's are below 8,000)")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_shard_options(app, &o.shard, &o.num_shards, "the I-th of N contiguous slices of the sample");
  app.add_flag("--stats", stats, "print histograms of edges and distances");
  app.add_option("--stats-reference", stats_ref, "R2R file to show beside them (implies --stats)");

  std::vector<HouseGraph> graphs;
  const auto want_stats = [&] { return stats || !stats_ref.empty(); };
  auto print_stats = [&](const std::vector<R2RPath>& paths) {
    std::vector<R2RPath> ref;
    if (!stats_ref.empty()) ref = read_r2r(stats_ref);
    std::string name = stats_ref.empty() ? "" : stats_ref.substr(stats_ref.find_last_of('/') + 1);
    std::fputs(path_statistics(paths, stats_ref.empty() ? nullptr : &ref, name).c_str(), stdout);
  };
  return stage_main(app, argc, argv, [&](const Ranks& ranks) {
    apply_ranks(ranks, &o.shard, &o.num_shards);
    if (heading != "random") {
      char* end = nullptr;
      double h = std::strtod(heading.c_str(), &end);
      if (end == heading.c_str() || *end || !std::isfinite(h))
        throw InputError("", "--heading", "'" + heading + "' is neither 'random' nor a number of radians");
      o.fixed_heading = h;
    }
    check_sample_options(o);
    const std::vector<std::string> kept = select_scans(conn_dir, scans_csv, scans_file, exclude_csv, exclude_file);

    double t0 = now_seconds();
    graphs = load_graphs(conn_dir, kept, o.threads);
    for (auto& f : exclude_pairs) add_excluded_pairs(f, graphs, &o.excluded_pairs);
    if (!match.empty()) o.target_histogram = reference_histogram(read_r2r(match));
    double t1 = now_seconds();
    SampleResult r = sample_paths(graphs, o);
    double t2 = now_seconds();
    // Under mpirun each rank writes its slice as a part; rank 0 joins them (below).
    const std::string file = ranks.size > 1 ? rank_part(output, ranks) : output;
    r.write_json(file, graphs, o.threads);
    std::fprintf(stderr,
                 "sample-paths: %zu scans, %lld qualifying pairs, %lld selected, %zu written to %s "
                 "(load %.3f s, sample %.3f s, write %.3f s)\n",
                 graphs.size(), (long long)r.qualifying_pairs, (long long)r.selected, r.paths.size(), file.c_str(),
                 t1 - t0, t2 - t1, now_seconds() - t2);
    // Only with --stats: 178,300 paths as R2RPath strings cost as much as writing them did.
    if (ranks.size == 1 && want_stats()) print_stats(r.to_r2r(graphs));
  }, [&](const Ranks& ranks) {
    if (ranks.size == 1) return;
    join_rank_parts(output, ranks);
    std::fprintf(stderr, "sample-paths: rank 0 joined the %d ranks' parts -> %s\n", ranks.size, output.c_str());
    if (want_stats()) print_stats(read_r2r(output));
  });
}
