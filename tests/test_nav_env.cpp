// The navigation environment: the shortest-path teacher through it is the discretized teacher
// of trajectory_actions on every R2R train path, observations are the store's rows with the
// conventions' orientation features, the episode limit holds, bad actions are named.
#include <random>
#include <set>

#include "navforge/features/feature_store.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/nav/env.h"
#include "test_util.h"

namespace navforge {
namespace {

std::vector<std::string> scans_of_paths(const std::vector<R2RPath>& paths) {
  std::set<std::string> s;
  for (auto& p : paths) s.insert(p.scan);
  return {s.begin(), s.end()};
}

TEST(NavEnv, TeacherIsTheDiscretizedTeacherOnR2RTrain) {
  NAVFORGE_NEED_SHARED();
  const auto train = read_r2r(test::r2r_file("train"));
  NavEnvOptions o;
  o.threads = 2;
  NavEnv env(test::connectivity_dir(), scans_of_paths(train), nullptr, o);
  EXPECT_EQ(env.feature_dim(), 128);
  size_t steps = 0;
  for (size_t first = 0; first < train.size(); first += 64) {
    std::vector<NavEpisode> batch;
    for (size_t i = first; i < std::min(train.size(), first + 64); ++i)
      batch.push_back({train[i].scan, train[i].path.front(), train[i].path.back(), train[i].heading});
    env.reset(batch);
    std::vector<std::vector<StepAction>> want(batch.size());
    for (size_t b = 0; b < batch.size(); ++b) {
      const R2RPath& p = train[first + b];
      want[b] = trajectory_actions(env.graph(b), env.graph(b).walk(p.path, "train", "path"), p.heading);
    }
    for (int t = 0; !env.all_done(); ++t) {
      std::vector<int> actions(batch.size(), 0);
      for (size_t b = 0; b < batch.size(); ++b) {
        if (env.done(b)) continue;
        ASSERT_LT(size_t(t), want[b].size());
        const StepAction& a = want[b][size_t(t)];
        EXPECT_EQ(env.viewpoint(b), a.viewpoint);
        EXPECT_EQ(env.pose(b).view_index, a.view_index);
        EXPECT_EQ(env.pose(b).heading, a.heading);
        actions[b] = env.teacher_action(b);
        EXPECT_EQ(actions[b], a.action) << train[first + b].path_id << " step " << t;
        ++steps;
      }
      env.step(actions);
    }
    for (size_t b = 0; b < batch.size(); ++b) {
      EXPECT_EQ(env.trajectory(b), env.graph(b).walk(train[first + b].path, "train", "path"));
      EXPECT_EQ(env.distance_to_goal(b), 0.0);
    }
  }
  EXPECT_EQ(steps, [&] { size_t n = 0; for (auto& p : train) n += p.path.size(); return n; }());
}

TEST(NavEnv, ObservationsLimitAndBadActions) {
  NAVFORGE_NEED_SHARED();
  const auto val = read_r2r(test::r2r_file("val_seen"));
  const std::string scan = val[0].scan;
  test::TempDir dir;
  FeatureStoreInfo info;
  info.dim = 5;
  const HouseGraph g = HouseGraph::load(test::connectivity_dir(), scan);
  {
    FeatureStoreWriter w(dir.file("store"), info, 64);
    std::mt19937 rng(3);
    std::normal_distribution<float> n;
    std::vector<float> f(36 * 5);
    for (int v = 0; v < g.size(); ++v) {
      if (!g.included(v)) continue;
      for (auto& x : f) x = n(rng);
      w.add(scan, g.id(v), f.data());
    }
    w.finish({});
  }
  const FeatureStore store(dir.file("store"));
  NavEnvOptions o;
  o.max_steps = 3;
  NavEnv env(test::connectivity_dir(), {scan}, &store, o);
  ASSERT_EQ(env.feature_dim(), 133);
  env.reset({{scan, val[0].path.front(), val[0].path.back(), val[0].heading}});
  const size_t F = 133, K = size_t(env.max_candidates());
  std::vector<float> views(36 * F), cands(K * F), row(36 * 5), orient(128);
  for (int t = 0; !env.done(0); ++t) {
    env.observe(0, views.data(), cands.data());
    store.get(feature_key(scan, g.id(env.viewpoint(0))), row.data());
    for (int ix = 0; ix < 36; ++ix) {
      for (int d = 0; d < 5; ++d) EXPECT_EQ(views[ix * F + d], row[ix * 5 + d]);
      orientation_feature(view_heading(ix) - env.pose(0).heading, view_elevation(ix), AngleLayout::kInterleaved, orient.data());
      for (int d = 0; d < 128; ++d) EXPECT_EQ(views[ix * F + 5 + d], orient[d]);
    }
    const int n = env.num_candidates(0);
    ASSERT_GE(n, 1);
    for (int k = 1; k <= n; ++k) {
      const ActionCandidate& c = env.candidate(0, k);
      for (int d = 0; d < 5; ++d) EXPECT_EQ(cands[(k - 1) * F + d], row[c.view_index * 5 + d]);
      orientation_feature(c.rel_heading, c.rel_elevation, AngleLayout::kInterleaved, orient.data());
      for (int d = 0; d < 128; ++d) EXPECT_EQ(cands[(k - 1) * F + 5 + d], orient[d]);
    }
    for (size_t x = size_t(n) * F; x < K * F; ++x) EXPECT_EQ(cands[x], 0.0f);
    EXPECT_THROW(env.step({n + 1}), InputError);
    env.step({1});  // always the first candidate: the limit ends it
    EXPECT_LE(t, 2);
  }
  EXPECT_EQ(env.trajectory(0).size(), 4u);
  EXPECT_THROW(env.reset({{scan, "nope", val[0].path.back(), 0}}), InputError);
  EXPECT_THROW(env.reset({{"noscan", val[0].path.front(), val[0].path.back(), 0}}), InputError);
}

}  // namespace
}  // namespace navforge
