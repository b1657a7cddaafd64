// House graphs and shortest paths: against an independent algorithm and against R2R.
#include <cmath>

#include "navforge/formats/connectivity.h"
#include "navforge/formats/r2r.h"
#include "navforge/sampler/house_graph.h"
#include "test_util.h"

using namespace navforge;

namespace {
std::vector<HouseGraph> all_graphs() { return load_graphs(test::connectivity_dir(), list_scans(test::connectivity_dir()), 2); }

// Checks an R2R record against the graph; returns "" when it is a shortest path whose
// distance is the geodesic distance to 2 decimals.
std::string check_shortest(const HouseGraph& g, const AllPairs& ap, const R2RPath& p) {
  std::vector<int> walk;
  for (auto& id : p.path) {
    int i = g.index(id);
    if (i < 0) return "unknown viewpoint " + id;
    walk.push_back(i);
  }
  double len = walk_length(g, walk);
  if (len < 0) return "not a walk along edges";
  double geo = ap.distance(walk.front(), walk.back());
  if (len > geo + 1e-9) return "walk of " + std::to_string(len) + " m, shortest " + std::to_string(geo) + " m";
  if (std::abs(geo - p.distance) > 0.005 + 1e-9) return "distance " + std::to_string(p.distance) + " vs " + std::to_string(geo);
  return "";
}
}  // namespace

TEST(HouseGraph, DijkstraAgreesWithFloydWarshallOnAllNinetyScans) {
  NAVFORGE_NEED_SHARED();
  size_t edges = 0, checked = 0;
  for (const HouseGraph& g : all_graphs()) {
    edges += g.num_edges();
    const int n = g.size();
    // Floyd-Warshall on the adjacency straight from the file (not the graph's CSR).
    const auto& c = g.connectivity();
    std::vector<double> d(size_t(n) * size_t(n), INFINITY);
    for (int i = 0; i < n; ++i) {
      if (!c.viewpoints[size_t(i)].included) continue;
      d[size_t(i) * size_t(n) + size_t(i)] = 0;
      for (int j = 0; j < n; ++j)
        if (c.viewpoints[size_t(i)].unobstructed[size_t(j)] && c.viewpoints[size_t(j)].included && i != j) {
          auto a = c.viewpoints[size_t(i)].position(), b = c.viewpoints[size_t(j)].position();
          d[size_t(i) * size_t(n) + size_t(j)] = std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
        }
    }
    for (int k = 0; k < n; ++k)
      for (int i = 0; i < n; ++i) {
        double dik = d[size_t(i) * size_t(n) + size_t(k)];
        if (dik == INFINITY) continue;
        for (int j = 0; j < n; ++j) {
          double& dij = d[size_t(i) * size_t(n) + size_t(j)];
          dij = std::min(dij, dik + d[size_t(k) * size_t(n) + size_t(j)]);
        }
      }
    AllPairs ap(g);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (!g.included(i) || !g.included(j)) continue;
        double fw = d[size_t(i) * size_t(n) + size_t(j)];
        ASSERT_EQ(ap.reachable(i, j), fw != INFINITY) << g.scan() << " " << i << " " << j;
        if (fw == INFINITY) continue;
        ASSERT_NEAR(ap.distance(i, j), fw, 1e-9) << g.scan();
        auto path = ap.path(i, j);
        ASSERT_EQ(int(path.size()) - 1, ap.hops(i, j));
        ASSERT_NEAR(walk_length(g, path), fw, 1e-9);
        if (i != j) {
          ASSERT_EQ(ap.next_hop(i, j), path[1]);
        }
        ++checked;
      }
  }
  EXPECT_EQ(edges, 21468u);
  EXPECT_GT(checked, 1000000u);
}

TEST(HouseGraph, EveryR2RTrainPathIsAShortestPath) {
  NAVFORGE_NEED_SHARED();
  auto graphs = all_graphs();
  std::map<std::string, std::pair<const HouseGraph*, std::unique_ptr<AllPairs>>> by_scan;
  for (auto& g : graphs) by_scan[g.scan()] = {&g, std::make_unique<AllPairs>(g)};
  auto train = read_r2r(test::r2r_file("train"));
  int bad = 0;
  for (auto& p : train) {
    auto& [g, ap] = by_scan.at(p.scan);
    std::string why = check_shortest(*g, *ap, p);
    if (!why.empty() && bad++ < 5) ADD_FAILURE() << "path_id " << p.path_id << ": " << why;
  }
  EXPECT_EQ(bad, 0);

  // val_seen: all but path 4554, where the released graph has a shorter route than the one
  // R2R recorded.
  std::vector<int64_t> exceptions;
  for (auto& p : read_r2r(test::r2r_file("val_seen"))) {
    auto& [g, ap] = by_scan.at(p.scan);
    if (!check_shortest(*g, *ap, p).empty()) exceptions.push_back(p.path_id);
  }
  EXPECT_EQ(exceptions, std::vector<int64_t>{4554});
}

TEST(HouseGraph, ExcludedViewpointsAreIsolated) {
  NAVFORGE_NEED_SHARED();
  size_t excluded = 0;
  for (const HouseGraph& g : all_graphs())
    for (int i = 0; i < g.size(); ++i) {
      if (g.included(i)) continue;
      ++excluded;
      EXPECT_TRUE(g.neighbours(i).empty());
      for (int j = 0; j < g.size(); ++j)
        for (const Edge& e : g.neighbours(j)) ASSERT_NE(e.to, i);
    }
  EXPECT_EQ(excluded, 10800u - 10567u);
}
