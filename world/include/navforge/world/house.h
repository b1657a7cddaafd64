#pragma once
// The synthetic world: seeded procedural houses with named rooms, doorways and furniture,
// written as a mesh assimp reads (OBJ + MTL + PNG floor textures) plus a JSON description of
// the rooms (polygons, types, colours), the walls with their openings (the true free space,
// for tests) and the objects (boxes, categories). Format: docs/formats.md, "Synthetic houses".
//
// A house is a row of rooms above a hallway and (usually) a row below it, every room opening
// onto the hallway through a doorway, neighbouring rooms sometimes through another. Furniture
// stands against the walls (tables also in the middle), always 1 m from other furniture and
// out of the doorways' approach, so every room's floor stays connected.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navforge/mesh/mesh.h"

namespace navforge {

struct HouseRoom {
  std::string type;    // "bedroom", "kitchen", "hallway", "living room", ...
  std::string colour;  // the walls' colour name: "blue"
  std::array<float, 3> wall_rgb{};
  std::string floor;   // "wood", "tiles", "carpet"
  std::array<float, 3> floor_rgb{};
  std::array<double, 4> box{};  // x0, x1, y0, y1: the walls' centre lines
  std::string name() const { return colour + " " + type; }  // "blue bedroom"
};

// An axis-aligned wall (centre line from → to) with doorway openings, intervals of the
// distance from `from`, open from the floor to the door height.
struct HouseWall {
  std::array<double, 2> from{}, to{};
  std::vector<std::array<double, 2>> openings;
  bool exterior = false;
};

struct HouseDoor {
  int room_a = -1, room_b = -1;
  std::array<double, 2> centre{};
  double width = 1;
  int wall = -1;  // index into walls
};

struct HouseObject {
  std::string category;  // "bed", "lamp", ...
  std::string colour;
  std::array<float, 3> rgb{};
  int room = -1;
  std::array<double, 3> min{}, max{};
};

struct House {
  std::string scan;
  double ceiling = 2.7, wall_thickness = 0.1, door_height = 2.1;
  std::vector<HouseRoom> rooms;
  std::vector<HouseWall> walls;
  std::vector<HouseDoor> doors;
  std::vector<HouseObject> objects;

  // The room whose box holds (x, y) (boxes share edges: the first wins), -1 outside all.
  int room_at(double x, double y) const;
};

House generate_house(const std::string& scan, uint64_t seed);

// The triangles, materials and floor textures of a house (z up, metres).
TriangleMesh house_mesh(const House& h);

// Schema navforge.house v1.
nlohmann::ordered_json house_to_json(const House& h);
// InputError naming the file and the record (room 3, object 7, …) when it is not a valid house.
House read_house(const std::string& file);

// <dir>/<scan>/<scan>.obj (+ .mtl, floor textures) and <dir>/<scan>/<scan>_house.json.
std::string house_file(const std::string& dir, const std::string& scan);
void write_house(const std::string& dir, const House& h);

}  // namespace navforge
