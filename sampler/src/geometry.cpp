#include "navforge/sampler/geometry.h"

#include <algorithm>
#include <cmath>

namespace navforge {

double wrap_two_pi(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}

double wrap_pi(double a) {
  a = wrap_two_pi(a);
  return a > kPi ? a - 2 * kPi : a;
}

int nearest_view(double heading, double elevation) {
  int step = int(std::lround(wrap_two_pi(heading) / kViewStep)) % kViewsPerLevel;
  int level = std::clamp(int(std::lround(elevation / kViewStep)) + 1, 0, 2);
  return step + kViewsPerLevel * level;
}

double heading_between(const Vec3& a, const Vec3& b) { return wrap_two_pi(std::atan2(b[0] - a[0], b[1] - a[1])); }

namespace {
// Angles of neighbour `to` seen from `from` with the camera at (heading, elevation), following
// MatterSim: the horizontal target direction against the camera's horizontal direction.
Candidate relative(const HouseGraph& g, int from, int to, double heading, double elevation, double* cos_angle) {
  const Vec3 &p = g.position(from), &q = g.position(to);
  double dx = q[0] - p[0], dy = q[1] - p[1], dz = q[2] - p[2];
  double horiz = std::sqrt(dx * dx + dy * dy);
  double tx = horiz > 0 ? dx / horiz : 0, ty = horiz > 0 ? dy / horiz : 0;
  double cx = std::sin(heading), cy = std::cos(heading);
  if (cos_angle) *cos_angle = tx * cx + ty * cy;
  Candidate c;
  c.viewpoint = to;
  c.rel_heading = std::atan2(tx * cy - ty * cx, tx * cx + ty * cy);
  c.rel_elevation = std::atan2(dz, horiz) - elevation;
  c.distance = std::sqrt(dx * dx + dy * dy + dz * dz);
  return c;
}

double angular(const Candidate& c) { return std::sqrt(c.rel_heading * c.rel_heading + c.rel_elevation * c.rel_elevation); }

// MatterSim's candidates are unobstructed & included neighbours, which for an included
// viewpoint are exactly the graph's edges.
template <class F> void for_each_neighbour(const HouseGraph& g, int vp, F&& f) {
  for (const Edge& e : g.neighbours(vp)) f(e.to);
}
}  // namespace

std::vector<Candidate> navigable_locations(const HouseGraph& g, int vp, double heading, double elevation,
                                           const Camera& cam) {
  std::vector<Candidate> out = {{vp, 0, 0, 0}};
  const double cos_half = std::cos(cam.half_hfov());
  for_each_neighbour(g, vp, [&](int j) {
    double cos_angle;
    Candidate c = relative(g, vp, j, heading, elevation, &cos_angle);
    if (cos_angle >= cos_half) out.push_back(c);
  });
  std::stable_sort(out.begin() + 1, out.end(), [](const Candidate& a, const Candidate& b) { return angular(a) < angular(b); });
  return out;
}

std::vector<Candidate> panorama_candidates(const HouseGraph& g, int vp, double heading) {
  std::vector<Candidate> out;
  for_each_neighbour(g, vp, [&](int j) { out.push_back(relative(g, vp, j, heading, 0.0, nullptr)); });
  std::sort(out.begin(), out.end(), [](const Candidate& a, const Candidate& b) {
    double x = std::abs(a.rel_heading), y = std::abs(b.rel_heading);
    return x != y ? x < y : a.viewpoint < b.viewpoint;
  });
  return out;
}

std::vector<CandidateView> candidate_views(const HouseGraph& g, int vp, const Camera& cam) {
  std::vector<CandidateView> best;
  std::vector<int> slot(static_cast<size_t>(g.size()), -1);
  for (int ix = 0; ix < kNumViews; ++ix) {
    auto locs = navigable_locations(g, vp, view_heading(ix), view_elevation(ix), cam);
    for (size_t k = 1; k < locs.size(); ++k) {
      const Candidate& c = locs[k];
      double d = angular(c);
      int& s = slot[size_t(c.viewpoint)];
      if (s < 0) {
        s = int(best.size());
        best.push_back({c.viewpoint, ix, d, c.rel_heading, c.rel_elevation});
      } else if (d < best[size_t(s)].angular_distance) {
        best[size_t(s)] = {c.viewpoint, ix, d, c.rel_heading, c.rel_elevation};
      }
    }
  }
  std::sort(best.begin(), best.end(), [](auto& a, auto& b) { return a.viewpoint < b.viewpoint; });
  return best;
}

std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           const Camera& cam) {
  std::vector<CandidateView> views;
  return trajectory_actions(g, walk, start_heading, [&](int vp) -> const std::vector<CandidateView>& {
    views = candidate_views(g, vp, cam);
    return views;
  });
}

std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           const CandidateViewsOf& views_of) {
  std::vector<StepAction> steps;
  double heading = wrap_two_pi(start_heading);
  for (size_t t = 0; t < walk.size(); ++t) {
    StepAction s{walk[t], heading, 0, -1, -1, 0, 0};
    if (t + 1 < walk.size()) {
      auto cands = panorama_candidates(g, walk[t], heading);
      auto it = std::find_if(cands.begin(), cands.end(), [&](const Candidate& c) { return c.viewpoint == walk[t + 1]; });
      if (it == cands.end()) return {};
      s.action = int(it - cands.begin()) + 1;
      s.next_viewpoint = walk[t + 1];
      s.rel_heading = it->rel_heading;
      s.rel_elevation = it->rel_elevation;
      for (const CandidateView& v : views_of(walk[t]))
        if (v.viewpoint == walk[t + 1]) s.action_view = v.view_index;
      heading = heading_between(g.position(walk[t]), g.position(walk[t + 1]));
    }
    steps.push_back(s);
  }
  return steps;
}

}  // namespace navforge
