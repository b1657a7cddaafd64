// bench-nav-env: the navigation environment's steps/s (observe [36, F] + candidates [K, F], the
// teacher's action, step), teacher-forced over R2R-format episodes in batches; the C++ side of
// benchmarks/bench_nav_env.py, which runs the same episodes through an EnvDrop-style Python peer.
//
//   bench-nav-env --connectivity DIR --episodes R2R.json --features STORE [--batch 64] [--rounds 3]
//   bench-nav-env --connectivity DIR --episodes R2R.json --make-store STORE --dim 512   (random F32 features)
#include <chrono>
#include <cstdio>
#include <random>

#include "navforge/common/tool.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/r2r.h"
#include "navforge/nav/env.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Navigation environment steps/s.", "bench-nav-env"};
  std::string conn, episodes_file, store_dir, make_store;
  int batch = 64, rounds = 3, dim = 512;
  app.add_option("--connectivity", conn)->required();
  app.add_option("--episodes", episodes_file)->required();
  app.add_option("--features", store_dir);
  app.add_option("--make-store", make_store);
  app.add_option("--dim", dim);
  app.add_option("--batch", batch);
  app.add_option("--rounds", rounds);
  return tool_main(app, argc, argv, [&] {
    const std::vector<R2RPath> paths = read_r2r(episodes_file);
    std::vector<std::string> scans;
    for (auto& p : paths)
      if (std::find(scans.begin(), scans.end(), p.scan) == scans.end()) scans.push_back(p.scan);
    std::sort(scans.begin(), scans.end());
    if (!make_store.empty()) {
      FeatureStoreInfo info;
      info.dim = dim;
      FeatureStoreWriter w(make_store, info, 256);
      std::mt19937 rng(1);
      std::normal_distribution<float> n;
      std::vector<float> f(size_t(36) * size_t(dim));
      for (auto& s : scans)
        for (auto& v : read_connectivity(connectivity_file(conn, s), s).viewpoints) {
          if (!v.included) continue;
          for (auto& x : f) x = n(rng);
          w.add(s, v.image_id, f.data());
        }
      w.finish({});
      return;
    }
    const FeatureStore store(store_dir);
    NavEnv env(conn, scans, &store);
    std::vector<NavEpisode> all;
    for (auto& p : paths) all.push_back({p.scan, p.path.front(), p.path.back(), p.heading});
    const size_t F = size_t(env.feature_dim()), K = size_t(env.max_candidates());
    std::vector<float> views(size_t(batch) * 36 * F), cands(size_t(batch) * K * F);
    std::vector<int> actions;
    double best = 0;
    int64_t steps = 0;
    double checksum = 0;
    for (int r = 0; r < rounds; ++r) {
      steps = 0;
      const auto t0 = std::chrono::steady_clock::now();
      for (size_t first = 0; first < all.size(); first += size_t(batch)) {
        std::vector<NavEpisode> part(all.begin() + long(first), all.begin() + long(std::min(all.size(), first + size_t(batch))));
        env.reset(part);
        actions.assign(part.size(), 0);
        while (!env.all_done()) {
          for (size_t b = 0; b < part.size(); ++b) {
            if (env.done(b)) continue;
            env.observe(b, &views[b * 36 * F], &cands[b * K * F]);
            checksum += views[b * 36 * F] + cands[b * K * F];
            actions[b] = env.teacher_action(b);
            ++steps;
          }
          env.step(actions);
        }
      }
      best = std::max(best, double(steps) / std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    std::printf("bench-nav-env: %zu episodes, batch %d, F = %zu, K = %zu: %.0f steps/s (checksum %.3f)\n", all.size(), batch,
                F, K, best, checksum);
  });
}
