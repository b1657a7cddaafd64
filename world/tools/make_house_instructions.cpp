// make-house-instructions: R2R-style template instructions for paths in synthetic houses
// (make-houses' navforge.house annotations + mesh-graph's connectivity). See
// navforge/world/instructions.h for what they say.
#include <cstdio>
#include <map>

#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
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
    if (per_path < 1) throw InputError("", "--per-path", "must be positive");
    std::vector<R2RPath> paths = read_r2r(paths_file);
    std::map<std::string, std::pair<House, HouseGraph>> scans;
    for (size_t i = 0; i < paths.size(); ++i) {
      R2RPath& p = paths[i];
      const std::string record = "record " + std::to_string(i) + " (path_id " + std::to_string(p.path_id) + ")";
      auto it = scans.find(p.scan);
      if (it == scans.end())
        it = scans.emplace(p.scan, std::make_pair(read_house(house_file(houses, p.scan)), HouseGraph::load(connectivity, p.scan)))
                 .first;
      const House& house = it->second.first;
      const HouseGraph& g = it->second.second;
      const std::vector<int> walk = g.walk(p.path, paths_file, record);
      // The template describes the path itself, so its turns follow the true direction of travel.
      const std::vector<StepAction> steps = trajectory_actions(g, walk, p.heading, AgentModel::kContinuous);
      if (steps.empty()) throw InputError(paths_file, record, "consecutive viewpoints are not neighbours");
      Rng rng(hash_combine(seed, uint64_t(p.path_id)));
      p.instructions.clear();
      for (int k = 0; k < per_path; ++k) p.instructions.push_back(house_instruction(house, g, walk, steps, rng));
    }
    write_r2r(out, paths);
    std::fprintf(stderr, "make-house-instructions: %d instructions for each of %zu paths -> %s\n", per_path, paths.size(),
                 out.c_str());
  });
}
