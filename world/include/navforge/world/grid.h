#pragma once
// Grid worlds: small house graphs on a regular grid, in the Matterport connectivity format. Their
// geodesics are known in closed form (spacing × Manhattan distance on a full 4-neighbour grid),
// which makes them the tests' independent check on the sampler and a fixture that is quick to
// make; the synthetic houses (house.h) are the world the demo runs on.
//
// With skyboxes, every viewpoint also gets a Matterport skybox of its house seen as one box room
// (floor checkerboard, ceiling, four walls of the house's colours with stripes), painted by
// casting each face texel's ray against the box: views are consistent with the geometry, so
// features differ by position and direction the way real ones do. The walls' colour names go to
// rooms.json, from which grid instructions are written.
#include <cstdint>
#include <string>

namespace navforge {

struct GridWorldOptions {
  int houses = 3, min_side = 4, max_side = 8;  // houses; grid rows and columns in [min_side, max_side]
  double spacing = 2.0;                        // metres between neighbouring viewpoints
  double exclude_fraction = 0.0;               // viewpoints marked not included
  uint64_t seed = 0;
  int face_size = 0;            // skybox face size in texels; 0: no skyboxes
  std::string layout = "strip";  // strip (<pano>_skybox_small.jpg) or faces (<pano>_skybox<i>_sami.jpg)
  int threads = 1;              // for painting
};
// Writes <out>/grid<NNN>_connectivity.json and scans.txt, and with face_size > 0 the skyboxes
// (<out>/images/<scan>/matterport_skybox_images/) and rooms.json. InputError for bad options.
void write_grid_world(const std::string& out, const GridWorldOptions& o);

// R2R-style instructions from templates for R2R paths in a grid world made with skyboxes: turns
// from the geometry, the walls' colours (rooms.json) as landmarks ("Turn left and walk toward the
// green wall. Go straight for 4 meters. Stop near the blue wall."). `per_path` of them per path,
// written with the paths to `out` (R2R JSON).
void write_grid_instructions(const std::string& world, const std::string& paths_file, const std::string& out,
                             int per_path, uint64_t seed);

}  // namespace navforge
