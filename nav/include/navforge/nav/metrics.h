#pragma once
// R2R's navigation metrics (docs/navigation.md), on the geodesic distances of the house graphs:
//
//   TL   trajectory length: the sum of the distances between consecutive trajectory points
//   NE   navigation error: the distance from the final point to the goal
//   SR   success: NE < 3 m
//   OSR  oracle success: some point of the trajectory within 3 m of the goal
//   SPL  success weighted by path length: SR · d(start, goal) / max(TL, d(start, goal))
//   nDTW normalised dynamic time warping against the reference path: exp(−DTW / (|R| · 3 m))
//   SDTW SR · nDTW
//   CLS  coverage weighted by length score: PC · LS, PC = mean over reference points r of
//        exp(−d(r, P) / 3 m), EPL = PC · PL(R), LS = EPL / (EPL + |EPL − PL(P)|)
//
// The reference path R is the record's `path`; the trajectory P is the agent's viewpoints with
// consecutive repeats (turns in place) collapsed for nDTW and CLS. Scores are averaged over
// episodes.
#include <map>
#include <string>
#include <vector>

#include "navforge/formats/r2r.h"
#include "navforge/sampler/house_graph.h"

namespace navforge {

constexpr double kSuccessDistance = 3.0;  // metres: R2R's error margin and the nDTW/CLS threshold

struct EpisodeScores {
  double tl = 0, ne = 0, sr = 0, osr = 0, spl = 0, ndtw = 0, sdtw = 0, cls = 0;
  double shortest = 0;  // d(start, goal)
  double steps = 0;     // trajectory points minus one (R2R's trajectory_steps)
};

// One episode: the trajectory and the reference as graph indices of g (a = all-pairs on g).
EpisodeScores score_episode(const AllPairs& a, const std::vector<int>& trajectory, const std::vector<int>& reference);

// The averages of a set of episodes.
struct NavScores {
  int64_t episodes = 0;
  EpisodeScores mean;
};
NavScores average(const std::vector<EpisodeScores>& episodes);

// A submission is formats/r2r.h's (Trajectory, read_submission).

// Scores a submission against R2R-format splits over the graphs in connectivity_dir. Every
// instruction of every split must have exactly one trajectory and every trajectory must belong
// to a split; a trajectory must start at the episode's start and move only between neighbours
// (or stay). Each of these, and an unknown viewpoint, is an InputError naming the file and record.
struct SplitScores {
  std::string name;
  NavScores scores;
};
struct NavEvaluation {
  std::vector<SplitScores> splits;
  NavScores total;
  std::map<std::string, EpisodeScores> episodes;  // by instr_id
};
NavEvaluation evaluate_navigation(const std::string& connectivity_dir,
                                  const std::vector<std::pair<std::string, std::string>>& splits,  // name, file
                                  const std::string& trajectories_file, int threads = 1);

}  // namespace navforge
