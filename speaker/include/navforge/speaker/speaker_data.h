#pragma once
// What the speaker sees of a path (docs/speaker.md): per step, the 36 view features
// (a feature store's [36, D] plus the 128-d orientation relative to the agent's heading, EnvDrop's
// interleaved layout) and the feature of the action taken (the chosen view's D features plus the
// orientation of the next viewpoint relative to the heading; zeros for the final STOP).
// Without a feature store D = 0 and the speaker sees geometry alone.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "navforge/features/feature_store.h"
#include "navforge/formats/r2r.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

// One path as the speaker sees it: T steps (the last is STOP).
struct SpeakerPath {
  std::string scan;
  std::vector<int> walk;               // viewpoint indices in the scan's graph
  std::vector<StepAction> steps;       // trajectory_actions of the walk
};

class SpeakerWorld {
 public:
  // Graphs of every scan the paths use; store may be "" (orientation features only). The agent
  // model decides the steps' poses, and so what the speaker sees (EnvDrop's: discretized).
  SpeakerWorld(const std::string& connectivity_dir, const std::vector<std::string>& scans, const std::string& store,
               AgentModel agent);
  AgentModel agent() const { return agent_; }
  int feature_dim() const { return store_dim_ + 128; }  // F = D + 128
  int store_dim() const { return store_dim_; }
  const std::string& store_dir() const { return store_dir_; }
  // Checks the path against the graphs (known scan, known viewpoints, consecutive neighbours,
  // features present) and builds its steps. InputError naming `file` and `record`.
  SpeakerPath prepare(const R2RPath& p, const std::string& file, const std::string& record) const;
  // Fills view features [T, 36, F] and action features [T, F] for path p (T = p.steps.size());
  // rows past T are left as they are. Either may be null: without views only each step's action
  // view is read from the store.
  void fill(const SpeakerPath& p, float* views, float* actions) const;
  // What step t's action feature reads from the store: the record of the step's viewpoint and
  // the view the action goes towards; record -1 for STOP and without a store.
  struct ActionView {
    int64_t record = -1;
    int view = 0;
  };
  ActionView action_view(const SpeakerPath& p, size_t t) const;
  void read_view(const ActionView& a, float* out) const;  // the view's D stored features

 private:
  std::map<std::string, HouseGraph> graphs_;
  std::unique_ptr<FeatureStore> store_;
  std::string store_dir_;
  int store_dim_ = 0;
  AgentModel agent_;
};

// The scans named by a set of R2R records, sorted and unique.
std::vector<std::string> scans_of(const std::vector<R2RPath>& paths);

}  // namespace navforge
