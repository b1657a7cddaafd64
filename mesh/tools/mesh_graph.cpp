// mesh-graph: navigation graphs from house meshes (anything assimp reads: the synthetic houses'
// OBJ, HM3D/Gibson glb), written as Matterport connectivity files that sample-paths and every
// later stage read unchanged. The algorithm is in navforge/mesh/navgraph.h and docs/mesh.md.
#include <cstdio>
#include <filesystem>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/mesh/mesh.h"
#include "navforge/mesh/navgraph.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Build navigation graphs (Matterport connectivity JSON) from house meshes.", "mesh-graph"};
  std::string mesh_file, scan, meshes, scans, scans_file, up_name = "z", out;
  GraphOptions o;
  app.add_option("--mesh", mesh_file, "one mesh file (with --scan)");
  app.add_option("--scan", scan, "the scan id of --mesh");
  app.add_option("--meshes", meshes, "a folder of meshes, <dir>/<scan>/<scan>.glb|obj|ply (scans from scans.txt)");
  app.add_option("--scans", scans, "comma-separated scans of --meshes");
  app.add_option("--scans-file", scans_file, "file of scans of --meshes, one per line");
  app.add_option("--up", up_name, "the mesh's up axis: z (OBJ, Matterport) or y (glTF, HM3D)")->capture_default_str();
  app.add_option("--grid", o.grid, "metres between candidate floor points")->capture_default_str();
  app.add_option("--min-spacing", o.min_spacing, "viewpoints at least this far apart (m)")->capture_default_str();
  app.add_option("--max-edge", o.max_edge, "neighbours at most this far apart (m)")->capture_default_str();
  app.add_option("--camera-height", o.camera_height, "camera above the floor (m)")->capture_default_str();
  app.add_option("--knee-height", o.knee_height, "second line of sight for edges (m)")->capture_default_str();
  app.add_option("--headroom", o.headroom, "free height above a viewpoint (m)")->capture_default_str();
  app.add_option("--clearance", o.clearance, "free radius around the body (m)")->capture_default_str();
  app.add_option("--max-climb", o.max_climb, "floor under an edge within this of its line (m)")->capture_default_str();
  app.add_option("--max-step", o.max_step, "highest step between floor samples 25 cm apart (m)")->capture_default_str();
  app.add_option("--bridge-detour", o.bridge_detour, "bridge where the way round is this many times longer")
      ->capture_default_str();
  app.add_option("--max-visible", o.max_visible, "'visible' pairs at most this far apart (m)")->capture_default_str();
  app.add_option("--min-region-area", o.min_region_area, "free regions smaller than this get no viewpoints (m²)")
      ->capture_default_str();
  app.add_option("--min-component", o.min_component, "drop components with fewer viewpoints")->capture_default_str();
  app.add_option("--seed", o.seed, "random seed (viewpoint choice, ids, panorama yaw)")->capture_default_str();
  add_threads_option(app, &o.threads);
  app.add_option("-o,--output", out, "output folder of <scan>_connectivity.json")->required();
  return tool_main(app, argc, argv, [&] {
    UpAxis up;
    if (!up_axis_from_name(up_name, &up)) throw InputError("", "--up", "'" + up_name + "' is not z or y");
    std::vector<std::pair<std::string, std::string>> jobs;  // scan, mesh file
    if (!mesh_file.empty()) {
      if (scan.empty() || !meshes.empty()) throw InputError("", "options", "--mesh needs --scan, and not --meshes");
      jobs.emplace_back(scan, mesh_file);
    } else if (!meshes.empty()) {
      for (auto& s : select_scans(meshes, scans, scans_file)) jobs.emplace_back(s, find_scan_mesh(meshes, s));
    } else {
      throw InputError("", "options", "give --mesh FILE --scan ID, or --meshes DIR");
    }
    std::filesystem::create_directories(out);
    std::fprintf(stderr, "scan\tfloor_points\tfree_points\twalkable_points\tviewpoints\tbridges\tdropped\tcomponents\tedges\tmean_edge_m\tseconds\n");
    std::string listed;
    for (auto& [s, file] : jobs) {
      const TriangleMesh mesh = load_mesh(file, up);
      const RayScene scene(mesh);
      GraphReport r;
      Connectivity c;
      try {
        c = build_graph(scene, s, o, &r);
      } catch (const InputError& e) {
        throw InputError(file, s, e.message());
      }
      write_connectivity(connectivity_file(out, s), c);
      std::fprintf(stderr, "%s\t%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t%zu\t%.2f\t%.2f\n", s.c_str(), r.floor_points, r.free_points, r.walkable_points,
                   r.viewpoints, r.bridges, r.dropped, r.components, r.edges, r.mean_edge_length, r.seconds);
      listed += s + "\n";
    }
    if (!meshes.empty()) write_file_atomic(out + "/scans.txt", listed);
  });
}
