// render-skyboxes: each viewpoint's six skybox faces ray cast from its house mesh, in
// Matterport's layout and conventions, so `featurize --images` reads a rendered house exactly
// like a Matterport scan. Shading rule: navforge/mesh/render.h, docs/mesh.md: a scan with a
// <scan>_lighting.json beside its mesh (make-houses writes one) is lit by it, others by the fixed
// sky light.
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/mesh/mesh.h"
#include "navforge/mesh/render.h"
#include "navforge/views/skybox.h"

using namespace navforge;


int main(int argc, char** argv) {
  CLI::App app{"Render Matterport-layout skyboxes of every viewpoint from house meshes.", "render-skyboxes"};
  std::string connectivity, meshes, mesh_file, scans, scans_file, up_name = "z", layout = "strip", lighting = "auto", out;
  int face_size = 256, quality = 95, threads = 1;
  add_connectivity_option(app, &connectivity);
  app.add_option("--meshes", meshes, "folder of meshes, <dir>/<scan>/<scan>.glb|obj|ply");
  app.add_option("--mesh", mesh_file, "one mesh file (for the one scan of --scans)");
  app.add_option("--scans", scans, "comma-separated scans");
  app.add_option("--scans-file", scans_file, "file of scans, one per line");
  app.add_option("--up", up_name, "the mesh's up axis: z or y")->capture_default_str();
  app.add_option("--face-size", face_size, "texels per face side (Matterport: 1024; the strip layout: 512)")
      ->capture_default_str();
  app.add_option("--layout", layout, "strip (<pano>_skybox_small.jpg) or faces (<pano>_skybox<i>_sami.jpg)")
      ->capture_default_str();
  app.add_option("--lighting", lighting,
                 "auto (the scan's <scan>_lighting.json under --meshes when there is one, else the fixed sky light) "
                 "or fixed")
      ->capture_default_str();
  app.add_option("--quality", quality, "JPEG quality")->capture_default_str();
  add_threads_option(app, &threads);
  app.add_option("-o,--output", out, "images folder: <output>/<scan>/matterport_skybox_images/")->required();
  return tool_main(app, argc, argv, [&] {
    UpAxis up;
    if (!up_axis_from_name(up_name, &up)) throw InputError("", "--up", "'" + up_name + "' is not z or y");
    SkyboxLayout kind;
    if ((layout != "strip" && layout != "faces") || !skybox_layout_from_name(layout, &kind))
      throw InputError("", "--layout", "'" + layout + "' is unknown");
    if (face_size < 2) throw InputError("", "--face-size", "a face is at least 2 texels");
    if (lighting != "auto" && lighting != "fixed") throw InputError("", "--lighting", "'" + lighting + "' is not auto or fixed");
    if (meshes.empty() == mesh_file.empty()) throw InputError("", "options", "give exactly one of --meshes and --mesh");
    const std::vector<std::string> list = select_scans(connectivity, scans, scans_file);
    if (!mesh_file.empty() && list.size() != 1) throw InputError("", "--mesh", "needs exactly one scan in --scans");
    const double t0 = now_seconds();
    size_t panoramas = 0;
    for (auto& s : list) {
      const Connectivity c = read_connectivity(connectivity_file(connectivity, s), s);
      const std::string file = mesh_file.empty() ? find_scan_mesh(meshes, s) : mesh_file;
      const TriangleMesh mesh = load_mesh(file, up);
      const RayScene scene(mesh);
      ShadeOptions shading;
      Lighting lit;
      if (lighting == "auto" && !meshes.empty() && std::filesystem::exists(lighting_file(meshes, s))) {
        lit = read_lighting(lighting_file(meshes, s));
        shading.lighting = &lit;
      }
      const std::string dir = skybox_dir(out, s);
      std::filesystem::create_directories(dir);
      parallel_for(c.viewpoints.size(), threads, [&](size_t i) {
        write_skybox(dir, c.viewpoints[i].image_id, render_skybox(scene, c.viewpoints[i].pose, face_size, shading), kind, quality);
      });
      panoramas += c.viewpoints.size();
    }
    const double secs = now_seconds() - t0;
    std::fprintf(stderr, "render-skyboxes: %zu panoramas of %zu scans in %.1f s (%.0f rays/s) -> %s\n", panoramas,
                 list.size(), secs, double(panoramas) * 6 * face_size * face_size / secs, out.c_str());
  });
}
