#include "navforge/world/house.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/random.h"

namespace navforge {

namespace {
// Geometry in whole millimetres and colours in steps of 1e-4, so the JSON, the OBJ (%.5f) and
// the MTL (%.4f) state the same numbers.
double mm(double x) { return std::round(x * 1000) / 1000; }
std::array<float, 3> rgb4(std::array<float, 3> c) {
  for (auto& v : c) v = float(std::round(double(v) * 1e4) / 1e4);
  return c;
}

struct NamedColour {
  const char* name;
  std::array<float, 3> rgb;
};
// Wall colours are distinct within a house, so an instruction's "the blue bedroom" names one room.
const NamedColour kWallColours[] = {{"red", {0.72f, 0.16f, 0.14f}},   {"green", {0.22f, 0.58f, 0.26f}},
                                    {"blue", {0.16f, 0.30f, 0.74f}},  {"yellow", {0.90f, 0.80f, 0.22f}},
                                    {"orange", {0.92f, 0.50f, 0.14f}}, {"purple", {0.50f, 0.22f, 0.60f}},
                                    {"pink", {0.92f, 0.52f, 0.70f}},  {"teal", {0.12f, 0.55f, 0.55f}},
                                    {"grey", {0.50f, 0.50f, 0.52f}},  {"white", {0.90f, 0.90f, 0.88f}}};
const NamedColour kObjectColours[] = {{"red", {0.70f, 0.12f, 0.10f}},   {"green", {0.20f, 0.50f, 0.20f}},
                                      {"blue", {0.12f, 0.25f, 0.65f}},  {"yellow", {0.85f, 0.75f, 0.15f}},
                                      {"white", {0.92f, 0.92f, 0.92f}}, {"black", {0.10f, 0.10f, 0.11f}},
                                      {"brown", {0.42f, 0.26f, 0.14f}}, {"grey", {0.45f, 0.45f, 0.47f}}};

struct ObjectKind {
  const char* category;
  double width, depth, height;  // width along the wall it stands against
  bool centre;                  // stands in the middle of the room instead
};
const std::vector<ObjectKind>& kinds_for(const std::string& type) {
  static const std::vector<ObjectKind> bedroom = {{"bed", 1.6, 2.0, 0.55, false}, {"wardrobe", 1.2, 0.6, 2.0, false},
                                                  {"nightstand", 0.45, 0.45, 0.55, false}, {"lamp", 0.3, 0.3, 1.5, false}};
  static const std::vector<ObjectKind> kitchen = {{"counter", 2.0, 0.6, 0.9, false}, {"fridge", 0.7, 0.7, 1.8, false},
                                                  {"table", 1.2, 0.8, 0.75, true}};
  static const std::vector<ObjectKind> living = {{"sofa", 2.0, 0.9, 0.8, false}, {"armchair", 0.8, 0.8, 0.8, false},
                                                 {"plant", 0.4, 0.4, 1.2, false}, {"tv stand", 1.4, 0.5, 0.6, false},
                                                 {"lamp", 0.3, 0.3, 1.5, false}};
  static const std::vector<ObjectKind> bathroom = {{"bathtub", 1.6, 0.75, 0.55, false}, {"sink", 0.5, 0.6, 0.85, false},
                                                   {"toilet", 0.4, 0.6, 0.7, false}};
  static const std::vector<ObjectKind> office = {{"desk", 1.4, 0.7, 0.75, false}, {"bookshelf", 1.0, 0.35, 1.9, false},
                                                 {"plant", 0.4, 0.4, 1.2, false}};
  static const std::vector<ObjectKind> dining = {{"table", 1.8, 1.0, 0.75, true}, {"cabinet", 1.2, 0.5, 1.0, false},
                                                 {"plant", 0.4, 0.4, 1.2, false}};
  static const std::vector<ObjectKind> hallway = {{"plant", 0.4, 0.4, 1.2, false}, {"cabinet", 0.9, 0.4, 1.0, false}};
  if (type == "bedroom") return bedroom;
  if (type == "kitchen") return kitchen;
  if (type == "living room") return living;
  if (type == "bathroom") return bathroom;
  if (type == "office") return office;
  if (type == "dining room") return dining;
  return hallway;
}

std::string floor_for(const std::string& type) {
  if (type == "kitchen" || type == "bathroom") return "tiles";
  if (type == "bedroom" || type == "office") return "carpet";
  return "wood";
}
std::array<float, 3> floor_tint(const std::string& floor, Rng& rng) {
  const float j = float(0.9 + 0.2 * rng.uniform());
  if (floor == "tiles") return rgb4({0.85f * j, 0.85f * j, 0.82f * j});
  if (floor == "carpet") return rgb4({0.62f * j, 0.55f * j, 0.45f * j});
  return rgb4({0.60f * j, 0.42f * j, 0.26f * j});
}

// Cut [a, b] into n pieces of roughly equal length (±0.4 m), each at least 3 m.
std::vector<double> cuts(double a, double b, int n, Rng& rng) {
  std::vector<double> c = {a};
  for (int i = 1; i < n; ++i) c.push_back(mm(a + (b - a) * i / n + (rng.uniform() - 0.5) * 0.8));
  c.push_back(b);
  return c;
}

struct Rect {
  double x0, x1, y0, y1;
  // The gap between two rectangles (0 when they touch or overlap).
  double gap(const Rect& o) const {
    const double dx = std::max({0.0, o.x0 - x1, x0 - o.x1}), dy = std::max({0.0, o.y0 - y1, y0 - o.y1});
    return std::max(dx, dy);
  }
};

// The 64×64 floor textures (tinted by the room's floor colour): 1 m per texture repeat.
cv::Mat floor_texture(const std::string& floor) {
  cv::Mat t(64, 64, CV_8UC3);
  Rng rng(hash_string(floor));
  std::vector<double> plank(8);
  for (auto& p : plank) p = 0.8 + 0.2 * rng.uniform();
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      double v;
      if (floor == "tiles") v = (x % 32 < 2 || y % 32 < 2) ? 0.55 : (((x / 32 + y / 32) & 1) ? 1.0 : 0.9);
      else if (floor == "carpet") v = 0.85 + 0.15 * unit_double(hash_combine(uint64_t(y), uint64_t(x)));
      else v = (y % 8 == 0) ? 0.5 : plank[size_t(y / 8)] * (0.92 + 0.08 * std::sin(x * 0.7 + y));
      const uint8_t c = uint8_t(std::lround(255 * std::clamp(v, 0.0, 1.0)));
      t.at<cv::Vec3b>(y, x) = {c, c, c};
    }
  return t;
}
}  // namespace

int House::room_at(double x, double y) const {
  for (size_t i = 0; i < rooms.size(); ++i) {
    const auto& b = rooms[i].box;
    if (x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3]) return int(i);
  }
  return -1;
}

House generate_house(const std::string& scan, uint64_t seed) {
  Rng rng(hash_string(scan, seed));
  House h;
  h.scan = scan;
  const double length = mm(8 + 6 * rng.uniform());
  const double hall = mm(1.6 + 0.6 * rng.uniform());
  const double top = mm(3.4 + 1.8 * rng.uniform());
  const bool has_bottom = rng.uniform() < 0.75;
  const double bottom = has_bottom ? mm(3.4 + 1.8 * rng.uniform()) : 0;
  const double y_hall0 = bottom, y_hall1 = bottom + hall, y_top = y_hall1 + top;
  const int n_top = length < 10.5 ? 2 : 3;
  const int n_bottom = has_bottom ? (length < 9.5 ? 2 : int(2 + rng.below(2))) : 0;

  // Room types: the hallway, then the others from a shuffled list that always has the basics.
  std::vector<std::string> types = {"living room", "kitchen", "bedroom", "bathroom"};
  std::vector<std::string> extra = {"bedroom", "office", "dining room", "bedroom", "bathroom"};
  for (size_t i = extra.size(); i > 1; --i) std::swap(extra[i - 1], extra[rng.below(i)]);
  types.insert(types.end(), extra.begin(), extra.end());
  types.resize(size_t(n_top + n_bottom));
  for (size_t i = types.size(); i > 1; --i) std::swap(types[i - 1], types[rng.below(i)]);
  std::vector<int> colours(std::size(kWallColours));
  for (size_t i = 0; i < colours.size(); ++i) colours[i] = int(i);
  for (size_t i = colours.size(); i > 1; --i) std::swap(colours[i - 1], colours[rng.below(i)]);

  auto add_room = [&](const std::string& type, std::array<double, 4> box) {
    HouseRoom r;
    r.type = type;
    const NamedColour& c = kWallColours[colours[h.rooms.size()]];
    r.colour = c.name;
    r.wall_rgb = rgb4(c.rgb);
    r.floor = floor_for(type);
    r.floor_rgb = floor_tint(r.floor, rng);
    r.box = box;
    h.rooms.push_back(r);
  };
  add_room("hallway", {0, length, y_hall0, y_hall1});
  const std::vector<double> top_cuts = cuts(0, length, n_top, rng);
  for (int i = 0; i < n_top; ++i) add_room(types[size_t(i)], {top_cuts[size_t(i)], top_cuts[size_t(i) + 1], y_hall1, y_top});
  std::vector<double> bottom_cuts;
  if (has_bottom) {
    bottom_cuts = cuts(0, length, n_bottom, rng);
    for (int i = 0; i < n_bottom; ++i)
      add_room(types[size_t(n_top + i)], {bottom_cuts[size_t(i)], bottom_cuts[size_t(i) + 1], 0, y_hall0});
  }

  // Walls: the outline, the hallway's two sides, the partitions between neighbouring rooms.
  auto add_wall = [&](std::array<double, 2> a, std::array<double, 2> b, bool exterior) {
    h.walls.push_back({a, b, {}, exterior});
    return int(h.walls.size() - 1);
  };
  add_wall({0, 0}, {length, 0}, true);
  add_wall({0, y_top}, {length, y_top}, true);
  add_wall({0, 0}, {0, y_top}, true);
  add_wall({length, 0}, {length, y_top}, true);
  const int hall_top_wall = add_wall({0, y_hall1}, {length, y_hall1}, false);
  const int hall_bottom_wall = has_bottom ? add_wall({0, y_hall0}, {length, y_hall0}, false) : -1;

  // A doorway of width 1.0–1.2 m in wall w, centred somewhere in [a, b] (distances along w), between rooms.
  auto add_door = [&](int w, double a, double b, int ra, int rb) {
    const double width = mm(1.0 + 0.2 * rng.uniform());
    const double lo = a + 0.35 + width / 2, hi = b - 0.35 - width / 2;
    const double c = mm(lo + (hi - lo) * rng.uniform());
    HouseWall& wall = h.walls[size_t(w)];
    wall.openings.push_back({c - width / 2, c + width / 2});
    std::sort(wall.openings.begin(), wall.openings.end());
    const bool along_x = wall.from[1] == wall.to[1];
    HouseDoor d;
    d.room_a = ra;
    d.room_b = rb;
    d.width = width;
    d.wall = w;
    d.centre = along_x ? std::array<double, 2>{wall.from[0] + c, wall.from[1]}
                       : std::array<double, 2>{wall.from[0], wall.from[1] + c};
    h.doors.push_back(d);
  };
  for (int i = 0; i < n_top; ++i) add_door(hall_top_wall, top_cuts[size_t(i)], top_cuts[size_t(i) + 1], 0, 1 + i);
  for (int i = 0; i < n_bottom; ++i)
    add_door(hall_bottom_wall, bottom_cuts[size_t(i)], bottom_cuts[size_t(i) + 1], 0, 1 + n_top + i);
  for (int i = 1; i < n_top; ++i) {
    const int w = add_wall({top_cuts[size_t(i)], y_hall1}, {top_cuts[size_t(i)], y_top}, false);
    if (rng.uniform() < 0.35) add_door(w, 0, top, i, 1 + i);
  }
  for (int i = 1; i < n_bottom; ++i) {
    const int w = add_wall({bottom_cuts[size_t(i)], 0}, {bottom_cuts[size_t(i)], y_hall0}, false);
    if (rng.uniform() < 0.35) add_door(w, 0, bottom, n_top + i, 1 + n_top + i);
  }

  // Furniture: kept 1 m from other furniture and out of every doorway's approach (±1.2 m deep).
  std::vector<Rect> door_zones, placed;
  for (auto& d : h.doors) {
    const bool along_x = h.walls[size_t(d.wall)].from[1] == h.walls[size_t(d.wall)].to[1];
    const double w = d.width / 2 + 0.3, depth = 1.2;
    door_zones.push_back(along_x ? Rect{d.centre[0] - w, d.centre[0] + w, d.centre[1] - depth, d.centre[1] + depth}
                                 : Rect{d.centre[0] - depth, d.centre[0] + depth, d.centre[1] - w, d.centre[1] + w});
  }
  const double half_wall = h.wall_thickness / 2 + 0.02;  // objects stand 2 cm off the wall
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    const HouseRoom& room = h.rooms[r];
    const Rect in{room.box[0] + half_wall, room.box[1] - half_wall, room.box[2] + half_wall, room.box[3] - half_wall};
    const auto& kinds = kinds_for(room.type);
    const int wanted = room.type == "hallway" ? 1 + int(rng.below(2)) : 2 + int(rng.below(3));
    for (int k = 0; k < wanted; ++k) {
      const ObjectKind& kind = kinds[size_t(k) < kinds.size() ? size_t(k) : rng.below(kinds.size())];
      for (int attempt = 0; attempt < 12; ++attempt) {
        Rect box{};
        if (kind.centre) {
          const double cx = mm((in.x0 + in.x1) / 2 + (rng.uniform() - 0.5) * 0.6);
          const double cy = mm((in.y0 + in.y1) / 2 + (rng.uniform() - 0.5) * 0.6);
          box = {cx - kind.width / 2, cx + kind.width / 2, cy - kind.depth / 2, cy + kind.depth / 2};
        } else {
          const int side = int(rng.below(4));  // against the wall at x0, x1, y0, y1
          const bool vertical = side < 2;      // the wall runs along y
          const double along0 = vertical ? in.y0 : in.x0, along1 = vertical ? in.y1 : in.x1;
          if (along1 - along0 < kind.width) continue;
          const double a = mm(along0 + (along1 - along0 - kind.width) * rng.uniform());
          const double across = vertical ? in.x1 - in.x0 : in.y1 - in.y0;
          if (kind.depth > 0.45 * across) continue;
          if (side == 0) box = {in.x0, in.x0 + kind.depth, a, a + kind.width};
          if (side == 1) box = {in.x1 - kind.depth, in.x1, a, a + kind.width};
          if (side == 2) box = {a, a + kind.width, in.y0, in.y0 + kind.depth};
          if (side == 3) box = {a, a + kind.width, in.y1 - kind.depth, in.y1};
        }
        if (kind.centre && (box.x0 < in.x0 + 1 || box.x1 > in.x1 - 1 || box.y0 < in.y0 + 1 || box.y1 > in.y1 - 1)) continue;
        if (box.x0 < in.x0 - 1e-9 || box.x1 > in.x1 + 1e-9 || box.y0 < in.y0 - 1e-9 || box.y1 > in.y1 + 1e-9) continue;
        bool ok = true;
        for (auto& z : door_zones) ok = ok && box.gap(z) > 0;
        for (auto& o : placed) ok = ok && box.gap(o) >= 1.0;
        if (!ok) continue;
        const NamedColour& c = kObjectColours[rng.below(std::size(kObjectColours))];
        h.objects.push_back({kind.category, c.name, rgb4(c.rgb), int(r), {box.x0, box.y0, 0}, {box.x1, box.y1, kind.height}});
        placed.push_back(box);
        break;
      }
    }
  }
  return h;
}

TriangleMesh house_mesh(const House& h) {
  TriangleMesh m;
  auto material = [&](const std::string& name, std::array<float, 3> rgb, int texture = -1) {
    m.materials.push_back({name, rgb, texture});
    return int(m.materials.size() - 1);
  };
  auto slug = [](std::string s) {
    std::replace(s.begin(), s.end(), ' ', '_');
    return s;
  };
  const char* floors[] = {"wood", "tiles", "carpet"};
  for (const char* f : floors) {
    m.textures.push_back(floor_texture(f));
    m.texture_files.push_back(std::string("floor_") + f + ".png");
  }
  auto texture_of = [&](const std::string& floor) {
    for (int i = 0; i < 3; ++i)
      if (floor == floors[i]) return i;
    return 0;
  };
  std::vector<int> wall_mat, floor_mat, ceiling_mat;
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    const HouseRoom& room = h.rooms[r];
    const std::string base = "room" + std::to_string(r) + "_" + slug(room.type);
    wall_mat.push_back(material(base + "_wall", room.wall_rgb));
    floor_mat.push_back(material(base + "_floor", room.floor_rgb, texture_of(room.floor)));
    ceiling_mat.push_back(material(base + "_ceiling", {0.93f, 0.93f, 0.9f}));
  }
  const int exterior = material("exterior", {0.6f, 0.6f, 0.6f});



  // Floors (textured, 1 m per repeat) and ceilings.
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    const auto& b = h.rooms[r].box;
    const float x0 = float(b[0]), x1 = float(b[1]), y0 = float(b[2]), y1 = float(b[3]), z = float(h.ceiling);
    m.add_quad({{{x0, y0, 0}, {x1, y0, 0}, {x1, y1, 0}, {x0, y1, 0}}}, floor_mat[r],
               {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}});
    m.add_quad({{{x0, y0, z}, {x0, y1, z}, {x1, y1, z}, {x1, y0, z}}}, ceiling_mat[r]);
  }
  // Walls: solid pieces between the openings (full height), lintels over the openings. Each
  // side takes the colour of the room it faces; the outside of the house is `exterior`.
  const double t = h.wall_thickness / 2;
  for (const HouseWall& w : h.walls) {
    const bool along_x = w.from[1] == w.to[1];
    const double len = along_x ? w.to[0] - w.from[0] : w.to[1] - w.from[1];
    const double probe = t + 0.05;
    auto side_material = [&](double along, double sign) {
      const double x = along_x ? w.from[0] + along : w.from[0] + sign * probe;
      const double y = along_x ? w.from[1] + sign * probe : w.from[1] + along;
      const int r = h.room_at(x, y);
      return r < 0 ? exterior : wall_mat[size_t(r)];
    };
    auto piece = [&](double a, double b, double z0, double z1, bool start_face, bool end_face) {
      const double mid = std::clamp((a + b) / 2, 0.0, len);
      const int plus = side_material(mid, +1), minus = side_material(mid, -1);
      const int end = plus != exterior ? plus : minus;
      const int below = z0 > 0 ? end : -1;
      if (along_x)
        m.add_box(w.from[0] + a, w.from[0] + b, w.from[1] - t, w.from[1] + t, z0, z1,
                {end_face ? end : -1, start_face ? end : -1, plus, minus, -1, below});
      else
        m.add_box(w.from[0] - t, w.from[0] + t, w.from[1] + a, w.from[1] + b, z0, z1,
                {plus, minus, end_face ? end : -1, start_face ? end : -1, -1, below});
    };
    // Pieces are also cut where the room on either side changes (a partition meets this wall),
    // so each face has one room's colour.
    std::vector<double> room_edges;
    for (auto& r : h.rooms)
      for (double e : along_x ? std::array<double, 2>{r.box[0], r.box[1]} : std::array<double, 2>{r.box[2], r.box[3]})
        room_edges.push_back(e - (along_x ? w.from[0] : w.from[1]));
    std::sort(room_edges.begin(), room_edges.end());
    auto split_piece = [&](double a, double b, double z0, double z1, bool ends) {
      double from = a;
      for (double e : room_edges)
        if (e > from + 1e-6 && e < b - 1e-6) {
          piece(from, e, z0, z1, ends && from == a, false);
          from = e;
        }
      piece(from, b, z0, z1, ends && from == a, ends);
    };
    double at = -t;  // solid pieces reach over the corners by half a thickness
    for (auto& o : w.openings) {
      split_piece(at, o[0], 0, h.ceiling, true);
      split_piece(o[0], o[1], h.door_height, h.ceiling, false);
      at = o[1];
    }
    split_piece(at, len + t, 0, h.ceiling, true);
  }
  // Furniture: boxes without a bottom.
  for (size_t i = 0; i < h.objects.size(); ++i) {
    const HouseObject& o = h.objects[i];
    const int mat = material("object" + std::to_string(i) + "_" + slug(o.category), o.rgb);
    m.add_box(o.min[0], o.max[0], o.min[1], o.max[1], o.min[2], o.max[2], {mat, mat, mat, mat, mat, -1});
  }
  return m;
}

nlohmann::ordered_json house_to_json(const House& h) {
  using J = nlohmann::ordered_json;
  auto colour = [](const std::array<float, 3>& c) {
    return J::array({std::round(double(c[0]) * 1e4) / 1e4, std::round(double(c[1]) * 1e4) / 1e4,
                     std::round(double(c[2]) * 1e4) / 1e4});
  };
  J rooms = J::array(), walls = J::array(), doors = J::array(), objects = J::array();
  for (auto& r : h.rooms) {
    const auto& b = r.box;
    rooms.push_back({{"type", r.type},
                     {"colour", r.colour},
                     {"wall_rgb", colour(r.wall_rgb)},
                     {"floor", r.floor},
                     {"floor_rgb", colour(r.floor_rgb)},
                     {"polygon", {{b[0], b[2]}, {b[1], b[2]}, {b[1], b[3]}, {b[0], b[3]}}}});
  }
  for (auto& w : h.walls) walls.push_back({{"from", w.from}, {"to", w.to}, {"openings", w.openings}, {"exterior", w.exterior}});
  for (auto& d : h.doors)
    doors.push_back({{"rooms", {d.room_a, d.room_b}}, {"centre", d.centre}, {"width", d.width}, {"wall", d.wall}});
  for (auto& o : h.objects)
    objects.push_back({{"category", o.category}, {"colour", o.colour}, {"rgb", colour(o.rgb)}, {"room", o.room},
                       {"min", o.min}, {"max", o.max}});
  return {{"schema", "navforge.house"}, {"version", 1},     {"scan", h.scan},   {"up", "z"},
          {"ceiling", h.ceiling},        {"wall_thickness", h.wall_thickness}, {"door_height", h.door_height},
          {"rooms", rooms},              {"walls", walls},  {"doors", doors},   {"objects", objects}};
}

namespace {
// Coordinates and sizes of a house, metres: generous, but finite and far from the int and float
// limits the mesh and the rasterizer convert to.
constexpr double kMaxCoordinate = 1e5;

// N numbers in [lo, hi] at `key` of a record (an RGB triple, a point).
template <size_t N>
std::array<double, N> numbers_in(const RecordReader& r, const nlohmann::json& v, const std::string& key, double lo,
                                 double hi) {
  if (!v.is_array() || v.size() != N)
    r.fail("field '" + key + "' must be an array of " + std::to_string(N) + " numbers, found " + json_excerpt(v));
  std::array<double, N> out;
  for (size_t k = 0; k < N; ++k) {
    if (!v[k].is_number() || !(v[k].get<double>() >= lo && v[k].get<double>() <= hi))
      r.fail("field '" + key + "'[" + std::to_string(k) + "] = " + json_excerpt(v[k]) + " is not a number in [" +
             json_excerpt(lo) + ", " + json_excerpt(hi) + "]");
    out[k] = v[k].get<double>();
  }
  return out;
}
std::array<float, 3> rgb(const RecordReader& r, const char* key) {
  const auto c = numbers_in<3>(r, r.field(key), key, 0.0, 1.0);
  return {float(c[0]), float(c[1]), float(c[2])};
}
std::array<double, 2> point2(const RecordReader& r, const nlohmann::json& v, const std::string& key) {
  return numbers_in<2>(r, v, key, -kMaxCoordinate, kMaxCoordinate);
}
std::vector<std::array<double, 2>> points2(const RecordReader& r, const char* key) {
  std::vector<std::array<double, 2>> out;
  const auto& a = r.array(key);
  for (size_t k = 0; k < a.size(); ++k) out.push_back(point2(r, a[k], std::string(key) + "[" + std::to_string(k) + "]"));
  return out;
}
}  // namespace

// Every field is typed and range-checked (RecordReader): a room, wall or door index names one
// that exists, colours are in [0, 1], coordinates within ±kMaxCoordinate.
House read_house(const std::string& file) {
  const nlohmann::json j = parse_json_file(file);
  if (!j.is_object()) throw InputError(file, "", "not a navforge.house file (not a JSON object)");
  const RecordReader top(file, "", j);
  if (!j.contains("schema") || !j["schema"].is_string() || j["schema"] != "navforge.house")
    throw InputError(file, "", "not a navforge.house file (schema)");
  if (top.integer_in("version", 0, 1 << 30) != 1) throw InputError(file, "", "unsupported navforge.house version");
  House h;
  h.scan = top.string("scan");
  h.ceiling = top.number_in("ceiling", 0, kMaxCoordinate);
  h.wall_thickness = top.number_in("wall_thickness", 0, kMaxCoordinate);
  h.door_height = top.number_in("door_height", 0, kMaxCoordinate);
  const auto& rooms = top.array("rooms");
  for (size_t i = 0; i < rooms.size(); ++i) {
    const RecordReader r(file, "room " + std::to_string(i), rooms[i]);
    HouseRoom room;
    room.type = r.string("type");
    room.colour = r.string("colour");
    room.wall_rgb = rgb(r, "wall_rgb");
    room.floor = r.string("floor");
    room.floor_rgb = rgb(r, "floor_rgb");
    const auto poly = points2(r, "polygon");
    if (poly.size() != 4) r.fail("the polygon is not a rectangle of 4 corners");
    room.box = {poly[0][0], poly[2][0], poly[0][1], poly[2][1]};
    if (!(room.box[0] < room.box[1] && room.box[2] < room.box[3]))
      r.fail("the polygon is not an axis-aligned rectangle listed counter-clockwise");
    h.rooms.push_back(room);
  }
  const auto& walls = top.array("walls");
  for (size_t i = 0; i < walls.size(); ++i) {
    const RecordReader r(file, "wall " + std::to_string(i), walls[i]);
    HouseWall wall{point2(r, r.field("from"), "from"), point2(r, r.field("to"), "to"), points2(r, "openings"),
                   r.boolean("exterior")};
    if (wall.from[0] != wall.to[0] && wall.from[1] != wall.to[1]) r.fail("not axis-aligned");
    h.walls.push_back(wall);
  }
  const int num_rooms = int(h.rooms.size()), num_walls = int(h.walls.size());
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
  const auto& objects = top.array("objects");
  for (size_t i = 0; i < objects.size(); ++i) {
    const RecordReader r(file, "object " + std::to_string(i), objects[i]);
    HouseObject obj{r.string("category"), r.string("colour"), rgb(r, "rgb"), int(r.integer_in("room", 0, num_rooms - 1)),
                    numbers_in<3>(r, r.field("min"), "min", -kMaxCoordinate, kMaxCoordinate),
                    numbers_in<3>(r, r.field("max"), "max", -kMaxCoordinate, kMaxCoordinate)};
    h.objects.push_back(obj);
  }
  return h;
}

std::string house_file(const std::string& dir, const std::string& scan) { return dir + "/" + scan + "/" + scan + "_house.json"; }

void write_house(const std::string& dir, const House& h) {
  const std::string sub = dir + "/" + h.scan;
  std::filesystem::create_directories(sub);
  write_obj(sub + "/" + h.scan + ".obj", house_mesh(h));
  write_file_atomic(house_file(dir, h.scan), house_to_json(h).dump(1) + "\n");
}

}  // namespace navforge
