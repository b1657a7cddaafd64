// make-grid-world: small house graphs on a regular grid, written as Matterport connectivity
// files. Their geodesics are known in closed form (spacing * Manhattan distance on a full
// 4-neighbour grid), which makes them a check on the sampler, and they give `make demo`
// something to run on before the rendered synthetic world (issue 6) exists.
#include <cstdio>
#include <filesystem>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/cli.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/random.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write grid-shaped house graphs in the Matterport connectivity format.", "make-grid-world"};
  std::string out;
  int houses = 3, min_side = 4, max_side = 8;
  double spacing = 2.0, exclude_fraction = 0.0;
  uint64_t seed = 0;
  app.add_option("-o,--output", out, "output folder")->required();
  app.add_option("--houses", houses, "number of houses")->capture_default_str();
  app.add_option("--min-side", min_side, "fewest grid rows/columns")->capture_default_str();
  app.add_option("--max-side", max_side, "most grid rows/columns")->capture_default_str();
  app.add_option("--spacing", spacing, "metres between neighbouring viewpoints")->capture_default_str();
  app.add_option("--exclude-fraction", exclude_fraction, "fraction of viewpoints marked not included")
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    if (houses < 1 || min_side < 1 || max_side < min_side || !(spacing > 0))
      throw InputError("", "options", "need --houses >= 1, 1 <= --min-side <= --max-side, --spacing > 0");
    std::filesystem::create_directories(out);
    std::string scans;
    for (int h = 0; h < houses; ++h) {
      Rng rng(hash_combine(seed, uint64_t(h)));
      int rows = min_side + int(rng.below(uint64_t(max_side - min_side + 1)));
      int cols = min_side + int(rng.below(uint64_t(max_side - min_side + 1)));
      char name[32];
      std::snprintf(name, sizeof name, "grid%03d", h);
      Connectivity c;
      c.scan = name;
      const size_t n = size_t(rows * cols);
      for (int r = 0; r < rows; ++r)
        for (int k = 0; k < cols; ++k) {
          Viewpoint v;
          char id[64];
          std::snprintf(id, sizeof id, "%s_r%02d_c%02d", name, r, k);
          v.image_id = id;
          v.pose = {1, 0, 0, k * spacing, 0, 1, 0, r * spacing, 0, 0, 1, 1.5, 0, 0, 0, 1};
          v.included = rng.uniform() >= exclude_fraction;
          v.height = 1.5;
          v.visible.assign(n, false);
          v.unobstructed.assign(n, false);
          auto link = [&](int r2, int k2) {
            if (r2 < 0 || r2 >= rows || k2 < 0 || k2 >= cols) return;
            v.unobstructed[size_t(r2 * cols + k2)] = v.visible[size_t(r2 * cols + k2)] = true;
          };
          link(r - 1, k); link(r + 1, k); link(r, k - 1); link(r, k + 1);
          c.viewpoints.push_back(v);
        }
      write_connectivity(connectivity_file(out, name), c);
      scans += std::string(name) + "\n";
    }
    write_file_atomic(out + "/scans.txt", scans);
    std::fprintf(stderr, "make-grid-world: %d houses in %s\n", houses, out.c_str());
  });
}
