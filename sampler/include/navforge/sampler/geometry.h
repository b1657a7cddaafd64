#pragma once
// MatterSim's geometry conventions (docs/conventions.md): world z up, heading from +y with right
// positive, elevation up positive; 36 discretized views ix = heading_step + 12 * level with
// heading (ix % 12) * 30 deg and elevation (ix / 12 - 1) * 30 deg.
#include <array>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "navforge/formats/conventions.h"
#include "navforge/sampler/house_graph.h"

namespace navforge {

// The views and their angles (kNumViews, view_heading, view_elevation): formats/conventions.h.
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

// A viewpoint's camera pose, Matterport's convention (docs/conventions.md): `rotation` takes camera
// coordinates (x right, y up, looking down −z: the frame a skybox's cube map is in) to the world
// (z up); the connectivity file's 4×4 `pose` is [rotation | position] row-major.
struct CameraPose {
  Eigen::Matrix3d rotation = Eigen::Matrix3d::Identity();
  Vec3 position = Vec3::Zero();

  static CameraPose from_matrix(const std::array<double, 16>& pose);
  std::array<double, 16> matrix() const;
  // As real scans have it: the camera frame (y up) turned `yaw` about world z, so that skybox face
  // 0 looks up. What the synthetic worlds give their viewpoints.
  static CameraPose upright(const Vec3& position, double yaw);
  // The rotation taking an eye ray of the view (heading, elevation) — x right, y up, looking down
  // −z — into the cube frame, as MatterSim's shader does: Mᵀ with
  // M = Rx(−π/2 + elevation) · Rz(π + heading) · rotation.
  Eigen::Matrix3d eye_to_cube(double heading, double elevation) const;
  // The world direction of cube-frame direction u (where a skybox texel looks): −rotation · u,
  // summed column by column (Eigen's product sums in another order, which would move the last
  // bit of a rendered skybox's rays).
  Vec3 cube_to_world(const Vec3& u) const {
    return -(rotation.col(0) * u[0] + rotation.col(1) * u[1] + rotation.col(2) * u[2]);
  }
};

struct Candidate {
  int viewpoint;
  double rel_heading;    // right positive, in (-pi, pi]
  double rel_elevation;  // up positive
  double distance;       // 3D, metres
};

// MatterSim's navigableLocations: index 0 is the viewpoint itself, then the included
// `unobstructed` neighbours inside the horizontal field of view (every one, when not
// `restricted`: MatterSim's setRestrictedNavigation(false)), sorted by
// sqrt(rel_heading^2 + rel_elevation^2).
std::vector<Candidate> navigable_locations(const HouseGraph& g, int vp, double heading, double elevation,
                                           const Camera& cam = {}, bool restricted = true);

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
// scanvp_candview_relangles.json (HAMT, DUET, ScaleVLN read it; docs/formats.md): for every
// included viewpoint, {"<scan>_<vp>": {"<neighbour>": [view_index, angular_distance,
// rel_heading, rel_elevation]}}, one viewpoint a line. *viewpoints and *entries count them.
std::string candview_relangles_json(const std::vector<HouseGraph>& graphs, size_t* viewpoints, size_t* entries);

// The agent models (AgentModel, agent_model_name, agent_model_from_name): formats/conventions.h.

struct AgentPose {
  double heading = 0, elevation = 0;  // radians
  int view_index = 12;                // the discretized view the agent faces
};
// MatterSim's setHeadingElevation with discretized viewing angles: the heading taken mod 2 pi
// and snapped to lround(h / 30 deg) * 30 deg (step 12 is 0); the elevation -30 deg below
// -15 deg, +30 deg above +15 deg, else 0; view_index = heading step + 12 * level.
AgentPose discretized_pose(double heading, double elevation);
// The pose an agent of model m starts an episode in (elevation 0, as every R2R tool starts).
AgentPose start_pose(double heading, AgentModel m);

// One action of the panoramic action space: a navigable neighbour, the view of the 36 through
// which the agent moves to it (candidate_views), and its angles from the agent's heading
// (rel_heading in (-pi, pi], right positive) with the elevation absolute (PREVALENT, EnvDrop).
struct ActionCandidate {
  int viewpoint;
  int view_index;  // -1 when the neighbour is in no view (never, for MatterSim's field of view)
  double rel_heading, rel_elevation;
};

// The candidates of an agent at viewpoint vp in `pose`, in PREVALENT's order (candidate index
// k >= 1 names element k - 1; 0 is STOP). `views` are vp's candidate_views.
//   discretized: the angles compose the candidate view's offset from the agent's view with the
//     neighbour's angles from that view's centre, as Speaker-Follower's _get_panorama_states
//     does; sorted by |rel_heading|, ties in the order the sweep of the 36 views (from the
//     agent's heading, looking down first) first sees the neighbours.
//   continuous: the angles measured directly from pose.heading; ties by viewpoint index.
std::vector<ActionCandidate> action_candidates(const HouseGraph& g, int vp, const AgentPose& pose, AgentModel m,
                                               const std::vector<CandidateView>& views, const Camera& cam = {});

// The teacher's view of one step of a trajectory.
struct StepAction {
  int viewpoint;
  double heading, elevation;  // the agent's pose at this step
  int view_index;             // the discretized view the agent faces (the nearest one, for the continuous agent)
  int action;                 // PREVALENT candidate index: 0 = STOP, k = action_candidates()[k-1]
  int action_view;            // the 36-view index of the next viewpoint's best view; -1 for STOP
  int next_viewpoint;         // -1 for STOP
  double rel_heading, rel_elevation;  // of the next viewpoint, as its ActionCandidate (0, 0 for STOP)
};

// Steps of a walk (consecutive viewpoints joined by edges), the last one STOP. The discretized
// teacher turns in 30-degree steps until it faces the next viewpoint's view, then moves, and
// moving keeps the heading: so after each move the agent's pose is that view's. The continuous
// agent takes the heading of each hop, at elevation 0. Returns an empty vector when two
// consecutive viewpoints are not neighbours. With `candidates`, each step's action candidates too.
std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           AgentModel m = AgentModel::kDiscretized, const Camera& cam = {});
// The same with each viewpoint's candidate_views supplied by the caller (a cache: computing them
// is most of the cost, and stages that walk millions of steps meet each viewpoint many times).
using CandidateViewsOf = std::function<const std::vector<CandidateView>&(int viewpoint)>;
std::vector<StepAction> trajectory_actions(const HouseGraph& g, const std::vector<int>& walk, double start_heading,
                                           AgentModel m, const CandidateViewsOf& views_of,
                                           std::vector<std::vector<ActionCandidate>>* candidates = nullptr,
                                           const Camera& cam = {});

}  // namespace navforge
