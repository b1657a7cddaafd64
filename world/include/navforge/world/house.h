#pragma once
// The synthetic world: seeded procedural houses of one to three floors, written as a mesh assimp
// reads (OBJ + MTL + PNG textures), a lighting file the renderer reads (mesh/lighting.h) and a
// JSON description carrying every label the generator knows: rooms (type, floor, extent, wall
// colour and pattern, floor material, light), walls with their doorways and windows (the true
// free space, for tests), staircases and objects (category, colour, box and parts). Format:
// docs/formats.md, "Synthetic houses"; the rules: docs/mesh.md.
//
// Each floor is a hallway with a row of rooms above it and (usually) a row below, every room
// opening onto the hallway; floors are joined by straight staircases in stairwells at the
// hallway's ends. Furniture stands by rules (against walls, chairs around tables, nightstands
// beside beds), each piece at least `kFurnitureGap` from other groups and out of the doorways'
// approach, so every room's floor stays connected.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "navforge/mesh/lighting.h"
#include "navforge/mesh/mesh.h"

namespace navforge {

// The knobs of make-houses (docs/mesh.md says what each changes).
struct HouseOptions {
  int min_floors = 1, max_floors = 3;
  int min_rooms = 4, max_rooms = 7;  // per floor, besides the hallway and the stairwells
  double object_density = 1.0;       // scales the furniture per room (0: empty rooms)
  double lighting_variation = 1.0;   // 0: every room the same white light, a fixed sun
  double material_variation = 1.0;   // 0: plain walls and one floor material per type, no colour jitter
  bool decor = true;                 // rugs, paintings, mirrors, windows and door frames
};

struct HouseRoom {
  std::string type;    // "bedroom", "kitchen", "hallway", "staircase", ... (kRoomTypes)
  int floor = 0;       // 0 = ground floor
  std::string colour;  // the walls' colour name: "blue"
  std::array<float, 3> wall_rgb{};
  std::string wall_pattern;    // "plaster", "stripes", "dots", ...
  std::string floor_material;  // "wood", "tiles", "carpet", ...
  std::array<float, 3> floor_rgb{};
  std::array<double, 4> box{};          // x0, x1, y0, y1: the walls' centre lines
  std::array<float, 3> light_rgb{};     // its light's colour × intensity
  // "blue bedroom"; a staircase is "staircase" (its walls' colour is not how one names it).
  std::string name() const { return type == "staircase" ? type : colour + " " + type; }
};

// An axis-aligned wall (centre line from → to) on one floor, with doorway openings (intervals
// of the distance from `from`, open from the floor to the door height) and windows (from, to,
// sill height, top height above the floor).
struct HouseWall {
  int floor = 0;
  std::array<double, 2> from{}, to{};
  std::vector<std::array<double, 2>> openings;
  std::vector<std::array<double, 4>> windows;
  bool exterior = false;
};

struct HouseDoor {
  int room_a = -1, room_b = -1;
  std::array<double, 2> centre{};
  double width = 1;
  int wall = -1;  // index into walls
};

// A straight staircase from the floor of room_low (its foot) up to the floor of room_high (its
// head): `steps` risers of storey / steps, treads of `tread` metres, climbing along x in
// `direction` (+1 or −1) over the footprint box (x0, x1, y0, y1), the head at the x end it climbs to.
struct HouseStair {
  int room_low = -1, room_high = -1;
  std::array<double, 4> box{};
  int steps = 16;
  double tread = 0.28;
  int direction = 1;
};

// One box of an object's mesh, in world coordinates, with its colour (and a texture name from
// the house's set, or empty).
struct HousePart {
  std::string name;  // "top", "leg", "mattress", ...
  std::array<double, 3> min{}, max{};
  std::array<float, 3> rgb{};
  std::string texture;
};

struct HouseObject {
  std::string category;  // "bed", "piano", "painting", ... (docs/mesh.md lists them)
  std::string colour;    // its main colour's name
  std::array<float, 3> rgb{};
  int room = -1;
  std::array<double, 3> min{}, max{};  // the parts' bounds
  std::vector<HousePart> parts;
};

struct House {
  std::string scan;
  int floors = 1;
  double ceiling = 2.7, slab = 0.2, wall_thickness = 0.1, door_height = 2.1;
  std::vector<HouseRoom> rooms;
  std::vector<HouseWall> walls;
  std::vector<HouseDoor> doors;
  std::vector<HouseStair> stairs;
  std::vector<HouseObject> objects;
  Lighting lighting;

  double storey() const { return ceiling + slab; }  // floor to floor
  double floor_z(int floor) const { return floor * storey(); }
  // The floor a height belongs to: from half a metre under its floor to half a metre under the next.
  int floor_at(double z) const;
  // The room whose box holds (x, y) on the floor of height z (boxes share edges: the first wins), -1 outside all.
  int room_at(double x, double y, double z) const;
};

House generate_house(const std::string& scan, uint64_t seed, const HouseOptions& options = {});

// The triangles, materials and textures of a house (z up, metres). Every material of object i
// is named "object<i>_<category>..." and every material of room r "room<r>_<type>_...", so a
// ray's hit names what it sees.
TriangleMesh house_mesh(const House& h);

// Schema navforge.house v2.
nlohmann::ordered_json house_to_json(const House& h);
// InputError naming the file and the record (room 3, object 7, …) when it is not a valid house.
House read_house(const std::string& file);

// <dir>/<scan>/<scan>.obj (+ .mtl, textures), <scan>_house.json and <scan>_lighting.json.
std::string house_file(const std::string& dir, const std::string& scan);
void write_house(const std::string& dir, const House& h);

}  // namespace navforge
