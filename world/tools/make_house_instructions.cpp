// make-house-instructions: R2R-style template instructions for paths in synthetic houses
// (make-houses' navforge.house annotations + mesh-graph's connectivity). See
// navforge/world/instructions.h for what they say.
#include <cstdio>
#include <map>

#include "navforge/common/tool.h"
#include "navforge/formats/r2r.h"
#include "navforge/world/instructions.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write template instructions for paths in synthetic houses.", "make-house-instructions"};
  std::string houses, connectivity, paths_file, out;
  int per_path = 3;
  uint64_t seed = 0;
  app.add_option("--houses", houses, "make-houses' output folder (<scan>/<scan>_house.json)")->required();
  app.add_option("--connectivity", connectivity, "mesh-graph's output folder")->required();
  app.add_option("--paths", paths_file, "R2R-format paths")->required();
  app.add_option("-o,--output", out, "output R2R JSON")->required();
  app.add_option("-k,--per-path", per_path, "instructions per path")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    std::map<std::string, std::pair<House, HouseGraph>> scans;
    const auto scan = [&](const std::string& id) -> const std::pair<House, HouseGraph>& {
      auto it = scans.find(id);
      if (it == scans.end())
        it = scans.emplace(id, std::make_pair(read_house(house_file(houses, id)), HouseGraph::load(connectivity, id))).first;
      return it->second;
    };
    const size_t n = write_path_instructions(
        paths_file, out, per_path, seed, [&](const std::string& id) -> const HouseGraph& { return scan(id).second; },
        [&](const R2RPath& p, const HouseGraph& g, const std::vector<int>& walk, const std::vector<StepAction>& steps,
            Rng& rng) { return house_instruction(scan(p.scan).first, g, walk, steps, rng); });
    std::fprintf(stderr, "make-house-instructions: %d instructions for each of %zu paths -> %s\n", per_path, n, out.c_str());
  });
}
