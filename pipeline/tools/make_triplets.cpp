// make-triplets: R2R-format instruction files (human or synthesized, merged per path_id) + house
// graphs + a feature store -> PREVALENT's image-text-action triplets (docs/formats.md,
// navforge.triplets): one per instruction and step of its trajectory.
#include <cstdio>
#include <thread>

#include "navforge/common/agent_option.h"
#include "navforge/common/options.h"
#include "navforge/common/provenance_options.h"
#include "navforge/common/tool.h"
#include "navforge/dist/dist.h"
#include "navforge/pipeline/triplets.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Make image-text-action triplets from instructions, house graphs and a feature store.", "make-triplets"};
  std::vector<std::string> instructions;
  std::string conn, features, out;
  TripletOptions o;
  o.threads = int(std::max(1u, std::thread::hardware_concurrency()));
  ProvenanceOptions recorded(app);
  recorded.add_option("--instructions", instructions, "R2R-format files; records sharing a path_id are merged")
      ->required()->expected(1, -1);
  recorded.record(add_connectivity_option(app, &conn), conn);
  recorded.add_option("--features", features, "feature store folder (its rows are referenced, not copied)")->required();
  app.add_option("-o,--output", out, "output folder (must not exist)")->required();
  app.add_flag("--recorded-path", o.recorded_path, "walk each record's path instead of the shortest start-goal path");
  recorded.derived("trajectory", [&] { return o.recorded_path ? "recorded" : "shortest"; });
  recorded.add_flag("--unique", o.unique, "drop an instruction already given for the same path_id");
  add_agent_option(app, &o.agent);
  recorded.derived("agent", [&] { return agent_model_name(o.agent); });
  recorded.add_option("--per-shard", o.per_shard, "triplets per shard")->capture_default_str();
  app.add_option("--max-listed", o.max_listed, "offending records named in an error")->capture_default_str();
  add_threads_option(app, &o.threads);
  add_shard_options(app, &o.shard, &o.num_shards, "the shards s with s % N == I");
  TripletStats s;
  double t0 = 0;
  auto run = [&](const Ranks& ranks, bool finish) {
    apply_ranks(ranks, &o.shard, &o.num_shards);
    o.finish = finish;
    t0 = now_seconds();
    s = make_triplets(instructions, conn, features, out, o, recorded.provenance());
  };
  auto report = [&] {
    const double dt = now_seconds() - t0;
    print_shard_progress("make-triplets", o.shard, o.num_shards, s.shards_written, s.shards_reused, s.complete);
    std::fprintf(stderr,
                 "make-triplets: %lld paths, %lld instructions (%lld duplicates dropped) -> %lld triplets "
                 "(%.2f per instruction, up to %d candidates) in %.2f s (%.0f triplets/s) -> %s\n",
                 (long long)s.paths, (long long)s.instructions, (long long)s.duplicates_dropped, (long long)s.triplets,
                 s.instructions ? double(s.triplets) / double(s.instructions) : 0.0, s.max_candidates, dt,
                 dt > 0 ? double(s.triplets) / dt : 0.0, out.c_str());
  };
  return sharded_stage_main(app, argc, argv, [&](const Ranks& r, bool finish) {
    run(r, finish);
    report();
  });
}
