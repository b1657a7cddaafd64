#include "navforge/sampler/house_graph.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <optional>

#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"

namespace navforge {

HouseGraph::HouseGraph(Connectivity c) : conn_(std::move(c)) {
  const int n = size();
  positions_.resize(size_t(n));
  for (int i = 0; i < n; ++i) {
    const std::array<double, 3> p = conn_.viewpoints[size_t(i)].position();
    positions_[size_t(i)] = Vec3(p[0], p[1], p[2]);
    index_.emplace(id(i), i);
  }
  offsets_.assign(size_t(n) + 1, 0);
  for (int i = 0; i < n; ++i) {
    if (included(i))
      for (int j = 0; j < n; ++j)
        if (j != i && included(j) && conn_.viewpoints[size_t(i)].unobstructed[size_t(j)]) {
          edges_.push_back({j, (positions_[size_t(i)] - positions_[size_t(j)]).norm()});
        }
    offsets_[size_t(i) + 1] = edges_.size();
  }
}

HouseGraph HouseGraph::load(const std::string& dir, const std::string& scan) {
  return HouseGraph(read_connectivity(connectivity_file(dir, scan), scan));
}

std::vector<HouseGraph> load_graphs(const std::string& dir, const std::vector<std::string>& scans, int threads) {
  std::vector<std::optional<HouseGraph>> slots(scans.size());
  parallel_for(scans.size(), threads, [&](size_t i) { slots[i].emplace(HouseGraph::load(dir, scans[i])); });
  std::vector<HouseGraph> graphs;
  graphs.reserve(scans.size());
  for (auto& s : slots) graphs.push_back(std::move(*s));
  return graphs;
}

int HouseGraph::index(const std::string& viewpoint) const {
  auto it = index_.find(viewpoint);
  return it == index_.end() ? -1 : it->second;
}

std::vector<int> HouseGraph::walk(const std::vector<std::string>& path, const std::string& file,
                                  const std::string& record) const {
  std::vector<int> out;
  for (auto& vp : path) {
    out.push_back(index(vp));
    if (out.back() < 0) throw InputError(file, record, "viewpoint '" + vp + "' is not in scan " + scan());
  }
  return out;
}

int HouseGraph::num_included() const {
  int k = 0;
  for (int i = 0; i < size(); ++i) k += included(i);
  return k;
}

void AllPairs::compute(const HouseGraph& g) {
  n_ = g.size();
  const size_t nn = size_t(n_) * size_t(n_);
  dist_.assign(nn, std::numeric_limits<double>::infinity());
  pred_.assign(nn, -1);
  hops_.assign(nn, -1);
  using Item = std::pair<double, int>;
  std::vector<char> done(static_cast<size_t>(n_));
  // A binary heap on one reused vector: std::priority_queue's own operations (push_heap,
  // pop_heap, same order) without a fresh allocation per source.
  std::vector<Item> heap;
  const std::greater<Item> later;
  for (int s = 0; s < n_; ++s) {
    if (!g.included(s)) continue;
    double* dist = &dist_[idx(s, 0)];
    int32_t* pred = &pred_[idx(s, 0)];
    int16_t* hops = &hops_[idx(s, 0)];
    std::fill(done.begin(), done.end(), 0);
    heap.clear();
    dist[s] = 0;
    hops[s] = 0;
    pred[s] = s;
    heap.push_back({0.0, s});
    while (!heap.empty()) {
      std::pop_heap(heap.begin(), heap.end(), later);
      auto [d, u] = heap.back();
      heap.pop_back();
      if (done[size_t(u)]) continue;
      done[size_t(u)] = 1;
      for (const Edge& e : g.neighbours(u)) {
        double nd = d + e.weight;
        // Strictly shorter only: on a tie the first path found stays, as in networkx.
        if (nd < dist[e.to]) {
          dist[e.to] = nd;
          pred[e.to] = u;
          hops[e.to] = int16_t(hops[u] + 1);
          heap.push_back({nd, e.to});
          std::push_heap(heap.begin(), heap.end(), later);
        }
      }
    }
  }
}

std::vector<int> AllPairs::path(int a, int b) const {
  std::vector<int> p;
  path(a, b, &p);
  return p;
}

void AllPairs::path(int a, int b, std::vector<int>* out) const {
  out->clear();
  if (!reachable(a, b)) return;
  out->resize(size_t(hops(a, b)) + 1);
  size_t k = out->size();
  for (int v = b;; v = pred_[idx(a, v)]) {
    (*out)[--k] = v;
    if (v == a) break;
  }
}

int AllPairs::next_hop(int a, int b) const {
  if (!reachable(a, b)) return -1;
  if (a == b) return a;
  int v = b;
  while (pred_[idx(a, v)] != a) v = pred_[idx(a, v)];
  return v;
}

double walk_length(const HouseGraph& g, const std::vector<int>& walk) {
  double total = 0;
  for (size_t k = 1; k < walk.size(); ++k) {
    double w = -1;
    for (const Edge& e : g.neighbours(walk[k - 1]))
      if (e.to == walk[k]) w = e.weight;
    if (w < 0) return -1;
    total += w;
  }
  return total;
}

}  // namespace navforge
