// The house file (schema navforge.house v2, docs/formats.md): written from a House, read back
// with every field typed and range-checked; write_house puts the mesh, the house file and the
// lighting file side by side.
#include <filesystem>

#include "house_internal.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {

namespace {
using J = nlohmann::ordered_json;
J colour(const std::array<float, 3>& c) {
  return J::array({std::round(double(c[0]) * 1e4) / 1e4, std::round(double(c[1]) * 1e4) / 1e4, std::round(double(c[2]) * 1e4) / 1e4});
}

// Coordinates and sizes of a house, metres: generous, but finite and far from the int and float
// limits the mesh and the rasterizer convert to.
constexpr double kMaxCoordinate = 1e5;

std::array<float, 3> rgb(const RecordReader& r, const char* key) {
  const auto c = numbers_in<3>(r, r.field(key), key, 0.0, 1.0);
  return {float(c[0]), float(c[1]), float(c[2])};
}
std::array<double, 2> point2(const RecordReader& r, const nlohmann::json& v, const std::string& key) {
  return numbers_in<2>(r, v, key, -kMaxCoordinate, kMaxCoordinate);
}
template <size_t N>
std::vector<std::array<double, N>> tuples(const RecordReader& r, const char* key) {
  std::vector<std::array<double, N>> out;
  const auto& a = r.array(key);
  for (size_t k = 0; k < a.size(); ++k)
    out.push_back(numbers_in<N>(r, a[k], std::string(key) + "[" + std::to_string(k) + "]", -kMaxCoordinate, kMaxCoordinate));
  return out;
}
std::array<double, 3> point3(const RecordReader& r, const char* key) {
  return numbers_in<3>(r, r.field(key), key, -kMaxCoordinate, kMaxCoordinate);
}
}  // namespace

nlohmann::ordered_json house_to_json(const House& h) {
  J rooms = J::array(), walls = J::array(), doors = J::array(), stairs = J::array(), objects = J::array();
  for (auto& r : h.rooms) {
    const auto& b = r.box;
    rooms.push_back({{"type", r.type},
                     {"floor", r.floor},
                     {"colour", r.colour},
                     {"wall_rgb", colour(r.wall_rgb)},
                     {"wall_pattern", r.wall_pattern},
                     {"floor_material", r.floor_material},
                     {"floor_rgb", colour(r.floor_rgb)},
                     {"light_rgb", colour(r.light_rgb)},
                     {"polygon", {{b[0], b[2]}, {b[1], b[2]}, {b[1], b[3]}, {b[0], b[3]}}}});
  }
  for (auto& w : h.walls)
    walls.push_back({{"floor", w.floor}, {"from", w.from}, {"to", w.to}, {"openings", w.openings}, {"windows", w.windows}, {"exterior", w.exterior}});
  for (auto& d : h.doors)
    doors.push_back({{"rooms", {d.room_a, d.room_b}}, {"centre", d.centre}, {"width", d.width}, {"wall", d.wall}});
  for (auto& s : h.stairs)
    stairs.push_back({{"rooms", {s.room_low, s.room_high}}, {"box", s.box}, {"steps", s.steps}, {"tread", s.tread}, {"direction", s.direction}});
  for (auto& o : h.objects) {
    J parts = J::array();
    for (auto& p : o.parts) {
      J part = {{"name", p.name}, {"min", p.min}, {"max", p.max}, {"rgb", colour(p.rgb)}};
      if (!p.texture.empty()) part["texture"] = p.texture;
      parts.push_back(part);
    }
    objects.push_back({{"category", o.category}, {"colour", o.colour}, {"rgb", colour(o.rgb)}, {"room", o.room},
                       {"min", o.min}, {"max", o.max}, {"parts", parts}});
  }
  return {{"schema", "navforge.house"}, {"version", 2},        {"scan", h.scan},       {"up", "z"},
          {"floors", h.floors},         {"ceiling", h.ceiling}, {"slab", h.slab},       {"wall_thickness", h.wall_thickness},
          {"door_height", h.door_height}, {"rooms", rooms},     {"walls", walls},       {"doors", doors},
          {"stairs", stairs},           {"objects", objects}};
}

// Every field is typed and range-checked (RecordReader): a room, wall or door index names one
// that exists, colours are in [0, 1], coordinates within ±kMaxCoordinate, floors within the house's.
House read_house(const std::string& file) {
  const nlohmann::json j = parse_json_file(file);
  if (!j.is_object()) throw InputError(file, "", "not a navforge.house file (not a JSON object)");
  const RecordReader top(file, "", j);
  if (!j.contains("schema") || !j["schema"].is_string() || j["schema"] != "navforge.house")
    throw InputError(file, "", "not a navforge.house file (schema)");
  const int64_t version = top.integer_in("version", 0, 1 << 30);
  if (version != 2)
    throw InputError(file, "", "navforge.house version " + std::to_string(version) + " is not 2 (make-houses writes version 2; " +
                                   "regenerate the houses)");
  House h;
  h.scan = top.string("scan");
  h.floors = int(top.integer_in("floors", 1, 64));
  h.ceiling = top.number_in("ceiling", 0, kMaxCoordinate);
  h.slab = top.number_in("slab", 0, kMaxCoordinate);
  h.wall_thickness = top.number_in("wall_thickness", 0, kMaxCoordinate);
  h.door_height = top.number_in("door_height", 0, kMaxCoordinate);
  const auto& rooms = top.array("rooms");
  for (size_t i = 0; i < rooms.size(); ++i) {
    const RecordReader r(file, "room " + std::to_string(i), rooms[i]);
    HouseRoom room;
    room.type = r.string("type");
    room.floor = int(r.integer_in("floor", 0, h.floors - 1));
    room.colour = r.string("colour");
    room.wall_rgb = rgb(r, "wall_rgb");
    room.wall_pattern = r.string("wall_pattern");
    room.floor_material = r.string("floor_material");
    room.floor_rgb = rgb(r, "floor_rgb");
    const auto light = numbers_in<3>(r, r.field("light_rgb"), "light_rgb", 0, 100);
    room.light_rgb = {float(light[0]), float(light[1]), float(light[2])};
    const auto poly = tuples<2>(r, "polygon");
    if (poly.size() != 4) r.fail("the polygon is not a rectangle of 4 corners");
    room.box = {poly[0][0], poly[2][0], poly[0][1], poly[2][1]};
    if (!(room.box[0] < room.box[1] && room.box[2] < room.box[3]))
      r.fail("the polygon is not an axis-aligned rectangle listed counter-clockwise");
    h.rooms.push_back(room);
  }
  const int num_rooms = int(h.rooms.size());
  const auto& walls = top.array("walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const RecordReader r(file, "wall " + std::to_string(i), walls[i]);
    HouseWall wall;
    wall.floor = int(r.integer_in("floor", 0, h.floors - 1));
    wall.from = point2(r, r.field("from"), "from");
    wall.to = point2(r, r.field("to"), "to");
    wall.openings = tuples<2>(r, "openings");
    wall.windows = tuples<4>(r, "windows");
    wall.exterior = r.boolean("exterior");
    if (wall.from[0] != wall.to[0] && wall.from[1] != wall.to[1]) r.fail("not axis-aligned");
    h.walls.push_back(wall);
  }
  const int num_walls = int(h.walls.size());
  const auto& doors = top.array("doors");
  for (size_t i = 0; i < doors.size(); ++i) {
    const RecordReader r(file, "door " + std::to_string(i), doors[i]);
    const auto& ab = r.array("rooms");
    if (ab.size() != 2) r.fail("field 'rooms' must name the door's 2 rooms");
    HouseDoor door;
    door.room_a = int(r.integer_element_in("rooms", 0, 0, num_rooms - 1));
    door.room_b = int(r.integer_element_in("rooms", 1, 0, num_rooms - 1));
    door.centre = point2(r, r.field("centre"), "centre");
    door.width = r.number_in("width", 0, kMaxCoordinate);
    door.wall = int(r.integer_in("wall", 0, num_walls - 1));
    h.doors.push_back(door);
  }
  const auto& stairs = top.array("stairs");
  for (size_t i = 0; i < stairs.size(); ++i) {
    const RecordReader r(file, "stair " + std::to_string(i), stairs[i]);
    if (r.array("rooms").size() != 2) r.fail("field 'rooms' must name the flight's 2 rooms (foot, head)");
    HouseStair s;
    s.room_low = int(r.integer_element_in("rooms", 0, 0, num_rooms - 1));
    s.room_high = int(r.integer_element_in("rooms", 1, 0, num_rooms - 1));
    s.box = numbers_in<4>(r, r.field("box"), "box", -kMaxCoordinate, kMaxCoordinate);
    s.steps = int(r.integer_in("steps", 2, 1000));
    s.tread = r.number_in("tread", 0, kMaxCoordinate);
    s.direction = int(r.integer_in("direction", -1, 1));
    if (s.direction == 0) r.fail("field 'direction' must be 1 or -1");
    if (h.rooms[size_t(s.room_high)].floor != h.rooms[size_t(s.room_low)].floor + 1)
      r.fail("its head's room is not on the floor above its foot's");
    h.stairs.push_back(s);
  }
  const auto& objects = top.array("objects");
  for (size_t i = 0; i < objects.size(); ++i) {
    const RecordReader r(file, "object " + std::to_string(i), objects[i]);
    HouseObject obj{r.string("category"), r.string("colour"), rgb(r, "rgb"), int(r.integer_in("room", 0, num_rooms - 1)),
                    point3(r, "min"), point3(r, "max"), {}};
    const auto& parts = r.array("parts");
    for (size_t k = 0; k < parts.size(); ++k) {
      const RecordReader p(file, "object " + std::to_string(i) + " part " + std::to_string(k), parts[k]);
      HousePart part{p.string("name"), point3(p, "min"), point3(p, "max"), rgb(p, "rgb"), p.has("texture") ? p.string("texture") : ""};
      for (size_t a = 0; a < 3; ++a)
        if (!(part.min[a] <= part.max[a])) p.fail("its box has min above max");
      obj.parts.push_back(part);
    }
    h.objects.push_back(obj);
  }
  h.lighting.scan = h.scan;
  return h;
}

std::string house_file(const std::string& dir, const std::string& scan) { return dir + "/" + scan + "/" + scan + "_house.json"; }

void write_house(const std::string& dir, const House& h) {
  const std::string sub = dir + "/" + h.scan;
  std::filesystem::create_directories(sub);
  write_obj(sub + "/" + h.scan + ".obj", house_mesh(h));
  write_lighting(lighting_file(dir, h.scan), h.lighting);
  write_file_atomic(house_file(dir, h.scan), house_to_json(h).dump(1) + "\n");
}

}  // namespace navforge
