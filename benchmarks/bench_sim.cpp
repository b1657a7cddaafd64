// bench-sim: makeAction + getState steps/s of the simulator core (sim/), the C++ side of
// benchmarks/bench_sim.py, which runs the same walk through the Python module.
//
//   bench-sim --connectivity DIR [--images DIR --render] [--batch 64] [--steps 200] [--width 640 --height 480]
//
// The walk: every batch entry starts at an included viewpoint (scans round robin, viewpoints in
// file order) at heading 0; at step t each entry takes navigable location 1 + (t mod (n - 1)) when
// it has one beside itself, else turns right; discretized viewing angles.
#include <chrono>
#include <cstdio>

#include "navforge/common/tool.h"
#include "navforge/formats/connectivity.h"
#include "navforge/sim/simulator.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Simulator core steps/s (makeAction + getState).", "bench-sim"};
  std::string conn, images;
  bool render = false;
  int batch = 64, steps = 200, width = 640, height = 480;
  app.add_option("--connectivity", conn)->required();
  app.add_option("--images", images);
  app.add_flag("--render", render);
  app.add_option("--batch", batch);
  app.add_option("--steps", steps);
  app.add_option("--width", width);
  app.add_option("--height", height);
  return tool_main(app, argc, argv, [&] {
    Simulator sim;
    SimSettings& s = sim.settings();
    s.nav_graph_path = conn;
    s.dataset_path = images;
    s.rendering = render;
    s.discretized = true;
    s.width = width;
    s.height = height;
    s.vfov = kPi / 3;
    s.batch_size = unsigned(batch);
    sim.initialize();
    std::vector<std::string> scan, vp;
    const std::vector<std::string> scans = list_scans(conn);
    std::vector<std::vector<std::string>> included(scans.size());
    for (size_t k = 0; k < scans.size(); ++k)
      for (auto& v : read_connectivity(connectivity_file(conn, scans[k]), scans[k]).viewpoints)
        if (v.included) included[k].push_back(v.image_id);
    for (int b = 0; b < batch; ++b) {
      const size_t k = size_t(b) % scans.size();
      scan.push_back(scans[k]);
      vp.push_back(included[k][(size_t(b) / scans.size()) % included[k].size()]);
    }
    sim.new_episode(scan, vp, std::vector<double>(size_t(batch), 0.0), std::vector<double>(size_t(batch), 0.0));
    const size_t B = size_t(batch);
    std::vector<int64_t> index(B);
    std::vector<double> heading(B), zero(B, 0.0);
    size_t checksum = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int t = 0; t < steps; ++t) {
      const std::vector<SimState>& states = sim.states();  // getState
      for (int b = 0; b < batch; ++b) {
        const size_t n = states[size_t(b)].navigableLocations.size();
        checksum += states[size_t(b)].location.ix;
        index[size_t(b)] = n > 1 ? int64_t(1 + size_t(t) % (n - 1)) : 0;
        heading[size_t(b)] = n > 1 ? 0.0 : 1.0;
      }
      sim.make_action(index, heading, zero);
    }
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf("bench-sim: %s, batch %d, %d steps: %.0f steps/s (checksum %zu)\n", render ? "rendering" : "no rendering",
                batch, steps, double(batch) * steps / dt, checksum);
  });
}
