#include "navforge/speaker/speaker_data.h"

#include <algorithm>
#include <cstring>
#include <set>

#include "navforge/features/orientation.h"
#include "navforge/formats/error.h"

namespace navforge {

std::vector<std::string> scans_of(const std::vector<R2RPath>& paths) {
  std::set<std::string> s;
  for (auto& p : paths) s.insert(p.scan);
  return {s.begin(), s.end()};
}

SpeakerWorld::SpeakerWorld(const std::string& connectivity_dir, const std::vector<std::string>& scans,
                           const std::string& store, AgentModel agent)
    : store_dir_(store), agent_(agent) {
  for (auto& g : load_graphs(connectivity_dir, scans, 2)) {
    std::string scan = g.scan();
    graphs_.emplace(scan, std::move(g));
  }
  if (!store.empty()) {
    store_ = std::make_unique<FeatureStore>(store);
    store_->require_panoramas("the speaker");
    store_dim_ = store_->info().dim;
  }
}

SpeakerPath SpeakerWorld::prepare(const R2RPath& p, const std::string& file, const std::string& record) const {
  auto it = graphs_.find(p.scan);
  if (it == graphs_.end()) throw InputError(file, record, "scan '" + p.scan + "' has no graph");
  const HouseGraph& g = it->second;
  SpeakerPath out;
  out.scan = p.scan;
  for (auto& vp : p.path) {
    const int i = g.index(vp);
    if (i < 0) throw InputError(file, record, "viewpoint '" + vp + "' is not in scan " + p.scan);
    if (store_ && !store_->contains(feature_key(p.scan, vp)))
      throw InputError(file, record, "viewpoint " + feature_key(p.scan, vp) + " has no features in " + store_dir_);
    out.walk.push_back(i);
  }
  out.steps = trajectory_actions(g, out.walk, p.heading, agent_);
  if (out.steps.empty()) throw InputError(file, record, "consecutive viewpoints of the path are not neighbours");
  return out;
}

void SpeakerWorld::fill(const SpeakerPath& p, float* views, float* actions) const {
  const int f = feature_dim(), d = store_dim_;
  std::vector<float> stored(size_t(views ? kNumViews : 1) * size_t(std::max(d, 1)));
  const HouseGraph& g = graphs_.at(p.scan);
  for (size_t t = 0; t < p.steps.size(); ++t) {
    const StepAction& s = p.steps[t];
    const size_t record = d > 0 ? store_->index_of(feature_key(p.scan, g.id(s.viewpoint))) : 0;
    if (views) {
      if (d > 0) store_->get(record, stored.data());
      panorama_input(stored.data(), d, view_orientation_features(s.heading, AngleLayout::kInterleaved).data(),
                     views + t * kNumViews * size_t(f));
    }
    if (!actions) continue;
    float* a = actions + t * size_t(f);
    if (s.action == 0) {
      std::fill(a, a + f, 0.0f);  // STOP
    } else if (views) {
      view_input(stored.data(), d, s.action_view, s.rel_heading, s.rel_elevation, AngleLayout::kInterleaved, a);
    } else {
      if (d > 0) store_->get_view(record, s.action_view, stored.data());
      view_input(stored.data(), d, 0, s.rel_heading, s.rel_elevation, AngleLayout::kInterleaved, a);
    }
  }
}

SpeakerWorld::ActionView SpeakerWorld::action_view(const SpeakerPath& p, size_t t) const {
  const StepAction& s = p.steps.at(t);
  if (!store_ || s.action == 0) return {};
  return {int64_t(store_->index_of(feature_key(p.scan, graphs_.at(p.scan).id(s.viewpoint)))), s.action_view};
}

void SpeakerWorld::read_view(const ActionView& a, float* out) const { store_->get_view(size_t(a.record), a.view, out); }

}  // namespace navforge
