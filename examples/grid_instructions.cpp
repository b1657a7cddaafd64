// make-grid-instructions: R2R-style instructions from templates for paths in the grid world,
// with turns computed from the geometry and the walls' colours (rooms.json) as landmarks:
// "Turn left and walk toward the green wall. Go straight for 4 meters. Stop near the blue wall."
// They stand in for human instructions when the demo trains a speaker. (Issue 6's houses with
// rooms and objects will have a richer generator; this one knows only turns, distances and walls.)
#include <cmath>
#include <cstdio>

#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"
#include "navforge/sampler/house_graph.h"

using namespace navforge;

namespace {
struct House {
  double box[4];          // x0, x1, y0, y1
  std::string walls[4];   // west, east, south, north
};

// The wall a horizontal heading runs toward (0 west, 1 east, 2 south, 3 north).
int wall_ahead(double heading) {
  const double x = std::sin(heading), y = std::cos(heading);
  if (std::abs(x) > std::abs(y)) return x > 0 ? 1 : 0;
  return y > 0 ? 3 : 2;
}

int nearest_wall(const House& h, const Vec3& p) {
  const double d[4] = {p[0] - h.box[0], h.box[1] - p[0], p[1] - h.box[2], h.box[3] - p[1]};
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (d[i] < d[best]) best = i;
  return best;
}

std::string capitalise(std::string s) {
  if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}

// One instruction for a walk; rng picks among phrasings.
std::string instruction(const HouseGraph& g, const House& house, const std::vector<int>& walk,
                        const std::vector<StepAction>& steps, Rng& rng) {
  auto pick = [&](std::initializer_list<const char*> options) {
    return std::string(*(options.begin() + rng.below(options.size())));
  };
  std::vector<std::string> sentences;
  size_t t = 0;
  while (t + 1 < steps.size()) {
    // A turn (or none), then every following straight step: one sentence.
    const double turn = steps[t].rel_heading * 180 / kPi;
    double metres = 0;
    size_t end = t;
    do {
      metres += walk_length(g, {walk[end], walk[end + 1]});
      ++end;
    } while (end + 1 < steps.size() && std::abs(steps[end].rel_heading) < kPi / 8);
    const double move_heading = heading_between(g.position(walk[t]), g.position(walk[t + 1]));
    const std::string wall = house.walls[wall_ahead(move_heading)] + " wall";
    std::string s;
    if (std::abs(turn) < 25) s = pick({"walk forward", "go straight", "head straight", "continue forward"});
    else if (std::abs(turn) > 135) s = pick({"turn around and walk", "turn around and go"});
    else s = std::string(turn > 0 ? "turn right" : "turn left") + pick({" and walk", " and go", " and head"});
    const int metres_rounded = int(std::lround(metres));
    switch (rng.below(3)) {
      case 0: s += " toward the " + wall; break;
      case 1: s += " " + std::to_string(metres_rounded) + (metres_rounded == 1 ? " meter" : " meters"); break;
      default: s += " " + std::to_string(metres_rounded) + " meters toward the " + wall; break;
    }
    sentences.push_back(capitalise(s) + ".");
    t = end;
  }
  const Vec3& last = g.position(walk.back());
  sentences.push_back(capitalise(pick({"stop", "wait", "stop", "stand"}) +
                                 pick({" near the ", " next to the ", " close to the "}) +
                                 house.walls[nearest_wall(house, last)] + " wall."));
  std::string text;
  for (auto& s : sentences) text += (text.empty() ? "" : " ") + s;
  return text;
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write template instructions for paths in the grid world (make-grid-world --skyboxes).",
               "make-grid-instructions"};
  std::string world, paths_file, out;
  int per_path = 3;
  uint64_t seed = 0;
  app.add_option("--world", world, "make-grid-world's output folder (connectivity + rooms.json)")->required();
  app.add_option("--paths", paths_file, "R2R-format paths")->required();
  app.add_option("-o,--output", out, "output R2R JSON")->required();
  app.add_option("-k,--per-path", per_path, "instructions per path")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    if (per_path < 1) throw InputError("", "--per-path", "must be positive");
    const std::string rooms_file = world + "/rooms.json";
    const nlohmann::json rooms = parse_json_file(rooms_file);
    std::vector<R2RPath> paths = read_r2r(paths_file);
    std::map<std::string, HouseGraph> graphs;
    for (size_t i = 0; i < paths.size(); ++i) {
      R2RPath& p = paths[i];
      const std::string record = "record " + std::to_string(i) + " (path_id " + std::to_string(p.path_id) + ")";
      if (!rooms.contains(p.scan)) throw InputError(rooms_file, p.scan, "no such house (paths from another world?)");
      House house;
      for (int k = 0; k < 4; ++k) house.box[k] = rooms[p.scan]["box"][size_t(k)].get<double>();
      const char* sides[4] = {"west", "east", "south", "north"};
      for (int k = 0; k < 4; ++k) house.walls[k] = rooms[p.scan]["walls"][sides[k]].get<std::string>();
      auto it = graphs.find(p.scan);
      if (it == graphs.end()) it = graphs.emplace(p.scan, HouseGraph::load(world, p.scan)).first;
      const HouseGraph& g = it->second;
      const std::vector<int> walk = g.walk(p.path, paths_file, record);
      // The template describes the path itself, so its turns follow the true direction of travel.
      const std::vector<StepAction> steps = trajectory_actions(g, walk, p.heading, AgentModel::kContinuous);
      if (steps.empty()) throw InputError(paths_file, record, "consecutive viewpoints are not neighbours");
      Rng rng(hash_combine(seed, uint64_t(p.path_id)));
      p.instructions.clear();
      for (int k = 0; k < per_path; ++k) p.instructions.push_back(instruction(g, house, walk, steps, rng));
    }
    write_r2r(out, paths);
    std::fprintf(stderr, "make-grid-instructions: %d instructions for each of %zu paths -> %s\n", per_path, paths.size(),
                 out.c_str());
  });
}
