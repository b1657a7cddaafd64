#pragma once
// The community's conventions, named once (docs/conventions.md): MatterSim's 36 discretized views
// and their angles, the "<scan>_<viewpoint>" key of the R2R TSV, HAMT and DUET, and R2R's
// "<path_id>_<j>" instruction id. Everything else that needs one of them includes this header.
// MatterSim's geometry (poses, headings between points, candidates) is sampler/geometry.h's.
#include <cstdint>
#include <string>

namespace navforge {

// Views ix = heading_step + 12 * level: heading (ix % 12) * 30 deg from +y with right positive,
// elevation (ix / 12 - 1) * 30 deg, up positive.
constexpr int kNumViews = 36;
constexpr int kViewsPerLevel = 12;
constexpr double kPi = 3.14159265358979323846;
constexpr double kViewStep = kPi / 6;  // 30 degrees

inline double view_heading(int ix) { return (ix % kViewsPerLevel) * kViewStep; }
inline double view_elevation(int ix) { return (ix / kViewsPerLevel - 1) * kViewStep; }

// How an agent's heading and elevation evolve along a trajectory (docs/conventions.md; the poses
// and candidates of each are sampler/geometry.h's). Every MatterSim-based tool (EnvDrop,
// Speaker-Follower, PREVALENT, HAMT, DUET) runs the simulator with discretized viewing angles, so
// their data assume the first model; the second is navforge's earlier one, kept for users who
// want the true direction of travel.
enum class AgentModel {
  kDiscretized,  // MatterSim, setDiscretizedViewingAngles(true): the agent always faces one of the 36 views
  kContinuous,   // the start heading, then the direction of each hop; elevation 0
};
inline const char* agent_model_name(AgentModel m) { return m == AgentModel::kDiscretized ? "discretized" : "continuous"; }
// false for another name
inline bool agent_model_from_name(const std::string& name, AgentModel* out) {
  if (name == "discretized") *out = AgentModel::kDiscretized;
  else if (name == "continuous") *out = AgentModel::kContinuous;
  else return false;
  return true;
}

// A viewpoint's key, "<scan>_<viewpoint>" (the R2R TSV's and HAMT/DUET's): scan ids have no '_'
// (every writer checks valid_scan_id), so a key splits at its first '_'.
inline std::string feature_key(const std::string& scan, const std::string& viewpoint) { return scan + "_" + viewpoint; }
inline bool valid_scan_id(const std::string& scan) { return !scan.empty() && scan.find('_') == std::string::npos; }
// (scan, viewpoint) of a key; false when it is not "<scan>_<viewpoint>" with both parts non-empty.
inline bool split_feature_key(const std::string& key, std::string* scan, std::string* viewpoint) {
  const size_t cut = key.find('_');
  if (cut == std::string::npos || cut == 0 || cut + 1 == key.size()) return false;
  *scan = key.substr(0, cut);
  *viewpoint = key.substr(cut + 1);
  return true;
}

// The instruction id of instruction j of a path: "<path_id>_<j>" (R2R's and every peer's
// submissions, EnvDrop's and PREVALENT's instr_id; the `*_enc.json` expansion).
inline std::string instruction_id(int64_t path_id, size_t j) { return std::to_string(path_id) + "_" + std::to_string(j); }

}  // namespace navforge
