#include "navforge/nav/env.h"

#include <algorithm>
#include <cstring>

#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"

namespace navforge {

NavEnv::NavEnv(const std::string& connectivity_dir, const std::vector<std::string>& scans, const FeatureStore* store,
               NavEnvOptions options)
    : graphs_(load_graphs(connectivity_dir, scans, options.threads)), store_(store), o_(options) {
  if (store_) {
    store_->require_panoramas("the navigation environment");
    dim_ = store_->info().dim;
    stored_.resize(size_t(kNumViews) * size_t(dim_));
  }
  view_orientation_.resize(size_t(kViewsPerLevel) * kNumViews * kOrientationDim);
  for (int h = 0; h < kViewsPerLevel; ++h)
    for (int ix = 0; ix < kNumViews; ++ix)
      orientation_feature(view_heading(ix) - view_heading(h), view_elevation(ix), o_.layout,
                          &view_orientation_[(size_t(h) * kNumViews + size_t(ix)) * kOrientationDim]);
  scans_.resize(graphs_.size());
  parallel_for(graphs_.size(), o_.threads, [&](size_t s) {
    const HouseGraph& g = graphs_[s];
    Scan& sc = scans_[s];
    sc.graph = &g;
    sc.paths.compute(g);
    sc.offset.assign(size_t(g.size()) * kViewsPerLevel + 1, 0);
    sc.feature_row.assign(size_t(g.size()), -1);
    for (int v = 0; v < g.size(); ++v) {
      if (store_) sc.feature_row[size_t(v)] = store_->find(feature_key(g.scan(), g.id(v)));
      const std::vector<CandidateView> views = g.included(v) ? candidate_views(g, v) : std::vector<CandidateView>{};
      for (int h = 0; h < kViewsPerLevel; ++h) {
        sc.offset[size_t(v) * kViewsPerLevel + size_t(h)] = uint32_t(sc.cands.size());
        if (!g.included(v)) continue;
        const AgentPose pose = {view_heading(h), 0, h + kViewsPerLevel};  // the order depends on the heading alone
        for (const ActionCandidate& c : action_candidates(g, v, pose, AgentModel::kDiscretized, views))
          sc.cands.push_back(c);
      }
    }
    sc.offset.back() = uint32_t(sc.cands.size());
  });
  for (auto& g : graphs_) {
    scan_names_.push_back(g.scan());
    for (int v = 0; v < g.size(); ++v)
      if (g.included(v)) max_candidates_ = std::max(max_candidates_, int(g.neighbours(v).size()));
  }
}

const ActionCandidate* NavEnv::candidates_of(const Env& e, int* n) const {
  const Scan& sc = scans_[size_t(e.scan)];
  const size_t at = size_t(e.vp) * kViewsPerLevel + size_t(e.pose.view_index % kViewsPerLevel);
  *n = int(sc.offset[at + 1] - sc.offset[at]);
  return sc.cands.data() + sc.offset[at];
}

size_t NavEnv::scan_index(const std::string& scan) const {
  return size_t(std::find(scan_names_.begin(), scan_names_.end(), scan) - scan_names_.begin());
}

void NavEnv::reset(const std::vector<NavEpisode>& episodes) {
  envs_.resize(episodes.size());
  for (size_t b = 0; b < episodes.size(); ++b) {
    const NavEpisode& ep = episodes[b];
    const std::string where = "episode " + std::to_string(b) + " (" + ep.scan + ")";
    const size_t s = scan_index(ep.scan);
    if (s == scan_names_.size()) throw InputError("", where, "scan " + ep.scan + " is not one of the environment's");
    const HouseGraph& g = *scans_[s].graph;
    const int start = g.index(ep.start), goal = g.index(ep.goal);
    if (start < 0 || !g.included(start)) throw InputError("", where, "unknown start viewpoint " + ep.start);
    if (goal < 0 || !g.included(goal)) throw InputError("", where, "unknown goal viewpoint " + ep.goal);
    if (!scans_[s].paths.reachable(start, goal))
      throw InputError("", where, "the goal " + ep.goal + " cannot be reached from " + ep.start);
    Env& e = envs_[b];
    e.scan = int(s);
    e.vp = start;
    e.goal = goal;
    e.steps = 0;
    e.done = false;
    e.pose = discretized_pose(ep.heading, 0);
    e.trajectory.clear();
    e.trajectory.reserve(size_t(o_.max_steps) + 1);
    e.trajectory.push_back(start);
  }
}

void NavEnv::step(const std::vector<int>& actions) {
  if (actions.size() != envs_.size()) throw InputError("", "actions", "one action per environment of the batch");
  for (size_t b = 0; b < envs_.size(); ++b) {
    Env& e = envs_[b];
    if (e.done) continue;
    const int a = actions[b];
    if (a == 0) {
      e.done = true;
      continue;
    }
    int n;
    const ActionCandidate* c = candidates_of(e, &n);
    if (a < 0 || a > n)
      throw InputError("", "environment " + std::to_string(b), "action " + std::to_string(a) + " is not STOP or one of " +
                                                                  std::to_string(n) + " candidates");
    const ActionCandidate& to = c[a - 1];
    // The teacher's semantics: turn to the candidate's view, move, keep the heading.
    e.pose = {view_heading(to.view_index), view_elevation(to.view_index), to.view_index};
    e.vp = to.viewpoint;
    e.trajectory.push_back(e.vp);
    if (++e.steps >= o_.max_steps) e.done = true;
  }
}

bool NavEnv::all_done() const {
  return std::all_of(envs_.begin(), envs_.end(), [](const Env& e) { return e.done; });
}

int NavEnv::num_candidates(size_t b) const {
  int n;
  candidates_of(envs_[b], &n);
  return n;
}

const ActionCandidate& NavEnv::candidate(size_t b, int k) const {
  int n;
  const ActionCandidate* c = candidates_of(envs_[b], &n);
  if (k < 1 || k > n) throw std::out_of_range("candidate index");
  return c[k - 1];
}

int NavEnv::teacher_action(size_t b) const {
  const Env& e = envs_[b];
  if (e.vp == e.goal) return 0;
  const int next = scans_[size_t(e.scan)].paths.next_hop(e.vp, e.goal);
  int n;
  const ActionCandidate* c = candidates_of(e, &n);
  for (int k = 0; k < n; ++k)
    if (c[k].viewpoint == next) return k + 1;
  return 0;  // unreachable: reset refuses goals that cannot be reached
}

double NavEnv::distance_to_goal(size_t b) const {
  const Env& e = envs_[b];
  return scans_[size_t(e.scan)].paths.distance(e.vp, e.goal);
}

void NavEnv::observe(size_t b, float* views, float* candidates) const {
  const Env& e = envs_[b];
  const Scan& sc = scans_[size_t(e.scan)];
  const size_t F = size_t(feature_dim());
  if (store_ && !o_.blind) {
    const int64_t row = sc.feature_row[size_t(e.vp)];
    if (row < 0) throw InputError(store_->dir(), feature_key(sc.graph->scan(), sc.graph->id(e.vp)), "no features for this viewpoint");
    store_->get(size_t(row), stored_.data());
  }
  const float* orient = &view_orientation_[size_t(e.pose.view_index % kViewsPerLevel) * kNumViews * kOrientationDim];
  panorama_input(stored_.data(), dim_, orient, views);
  if (!candidates) return;
  int n;
  const ActionCandidate* c = candidates_of(e, &n);
  std::fill(candidates + size_t(n) * F, candidates + size_t(max_candidates_) * F, 0.0f);
  for (int k = 0; k < n; ++k) {
    view_input(stored_.data(), dim_, c[k].view_index, c[k].rel_heading, c[k].rel_elevation, o_.layout,
               candidates + size_t(k) * F);
  }
}

}  // namespace navforge
