#include "navforge/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "navforge/formats/connectivity.h"
#include "navforge/formats/conventions.h"
#include "navforge/formats/error.h"
#include "navforge/views/skybox.h"

namespace navforge {
namespace fs = std::filesystem;

bool Simulator::set_elevation_limits(double min, double max) {
  if (min < 0.0 && min > -kPi / 2 && max > 0.0 && max < kPi / 2) {
    settings_.min_elevation = min;
    settings_.max_elevation = max;
    return true;
  }
  return false;
}

void Simulator::initialize() {
  if (initialized_) return;
  if (settings_.batch_size < 1) throw std::invalid_argument("navforge_sim: the batch size must be at least 1");
  if (settings_.rendering && settings_.depth)
    throw std::invalid_argument("navforge_sim: depth images are not supported: skyboxes hold no depth "
                                "(call setDepthEnabled(False), or setRenderingEnabled(False))");
  if (settings_.rendering) {
    if (settings_.width <= 0 || settings_.height <= 0 || !(settings_.vfov > 0 && settings_.vfov < kPi))
      throw std::invalid_argument("navforge_sim: camera resolution and vertical field of view must be positive");
    // The renderer takes degrees. Callers pass radians(whole degrees), so the conversion back is
    // rounded to a millionth of a degree: the rays are then featurize's to the bit.
    const double degrees = std::round(settings_.vfov * 180 / kPi * 1e6) / 1e6;
    renderer_ = std::make_unique<ViewRenderer>(ViewGeometry{settings_.width, settings_.height, degrees});
  }
  // The scans MatterSim knows: scans.txt, or (navforge's own worlds) every connectivity file.
  const std::string list = settings_.nav_graph_path + "/scans.txt";
  std::vector<std::string> scans;
  if (fs::exists(list)) {
    std::ifstream in(list);
    std::copy(std::istream_iterator<std::string>(in), std::istream_iterator<std::string>(), std::back_inserter(scans));
  } else if (fs::is_directory(settings_.nav_graph_path)) {
    scans = list_scans(settings_.nav_graph_path);
  }
  if (scans.empty())
    throw std::invalid_argument("MatterSim: Could not open list of scans at: " + list + ", is path valid?");
  for (auto& s : scans) graphs_[s] = nullptr;  // loaded on first use
  if (!settings_.feature_store.empty()) {
    try {
      store_ = std::make_unique<FeatureStore>(settings_.feature_store);
    } catch (const InputError& e) {
      throw std::invalid_argument(std::string("navforge_sim: ") + e.what());
    }
  }
  viewpoint_rng_.seed(std::minstd_rand0::result_type(settings_.seed));
  states_.assign(settings_.batch_size, SimState{});
  initialized_ = true;
}

const HouseGraph& Simulator::graph(const std::string& scan) const {
  auto it = graphs_.find(scan);
  if (it == graphs_.end())
    throw std::out_of_range("navforge_sim: ScanId: " + scan + " is not in the navigation graphs at " +
                            settings_.nav_graph_path);
  if (!it->second) {
    const std::string file = connectivity_file(settings_.nav_graph_path, scan);
    if (!fs::exists(file))
      throw std::invalid_argument("MatterSim: Could not open navigation graph file: " + file + ", is path valid?");
    try {
      it->second = std::make_unique<HouseGraph>(HouseGraph::load(settings_.nav_graph_path, scan));
    } catch (const InputError& e) {
      throw std::invalid_argument(std::string("navforge_sim: ") + e.what());
    }
  }
  return *it->second;
}

int Simulator::viewpoint_index(const HouseGraph& g, const std::string& viewpoint) const {
  const int ix = g.index(viewpoint);
  if (ix < 0) throw std::invalid_argument("MatterSim: Could not find viewpointId: " + viewpoint + ", is viewpoint id valid?");
  if (!g.included(ix))
    throw std::invalid_argument("MatterSim: ViewpointId: " + viewpoint + ", is excluded from the connectivity graph.");
  return ix;
}

void Simulator::check_batch(size_t n, const char* what) const {
  if (n != states_.size()) {
    std::ostringstream msg;
    msg << "navforge_sim: " << what << " has " << n << " entries for a batch of " << states_.size();
    throw std::out_of_range(msg.str());
  }
}

// MatterSim's setHeadingElevation: heading into [0, 2 pi), then either the discretized snap or
// the elevation clamped to its limits.
void Simulator::set_pose(SimState& s, double heading, double elevation) const {
  if (settings_.discretized) {
    const AgentPose p = discretized_pose(heading, elevation);
    s.heading = p.heading;
    s.elevation = p.elevation;
    s.viewIndex = unsigned(p.view_index);
    return;
  }
  s.heading = wrap_two_pi(heading);
  s.elevation = std::clamp(elevation, settings_.min_elevation, settings_.max_elevation);
}

void Simulator::populate(SimState& s) const {
  const HouseGraph& g = graph(s.scanId);
  Camera cam;
  cam.width = settings_.width;
  cam.height = settings_.height;
  cam.vfov = settings_.vfov;
  const std::vector<Candidate> locs =
      navigable_locations(g, int(s.location.ix), s.heading, s.elevation, cam, settings_.restricted);
  s.navigableLocations.clear();
  s.navigableLocations.push_back(s.location);
  for (size_t k = 1; k < locs.size(); ++k) {
    const Candidate& c = locs[k];
    const Vec3& p = g.position(c.viewpoint);
    s.navigableLocations.push_back(
        {g.id(c.viewpoint), unsigned(c.viewpoint), p[0], p[1], p[2], c.rel_heading, c.rel_elevation, c.distance});
  }
}

void Simulator::render(SimState& s) {
  const std::string key = feature_key(s.scanId, s.location.viewpointId);
  auto it = atlases_.find(key);
  if (it == atlases_.end()) {
    Skybox sky;
    try {
      sky = load_skybox(skybox_dir(settings_.dataset_path, s.scanId), s.location.viewpointId, SkyboxLayout::kAuto);
    } catch (const InputError& e) {
      throw std::invalid_argument("MatterSim: Could not open skybox RGB files at: " +
                                  skybox_dir(settings_.dataset_path, s.scanId) + "/" + s.location.viewpointId +
                                  "_skybox_small.jpg (" + e.what() + ")");
    }
    lru_.push_front(key);
    it = atlases_.emplace(key, std::make_pair(Atlas{ViewRenderer::make_atlas(sky), sky.faces[0].rows}, lru_.begin())).first;
    while (atlases_.size() > std::max(1u, settings_.cache_size)) {
      atlases_.erase(lru_.back());
      lru_.pop_back();
    }
  } else {
    lru_.splice(lru_.begin(), lru_, it->second.second);
  }
  const HouseGraph& g = graph(s.scanId);
  s.rgb = renderer_->render(it->second.first.atlas, it->second.first.face, g.viewpoint(int(s.location.ix)).pose,
                            s.heading, s.elevation);
}

void Simulator::new_episode(const std::vector<std::string>& scan, const std::vector<std::string>& viewpoint,
                            const std::vector<double>& heading, const std::vector<double>& elevation) {
  initialize();
  check_batch(scan.size(), "scanId");
  check_batch(viewpoint.size(), "viewpointId");
  check_batch(heading.size(), "heading");
  check_batch(elevation.size(), "elevation");
  // Everything is checked before any state changes, so a bad call leaves the episode as it was.
  std::vector<int> ix(scan.size());
  for (size_t i = 0; i < scan.size(); ++i) ix[i] = viewpoint_index(graph(scan[i]), viewpoint[i]);
  std::vector<SimState> next(states_.size());
  for (size_t i = 0; i < next.size(); ++i) {
    SimState& s = next[i];
    s.scanId = scan[i];
    set_pose(s, heading[i], elevation[i]);
    const HouseGraph& g = graph(scan[i]);
    const Vec3& p = g.position(ix[i]);
    s.location = {viewpoint[i], unsigned(ix[i]), p[0], p[1], p[2], 0, 0, 0};
    populate(s);
    if (settings_.rendering) render(s);
  }
  states_ = std::move(next);
  episode_ = true;
}

void Simulator::new_random_episode(const std::vector<std::string>& scan) {
  initialize();
  std::vector<std::string> viewpoint;
  std::vector<double> heading;
  std::minstd_rand0 heading_rng;  // MatterSim draws the headings from a fresh default engine each call
  std::uniform_real_distribution<double> uniform(0.0, 2 * kPi);
  for (const std::string& s : scan) {
    const HouseGraph& g = graph(s);
    std::uniform_int_distribution<int> pick(0, g.size() - 1);
    const int start = pick(viewpoint_rng_);
    int ix = start;
    while (!g.included(ix)) {  // never start at an excluded viewpoint
      if (++ix >= g.size()) ix = 0;
      if (ix == start) throw std::logic_error("MatterSim: ScanId: " + s + " has no included viewpoints!");
    }
    viewpoint.push_back(g.id(ix));
    heading.push_back(uniform(heading_rng));
  }
  new_episode(scan, viewpoint, heading, std::vector<double>(scan.size(), 0.0));
}

void Simulator::make_action(const std::vector<int64_t>& index, const std::vector<double>& heading,
                            const std::vector<double>& elevation) {
  if (!initialized_ || !episode_) throw std::runtime_error("MatterSim: newEpisode must be called before makeAction");
  check_batch(index.size(), "index");
  check_batch(heading.size(), "heading");
  check_batch(elevation.size(), "elevation");
  for (size_t i = 0; i < states_.size(); ++i)
    if (index[i] < 0 || size_t(index[i]) >= states_[i].navigableLocations.size()) {
      std::ostringstream msg;
      msg << "MatterSim: Invalid action index: " << index[i] << " in environment " << i << " of " << states_.size();
      throw std::domain_error(msg.str());
    }
  for (size_t i = 0; i < states_.size(); ++i) {
    SimState& s = states_[i];
    s.location = s.navigableLocations[size_t(index[i])];
    s.location.rel_heading = s.location.rel_elevation = s.location.rel_distance = 0;
    s.step += 1;
    double h = heading[i], e = elevation[i];
    if (settings_.discretized) {  // one 30-degree step in the sign of each
      h = h > 0 ? kViewStep : h < 0 ? -kViewStep : 0.0;
      e = e > 0 ? kViewStep : e < 0 ? -kViewStep : 0.0;
    }
    set_pose(s, s.heading + h, s.elevation + e);
    populate(s);
    if (settings_.rendering) render(s);
  }
}

std::vector<float> Simulator::features(size_t i) const {
  if (!store_) return {};
  const SimState& s = states_.at(i);
  const std::string key = feature_key(s.scanId, s.location.viewpointId);
  if (!store_->contains(key))
    throw std::invalid_argument("navforge_sim: " + key + " has no features in " + settings_.feature_store);
  return store_->get(key);
}

void Simulator::close() {
  initialized_ = episode_ = false;
  states_.clear();
  atlases_.clear();
  lru_.clear();
  renderer_.reset();
  store_.reset();
  graphs_.clear();
}

}  // namespace navforge
