#include "navforge/featurize/featurize.h"

#include <cstdio>
#include <filesystem>
#include <future>
#include <span>

#include "navforge/features/feature_store.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/sharded_output.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace fs = std::filesystem;

namespace {
struct Job {
  std::string scan, viewpoint;
  std::array<double, 16> pose;
};

// A panorama's 36 views, or why it has none.
struct Rendered {
  std::vector<cv::Mat> views;
  std::string error;
  double seconds = 0;
};

Rendered render_job(const FeaturizeOptions& o, const ViewRenderer& renderer, const Job& j) {
  Rendered r;
  const double t0 = now_seconds();
  try {
    Skybox sky = load_skybox(skybox_dir(o.images_dir, j.scan), j.viewpoint, o.layout);
    r.views = renderer.render_views(sky, j.pose, o.threads);
  } catch (const InputError& e) {
    if (!o.skip_missing) throw;
    r.error = e.what();
  }
  r.seconds = now_seconds() - t0;
  return r;
}

// Store shard c from its viewpoints: each panorama rendered to 36 views (the next one decoded and
// rendered while the CNN runs on this one) and featurized; a missing panorama under
// --skip-missing is listed in the shard's "skipped" metadata. Returns the viewpoints kept.
size_t make_feature_shard(ShardedOutput& out, size_t c, std::span<const Job> jobs, const FeaturizeOptions& o,
                          const ViewRenderer& renderer, Backbone& net, const FeatureStoreInfo& info,
                          FeaturizeReport& rep) {
  std::vector<float> features(size_t(kNumViews) * size_t(info.dim)), logits(size_t(kNumViews) * size_t(info.logits));
  FeatureShardBuffer data(info, jobs.size());
  std::vector<std::string> keys;
  nlohmann::ordered_json skipped = nlohmann::ordered_json::array();
  std::future<Rendered> next = std::async(std::launch::async, render_job, std::cref(o), std::cref(renderer),
                                          std::cref(jobs[0]));
  for (size_t i = 0; i < jobs.size(); ++i) {
    Rendered r = next.get();
    if (i + 1 < jobs.size())
      next = std::async(std::launch::async, render_job, std::cref(o), std::cref(renderer), std::cref(jobs[i + 1]));
    rep.render_seconds += r.seconds;
    const std::string key = feature_key(jobs[i].scan, jobs[i].viewpoint);
    if (!r.error.empty()) {
      skipped.push_back({{"key", key}, {"reason", r.error}});
      ++rep.skipped;
      continue;
    }
    const double tc = now_seconds();
    float* keep_logits = info.logits > 0 ? logits.data() : nullptr;
    net.extract(r.views, features.data(), keep_logits);
    rep.cnn_seconds += now_seconds() - tc;
    data.add(features.data(), keep_logits);
    keys.push_back(key);
    ++rep.computed;
  }
  // Written only now: bad input met before the first shard leaves nothing behind.
  out.write_shard(c, int64_t(keys.size()), [&](const std::string& path) {
    write_feature_shard(path, info, keys, data, {{"run", out.run()}, {"skipped", skipped.dump()}});
  });
  ++rep.shards_written;
  return keys.size();
}
}  // namespace

FeaturizeReport run_featurize(const FeaturizeOptions& o, Provenance provenance) {
  const double t_start = now_seconds();
  if (o.per_shard <= 0) throw OptionError("per_shard", "must be positive");
  if (o.num_shards <= 0 || o.shard < 0 || o.shard >= o.num_shards)
    throw OptionError("shard", "need 0 <= shard < num_shards");
  if (o.output.empty()) throw InputError("", "-o", "an output folder is required");

  // The viewpoints, in store order.
  std::vector<Job> jobs;
  for (const std::string& scan : o.scans) {
    if (!valid_scan_id(scan)) throw InputError("", scan, "a scan id must be non-empty and without '_'");
    const std::string file = connectivity_file(o.connectivity_dir, scan);
    provenance.inputs.push_back(describe_input(file));
    Connectivity c = read_connectivity(file, scan);
    for (auto& v : c.viewpoints)
      if (v.included) jobs.push_back({scan, v.image_id, v.pose});
  }
  if (jobs.empty()) throw InputError(o.connectivity_dir, "", "the chosen scans have no included viewpoints");
  provenance.inputs.push_back(describe_input(o.backbone.model));
  if (!o.backbone.config.empty()) provenance.inputs.push_back(describe_input(o.backbone.config));

  // Store shard c holds viewpoints [c * per_shard, (c + 1) * per_shard) of jobs.
  const int num_shards = int((jobs.size() + size_t(o.per_shard) - 1) / size_t(o.per_shard));

  // The shards are built in <output>.partial and tagged with the run's digest (ShardedOutput):
  // a rerun keeps its own, refuses another run's, and a finished store of this run is left as it is.
  ShardedOutput out(o.output, run_digest(provenance, RunDigest::kArgumentsAndInputs), o.shard, o.num_shards,
                    size_t(num_shards), feature_shard_name);
  const std::string& run = out.run();

  FeaturizeReport rep;
  rep.viewpoints = int64_t(jobs.size());
  rep.shards = num_shards;
  rep.shards_reused = int(out.reused());
  if (out.finished()) {
    rep.complete = true;
    rep.shards_reused = rep.shards;
    rep.seconds = now_seconds() - t_start;
    return rep;
  }

  const ViewRenderer renderer(o.view);
  BackboneOptions bo = o.backbone;
  bo.threads = o.threads;
  Backbone net(bo, o.view.width, o.view.height);
  FeatureStoreInfo info;
  info.views = kNumViews;
  info.dim = net.dim();
  info.dtype = o.dtype;
  info.image_w = o.view.width;
  info.image_h = o.view.height;
  info.vfov = o.view.vfov_deg;
  info.model = o.model_name;
  info.logits = net.logits_dim();
  for (size_t c : out.damaged())
    std::fprintf(stderr, "featurize: %s/%s is damaged or incomplete; making it again\n", out.tmp().c_str(),
                 out.name(c).c_str());
  for (size_t c : out.todo()) {
    const double t0 = now_seconds();
    const size_t begin = c * size_t(o.per_shard), end = std::min(jobs.size(), begin + size_t(o.per_shard));
    const size_t kept = make_feature_shard(out, c, {jobs.begin() + ptrdiff_t(begin), jobs.begin() + ptrdiff_t(end)},
                                           o, renderer, net, info, rep);
    const double dt = now_seconds() - t0;
    std::fprintf(stderr, "featurize: %s: %zu viewpoints (%zu views) in %.1f s, %.1f views/s\n",
                 feature_shard_name(c).c_str(), end - begin, kept * kNumViews, dt,
                 double(kept * kNumViews) / std::max(dt, 1e-9));
  }

  // Whoever sees every shard present writes the manifest (the same bytes whoever it is); under
  // MPI, rank 0 once every rank is done.
  if (!o.finish) {
    rep.seconds = now_seconds() - t_start;
    return rep;
  }
  auto records_of = [](size_t, const std::string& path) { return ShardReader(path).tensor("keys").rows(); };
  rep.complete = out.finish(o.threads, records_of, [&](const std::string& tmp, const std::vector<ShardEntry>& entries) {
    nlohmann::ordered_json skipped = nlohmann::ordered_json::array();
    for (const ShardEntry& e : entries) {
      const ShardReader r((fs::path(tmp) / e.file).string());
      for (auto& s : parse_ordered_json_text(r.metadata("skipped"), r.path(), "skipped")) skipped.push_back(s);
    }
    // The run digest goes beside the store's description, so a rerun recognises a finished store.
    write_feature_manifest(tmp, info, entries, provenance, {{"skipped", skipped}, {"run", run}});
  });
  rep.seconds = now_seconds() - t_start;
  return rep;
}

}  // namespace navforge
