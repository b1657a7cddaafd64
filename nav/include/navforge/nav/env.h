#pragma once
// The navigation environment the follower trains in (docs/navigation.md): batched, discrete,
// feature-based episodes over house graphs and a feature store, with MatterSim's discretized
// agent (docs/conventions.md), as EnvDrop's environment runs without rendering.
//
// Per environment of the batch: reset to (scan, start, heading) — the heading snapped as
// MatterSim snaps it; observe the 36 views' features with their orientation relative to the
// agent's heading, and the navigable candidates (PREVALENT's order) with their view's features
// and their angles; step by candidate k >= 1 (the agent turns to the candidate's view and moves,
// so its pose becomes that view's) or STOP = 0, which ends the episode; the shortest-path
// teacher's action toward the episode's goal; an episode ends at STOP or after max_steps moves.
//
// Candidates of every (viewpoint, heading step) are computed once at construction, so reset
// and step allocate nothing once the batch has been seen.
#include <cstdint>
#include <string>
#include <vector>

#include "navforge/features/feature_store.h"
#include "navforge/features/orientation.h"
#include "navforge/sampler/geometry.h"
#include "navforge/sampler/house_graph.h"

namespace navforge {

struct NavEpisode {
  std::string scan, start, goal;
  double heading = 0;  // the file's, radians
};

struct NavEnvOptions {
  int max_steps = 20;  // moves before the episode is cut (EnvDrop's maxAction)
  AngleLayout layout = AngleLayout::kInterleaved;  // EnvDrop's and PREVALENT fine-tuning's
  int threads = 1;
  // The store's features read as zeros (its size kept): the "does vision matter?" ablation.
  bool blind = false;
};

class NavEnv {
 public:
  // The graphs of `scans`; store may be null (orientation features only, D = 0).
  NavEnv(const std::string& connectivity_dir, const std::vector<std::string>& scans, const FeatureStore* store,
         NavEnvOptions options = {});
  int feature_dim() const { return dim_ + kOrientationDim; }  // F = D + 128
  int max_candidates() const { return max_candidates_; }      // K: the most any viewpoint has

  // InputError naming the episode for an unknown scan or viewpoint, or a goal cut off from the start.
  void reset(const std::vector<NavEpisode>& episodes);
  size_t size() const { return envs_.size(); }
  // actions[b]: 0 = STOP, k = candidate k; ignored for finished environments. InputError for an
  // index past the candidates.
  void step(const std::vector<int>& actions);

  bool done(size_t b) const { return envs_[b].done; }
  bool all_done() const;
  int viewpoint(size_t b) const { return envs_[b].vp; }
  const AgentPose& pose(size_t b) const { return envs_[b].pose; }
  int num_candidates(size_t b) const;
  const ActionCandidate& candidate(size_t b, int k) const;  // k = 1 .. num_candidates
  int teacher_action(size_t b) const;    // the next hop of a shortest path to the goal, 0 there
  double distance_to_goal(size_t b) const;
  const std::vector<int>& trajectory(size_t b) const { return envs_[b].trajectory; }  // viewpoints, start first
  const HouseGraph& graph(size_t b) const { return *scans_[size_t(envs_[b].scan)].graph; }
  const AllPairs& shortest_paths(size_t b) const { return scans_[size_t(envs_[b].scan)].paths; }
  // A scan's graph and shortest paths (std::out_of_range for a scan the environment lacks).
  const HouseGraph& graph_of(const std::string& scan) const { return *scans_.at(scan_index(scan)).graph; }
  const AllPairs& paths_of(const std::string& scan) const { return scans_.at(scan_index(scan)).paths; }
  int goal(size_t b) const { return envs_[b].goal; }
  // [36, F]: the store's features of the viewpoint and each view's orientation relative to the
  // agent's heading; [K, F]: each candidate's view features and its angles, zeros past the last.
  void observe(size_t b, float* views, float* candidates) const;

 private:
  struct Scan {
    const HouseGraph* graph;
    AllPairs paths;
    // Candidates of viewpoint v with the agent at heading step h: entries offset[v*12+h] ..
    // offset[v*12+h+1] of `cands`.
    std::vector<uint32_t> offset;
    std::vector<ActionCandidate> cands;
    std::vector<int64_t> feature_row;  // of each viewpoint in the store, -1 without
  };
  struct Env {
    int scan = -1, vp = -1, goal = -1, steps = 0;
    AgentPose pose;
    bool done = true;
    std::vector<int> trajectory;
  };
  const ActionCandidate* candidates_of(const Env& e, int* n) const;
  size_t scan_index(const std::string& scan) const;  // scan_names_.size() when absent

  std::vector<HouseGraph> graphs_;
  std::vector<Scan> scans_;
  std::vector<std::string> scan_names_;
  const FeatureStore* store_;
  NavEnvOptions o_;
  int dim_ = 0, max_candidates_ = 0;
  std::vector<Env> envs_;
  mutable std::vector<float> stored_;  // one viewpoint's [36, D], reused
  std::vector<float> view_orientation_;  // [12 heading steps][36 views][128]: the agent's pose is a view's
};

}  // namespace navforge
