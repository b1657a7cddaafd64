#include "navforge/sampler/geometry.h"

#include <algorithm>
#include <cmath>

#include "navforge/formats/json_io.h"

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

CameraPose CameraPose::from_matrix(const std::array<double, 16>& pose) {
  CameraPose c;
  const Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(pose.data());
  c.rotation = m.topLeftCorner<3, 3>();
  c.position = m.topRightCorner<3, 1>();
  return c;
}

std::array<double, 16> CameraPose::matrix() const {
  std::array<double, 16> pose;
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> m(pose.data());
  m.setIdentity();
  m.topLeftCorner<3, 3>() = rotation;
  m.topRightCorner<3, 1>() = position;
  return pose;
}

CameraPose CameraPose::upright(const Vec3& position, double yaw) {
  const double c = std::cos(yaw), s = std::sin(yaw);
  CameraPose p;
  p.rotation << c, 0, -s,  //
      s, 0, c,             //
      0, -1, 0;
  p.position = position;
  return p;
}

Eigen::Matrix3d CameraPose::eye_to_cube(double heading, double elevation) const {
  const double a = -kPi / 2 + elevation, b = kPi + heading;
  const double ca = std::cos(a), sa = std::sin(a), cb = std::cos(b), sb = std::sin(b);
  Eigen::Matrix3d rx, rz;  // Rx(a), Rz(b)
  rx << 1, 0, 0,  //
      0, ca, -sa,  //
      0, sa, ca;
  rz << cb, -sb, 0,  //
      sb, cb, 0,     //
      0, 0, 1;
  return (rx * rz * rotation).transpose();
}

double heading_between(const Vec3& a, const Vec3& b) { return wrap_two_pi(std::atan2(b[0] - a[0], b[1] - a[1])); }

namespace {
// Angles of neighbour `to` seen from `from` with the camera at (heading, elevation), following
// MatterSim: the horizontal target direction against the camera's horizontal direction.
Candidate relative(const HouseGraph& g, int from, int to, double heading, double elevation, double* cos_angle) {
  const Vec3 d = g.position(to) - g.position(from);
  const double dx = d[0], dy = d[1], dz = d[2];
  const double horiz = d.head<2>().norm();
  double tx = horiz > 0 ? dx / horiz : 0, ty = horiz > 0 ? dy / horiz : 0;
  double cx = std::sin(heading), cy = std::cos(heading);
  if (cos_angle) *cos_angle = tx * cx + ty * cy;
  Candidate c;
  c.viewpoint = to;
  c.rel_heading = std::atan2(tx * cy - ty * cx, tx * cx + ty * cy);
  c.rel_elevation = std::atan2(dz, horiz) - elevation;
  c.distance = d.norm();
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
                                           const Camera& cam, bool restricted) {
  std::vector<Candidate> out = {{vp, 0, 0, 0}};
  const double cos_half = std::cos(cam.half_hfov());
  for_each_neighbour(g, vp, [&](int j) {
    double cos_angle;
    Candidate c = relative(g, vp, j, heading, elevation, &cos_angle);
    if (!restricted || cos_angle >= cos_half) out.push_back(c);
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

AgentPose discretized_pose(double heading, double elevation) {
  AgentPose p;
  const int step = int(std::lround(wrap_two_pi(heading) / kViewStep)) % kViewsPerLevel;
  // MatterSim's thresholds are strict: exactly -15 or +15 degrees stays level.
  const int level = elevation < -kViewStep / 2 ? 0 : elevation > kViewStep / 2 ? 2 : 1;
  p.heading = step * kViewStep;
  p.elevation = (level - 1) * kViewStep;
  p.view_index = step + kViewsPerLevel * level;
  return p;
}

AgentPose start_pose(double heading, AgentModel m) {
  if (m == AgentModel::kDiscretized) return discretized_pose(heading, 0);
  AgentPose p;
  p.heading = wrap_two_pi(heading);
  p.view_index = nearest_view(p.heading, 0);
  return p;
}

namespace {
// Speaker-Follower's _canonical_angle: x - 2 pi round(x / 2 pi), rounding half to even as Python does.
double canonical_angle(double x) { return x - 2 * kPi * std::nearbyint(x / (2 * kPi)); }

// Where the sweep of the 36 views that starts at the agent's heading, looking down, first sees
// neighbour j: the first of the 12 headings (visibility is horizontal, so the first row of views
// decides), then its place in that view's navigableLocations (angular distance).
std::pair<int, double> first_seen(const HouseGraph& g, int vp, int j, int agent_step, const Camera& cam) {
  const double cos_half = std::cos(cam.half_hfov());
  for (int r = 0; r < kViewsPerLevel; ++r) {
    const int ix = (agent_step + r) % kViewsPerLevel;
    double cos_angle;
    const Candidate c = relative(g, vp, j, view_heading(ix), view_elevation(ix), &cos_angle);
    if (cos_angle >= cos_half) return {r, angular(c)};
  }
  return {kViewsPerLevel, 0};
}
}  // namespace

std::vector<ActionCandidate> action_candidates(const HouseGraph& g, int vp, const AgentPose& pose, AgentModel m,
                                               const std::vector<CandidateView>& views, const Camera& cam) {
  std::vector<ActionCandidate> out;
  if (m == AgentModel::kContinuous) {
    for (const Candidate& c : panorama_candidates(g, vp, pose.heading)) {
      auto it = std::find_if(views.begin(), views.end(), [&](const CandidateView& v) { return v.viewpoint == c.viewpoint; });
      out.push_back({c.viewpoint, it == views.end() ? -1 : it->view_index, c.rel_heading, c.rel_elevation});
    }
    return out;
  }
  const int agent_step = pose.view_index % kViewsPerLevel;
  std::vector<std::pair<int, double>> seen;
  for (const CandidateView& v : views) {
    const int offset = ((v.view_index % kViewsPerLevel) - agent_step + kViewsPerLevel) % kViewsPerLevel;
    out.push_back({v.viewpoint, v.view_index, canonical_angle(offset * kViewStep + v.rel_heading),
                   view_elevation(v.view_index) + v.rel_elevation});
  }
  // The sweep's order first, then a stable sort by |rel_heading|: Python's sorted() of the
  // dictionary the sweep filled.
  std::vector<size_t> order(out.size());
  std::vector<std::pair<int, double>> key(out.size());
  for (size_t k = 0; k < out.size(); ++k) {
    order[k] = k;
    key[k] = first_seen(g, vp, out[k].viewpoint, agent_step, cam);
  }
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  std::vector<ActionCandidate> sorted;
  for (size_t k : order) sorted.push_back(out[k]);
  std::stable_sort(sorted.begin(), sorted.end(), [](const ActionCandidate& a, const ActionCandidate& b) {
    return std::abs(a.rel_heading) < std::abs(b.rel_heading);
  });
  return sorted;
}

std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           AgentModel m, const Camera& cam) {
  std::vector<CandidateView> views;
  return trajectory_actions(
      g, walk, start_heading, m,
      [&](int vp) -> const std::vector<CandidateView>& {
        views = candidate_views(g, vp, cam);
        return views;
      },
      nullptr, cam);
}

std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           AgentModel m, const CandidateViewsOf& views_of,
                                           std::vector<std::vector<ActionCandidate>>* candidates, const Camera& cam) {
  std::vector<StepAction> steps;
  if (candidates) candidates->clear();
  AgentPose pose = start_pose(start_heading, m);
  for (size_t t = 0; t < walk.size(); ++t) {
    StepAction s{walk[t], pose.heading, pose.elevation, pose.view_index, 0, -1, -1, 0, 0};
    const bool last = t + 1 == walk.size();
    if (last && !candidates) {
      steps.push_back(s);
      break;
    }
    std::vector<ActionCandidate> cands = action_candidates(g, walk[t], pose, m, views_of(walk[t]), cam);
    if (!last) {
      auto it = std::find_if(cands.begin(), cands.end(), [&](const ActionCandidate& c) { return c.viewpoint == walk[t + 1]; });
      if (it == cands.end()) return {};
      s.action = int(it - cands.begin()) + 1;
      s.next_viewpoint = walk[t + 1];
      s.action_view = it->view_index;
      s.rel_heading = it->rel_heading;
      s.rel_elevation = it->rel_elevation;
      if (m == AgentModel::kDiscretized) {
        // The teacher turned until it faced that view, and moving keeps the heading.
        pose = {view_heading(s.action_view), view_elevation(s.action_view), s.action_view};
      } else {
        pose.heading = heading_between(g.position(walk[t]), g.position(walk[t + 1]));
        pose.view_index = nearest_view(pose.heading, 0);
      }
    }
    steps.push_back(s);
    if (candidates) candidates->push_back(std::move(cands));
  }
  return steps;
}

std::string candview_relangles_json(const std::vector<HouseGraph>& graphs, size_t* viewpoints, size_t* entries) {
  std::string json = "{";
  *viewpoints = *entries = 0;
  for (const HouseGraph& g : graphs)
    for (int v = 0; v < g.size(); ++v) {
      if (!g.included(v)) continue;
      json += (*viewpoints)++ ? ",\n" : "\n";
      append_json_string(json, feature_key(g.scan(), g.id(v)));
      json += ":{";
      bool first = true;
      for (const CandidateView& c : candidate_views(g, v)) {
        if (!first) json += ",";
        first = false;
        append_json_string(json, g.id(c.viewpoint));
        json += ":[";
        append_json_int(json, c.view_index);
        for (double x : {c.angular_distance, c.rel_heading, c.rel_elevation}) {
          json += ",";
          append_json_double(json, x);
        }
        json += "]";
        ++*entries;
      }
      json += "}";
    }
  json += "\n}\n";
  return json;
}

}  // namespace navforge
