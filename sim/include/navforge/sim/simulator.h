#pragma once
// A batched simulator with the Matterport3D Simulator's semantics (docs/simulator.md), without
// OpenGL: navigation over house graphs (Matterport connectivity files, or graphs navforge built
// from meshes), observations rendered on the CPU from skyboxes (featurize's renderer, which
// matches MatterSim's pixels) or read from a feature store. The Python module navforge_sim
// exposes it as MatterSim's Python API; the conventions are docs/conventions.md's.
#include <array>
#include <list>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include <opencv2/core.hpp>

#include "navforge/features/feature_store.h"
#include "navforge/sampler/geometry.h"
#include "navforge/sampler/house_graph.h"
#include "navforge/views/skybox.h"

namespace navforge {

// MatterSim's exception classes, so Python sees the same types (pybind11 turns
// std::invalid_argument and std::domain_error into ValueError, std::out_of_range into
// IndexError, std::runtime_error into RuntimeError).
struct SimViewpoint {
  std::string viewpointId;
  unsigned int ix = 0;
  double x = 0, y = 0, z = 0;
  double rel_heading = 0, rel_elevation = 0, rel_distance = 0;
};

struct SimState {
  std::string scanId;
  unsigned int step = 0;
  cv::Mat rgb;  // height × width BGR uint8 when rendering, else empty
  SimViewpoint location;
  double heading = 0, elevation = 0;
  unsigned int viewIndex = 0;
  std::vector<SimViewpoint> navigableLocations;
};

struct SimSettings {
  std::string dataset_path = "./data/v1/scans/";  // <scan>/matterport_skybox_images/
  std::string nav_graph_path = "./connectivity";   // <scan>_connectivity.json (and scans.txt)
  std::string feature_store;                       // optional: observations without rendering
  int width = 320, height = 240;
  double vfov = 0.8;  // radians
  double min_elevation = -0.94, max_elevation = 0.94;
  bool rendering = true, discretized = false, depth = false, preloading = false, restricted = true;
  unsigned int batch_size = 1, cache_size = 200;
  int seed = 1;
};

class Simulator {
 public:
  Simulator() = default;
  // MatterSim's setters: most take effect only before initialize() (the Python layer ignores
  // them after, as MatterSim does); the camera and the elevation limits apply at any time.
  SimSettings& settings() { return settings_; }
  const SimSettings& settings() const { return settings_; }
  bool set_elevation_limits(double min, double max);
  void initialize();
  bool initialized() const { return initialized_; }
  void new_episode(const std::vector<std::string>& scan, const std::vector<std::string>& viewpoint,
                   const std::vector<double>& heading, const std::vector<double>& elevation);
  void new_random_episode(const std::vector<std::string>& scan);
  void make_action(const std::vector<int64_t>& index, const std::vector<double>& heading,
                   const std::vector<double>& elevation);
  const std::vector<SimState>& states() const { return states_; }
  // The store's [views, dim] features of state i's viewpoint (empty without a store).
  std::vector<float> features(size_t i) const;
  const FeatureStore* feature_store() const { return store_.get(); }
  void close();

 private:
  const HouseGraph& graph(const std::string& scan) const;
  int viewpoint_index(const HouseGraph& g, const std::string& viewpoint) const;
  void set_pose(SimState& s, double heading, double elevation) const;
  void populate(SimState& s) const;
  void render(SimState& s);
  void check_batch(size_t n, const char* what) const;

  SimSettings settings_;
  bool initialized_ = false, episode_ = false;
  mutable std::map<std::string, std::unique_ptr<HouseGraph>> graphs_;  // loaded on first use
  std::vector<SimState> states_;
  std::unique_ptr<FeatureStore> store_;
  std::unique_ptr<ViewRenderer> renderer_;
  std::minstd_rand0 viewpoint_rng_;  // MatterSim's NavGraph generator (std::default_random_engine)
  // Skybox atlases, least recently used first out (MatterSim's cache of cube maps).
  struct Atlas {
    cv::Mat atlas;
    int face = 0;
  };
  std::list<std::string> lru_;
  std::unordered_map<std::string, std::pair<Atlas, std::list<std::string>::iterator>> atlases_;
};

}  // namespace navforge
