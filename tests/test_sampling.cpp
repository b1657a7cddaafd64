// Trajectory sampling: constraints, shortest paths, determinism across threads and shards.
#include <cmath>

#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/sampler/geometry.h"
#include "navforge/sampler/sampling.h"
#include "test_util.h"

using namespace navforge;

namespace {
std::vector<std::string> train_scans() {
  std::set<std::string> s;
  for (auto& p : read_r2r(test::r2r_file("train"))) s.insert(p.scan);
  return {s.begin(), s.end()};
}

// Grid houses from make-grid-world: geodesic = spacing * Manhattan distance.
std::vector<HouseGraph> grid_houses(const test::TempDir& dir) {
  auto r = test::run(test::tool("make-grid-world") + " --houses 3 --min-side 3 --max-side 6 --seed 5 -o " + dir.file("grid"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return load_graphs(dir.file("grid"), list_scans(dir.file("grid")));
}
}  // namespace

TEST(Sampling, GridHousesMatchClosedFormGeodesics) {
  test::TempDir dir;
  auto graphs = grid_houses(dir);
  SampleOptions o;
  o.enumerate_all = true;
  o.min_edges = 1;
  o.max_edges = 100;
  o.min_distance = 0;
  auto r = sample_paths(graphs, o);
  auto paths = r.to_r2r(graphs);
  // Every ordered pair of distinct viewpoints of each (connected) grid.
  int64_t expected = 0;
  for (auto& g : graphs) expected += int64_t(g.size()) * (g.size() - 1);
  EXPECT_EQ(r.selected, expected);
  std::map<std::string, const HouseGraph*> by_scan;
  for (auto& g : graphs) by_scan[g.scan()] = &g;
  for (auto& p : paths) {
    int r0, c0, r1, c1;
    ASSERT_EQ(std::sscanf(p.path.front().c_str() + 8, "r%d_c%d", &r0, &c0), 2);
    ASSERT_EQ(std::sscanf(p.path.back().c_str() + 8, "r%d_c%d", &r1, &c1), 2);
    int manhattan = std::abs(r0 - r1) + std::abs(c0 - c1);
    ASSERT_EQ(int(p.path.size()) - 1, manhattan);
    ASSERT_NEAR(p.distance, 2.0 * manhattan, 1e-9);
  }
}

TEST(Sampling, ConstraintsHoldAndPathsAreShortest) {
  NAVFORGE_NEED_SHARED();
  auto graphs = load_graphs(test::connectivity_dir(), {"17DRP5sb8fy", "1LXtFkjw3qL", "2n8kARJN3HM"});
  SampleOptions o;
  o.num_paths = 3000;
  o.min_edges = 3;
  o.max_edges = 5;
  o.min_distance = 6;
  o.max_distance = 12;
  o.seed = 11;
  o.threads = 2;
  auto r = sample_paths(graphs, o);
  auto paths = r.to_r2r(graphs);
  ASSERT_EQ(paths.size(), 3000u);
  std::map<std::string, std::pair<const HouseGraph*, std::unique_ptr<AllPairs>>> by_scan;
  for (auto& g : graphs) by_scan[g.scan()] = {&g, std::make_unique<AllPairs>(g)};
  std::set<std::tuple<std::string, std::string, std::string>> seen;
  std::set<int64_t> ids;
  for (auto& p : paths) {
    auto& [g, ap] = by_scan.at(p.scan);
    ASSERT_TRUE(seen.insert({p.scan, p.path.front(), p.path.back()}).second) << "duplicate pair";
    ASSERT_TRUE(ids.insert(p.path_id).second);
    ASSERT_GE(p.path_id, 1'000'000);
    int edges = int(p.path.size()) - 1;
    ASSERT_GE(edges, 3);
    ASSERT_LE(edges, 5);
    std::vector<int> walk;
    for (auto& id : p.path) walk.push_back(g->index(id));
    double len = walk_length(*g, walk);
    ASSERT_GE(len, 6 - 1e-9);
    ASSERT_LE(len, 12 + 1e-9);
    ASSERT_NEAR(len, ap->distance(walk.front(), walk.back()), 1e-9);
    ASSERT_NEAR(p.distance, std::round(len * 100) / 100, 1e-12);
    ASSERT_GE(p.heading, 0);
    ASSERT_LT(p.heading, 2 * kPi);
    ASSERT_TRUE(p.instructions.empty());
  }
}

TEST(Sampling, PrevalentScaleIsEveryQualifyingPairOfTheTrainScans) {
  NAVFORGE_NEED_SHARED();
  auto graphs = load_graphs(test::connectivity_dir(), train_scans(), 2);
  ASSERT_EQ(graphs.size(), 61u);
  SampleOptions o;  // R2R defaults: 4-6 edges, >= 5 m
  o.enumerate_all = true;
  o.threads = 2;
  auto r = sample_paths(graphs, o);
  // PREVALENT's augmentation set has 178,300 paths over the train scans: exactly the number
  // of (start, goal) pairs that meet R2R's constraints.
  EXPECT_EQ(r.qualifying_pairs, 178300);
  // Every R2R train pair with 4-6 edges and >= 5 m is among them.
  std::set<std::tuple<std::string, std::string, std::string>> all;
  for (auto& p : r.to_r2r(graphs)) all.insert({p.scan, p.path.front(), p.path.back()});
  int missing = 0, eligible = 0;
  for (auto& p : read_r2r(test::r2r_file("train"))) {
    if (p.path.size() < 5 || p.distance < 5.0) continue;
    ++eligible;
    missing += !all.count({p.scan, p.path.front(), p.path.back()});
  }
  EXPECT_GT(eligible, 4500);
  EXPECT_EQ(missing, 0);
}

TEST(Sampling, SameSeedSameOutputWhateverThreadsAndShards) {
  NAVFORGE_NEED_SHARED();
  auto scans = train_scans();
  scans.resize(12);
  auto graphs = load_graphs(test::connectivity_dir(), scans, 2);
  SampleOptions o;
  o.num_paths = 5000;
  o.seed = 3;
  o.threads = 1;
  auto first = sample_paths(graphs, o);
  std::string one = first.to_json(graphs, 1);
  // The direct formatter and the generic R2R writer agree byte for byte.
  EXPECT_EQ(r2r_to_json(first.to_r2r(graphs)), one);
  o.threads = 2;
  EXPECT_EQ(sample_paths(graphs, o).to_json(graphs, 2), one);
  std::vector<R2RPath> joined;
  o.num_shards = 3;
  for (o.shard = 0; o.shard < 3; ++o.shard) {
    auto part = sample_paths(graphs, o).to_r2r(graphs);
    EXPECT_GT(part.size(), 1600u);
    joined.insert(joined.end(), part.begin(), part.end());
  }
  EXPECT_EQ(r2r_to_json(joined), one);
  o.num_shards = 1;
  o.shard = 0;
  o.seed = 4;
  EXPECT_NE(sample_paths(graphs, o).to_json(graphs), one);
}

TEST(Sampling, ExcludedPairsAreNotSampled) {
  NAVFORGE_NEED_SHARED();
  auto graphs = load_graphs(test::connectivity_dir(), train_scans(), 2);
  SampleOptions o;
  o.enumerate_all = true;
  o.threads = 2;
  add_excluded_pairs(test::r2r_file("train"), graphs, &o.excluded_pairs);
  EXPECT_GT(o.excluded_pairs.size(), 4600u);
  auto r = sample_paths(graphs, o);
  for (auto& p : r.to_r2r(graphs)) ASSERT_FALSE(o.excluded_pairs.count({p.scan, p.path.front(), p.path.back()}));
  int64_t plain = 178300;
  EXPECT_LT(r.qualifying_pairs, plain);
  o.exclude_reversed = true;
  EXPECT_LT(sample_paths(graphs, o).qualifying_pairs, r.qualifying_pairs);
}

TEST(Sampling, ImpossibleConstraintsAreInputErrors) {
  NAVFORGE_NEED_SHARED();
  auto graphs = load_graphs(test::connectivity_dir(), {"17DRP5sb8fy"});
  SampleOptions o;
  o.num_paths = 10;
  o.min_edges = 5;
  o.max_edges = 4;
  EXPECT_THROW(sample_paths(graphs, o), InputError);
  o.max_edges = 6;
  o.num_paths = 1'000'000;  // a small house has far fewer pairs
  try {
    sample_paths(graphs, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pairs meet the constraints"), std::string::npos) << e.what();
  }
  o.num_paths = 1;
  o.min_distance = 500;
  o.max_distance = 600;
  EXPECT_THROW(sample_paths(graphs, o), InputError);
}

TEST(Sampling, StatisticsReportShowsBothColumns) {
  NAVFORGE_NEED_SHARED();
  auto train = read_r2r(test::r2r_file("train"));
  std::string s = path_statistics(train, &train, "R2R_train");
  EXPECT_NE(s.find("mean metres"), std::string::npos);
  EXPECT_NE(s.find("9.91"), std::string::npos);  // R2R train's mean geodesic distance
  EXPECT_NE(s.find("4675"), std::string::npos);
}

TEST(Sampling, MatchingAReferenceReproducesR2RTrainStatistics) {
  NAVFORGE_NEED_SHARED();
  auto graphs = load_graphs(test::connectivity_dir(), train_scans(), 2);
  auto train = read_r2r(test::r2r_file("train"));
  SampleOptions o;
  o.num_paths = 20000;
  o.threads = 2;
  o.target_histogram = reference_histogram(train);
  auto paths = sample_paths(graphs, o).to_r2r(graphs);
  ASSERT_EQ(paths.size(), 20000u);
  auto mine = reference_histogram(paths);
  // Marginals over edges and over whole metres follow R2R train's within 1.5 points.
  std::map<int, double> e_ref, e_mine, d_ref, d_mine;
  for (auto& [bin, f] : o.target_histogram) e_ref[bin.first] += f, d_ref[bin.second] += f;
  for (auto& [bin, f] : mine) e_mine[bin.first] += f, d_mine[bin.second] += f;
  for (int e = 4; e <= 6; ++e) EXPECT_NEAR(e_mine[e], e_ref[e], 0.015) << e << " edges";
  for (int d = 5; d <= 20; ++d) EXPECT_NEAR(d_mine[d], d_ref[d], 0.015) << d << " m";
  double mean = 0, mean_ref = 0;
  for (auto& p : paths) mean += p.distance / double(paths.size());
  for (auto& p : train) mean_ref += p.distance / double(train.size());
  EXPECT_NEAR(mean, mean_ref, 0.3);
  // Uniform sampling, for contrast, is visibly longer (R2R favours short paths).
  o.target_histogram.clear();
  double uniform = 0;
  for (auto& p : sample_paths(graphs, o).to_r2r(graphs)) uniform += p.distance / 20000.0;
  EXPECT_GT(uniform, mean_ref + 0.8);
}
