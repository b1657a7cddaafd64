// export-candviews: scanvp_candview_relangles.json, the file HAMT, DUET and ScaleVLN read to find,
// for every navigable neighbour of every viewpoint, the one of the 36 views it is seen best in
// (docs/formats.md): {"<scan>_<vp>": {"<neighbour>": [view_index, angular_distance, rel_heading,
// rel_elevation]}}. Their repositories ship the file for Matterport3D but not the script.
#include <cstdio>
#include <thread>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/sampler/geometry.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Write scanvp_candview_relangles.json (HAMT/DUET/ScaleVLN) for house graphs.", "export-candviews"};
  std::string conn, out, scans_csv, scans_file;
  int threads = int(std::max(1u, std::thread::hardware_concurrency()));
  add_connectivity_option(app, &conn);
  app.add_option("-o,--output", out, "output JSON")->required();
  app.add_option("--scans", scans_csv, "comma-separated scans (default: all of the folder)");
  app.add_option("--scans-file", scans_file, "file of scan ids, one per line");
  add_threads_option(app, &threads);
  return tool_main(app, argc, argv, [&] {
    const std::vector<HouseGraph> graphs = load_graphs(conn, select_scans(conn, scans_csv, scans_file), threads);
    size_t viewpoints = 0, entries = 0;
    const std::string json = candview_relangles_json(graphs, &viewpoints, &entries);
    write_file_atomic(out, json);
    std::fprintf(stderr, "export-candviews: %zu viewpoints, %zu neighbour views -> %s\n", viewpoints, entries, out.c_str());
  });
}
