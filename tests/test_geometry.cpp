// MatterSim geometry: views, navigable candidates, best views and teacher actions.
#include <cmath>

#include "navforge/formats/connectivity.h"
#include "navforge/formats/r2r.h"
#include "navforge/sampler/geometry.h"
#include "test_util.h"

using namespace navforge;

namespace {
constexpr double kDeg = kPi / 180;

// A star: viewpoint 0 at the origin, neighbours at the given headings (degrees), 2 m away
// horizontally and dz metres up.
HouseGraph star(const std::vector<std::pair<double, double>>& heading_dz) {
  Connectivity c;
  c.scan = "star";
  const size_t n = heading_dz.size() + 1;
  for (size_t i = 0; i < n; ++i) {
    Viewpoint v;
    v.image_id = "v" + std::to_string(i);
    v.pose = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1.5, 0, 0, 0, 1};
    if (i > 0) {
      double h = heading_dz[i - 1].first * kDeg;
      v.pose[3] = 2 * std::sin(h);
      v.pose[7] = 2 * std::cos(h);
      v.pose[11] = 1.5 + heading_dz[i - 1].second;
    }
    v.visible.assign(n, false);
    v.unobstructed.assign(n, false);
    v.unobstructed[0] = i > 0;
    if (i == 0) v.unobstructed.assign(n, true), v.unobstructed[0] = false;
    c.viewpoints.push_back(v);
  }
  return HouseGraph(c);
}
}  // namespace

TEST(Geometry, ViewIndicesFollowMatterSim) {
  EXPECT_DOUBLE_EQ(view_heading(0), 0);
  EXPECT_DOUBLE_EQ(view_elevation(0), -30 * kDeg);
  EXPECT_DOUBLE_EQ(view_heading(11), 330 * kDeg);
  EXPECT_DOUBLE_EQ(view_elevation(12), 0);
  EXPECT_DOUBLE_EQ(view_heading(13), 30 * kDeg);
  EXPECT_DOUBLE_EQ(view_elevation(35), 30 * kDeg);
  for (int ix = 0; ix < kNumViews; ++ix) EXPECT_EQ(nearest_view(view_heading(ix) + 0.2, view_elevation(ix) - 0.2), ix);
  EXPECT_EQ(nearest_view(-10 * kDeg, 0), 12);  // wraps to 350 deg -> step 0
  // Heading from +y, turning right (towards +x) positive.
  EXPECT_NEAR(heading_between({0, 0, 0}, {1, 0, 0}), kPi / 2, 1e-12);
  EXPECT_NEAR(heading_between({0, 0, 0}, {0, -1, 0}), kPi, 1e-12);
  EXPECT_NEAR(heading_between({0, 0, 0}, {-1, 0, 0}), 3 * kPi / 2, 1e-12);
  EXPECT_NEAR(wrap_pi(3 * kPi / 2), -kPi / 2, 1e-12);
}

TEST(Geometry, NavigableLocationsUseTheFortyDegreeHalfFov) {
  // Neighbours at 0, 30, 39, 41 and -35 degrees; 30 degrees one metre up.
  HouseGraph g = star({{0, 0}, {30, 1}, {39, 0}, {41, 0}, {-35, 0}});
  auto locs = navigable_locations(g, 0, 0, 0);
  ASSERT_EQ(locs.size(), 5u);  // self + 4 (41 degrees is outside +-40)
  EXPECT_EQ(locs[0].viewpoint, 0);
  EXPECT_EQ(locs[1].viewpoint, 1);  // straight ahead first
  EXPECT_NEAR(locs[1].rel_heading, 0, 1e-12);
  // Sorted by angular distance: 0, then -35 deg, then 39 deg, then 30 deg with atan(1/2) =
  // 26.57 deg up (sqrt(30^2 + 26.57^2) = 40.07 deg).
  EXPECT_EQ(locs[2].viewpoint, 5);
  EXPECT_NEAR(locs[2].rel_heading, -35 * kDeg, 1e-12);
  EXPECT_EQ(locs[3].viewpoint, 3);
  EXPECT_EQ(locs[4].viewpoint, 2);
  EXPECT_NEAR(locs[4].rel_heading, 30 * kDeg, 1e-12);
  EXPECT_NEAR(locs[4].rel_elevation, std::atan2(1.0, 2.0), 1e-12);
  EXPECT_NEAR(locs[4].distance, std::sqrt(5.0), 1e-12);
  // Looking 30 degrees down shifts every relative elevation up by 30 degrees.
  auto down = navigable_locations(g, 0, 0, -30 * kDeg);
  EXPECT_NEAR(down[1].rel_elevation, 30 * kDeg, 1e-12);
  // A wider image widens the field of view: at 1280x480 (vfov*W/H/2 = 80 deg) all five show.
  Camera wide;
  wide.width = 1280;
  EXPECT_EQ(navigable_locations(g, 0, 0, 0, wide).size(), 6u);
}

TEST(Geometry, PanoramaCandidatesAndBestViews) {
  HouseGraph g = star({{0, 0}, {95, 0}, {-60, 0}, {180, 0}, {30, 1.5}});
  auto c = panorama_candidates(g, 0, 0);
  ASSERT_EQ(c.size(), 5u);
  std::vector<int> order;
  for (auto& x : c) order.push_back(x.viewpoint);
  EXPECT_EQ(order, (std::vector<int>{1, 5, 3, 2, 4}));  // by |rel_heading|: 0, 30, 60, 95, 180
  EXPECT_NEAR(c[2].rel_heading, -60 * kDeg, 1e-12);
  EXPECT_NEAR(std::abs(c[4].rel_heading), kPi, 1e-12);
  auto best = candidate_views(g, 0);
  ASSERT_EQ(best.size(), 5u);
  EXPECT_EQ(best[0].view_index, 12);  // 0 deg, level: elevation 0
  EXPECT_NEAR(best[0].angular_distance, 0, 1e-12);
  EXPECT_EQ(best[1].view_index, 12 + 3);  // 95 deg: nearest step is 90 deg
  EXPECT_NEAR(best[1].rel_heading, 5 * kDeg, 1e-12);
  EXPECT_EQ(best[2].view_index, 12 + 10);  // -60 deg = 300 deg
  EXPECT_EQ(best[3].view_index, 12 + 6);   // 180 deg
  // 30 deg and atan(1.5/2) = 36.9 deg up: the upper level (30 deg) at step 1.
  EXPECT_EQ(best[4].view_index, 24 + 1);
  EXPECT_NEAR(best[4].rel_elevation, std::atan2(1.5, 2.0) - 30 * kDeg, 1e-12);
}

TEST(Geometry, EveryNeighbourGetsAViewOnTheNinetyGraphs) {
  NAVFORGE_NEED_SHARED();
  size_t entries = 0, edges = 0;
  for (auto& g : load_graphs(test::connectivity_dir(), list_scans(test::connectivity_dir()), 2)) {
    edges += g.num_edges();
    for (int v = 0; v < g.size(); ++v) {
      if (!g.included(v)) continue;
      auto views = candidate_views(g, v);
      entries += views.size();
      ASSERT_EQ(views.size(), g.neighbours(v).size()) << g.scan() << " " << g.id(v);
      for (auto& cv : views) {
        // The best view's heading is the 30-degree step nearest the neighbour's direction.
        double dir = heading_between(g.position(v), g.position(cv.viewpoint));
        ASSERT_LE(std::abs(wrap_pi(view_heading(cv.view_index) - dir)), 15 * kDeg + 1e-9);
        ASSERT_LE(std::abs(cv.rel_heading), 15 * kDeg + 1e-9);
      }
    }
  }
  EXPECT_EQ(entries, 42936u);
  EXPECT_EQ(entries, 2 * edges);
}

namespace {
// R2R train's paths with the graphs of their scans, each path as graph indices.
struct TrainWalks {
  std::vector<R2RPath> train = read_r2r(test::r2r_file("train"));
  std::vector<HouseGraph> graphs;
  std::map<std::string, const HouseGraph*> by_scan;
  TrainWalks() {
    std::set<std::string> scans;
    for (auto& p : train) scans.insert(p.scan);
    graphs = load_graphs(test::connectivity_dir(), {scans.begin(), scans.end()}, 2);
    for (auto& g : graphs) by_scan[g.scan()] = &g;
  }
  std::vector<int> walk(const R2RPath& p) const {
    std::vector<int> w;
    for (auto& id : p.path) w.push_back(by_scan.at(p.scan)->index(id));
    return w;
  }
};
}  // namespace

TEST(Geometry, ContinuousTeacherActionsFollowR2RTrainPaths) {
  NAVFORGE_NEED_SHARED();
  const TrainWalks data;
  const auto& train = data.train;
  size_t steps = 0;
  for (auto& p : train) {
    const HouseGraph& g = *data.by_scan.at(p.scan);
    const std::vector<int> walk = data.walk(p);
    auto actions = trajectory_actions(g, walk, p.heading, AgentModel::kContinuous);
    ASSERT_EQ(actions.size(), walk.size()) << p.path_id;
    steps += actions.size();
    double heading = p.heading;
    for (size_t t = 0; t < walk.size(); ++t) {
      const StepAction& a = actions[t];
      EXPECT_NEAR(a.heading, wrap_two_pi(heading), 1e-12);
      if (t + 1 == walk.size()) {
        EXPECT_EQ(a.action, 0);
        EXPECT_EQ(a.action_view, -1);
        continue;
      }
      // The candidate the action names is the next viewpoint of the path.
      auto cands = panorama_candidates(g, walk[t], heading);
      ASSERT_GE(a.action, 1);
      ASSERT_LE(size_t(a.action), cands.size());
      EXPECT_EQ(cands[size_t(a.action - 1)].viewpoint, walk[t + 1]);
      ASSERT_GE(a.action_view, 0);
      ASSERT_LT(a.action_view, kNumViews);
      heading = heading_between(g.position(walk[t]), g.position(walk[t + 1]));
    }
  }
  EXPECT_EQ(steps, 4675u + [&] { size_t e = 0; for (auto& p : train) e += p.path.size() - 1; return e; }());
}

namespace navforge {
namespace {

// MatterSim's setHeadingElevation with discretized views, case by case.
TEST(Geometry, DiscretizedPoseSnapsAsMatterSim) {
  const double deg = kPi / 180;
  struct Case { double h, e; int view; } cases[] = {
      {0, 0, 12},          {14.9 * deg, 0, 12},  {15.1 * deg, 0, 13},   {344.9 * deg, 0, 23},
      {345.1 * deg, 0, 12}, {-10 * deg, 0, 12},   {-20 * deg, 0, 23},    {725 * deg, 0, 12},
      {0, -15 * deg, 12},  {0, -15.01 * deg, 0}, {0, 15 * deg, 12},     {0, 15.01 * deg, 24},
      {90 * deg, -80 * deg, 3}, {90 * deg, 80 * deg, 27}};
  for (const Case& c : cases) {
    const AgentPose p = discretized_pose(c.h, c.e);
    EXPECT_EQ(p.view_index, c.view) << c.h / deg << " " << c.e / deg;
    EXPECT_EQ(p.heading, view_heading(c.view));
    EXPECT_EQ(p.elevation, view_elevation(c.view));
  }
  AgentModel m;
  EXPECT_TRUE(agent_model_from_name("continuous", &m));
  EXPECT_EQ(m, AgentModel::kContinuous);
  EXPECT_FALSE(agent_model_from_name("snapped", &m));
}

// The discretized teacher on R2R train: the start pose is MatterSim's snap of the file's
// heading, every later pose is the view the teacher moved through, and every candidate's angles
// are the direct angles from that pose (to rounding) with their view the one candidate_views names.
TEST(Geometry, DiscretizedTeacherMovesThroughViews) {
  NAVFORGE_NEED_SHARED();
  const TrainWalks data;
  size_t checked = 0;
  for (auto& p : data.train) {
    const HouseGraph& g = *data.by_scan.at(p.scan);
    const std::vector<int> walk = data.walk(p);
    std::vector<CandidateView> views;
    std::vector<std::vector<ActionCandidate>> cands;
    auto actions = trajectory_actions(
        g, walk, p.heading, AgentModel::kDiscretized,
        [&](int v) -> const std::vector<CandidateView>& { return views = candidate_views(g, v); }, &cands);
    ASSERT_EQ(actions.size(), walk.size()) << p.path_id;
    ASSERT_EQ(cands.size(), walk.size());
    EXPECT_EQ(actions[0].view_index, discretized_pose(p.heading, 0).view_index);
    for (size_t t = 0; t < walk.size(); ++t) {
      const StepAction& a = actions[t];
      EXPECT_EQ(a.heading, view_heading(a.view_index));
      EXPECT_EQ(a.elevation, view_elevation(a.view_index));
      if (t > 0) {
        EXPECT_EQ(a.view_index, actions[t - 1].action_view);
      }
      const auto direct = panorama_candidates(g, walk[t], a.heading);
      ASSERT_EQ(cands[t].size(), direct.size());
      for (const ActionCandidate& c : cands[t]) {
        auto it = std::find_if(direct.begin(), direct.end(), [&](const Candidate& d) { return d.viewpoint == c.viewpoint; });
        ASSERT_NE(it, direct.end());
        EXPECT_NEAR(c.rel_heading, it->rel_heading, 1e-9);
        EXPECT_NEAR(c.rel_elevation, it->rel_elevation, 1e-9);
        ++checked;
      }
      if (t + 1 < walk.size()) {
        EXPECT_EQ(cands[t][size_t(a.action - 1)].viewpoint, walk[t + 1]);
      }
    }
  }
  EXPECT_GT(checked, 50000u);
}

}  // namespace
}  // namespace navforge
