// make-grid-instructions: template instructions for paths in a grid world (world/grid.h).
#include "navforge/common/tool.h"
#include "navforge/world/grid.h"

using namespace navforge;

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
  return tool_main(app, argc, argv, [&] { write_grid_instructions(world, paths_file, out, per_path, seed); });
}
