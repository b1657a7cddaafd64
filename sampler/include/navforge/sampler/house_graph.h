#pragma once
// The navigation graph of one house, built from its connectivity file the way MatterSim and
// the R2R tools build it: an edge for every `unobstructed` pair whose ends are both
// `included`, weighted by the 3D Euclidean distance between the viewpoints' positions.
// Viewpoints keep their index in the file; excluded ones are isolated nodes.
#include <array>
#include <limits>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <Eigen/Core>

#include "navforge/formats/connectivity.h"

namespace navforge {

using Vec3 = Eigen::Vector3d;  // world coordinates, metres, z up

struct Edge {
  int to;
  double weight;
};

class HouseGraph {
 public:
  explicit HouseGraph(Connectivity c);
  static HouseGraph load(const std::string& connectivity_dir, const std::string& scan);

  const std::string& scan() const { return conn_.scan; }
  int size() const { return int(conn_.viewpoints.size()); }
  int index(const std::string& viewpoint) const;  // -1 when unknown
  // The indices of a path's viewpoints; InputError(file, record) naming the first unknown one.
  std::vector<int> walk(const std::vector<std::string>& path, const std::string& file, const std::string& record) const;
  const std::string& id(int i) const { return conn_.viewpoints[size_t(i)].image_id; }
  bool included(int i) const { return conn_.viewpoints[size_t(i)].included; }
  const Vec3& position(int i) const { return positions_[size_t(i)]; }
  const Viewpoint& viewpoint(int i) const { return conn_.viewpoints[size_t(i)]; }
  // Navigable edges out of i, in file order of the neighbours.
  std::span<const Edge> neighbours(int i) const {
    return {edges_.data() + offsets_[size_t(i)], edges_.data() + offsets_[size_t(i) + 1]};
  }
  size_t num_edges() const { return edges_.size() / 2; }  // undirected
  int num_included() const;
  const Connectivity& connectivity() const { return conn_; }

 private:
  Connectivity conn_;
  std::vector<Vec3> positions_;
  std::vector<size_t> offsets_;  // CSR
  std::vector<Edge> edges_;
  std::unordered_map<std::string, int> index_;
};

// All-pairs shortest paths by Dijkstra from every included viewpoint (graphs of Matterport
// size have a few hundred nodes: N Dijkstras with a binary heap take milliseconds, and the
// dense N x N tables are what the sampler and the geometry need anyway).
class AllPairs {
 public:
  AllPairs() = default;
  explicit AllPairs(const HouseGraph& g) { compute(g); }
  // (Re)computes for g, reusing the tables' memory: one AllPairs per thread can serve many
  // houses without fresh allocations.
  void compute(const HouseGraph& g);
  double distance(int a, int b) const { return dist_[idx(a, b)]; }  // +inf when unreachable
  bool reachable(int a, int b) const { return distance(a, b) < std::numeric_limits<double>::infinity(); }
  int hops(int a, int b) const { return hops_[idx(a, b)]; }  // edges on the path; -1 unreachable
  // The shortest path a..b (both ends included); empty when unreachable.
  std::vector<int> path(int a, int b) const;
  // The same into a caller's buffer (no allocation once it has grown).
  void path(int a, int b, std::vector<int>* out) const;
  // First step from a toward b; a when a == b, -1 when unreachable.
  int next_hop(int a, int b) const;

 private:
  size_t idx(int a, int b) const { return size_t(a) * size_t(n_) + size_t(b); }
  int n_ = 0;
  std::vector<double> dist_;
  std::vector<int32_t> pred_;  // pred_[a*n + b]: b's parent in a's shortest-path tree
  std::vector<int16_t> hops_;
};

// Loads <dir>/<scan>_connectivity.json for each scan, `threads` files at a time, in scan order.
std::vector<HouseGraph> load_graphs(const std::string& connectivity_dir, const std::vector<std::string>& scans,
                                    int threads = 1);

// Length of a walk along graph edges; InputError-free: returns -1 when two consecutive
// viewpoints are not joined by a navigable edge.
double walk_length(const HouseGraph& g, const std::vector<int>& walk);

}  // namespace navforge
