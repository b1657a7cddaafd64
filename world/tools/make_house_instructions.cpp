// make-house-instructions: R2R-style template instructions for paths in synthetic houses
// (make-houses' navforge.house annotations + mesh-graph's connectivity). See
// navforge/world/instructions.h for what they say.
#include <cstdio>
#include <map>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/r2r.h"
#include "navforge/sampler/house_graph.h"
#include "navforge/world/instructions.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write template instructions for paths in synthetic houses.", "make-house-instructions"};
  std::string houses, connectivity, paths_file, out;
  int per_path = 3;
  uint64_t seed = 0;
  app.add_option("--houses", houses, "make-houses' output folder (<scan>/<scan>_house.json)")->required();
  add_connectivity_option(app, &connectivity);
  app.add_option("--paths", paths_file, "R2R-format paths")->required();
  app.add_option("-o,--output", out, "output R2R JSON")->required();
  app.add_option("-k,--per-path", per_path, "instructions per path")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  bool landmarks_rule = true;
  app.add_flag("!--turns-always", landmarks_rule,
               "name the turns of every path (by default a path whose turns alone identify its goal is described "
               "without turn words)");
  return tool_main(app, argc, argv, [&] {
    struct Scan {
      House house;
      HouseGraph graph;
      AllPairs paths;
    };
    std::map<std::string, Scan> scans;
    const auto scan = [&](const std::string& id) -> const Scan& {
      auto it = scans.find(id);
      if (it == scans.end()) {
        HouseGraph g = HouseGraph::load(connectivity, id);
        AllPairs paths(g);
        it = scans.emplace(id, Scan{read_house(house_file(houses, id)), std::move(g), std::move(paths)}).first;
      }
      return it->second;
    };
    size_t by_landmarks = 0;
    const size_t n = write_path_instructions(
        paths_file, out, per_path, seed, [&](const std::string& id) -> const HouseGraph& { return scan(id).graph; },
        [&](const R2RPath& p, const HouseGraph& g, const std::vector<int>& walk, const std::vector<StepAction>& steps,
            Rng& rng) {
          const Scan& s = scan(p.scan);
          // A walk its turns alone would find is described without them (instructions.h).
          const bool name_turns = !(landmarks_rule && turns_identify_goal(s.house, g, s.paths, walk, p.heading));
          by_landmarks += !name_turns;
          return house_instruction(s.house, g, walk, steps, rng, name_turns);
        });
    std::fprintf(stderr, "make-house-instructions: %d instructions for each of %zu paths (%zu described without turn words) -> %s\n",
                 per_path, n, by_landmarks / size_t(std::max(1, per_path)), out.c_str());
  });
}
