// make-houses: seeded synthetic houses (named rooms, doorways, furniture), each as an OBJ mesh
// with materials and floor textures plus a navforge.house JSON of its rooms, walls and objects:
//   <output>/<scan>/<scan>.obj, .mtl, floor_*.png, <scan>_house.json; <output>/scans.txt
// mesh-graph builds their navigation graphs, render-skyboxes their panoramas.
#include <cstdio>
#include <filesystem>

#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/world/house.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Generate synthetic houses: OBJ meshes plus room/object annotations.", "make-houses"};
  std::string out, prefix = "house";
  int houses = 15, threads = 1;
  uint64_t seed = 0;
  app.add_option("--houses", houses, "number of houses")->capture_default_str();
  app.add_option("--prefix", prefix, "scan ids are <prefix>000, <prefix>001, ...")->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  app.add_option("--threads", threads, "threads")->capture_default_str();
  app.add_option("-o,--output", out, "output folder")->required();
  return tool_main(app, argc, argv, [&] {
    if (houses < 1) throw InputError("", "--houses", "must be positive");
    std::filesystem::create_directories(out);
    const size_t n = size_t(houses);
    std::vector<std::string> scans(n);
    std::vector<size_t> rooms(scans.size()), objects(scans.size());
    parallel_for(scans.size(), threads, [&](size_t i) {
      char name[64];
      std::snprintf(name, sizeof name, "%s%03zu", prefix.c_str(), i);
      scans[i] = name;
      const House h = generate_house(name, seed);
      write_house(out, h);
      rooms[i] = h.rooms.size();
      objects[i] = h.objects.size();
    });
    std::string list;
    size_t total_rooms = 0, total_objects = 0;
    for (size_t i = 0; i < scans.size(); ++i) {
      list += scans[i] + "\n";
      total_rooms += rooms[i];
      total_objects += objects[i];
    }
    write_file_atomic(out + "/scans.txt", list);
    std::fprintf(stderr, "make-houses: %d houses, %zu rooms, %zu objects -> %s\n", houses, total_rooms, total_objects,
                 out.c_str());
  });
}
