// make-grid-world: grid worlds (world/grid.h), the tests' fixture with closed-form geodesics.
#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/world/grid.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write grid-shaped house graphs in the Matterport connectivity format.", "make-grid-world"};
  std::string out;
  GridWorldOptions o;
  app.add_option("-o,--output", out, "output folder")->required();
  app.add_option("--skyboxes", o.face_size, "also paint skyboxes with faces of this size into <output>/images")
      ->capture_default_str();
  app.add_option("--skybox-layout", o.layout, "strip (<pano>_skybox_small.jpg) or faces (<pano>_skybox<i>_sami.jpg)")
      ->capture_default_str();
  add_threads_option(app, &o.threads);
  app.add_option("--houses", o.houses, "number of houses")->capture_default_str();
  app.add_option("--min-side", o.min_side, "fewest grid rows/columns")->capture_default_str();
  app.add_option("--max-side", o.max_side, "most grid rows/columns")->capture_default_str();
  app.add_option("--spacing", o.spacing, "metres between neighbouring viewpoints")->capture_default_str();
  app.add_option("--exclude-fraction", o.exclude_fraction, "fraction of viewpoints marked not included")
      ->capture_default_str();
  app.add_option("--seed", o.seed, "random seed")->capture_default_str();
  return tool_main(app, argc, argv, [&] { write_grid_world(out, o); }, {{"face_size", "--skyboxes"}, {"layout", "--skybox-layout"}});
}
