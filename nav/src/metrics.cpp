#include "navforge/nav/metrics.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <unordered_map>

#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/r2r.h"

namespace navforge {

namespace {
double path_length(const AllPairs& a, const std::vector<int>& p) {
  double l = 0;
  for (size_t k = 1; k < p.size(); ++k) l += a.distance(p[k - 1], p[k]);
  return l;
}

std::vector<int> collapse_repeats(const std::vector<int>& p) {
  std::vector<int> out;
  for (int v : p)
    if (out.empty() || out.back() != v) out.push_back(v);
  return out;
}

// Dynamic time warping of p against r with geodesic distances (Ilharco et al. 2019).
double dtw(const AllPairs& a, const std::vector<int>& p, const std::vector<int>& r) {
  const double inf = std::numeric_limits<double>::infinity();
  const size_t n = p.size(), m = r.size();
  std::vector<double> prev(m + 1, inf), cur(m + 1, inf);
  prev[0] = 0;
  for (size_t i = 1; i <= n; ++i) {
    cur[0] = inf;
    for (size_t j = 1; j <= m; ++j)
      cur[j] = a.distance(p[i - 1], r[j - 1]) + std::min({prev[j], cur[j - 1], prev[j - 1]});
    std::swap(prev, cur);
  }
  return prev[m];
}
}  // namespace

EpisodeScores score_episode(const AllPairs& a, const std::vector<int>& trajectory, const std::vector<int>& reference) {
  EpisodeScores s;
  const int start = reference.front(), goal = reference.back();
  s.steps = double(trajectory.size()) - 1;
  s.tl = path_length(a, trajectory);
  s.ne = a.distance(trajectory.back(), goal);
  s.shortest = a.distance(start, goal);
  double nearest = std::numeric_limits<double>::infinity();
  for (int v : trajectory) nearest = std::min(nearest, a.distance(v, goal));
  s.sr = s.ne < kSuccessDistance ? 1 : 0;
  s.osr = nearest < kSuccessDistance ? 1 : 0;
  s.spl = s.sr * s.shortest / std::max(s.tl, s.shortest);
  const std::vector<int> p = collapse_repeats(trajectory);
  s.ndtw = std::exp(-dtw(a, p, reference) / (double(reference.size()) * kSuccessDistance));
  s.sdtw = s.sr * s.ndtw;
  double coverage = 0;
  for (int r : reference) {
    double d = std::numeric_limits<double>::infinity();
    for (int v : p) d = std::min(d, a.distance(r, v));
    coverage += std::exp(-d / kSuccessDistance);
  }
  coverage /= double(reference.size());
  const double epl = coverage * path_length(a, reference), pl = path_length(a, p);
  const double ls = epl + std::abs(epl - pl) > 0 ? epl / (epl + std::abs(epl - pl)) : 1.0;
  s.cls = coverage * ls;
  return s;
}

NavScores average(const std::vector<EpisodeScores>& episodes) {
  NavScores out;
  out.episodes = int64_t(episodes.size());
  if (episodes.empty()) return out;
  EpisodeScores& m = out.mean;
  for (const EpisodeScores& e : episodes) {
    m.tl += e.tl, m.ne += e.ne, m.sr += e.sr, m.osr += e.osr, m.spl += e.spl;
    m.ndtw += e.ndtw, m.sdtw += e.sdtw, m.cls += e.cls, m.shortest += e.shortest, m.steps += e.steps;
  }
  const double n = double(episodes.size());
  m.tl /= n, m.ne /= n, m.sr /= n, m.osr /= n, m.spl /= n, m.ndtw /= n, m.sdtw /= n, m.cls /= n, m.shortest /= n;
  m.steps /= n;
  return out;
}

NavEvaluation evaluate_navigation(const std::string& connectivity_dir,
                                  const std::vector<std::pair<std::string, std::string>>& splits,
                                  const std::string& trajectories_file, int threads) {
  if (splits.empty()) throw OptionError("split", "no split to evaluate");
  struct Episode {
    size_t split;
    const R2RPath* path;
    std::string file;
  };
  std::vector<std::vector<R2RPath>> records(splits.size());
  std::unordered_map<std::string, Episode> episodes;
  std::set<std::string> scans;
  for (size_t s = 0; s < splits.size(); ++s) {
    records[s] = read_r2r(splits[s].second);
    for (const R2RPath& p : records[s]) {
      scans.insert(p.scan);
      for (size_t j = 0; j < p.instructions.size(); ++j) {
        const std::string id = instruction_id(p.path_id, j);
        if (!episodes.emplace(id, Episode{s, &p, splits[s].second}).second)
          throw InputError(splits[s].second, id, "instr_id " + id + " is in two splits");
      }
    }
  }
  const std::vector<Trajectory> trajectories = read_submission(trajectories_file);
  std::set<std::string> given;
  for (const Trajectory& t : trajectories) {
    if (!episodes.count(t.instr_id))
      throw InputError(trajectories_file, t.record, "instr_id " + t.instr_id + " is in none of the splits");
    given.insert(t.instr_id);
  }
  if (given.size() != episodes.size()) {
    std::vector<std::string> missing;
    for (auto& [id, e] : episodes)
      if (!given.count(id)) missing.push_back(id);
    std::sort(missing.begin(), missing.end());
    const Episode& e = episodes.at(missing.front());
    throw InputError(trajectories_file, "", std::to_string(missing.size()) + " of " + std::to_string(episodes.size()) +
                                                " instructions have no trajectory, the first instr_id " + missing.front() +
                                                " of " + e.file);
  }
  const std::vector<std::string> scan_list(scans.begin(), scans.end());
  std::vector<HouseGraph> graphs = load_graphs(connectivity_dir, scan_list, threads);
  std::vector<AllPairs> all(graphs.size());
  parallel_for(graphs.size(), threads, [&](size_t k) { all[k].compute(graphs[k]); });
  std::unordered_map<std::string, size_t> scan_of;
  for (size_t k = 0; k < graphs.size(); ++k) scan_of[graphs[k].scan()] = k;

  std::vector<EpisodeScores> scores(trajectories.size());
  parallel_for(trajectories.size(), threads, [&](size_t i) {
    const Trajectory& t = trajectories[i];
    const Episode& e = episodes.at(t.instr_id);
    const size_t k = scan_of.at(e.path->scan);
    const HouseGraph& g = graphs[k];
    const std::vector<int> reference = g.walk(e.path->path, e.file, "path_id " + std::to_string(e.path->path_id));
    std::vector<int> walk;
    for (size_t n = 0; n < t.points.size(); ++n) {
      const int v = g.index(t.points[n].viewpoint);
      if (v < 0 || !g.included(v))
        throw InputError(trajectories_file, t.record, "viewpoint " + t.points[n].viewpoint + " is " +
                                                          (v < 0 ? "not in" : "excluded from") + " scan " + e.path->scan);
      if (!walk.empty() && v != walk.back()) {
        const auto nb = g.neighbours(walk.back());
        if (std::none_of(nb.begin(), nb.end(), [&](const Edge& x) { return x.to == v; }))
          throw InputError(trajectories_file, t.record, "point " + std::to_string(n) + " jumps from " +
                                                            t.points[n - 1].viewpoint + " to " + t.points[n].viewpoint +
                                                            ", which are not neighbours in scan " + e.path->scan);
      }
      walk.push_back(v);
    }
    if (walk.front() != reference.front())
      throw InputError(trajectories_file, t.record, "the trajectory starts at " + t.points.front().viewpoint +
                                                        ", not at the episode's start " + e.path->path.front());
    scores[i] = score_episode(all[k], walk, reference);
  });

  NavEvaluation out;
  std::vector<std::vector<EpisodeScores>> by_split(splits.size());
  for (size_t i = 0; i < trajectories.size(); ++i) {
    by_split[episodes.at(trajectories[i].instr_id).split].push_back(scores[i]);
    out.episodes[trajectories[i].instr_id] = scores[i];
  }
  for (size_t s = 0; s < splits.size(); ++s) out.splits.push_back({splits[s].first, average(by_split[s])});
  out.total = average(scores);
  return out;
}

}  // namespace navforge
