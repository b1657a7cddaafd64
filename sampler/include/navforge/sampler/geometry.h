#pragma once
// MatterSim's geometry conventions (REFERENCE.md): world z up, heading from +y with right
// positive, elevation up positive; 36 discretized views ix = heading_step + 12 * level with
// heading (ix % 12) * 30 deg and elevation (ix / 12 - 1) * 30 deg.
#include <functional>
#include <vector>

#include "navforge/sampler/house_graph.h"

namespace navforge {

constexpr int kNumViews = 36;
constexpr int kViewsPerLevel = 12;
constexpr double kPi = 3.14159265358979323846;
constexpr double kViewStep = kPi / 6;  // 30 degrees

inline double view_heading(int ix) { return (ix % kViewsPerLevel) * kViewStep; }
inline double view_elevation(int ix) { return (ix / kViewsPerLevel - 1) * kViewStep; }
// The discretized view nearest to a camera pose (heading snapped to 30 deg, elevation to a level).
int nearest_view(double heading, double elevation);

double wrap_two_pi(double a);  // into [0, 2 pi)
double wrap_pi(double a);      // into (-pi, pi]
// Heading of the horizontal direction from a to b.
double heading_between(const Vec3& a, const Vec3& b);

struct Camera {
  int width = 640, height = 480;
  double vfov = kPi / 3;  // 60 degrees
  // MatterSim takes the horizontal field of view as vfov * width / height (not the true
  // perspective angle): +-40 degrees at the defaults.
  double half_hfov() const { return vfov * width / height / 2; }
};

struct Candidate {
  int viewpoint;
  double rel_heading;    // right positive, in (-pi, pi]
  double rel_elevation;  // up positive
  double distance;       // 3D, metres
};

// MatterSim's navigableLocations: index 0 is the viewpoint itself, then the included
// `unobstructed` neighbours inside the horizontal field of view, sorted by
// sqrt(rel_heading^2 + rel_elevation^2).
std::vector<Candidate> navigable_locations(const HouseGraph& g, int vp, double heading, double elevation,
                                           const Camera& cam = {});

// Every navigable neighbour whatever the field of view (the panoramic action space), relative
// to `heading` at elevation 0, sorted by |rel_heading| (ties by viewpoint index).
// PREVALENT's candidate index k >= 1 names element k - 1; 0 is STOP.
std::vector<Candidate> panorama_candidates(const HouseGraph& g, int vp, double heading);

struct CandidateView {
  int viewpoint;
  int view_index;           // the one of the 36 views in which the neighbour is nearest the centre
  double angular_distance;  // sqrt(rel_heading^2 + rel_elevation^2) in that view
  double rel_heading, rel_elevation;  // from that view's centre
};

// EnvDrop / HAMT / DUET (scanvp_candview_relangles.json): sweep the 36 views from
// (heading 0, elevation -30 deg) and keep for each neighbour the first view of least angular
// distance. Sorted by neighbour index.
std::vector<CandidateView> candidate_views(const HouseGraph& g, int vp, const Camera& cam = {});

// The teacher's view of one step of a trajectory.
struct StepAction {
  int viewpoint;
  double heading;        // the agent's heading at this step: the start heading, then the heading it moved in
  int action;            // PREVALENT candidate index: 0 = STOP, k = panorama_candidates()[k-1]
  int action_view;       // the 36-view index of the next viewpoint's best view; -1 for STOP
  int next_viewpoint;    // -1 for STOP
  double rel_heading, rel_elevation;  // of the next viewpoint from this heading (0, 0 for STOP)
};

// Steps of a walk (consecutive viewpoints joined by edges), the last one STOP.
// Returns an empty vector when two consecutive viewpoints are not neighbours.
std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           const Camera& cam = {});
// The same with each viewpoint's candidate_views supplied by the caller (a cache: computing them
// is most of the cost, and stages that walk millions of steps meet each viewpoint many times).
using CandidateViewsOf = std::function<const std::vector<CandidateView>&(int viewpoint)>;
std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           const CandidateViewsOf& views_of);

}  // namespace navforge
