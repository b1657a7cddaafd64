#include "navforge/pipeline/triplets.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "navforge/features/feature_store.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/dataset.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/sharded_output.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/version.h"
#include "navforge/sampler/geometry.h"

#include "navforge/corpus/columns.h"

namespace fs = std::filesystem;

namespace navforge {

namespace {
std::string triplet_shard_name(size_t index) { return numbered_shard_name("triplets", index); }
}  // namespace

// ---- make-triplets ---------------------------------------------------------------------------

namespace {

struct MergedPath {
  R2RPath path;
  std::string file, record;  // where it was first given, for errors
};

// Offenders of one kind of problem, listed in the error with the first few named.
class Offenders {
 public:
  explicit Offenders(int max_listed) : max_(max_listed) {}
  void add(const std::string& file, const std::string& record, const std::string& what) {
    if (file_.empty()) file_ = file;
    if (int(listed_.size()) < max_) listed_.push_back(format_error(file, record, what));
    ++count_;
  }
  void throw_if_any() const {
    if (!count_) return;
    std::string msg = std::to_string(count_) + " path(s) cannot be made into triplets";
    if (count_ > listed_.size()) msg += " (first " + std::to_string(listed_.size()) + " listed)";
    msg += ":";
    for (auto& l : listed_) msg += "\n  " + l;
    throw InputError(file_, "", msg);
  }

 private:
  int max_;
  size_t count_ = 0;
  std::string file_;
  std::vector<std::string> listed_;
};

std::vector<MergedPath> merge_instruction_files(const std::vector<std::string>& files, bool unique, int64_t* dropped) {
  std::vector<MergedPath> merged;
  std::unordered_map<int64_t, size_t> by_id;
  std::vector<std::unordered_set<std::string>> seen;
  for (const std::string& file : files) {
    std::vector<R2RPath> paths = read_r2r(file);
    for (size_t i = 0; i < paths.size(); ++i) {
      R2RPath& p = paths[i];
      const std::string record = "record " + std::to_string(i) + " (path_id " + std::to_string(p.path_id) + ")";
      auto [it, fresh] = by_id.emplace(p.path_id, merged.size());
      if (fresh) {
        merged.push_back({std::move(p), file, record});
        seen.emplace_back();
        auto& m = merged.back().path;
        if (unique) {
          std::vector<std::string> kept;
          for (auto& s : m.instructions)
            if (seen.back().insert(s).second) kept.push_back(std::move(s));
            else ++*dropped;
          m.instructions = std::move(kept);
        }
        continue;
      }
      MergedPath& m = merged[it->second];
      if (m.path.scan != p.scan || m.path.path != p.path)
        throw InputError(file, record, "path_id " + std::to_string(p.path_id) + " was given with another scan or path by " +
                                           m.file + " " + m.record);
      for (auto& s : p.instructions) {
        if (unique && !seen[it->second].insert(s).second) {
          ++*dropped;
          continue;
        }
        m.path.instructions.push_back(std::move(s));
      }
    }
  }
  return merged;
}

}  // namespace

namespace {

// The scans the paths name and, per scan, what every path there needs: its graph, its shortest
// paths (unless the recorded walks are used), each viewpoint's candidate views and feature row.
struct ScanTables {
  std::vector<std::string> scans;  // sorted
  std::map<std::string, size_t> index;
  std::vector<HouseGraph> graphs;
  std::vector<AllPairs> all_pairs;
  std::vector<std::vector<std::vector<CandidateView>>> views;
  std::vector<std::vector<int32_t>> feature_row;
  int max_candidates = 0;  // K: the most navigable neighbours any viewpoint has
};

ScanTables scan_tables(const std::vector<MergedPath>& paths, const std::string& connectivity_dir,
                       const FeatureStore& store, const TripletOptions& o) {
  // An unknown scan is an offender, not a missing file.
  Offenders offenders(o.max_listed);
  std::set<std::string> scan_set;
  for (auto& m : paths) {
    if (fs::exists(connectivity_file(connectivity_dir, m.path.scan))) scan_set.insert(m.path.scan);
    else offenders.add(m.file, m.record, "unknown scan '" + m.path.scan + "' (no " +
                                              connectivity_file(connectivity_dir, m.path.scan) + ")");
  }
  offenders.throw_if_any();
  ScanTables t;
  t.scans.assign(scan_set.begin(), scan_set.end());
  t.graphs = load_graphs(connectivity_dir, t.scans, o.threads);
  for (size_t s = 0; s < t.scans.size(); ++s) t.index[t.scans[s]] = s;
  t.all_pairs.resize(o.recorded_path ? 0 : t.graphs.size());
  t.views.resize(t.graphs.size());
  t.feature_row.resize(t.graphs.size());
  parallel_for(t.graphs.size(), o.threads, [&](size_t s) {
    const HouseGraph& g = t.graphs[s];
    if (!o.recorded_path) t.all_pairs[s].compute(g);
    t.views[s].resize(size_t(g.size()));
    t.feature_row[s].resize(size_t(g.size()));
    for (int v = 0; v < g.size(); ++v) {
      if (g.included(v)) t.views[s][size_t(v)] = candidate_views(g, v);
      t.feature_row[s][size_t(v)] = int32_t(store.find(feature_key(g.scan(), g.id(v))));
    }
  });
  for (auto& g : t.graphs)
    for (int v = 0; v < g.size(); ++v)
      if (g.included(v)) t.max_candidates = std::max(t.max_candidates, int(g.neighbours(v).size()));
  return t;
}

// Every path's walk (viewpoint indices), in parallel; problems are collected per path and reported
// in order. The walks fix every instruction's triplet rows, so each process knows which paths its
// shards need.
std::vector<std::vector<int>> path_walks(const std::vector<MergedPath>& paths, const ScanTables& t,
                                         const TripletOptions& o) {
  std::vector<std::vector<int>> walks(paths.size());
  std::vector<std::string> problem(paths.size());
  parallel_for(paths.size(), o.threads, [&](size_t i) {
    const R2RPath& p = paths[i].path;
    const size_t s = t.index.at(p.scan);
    const HouseGraph& g = t.graphs[s];
    std::vector<int> walk;
    for (auto& vp : p.path) {
      const int v = g.index(vp);
      if (v < 0 || !g.included(v)) {
        problem[i] = "viewpoint '" + vp + "' is " + (v < 0 ? "not in" : "excluded from") + " scan " + p.scan;
        return;
      }
      walk.push_back(v);
    }
    if (!o.recorded_path) {
      if (!t.all_pairs[s].reachable(walk.front(), walk.back())) {
        problem[i] = "start " + p.path.front() + " and goal " + p.path.back() + " are not connected in scan " + p.scan;
        return;
      }
      walk = t.all_pairs[s].path(walk.front(), walk.back());
    }
    for (size_t k = 0; k + 1 < walk.size(); ++k) {
      const auto nb = g.neighbours(walk[k]);
      if (std::none_of(nb.begin(), nb.end(), [&](const auto& e) { return e.to == walk[k + 1]; })) {
        problem[i] = "consecutive viewpoints of the path are not neighbours";
        return;
      }
    }
    walks[i] = std::move(walk);
  });
  Offenders offenders(o.max_listed);
  for (size_t i = 0; i < paths.size(); ++i)
    if (!problem[i].empty()) offenders.add(paths[i].file, paths[i].record, problem[i]);
  offenders.throw_if_any();
  return walks;
}

// The instruction table: one row per instruction, its triplets consecutive; (*path_of)[row] is
// the row's path.
InstructionRows instruction_rows(const std::vector<MergedPath>& paths, const std::vector<std::vector<int>>& walks,
                                 const ScanTables& t, const FeatureStore& store, std::vector<int32_t>* path_of) {
  InstructionRows rows;
  rows.scans = t.scans;
  rows.keys = store.keys();
  int64_t next = 0;
  for (size_t i = 0; i < paths.size(); ++i) {
    const R2RPath& p = paths[i].path;
    for (size_t j = 0; j < p.instructions.size(); ++j) {
      rows.path_id.push_back(p.path_id);
      rows.number.push_back(int32_t(j));
      rows.scan_index.push_back(int32_t(t.index.at(p.scan)));
      rows.heading.push_back(p.heading);
      rows.distance.push_back(p.distance);
      rows.first_triplet.push_back(next);
      rows.num_steps.push_back(int32_t(walks[i].size()));
      rows.text += p.instructions[j];
      rows.text_offsets.push_back(int64_t(rows.text.size()));
      path_of->push_back(int32_t(i));
      next += int64_t(walks[i].size());
    }
  }
  return rows;
}

// The agent's steps along the walks of the paths marked `needed` (those this process's shards
// hold), in parallel: one record per step, the candidates in PREVALENT's order.
std::vector<std::vector<StepRecord>> step_records(const std::vector<MergedPath>& paths,
                                                  const std::vector<std::vector<int>>& walks,
                                                  const std::vector<char>& needed, const ScanTables& t,
                                                  const std::string& feature_store, const TripletOptions& o) {
  std::vector<size_t> needed_paths;
  for (size_t i = 0; i < paths.size(); ++i)
    if (needed[i]) needed_paths.push_back(i);
  std::vector<std::vector<StepRecord>> steps(paths.size());
  std::vector<std::string> problem(paths.size());
  parallel_for(needed_paths.size(), o.threads, [&](size_t k) {
    const size_t i = needed_paths[k];
    const R2RPath& p = paths[i].path;
    const size_t s = t.index.at(p.scan);
    const HouseGraph& g = t.graphs[s];
    std::vector<std::vector<ActionCandidate>> cands;
    const std::vector<StepAction> actions = trajectory_actions(
        g, walks[i], p.heading, o.agent,
        [&](int v) -> const std::vector<CandidateView>& { return t.views[s][size_t(v)]; }, &cands);
    if (actions.size() != walks[i].size()) {
      problem[i] = "consecutive viewpoints of the path are not neighbours";
      return;
    }
    for (size_t n = 0; n < actions.size(); ++n) {
      const StepAction& a = actions[n];
      StepRecord r;
      r.step = int16_t(n);
      r.num_steps = int16_t(actions.size());
      r.feature_index = t.feature_row[s][size_t(a.viewpoint)];
      r.heading = float(a.heading);
      r.elevation = float(a.elevation);
      r.view_index = int8_t(a.view_index);
      r.teacher_action = int16_t(a.action);
      r.teacher_view = int8_t(a.action_view);
      r.teacher_rel_heading = float(a.rel_heading);
      r.teacher_rel_elevation = float(a.rel_elevation);
      if (r.feature_index < 0) {
        problem[i] = "viewpoint " + feature_key(p.scan, g.id(a.viewpoint)) + " has no features in " + feature_store;
        return;
      }
      for (const ActionCandidate& c : cands[n]) {
        const int32_t row = t.feature_row[s][size_t(c.viewpoint)];
        if (row < 0) {
          problem[i] = "neighbour " + feature_key(p.scan, g.id(c.viewpoint)) + " has no features in " + feature_store;
          return;
        }
        r.cand_feature_index.push_back(row);
        r.cand_view_index.push_back(int8_t(c.view_index));
        r.cand_rel_heading.push_back(float(c.rel_heading));
        r.cand_rel_elevation.push_back(float(c.rel_elevation));
      }
      r.num_candidates = int16_t(cands[n].size());
      steps[i].push_back(std::move(r));
    }
  });
  Offenders offenders(o.max_listed);
  for (size_t i = 0; i < paths.size(); ++i)
    if (!problem[i].empty()) offenders.add(paths[i].file, paths[i].record, problem[i]);
  offenders.throw_if_any();
  return steps;
}

}  // namespace

TripletStats make_triplets(const std::vector<std::string>& instruction_files, const std::string& connectivity_dir,
                           const std::string& feature_store, const std::string& out_dir, const TripletOptions& o,
                           Provenance provenance) {
  if (instruction_files.empty()) throw InputError("", "", "no instruction files given");
  if (o.per_shard < 1) throw OptionError("per_shard", "must be at least 1");
  if (fs::exists(out_dir)) throw InputError(out_dir, "", "output folder exists already");
  TripletStats stats;
  const std::vector<MergedPath> paths = merge_instruction_files(instruction_files, o.unique, &stats.duplicates_dropped);
  const FeatureStore store(feature_store);
  const ScanTables tables = scan_tables(paths, connectivity_dir, store, o);
  const int K = tables.max_candidates;
  const std::vector<std::vector<int>> walks = path_walks(paths, tables, o);
  std::vector<int32_t> path_of;  // instruction row -> merged path
  const InstructionRows rows = instruction_rows(paths, walks, tables, store, &path_of);
  const std::vector<std::string>& scans = tables.scans;
  stats.max_candidates = K;
  stats.paths = int64_t(paths.size());
  stats.instructions = int64_t(path_of.size());
  stats.triplets = rows.first_triplet.empty() ? 0 : rows.first_triplet.back() + rows.num_steps.back();

  // The output, possibly shared with other processes of the same run (PartialDataset).
  Manifest m;
  m.schema = kTripletSchema;
  m.schema_version = kTripletSchemaVersion;
  m.provenance = std::move(provenance);
  if (m.provenance.version.empty()) m.provenance.version = NAVFORGE_VERSION;
  for (auto& f : instruction_files) m.provenance.inputs.push_back(describe_input(f));
  m.provenance.inputs.push_back(describe_input(manifest_path(feature_store)));
  for (auto& s : scans) m.provenance.inputs.push_back(describe_input(connectivity_file(connectivity_dir, s)));
  const std::string run = run_digest(m.provenance);
  const int64_t num_shards = std::max<int64_t>(1, (stats.triplets + o.per_shard - 1) / o.per_shard);
  auto records_in = [&](size_t s) { return std::min(o.per_shard, stats.triplets - int64_t(s) * o.per_shard); };
  ShardedOutput out(out_dir, run, o.shard, o.num_shards, size_t(num_shards), triplet_shard_name);
  const std::vector<size_t>& todo = out.todo();
  stats.shards_reused = out.reused();
  auto instructions_of = [&](size_t s, const std::function<void(size_t ins)>& f) {
    const int64_t begin = int64_t(s) * o.per_shard, n = records_in(s);
    size_t ins = size_t(std::upper_bound(rows.first_triplet.begin(), rows.first_triplet.end(), begin) -
                        rows.first_triplet.begin()) - 1;
    for (; n > 0 && ins < path_of.size() && rows.first_triplet[ins] < begin + n; ++ins) f(ins);
  };

  // The steps of the paths those shards hold.
  std::vector<char> needed(paths.size(), 0);
  for (size_t sh : todo) instructions_of(sh, [&](size_t ins) { needed[size_t(path_of[ins])] = 1; });
  const std::vector<std::vector<StepRecord>> steps = step_records(paths, walks, needed, tables, feature_store, o);

  // This process's shards, filled, written and hashed in parallel, one per thread at a time.
  parallel_for(todo.size(), o.threads, [&](size_t k) {
    const size_t s = todo[k];
    const int64_t begin = int64_t(s) * o.per_shard, n = records_in(s);
    TripletColumns cols(n, K);
    instructions_of(s, [&](size_t ins) {
      const auto& st = steps[size_t(path_of[ins])];
      for (size_t t = 0; t < st.size(); ++t) {
        const int64_t row = rows.first_triplet[ins] + int64_t(t) - begin;
        if (row < 0 || row >= n) continue;
        cols.set(row, st[t]);
        cols.instruction[size_t(row)] = int32_t(ins);  // a path's steps are shared by its instructions
      }
    });
    out.write_shard(s, n, [&](const std::string& path) {
      ShardWriter w;
      cols.add_to(w);
      w.set_metadata("schema", kTripletSchema);
      w.set_metadata("schema_version", std::to_string(kTripletSchemaVersion));
      w.set_metadata("max_candidates", std::to_string(K));
      w.set_metadata("run", run);
      w.write(path);
    });
  });
  stats.shards_written = int64_t(todo.size());

  // Whoever finds every shard present (rank 0 under MPI) writes the table and the manifest.
  if (!o.finish) return stats;
  stats.complete = out.finish(o.threads, [&](size_t s, const std::string&) { return records_in(s); },
                              [&](const std::string& tmp, const std::vector<ShardEntry>& entries) {
    write_instruction_table((fs::path(tmp) / "instructions.safetensors").string(), rows, kTripletSchema);
    m.shards = entries;
    const ShardEntry table = describe_shard(tmp, "instructions.safetensors", stats.instructions);
    m.extra["max_candidates"] = K;
    m.extra["trajectory"] = o.recorded_path ? "recorded" : "shortest";
    m.extra["agent"] = agent_model_name(o.agent);
    m.extra["paths"] = stats.paths;
    m.extra["instructions"] = stats.instructions;
    m.extra["instruction_table"] = {{"file", table.file}, {"bytes", table.bytes}, {"sha256", table.sha256}};
    m.extra["feature_store"] = feature_store;
    m.extra["feature_keys"] = int64_t(store.size());
    write_manifest(tmp, m);
  });
  return stats;
}

}  // namespace navforge
