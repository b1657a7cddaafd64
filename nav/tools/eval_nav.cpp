// eval-nav: an R2R leaderboard submission + R2R-format splits + house graphs -> TL, NE, SR, OSR,
// SPL, nDTW, SDTW and CLS per split and in total (docs/navigation.md).
#include <cstdio>
#include <filesystem>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/nav/metrics.h"

using namespace navforge;

namespace {
nlohmann::ordered_json to_json(const EpisodeScores& s) {
  return {{"TL", s.tl}, {"NE", s.ne}, {"SR", s.sr}, {"OSR", s.osr}, {"SPL", s.spl}, {"nDTW", s.ndtw},
          {"SDTW", s.sdtw}, {"CLS", s.cls}, {"steps", s.steps}, {"shortest", s.shortest}};
}
nlohmann::ordered_json to_json(const NavScores& s) {
  nlohmann::ordered_json j = to_json(s.mean);
  j["episodes"] = s.episodes;
  return j;
}
void print_row(const std::string& name, const NavScores& s) {
  const EpisodeScores& m = s.mean;
  std::printf("%-14s %7lld %6.2f %6.2f %6.3f %6.3f %6.3f %6.3f %6.3f %6.3f\n", name.c_str(), (long long)s.episodes, m.tl,
              m.ne, m.sr, m.osr, m.spl, m.ndtw, m.sdtw, m.cls);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Score navigation trajectories (R2R's submission format) with R2R's metrics and nDTW/SDTW/CLS.", "eval-nav"};
  std::string conn, trajectories, out, per_episode;
  std::vector<std::string> split_args;
  int threads = int(std::max(1u, std::thread::hardware_concurrency()));
  add_connectivity_option(app, &conn);
  app.add_option("--split", split_args, "NAME=FILE or FILE: an R2R-format split (repeatable)")->required();
  app.add_option("--trajectories", trajectories, "the submission: [{instr_id, trajectory: [[vp, heading, elevation], ...]}]")
      ->required();
  app.add_option("-o,--output", out, "metrics JSON (per split and total)");
  app.add_option("--per-episode", per_episode, "also every episode's scores, as JSON by instr_id");
  add_threads_option(app, &threads);
  return tool_main(app, argc, argv, [&] {
    std::vector<std::pair<std::string, std::string>> splits;
    for (const std::string& a : split_args) {
      const auto eq = a.find('=');
      if (eq == std::string::npos) splits.emplace_back(std::filesystem::path(a).stem().string(), a);
      else splits.emplace_back(a.substr(0, eq), a.substr(eq + 1));
    }
    const NavEvaluation e = evaluate_navigation(conn, splits, trajectories, threads);
    std::printf("%-14s %7s %6s %6s %6s %6s %6s %6s %6s %6s\n", "split", "episodes", "TL", "NE", "SR", "OSR", "SPL", "nDTW",
                "SDTW", "CLS");
    nlohmann::ordered_json j = {{"splits", nlohmann::ordered_json::object()}};
    for (const SplitScores& s : e.splits) {
      print_row(s.name, s.scores);
      j["splits"][s.name] = to_json(s.scores);
    }
    if (e.splits.size() > 1) print_row("total", e.total);
    j["total"] = to_json(e.total);
    if (!out.empty()) write_file_atomic(out, j.dump(2) + "\n");
    if (!per_episode.empty()) {
      nlohmann::ordered_json p = nlohmann::ordered_json::object();
      for (auto& [id, s] : e.episodes) p[id] = to_json(s);
      write_file_atomic(per_episode, p.dump(1) + "\n");
    }
  });
}
