// make-houses: seeded synthetic houses of one to three floors (typed rooms, doorways, windows,
// staircases, furniture built of parts, textured surfaces, lights), each as an OBJ mesh with its
// materials and textures, a navforge.lighting file and a navforge.house JSON of every label:
//   <output>/<scan>/<scan>.obj, .mtl, tex_*.png, <scan>_lighting.json, <scan>_house.json;
//   <output>/scans.txt
// mesh-graph builds their navigation graphs, render-skyboxes their panoramas.
#include <cstdio>
#include <filesystem>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/world/house.h"

using namespace navforge;

namespace {
// "N" or "MIN-MAX".
void parse_range(const char* flag, const std::string& text, int* lo, int* hi) {
  const size_t dash = text.find('-');
  try {
    size_t used = 0;
    *lo = std::stoi(text.substr(0, dash), &used);
    *hi = dash == std::string::npos ? *lo : std::stoi(text.substr(dash + 1));
  } catch (const std::exception&) {
    throw InputError("", flag, "'" + text + "' is not N or MIN-MAX");
  }
  if (*hi < *lo) throw InputError("", flag, "'" + text + "': MAX is below MIN");
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Generate synthetic houses: OBJ meshes plus room/object annotations.", "make-houses"};
  std::string out, prefix = "house";
  int houses = 15, threads = 1;
  uint64_t seed = 0;
  app.add_option("--houses", houses, "number of houses")->capture_default_str();
  app.add_option("--prefix", prefix, "scan ids are <prefix>000, <prefix>001, ...")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  add_threads_option(app, &threads);
  HouseOptions options;
  std::string floors = "1-3", rooms = "4-7";
  app.add_option("--floors", floors, "floors per house: N or MIN-MAX")->capture_default_str();
  app.add_option("--rooms", rooms, "rooms per floor besides the hallway and stairwells: N or MIN-MAX")->capture_default_str();
  app.add_option("--object-density", options.object_density, "scales the furniture per room (0: empty rooms)")
      ->capture_default_str();
  app.add_option("--lighting-variation", options.lighting_variation,
                 "0: every room the same white light and a fixed sun; 1: colours, intensities and sun vary")
      ->capture_default_str();
  app.add_option("--material-variation", options.material_variation,
                 "0: plain walls and one floor material per room type; 1: patterns, materials and tints vary")
      ->capture_default_str();
  bool no_decor = false;
  app.add_flag("--no-decor", no_decor, "no rugs, paintings, mirrors, windows, door leaves or frames");
  app.add_option("-o,--output", out, "output folder")->required();
  return tool_main(app, argc, argv, [&] {
    if (houses < 1) throw InputError("", "--houses", "must be positive");
    parse_range("--floors", floors, &options.min_floors, &options.max_floors);
    parse_range("--rooms", rooms, &options.min_rooms, &options.max_rooms);
    options.decor = !no_decor;
    std::filesystem::create_directories(out);
    const size_t n = size_t(houses);
    std::vector<std::string> scans(n);
    std::vector<size_t> room_count(scans.size()), objects(scans.size()), floor_count(scans.size());
    parallel_for(scans.size(), threads, [&](size_t i) {
      char name[64];
      std::snprintf(name, sizeof name, "%s%03zu", prefix.c_str(), i);
      scans[i] = name;
      const House h = generate_house(name, seed, options);
      write_house(out, h);
      room_count[i] = h.rooms.size();
      objects[i] = h.objects.size();
      floor_count[i] = size_t(h.floors);
    });
    std::string list;
    size_t total_rooms = 0, total_objects = 0, total_floors = 0;
    for (size_t i = 0; i < scans.size(); ++i) {
      list += scans[i] + "\n";
      total_rooms += room_count[i];
      total_objects += objects[i];
      total_floors += floor_count[i];
    }
    write_file_atomic(out + "/scans.txt", list);
    std::fprintf(stderr, "make-houses: %d houses, %zu floors, %zu rooms, %zu objects -> %s\n", houses, total_floors, total_rooms,
                 total_objects, out.c_str());
  });
}
