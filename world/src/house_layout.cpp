// generate_house: the floor plan (rooms per floor, stairwells), the walls found from the rooms,
// doorways, windows, staircases, lighting, then the furniture (furniture.cpp). docs/mesh.md.
#include <algorithm>
#include <cmath>
#include <map>

#include "house_internal.h"
#include "navforge/formats/error.h"

namespace navforge {

using namespace house_detail;

namespace house_detail {
const std::vector<NamedColour> kWallColours = {
    {"red", {0.72f, 0.16f, 0.14f}},    {"green", {0.22f, 0.58f, 0.26f}},  {"blue", {0.16f, 0.30f, 0.74f}},
    {"yellow", {0.90f, 0.80f, 0.22f}}, {"orange", {0.92f, 0.50f, 0.14f}}, {"purple", {0.50f, 0.22f, 0.60f}},
    {"pink", {0.92f, 0.52f, 0.70f}},   {"teal", {0.12f, 0.55f, 0.55f}},   {"grey", {0.50f, 0.50f, 0.52f}},
    {"white", {0.90f, 0.90f, 0.88f}},  {"beige", {0.85f, 0.76f, 0.60f}},  {"brown", {0.45f, 0.30f, 0.18f}}};
}  // namespace house_detail

namespace {
// Stairwells: a straight flight of `steps` risers (about 18 cm each) and 27 cm treads along one
// side of a well 2.6 m wide, a 1.5 m passage beside it to the flight's foot, a 1 m landing at its head.
constexpr double kTread = 0.27, kWellWidth = 2.6, kFlightWidth = 1.1, kHeadLanding = 1.0, kFootLanding = 1.3;
// Risers of at most 19 cm from floor to floor.
int flight_steps(const House& h) { return int(std::ceil(h.storey() / 0.19)); }

// Cut [a, b] into n pieces of roughly equal length (±0.4 m).
std::vector<double> cuts(double a, double b, int n, Rng& rng) {
  std::vector<double> c = {a};
  for (int i = 1; i < n; ++i) c.push_back(mm(a + (b - a) * i / n + (rng.uniform() - 0.5) * 0.8));
  c.push_back(b);
  return c;
}

// The types of a floor's n rooms: the ground floor always has a living room and a kitchen, an
// upper floor a bedroom and a bathroom; the rest from the other types, bedrooms and bathrooms
// allowed twice.
std::vector<std::string> room_types(int floor, int n, Rng& rng) {
  std::vector<std::string> types = floor == 0 ? std::vector<std::string>{"living room", "kitchen"}
                                              : std::vector<std::string>{"bedroom", "bathroom"};
  std::vector<std::string> extra = {"bedroom", "bathroom", "dining room", "office",  "laundry room", "closet",
                                    "nursery", "gym",      "library",     "music room", "bedroom"};
  if (floor == 0) extra.push_back("dining room");
  shuffle(extra, rng);
  for (auto& t : extra) {
    if (int(types.size()) >= n) break;
    if (std::count(types.begin(), types.end(), t) < (t == "bedroom" || t == "bathroom" ? 2 : 1)) types.push_back(t);
  }
  types.resize(size_t(n), "bedroom");
  shuffle(types, rng);
  return types;
}

struct Footprint {
  double length, hall, top, bottom;  // the hallway's length and the three bands' depths
  double y_hall0() const { return bottom; }
  double y_hall1() const { return bottom + hall; }
  double y_top() const { return bottom + hall + top; }
  double well_length(const House& h) const {
    return kHeadLanding + (flight_steps(h) - 1) * kTread + kFootLanding;
  }
};

// Walls from the rooms of one floor: every room edge is cut where another room's corner lies on
// its line, each piece is labelled by the rooms on its two sides, and neighbouring pieces with the
// same two rooms are joined: one wall per pair of neighbouring rooms (or room and outside).
void add_walls(House& h, int floor) {
  const double probe = h.wall_thickness / 2 + 0.05, z = h.floor_z(floor) + 1;
  for (int axis = 0; axis < 2; ++axis) {  // 0: walls along x (lines y = c), 1: along y (lines x = c)
    std::map<double, std::vector<double>> lines;  // line -> breakpoints along it
    for (auto& r : h.rooms) {
      if (r.floor != floor) continue;
      const double across[2] = {axis == 0 ? r.box[2] : r.box[0], axis == 0 ? r.box[3] : r.box[1]};
      for (double c : across) {
        auto& b = lines[c];
        b.push_back(axis == 0 ? r.box[0] : r.box[2]);
        b.push_back(axis == 0 ? r.box[1] : r.box[3]);
      }
    }
    for (auto& [c, b] : lines) {
      for (auto& r : h.rooms)  // corners of rooms whose other edges end on this line
        if (r.floor == floor) {
          const double lo = axis == 0 ? r.box[0] : r.box[2], hi = axis == 0 ? r.box[1] : r.box[3];
          const double a0 = axis == 0 ? r.box[2] : r.box[0], a1 = axis == 0 ? r.box[3] : r.box[1];
          if (a0 < c && c < a1) continue;
          b.push_back(lo), b.push_back(hi);
        }
      std::sort(b.begin(), b.end());
      b.erase(std::unique(b.begin(), b.end()), b.end());
      int open_minus = -2, open_plus = -2;
      for (size_t k = 0; k + 1 < b.size(); ++k) {
        const double m = (b[k] + b[k + 1]) / 2;
        const int minus = axis == 0 ? h.room_at(m, c - probe, z) : h.room_at(c - probe, m, z);
        const int plus = axis == 0 ? h.room_at(m, c + probe, z) : h.room_at(c + probe, m, z);
        if (minus == plus) {  // outside both, or the line crosses a room
          open_minus = open_plus = -2;
          continue;
        }
        if (minus == open_minus && plus == open_plus) {  // the same two rooms: extend the last wall
          (axis == 0 ? h.walls.back().to[0] : h.walls.back().to[1]) = b[k + 1];
          continue;
        }
        HouseWall w;
        w.floor = floor;
        w.from = axis == 0 ? std::array<double, 2>{b[k], c} : std::array<double, 2>{c, b[k]};
        w.to = axis == 0 ? std::array<double, 2>{b[k + 1], c} : std::array<double, 2>{c, b[k + 1]};
        w.exterior = minus < 0 || plus < 0;
        h.walls.push_back(w);
        open_minus = minus, open_plus = plus;
      }
    }
  }
}

double wall_length(const HouseWall& w) { return std::abs(w.to[0] - w.from[0]) + std::abs(w.to[1] - w.from[1]); }

// The rooms on the two sides of a wall.
std::array<int, 2> wall_rooms(const House& h, const HouseWall& w) {
  const double probe = h.wall_thickness / 2 + 0.05, z = h.floor_z(w.floor) + 1;
  const double mx = (w.from[0] + w.to[0]) / 2, my = (w.from[1] + w.to[1]) / 2;
  return along_x(w) ? std::array<int, 2>{h.room_at(mx, my - probe, z), h.room_at(mx, my + probe, z)}
                    : std::array<int, 2>{h.room_at(mx - probe, my, z), h.room_at(mx + probe, my, z)};
}

// A doorway between rooms a and b in wall w: `width` wide, centred somewhere that leaves 0.35 m
// of wall on both sides (an archway over [lo, hi] when lo < hi are given).
void add_door(House& h, int w, int a, int b, double width, Rng& rng) {
  HouseWall& wall = h.walls[size_t(w)];
  const double len = wall_length(wall);
  const double lo = 0.35 + width / 2, hi = len - 0.35 - width / 2;
  const double c = mm(lo + (hi - lo) * rng.uniform());
  wall.openings.push_back({mm(c - width / 2), mm(c + width / 2)});
  std::sort(wall.openings.begin(), wall.openings.end());
  HouseDoor d;
  d.room_a = a;
  d.room_b = b;
  d.width = width;
  d.wall = w;
  d.centre = along_x(wall) ? std::array<double, 2>{wall.from[0] + c, wall.from[1]}
                           : std::array<double, 2>{wall.from[0], wall.from[1] + c};
  h.doors.push_back(d);
}

void add_doors_and_windows(House& h, int floor, int hallway, const HouseOptions& o, Rng& rng) {
  const size_t first = h.walls.size();
  add_walls(h, floor);
  for (size_t w = first; w < h.walls.size(); ++w) {
    const auto [a, b] = wall_rooms(h, h.walls[w]);
    const double len = wall_length(h.walls[w]);
    if (a >= 0 && b >= 0) {
      const bool hall = a == hallway || b == hallway;
      const int other = a == hallway ? b : a;
      const bool well = h.rooms[size_t(a)].type == "staircase" || h.rooms[size_t(b)].type == "staircase";
      if (hall && well) {  // the hallway runs on into its stairwell through an archway
        HouseWall& wall = h.walls[w];
        wall.openings.push_back({mm(0.15), mm(len - 0.15)});
        h.doors.push_back({hallway, other, {(wall.from[0] + wall.to[0]) / 2, (wall.from[1] + wall.to[1]) / 2}, mm(len - 0.3), int(w)});
      } else if (hall ? len >= 1.95 : (!well && len >= 2.6 && rng.uniform() < 0.35)) {
        add_door(h, int(w), hall ? hallway : a, other, mm(1.0 + 0.2 * rng.uniform()), rng);
      }
    } else if (o.decor && len >= 2.2 && rng.uniform() < 0.7) {  // an exterior wall: a window
      const double width = mm(std::min(len - 1.2, 0.8 + 0.8 * rng.uniform()));
      const double at = mm(0.6 + (len - 1.2 - width) * rng.uniform());
      h.walls[w].windows.push_back({at, mm(at + width), 0.9, 2.0});
    }
  }
  // A room the hallway does not reach (its wall with the hallway too short) gets a doorway to a
  // neighbour that is reached: the longest wall it shares with one.
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    if (h.rooms[r].floor != floor || int(r) == hallway) continue;
    bool reached = false;
    for (auto& d : h.doors) reached = reached || d.room_a == int(r) || d.room_b == int(r);
    if (reached) continue;
    int best = -1;
    for (size_t w = first; w < h.walls.size(); ++w) {
      const auto rooms = wall_rooms(h, h.walls[w]);
      if ((rooms[0] == int(r) || rooms[1] == int(r)) && rooms[0] >= 0 && rooms[1] >= 0 && wall_length(h.walls[w]) >= 1.95 &&
          (best < 0 || wall_length(h.walls[w]) > wall_length(h.walls[size_t(best)])))
        best = int(w);
    }
    if (best >= 0) {
      const auto rooms = wall_rooms(h, h.walls[size_t(best)]);
      add_door(h, best, rooms[0] == int(r) ? rooms[1] : rooms[0], int(r), mm(1.0 + 0.2 * rng.uniform()), rng);
    }
  }
}

// Colour temperature and intensity of a room light (white at variation 0).
std::array<float, 3> room_light(double variation, Rng& rng) {
  const double t = rng.uniform(), level = 0.9 * (1 + variation * (0.6 * rng.uniform() - 0.35));
  const std::array<double, 3> warm = {1.0, 0.8, 0.6}, cool = {0.8, 0.9, 1.0};
  std::array<float, 3> c;
  for (size_t k = 0; k < 3; ++k) c[k] = float(level * (1 + variation * ((warm[k] + t * (cool[k] - warm[k])) - 1)));
  return rgb4(c);
}

void light_house(House& h, const HouseOptions& o, Rng& rng) {
  Lighting& l = h.lighting;
  l.scan = h.scan;
  const double v = o.lighting_variation;
  const double azimuth = v > 0 ? 2 * M_PI * rng.uniform() : M_PI / 6;
  const double elevation = (v > 0 ? 12 + 43 * rng.uniform() : 35) * M_PI / 180;
  l.sun = Vec3f(float(std::round(std::cos(elevation) * std::sin(azimuth) * 1e4) / 1e4),
                float(std::round(std::cos(elevation) * std::cos(azimuth) * 1e4) / 1e4),
                float(std::round(std::sin(elevation) * 1e4) / 1e4));
  l.sun /= length_in_order(l.sun);
  const float low = float(1 - std::sin(elevation));  // a low sun is golden
  l.sun_rgb = rgb4({0.95f, 0.95f - 0.2f * low, 0.9f - 0.4f * low});
  l.sky_horizon = rgb4({0.86f, 0.88f - 0.08f * low, 0.95f - 0.2f * low});
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    HouseRoom& room = h.rooms[r];
    room.light_rgb = room_light(v, rng);
    const double z0 = h.floor_z(room.floor);
    // A stairwell's light also lights its flight up to the next floor.
    bool flight = false;
    for (auto& s : h.stairs) flight = flight || s.room_low == int(r);
    const float m = float(h.wall_thickness / 2 + 0.01);
    PointLight p;
    p.position = Vec3f(float(mm((room.box[0] + room.box[1]) / 2)), float(mm((room.box[2] + room.box[3]) / 2)),
                       float(mm(z0 + h.ceiling - 0.3)));
    p.rgb = room.light_rgb;
    p.lo = {float(room.box[0]) - m, float(room.box[2]) - m, float(z0 - 0.01)};
    p.hi = {float(room.box[1]) + m, float(room.box[3]) + m, float(z0 + (flight ? h.storey() : h.ceiling) + 0.01)};
    l.lights.push_back(p);
  }
}

void add_floor(House& h, const Footprint& fp, int floor, int n, const HouseOptions& o, Rng& rng,
               std::vector<int>* hallways) {
  const int n_top = fp.bottom > 0 ? (n + 1) / 2 : n, n_bottom = n - n_top;
  std::vector<std::string> types = room_types(floor, n, rng);
  std::vector<int> colours(kWallColours.size());
  for (size_t i = 0; i < colours.size(); ++i) colours[i] = int(i);
  shuffle(colours, rng);
  size_t next_colour = 0;
  auto add_room = [&](const std::string& type, std::array<double, 4> box) {
    HouseRoom r;
    r.type = type;
    r.floor = floor;
    // A colour no room of the same type has on another floor, so "the blue bedroom" names one room.
    for (;; ++next_colour) {
      const NamedColour& c = kWallColours[size_t(colours[next_colour % colours.size()])];
      bool taken = false;
      for (auto& other : h.rooms) taken = taken || (other.type == type && other.colour == c.name);
      if (!taken || next_colour > 4 * colours.size()) break;
    }
    const NamedColour& c = kWallColours[size_t(colours[next_colour++ % colours.size()])];
    r.colour = c.name;
    const float j = float(1 + o.material_variation * 0.12 * (rng.uniform() - 0.5));
    r.wall_rgb = rgb4({c.rgb[0] * j, c.rgb[1] * j, c.rgb[2] * j});
    r.wall_pattern = o.material_variation > 0 ? kWallPatterns[rng.below(kWallPatterns.size())] : "plaster";
    r.box = box;
    h.rooms.push_back(r);
  };
  hallways->push_back(int(h.rooms.size()));
  add_room("hallway", {0, fp.length, fp.y_hall0(), fp.y_hall1()});
  const std::vector<double> top = cuts(0, fp.length, n_top, rng);
  for (int i = 0; i < n_top; ++i) add_room(types[size_t(i)], {top[size_t(i)], top[size_t(i) + 1], fp.y_hall1(), fp.y_top()});
  if (n_bottom > 0) {
    const std::vector<double> bottom = cuts(0, fp.length, n_bottom, rng);
    for (int i = 0; i < n_bottom; ++i) add_room(types[size_t(n_top + i)], {bottom[size_t(i)], bottom[size_t(i) + 1], 0, fp.y_hall0()});
  }
  // Stairwells: flight t (floor t to t + 1) at the hallway's east end for even t, west for odd.
  const double S = fp.well_length(h), yc = (fp.y_hall0() + fp.y_hall1()) / 2;
  const double y0 = mm(yc - kWellWidth / 2), y1 = mm(yc + kWellWidth / 2);
  const bool east = (floor % 2 == 0 && floor + 1 < h.floors) || floor % 2 == 1;
  const bool west = (floor % 2 == 1 && floor + 1 < h.floors) || (floor >= 2 && floor % 2 == 0);
  if (east) add_room("staircase", {fp.length, mm(fp.length + S), y0, y1});
  if (west) add_room("staircase", {mm(-S), 0, y0, y1});
}

// Flight t joins the stairwell at its end of floor t to the one above it.
void add_stairs(House& h, const Footprint& fp) {
  const int steps = flight_steps(h);
  const double run = (steps - 1) * kTread;
  for (int t = 0; t + 1 < h.floors; ++t) {
    const bool east = t % 2 == 0;
    HouseStair s;
    for (size_t r = 0; r < h.rooms.size(); ++r) {
      const HouseRoom& room = h.rooms[r];
      if (room.type != "staircase" || (east ? room.box[0] != fp.length : room.box[1] != 0)) continue;
      if (room.floor == t) s.room_low = int(r);
      if (room.floor == t + 1) s.room_high = int(r);
    }
    const auto& well = h.rooms[size_t(s.room_low)].box;
    const double y0 = well[2] + h.wall_thickness / 2;
    s.steps = steps;
    s.tread = kTread;
    s.direction = east ? -1 : 1;  // climbing back towards the hallway, the head beside it
    s.box = east ? std::array<double, 4>{mm(fp.length + kHeadLanding), mm(fp.length + kHeadLanding + run), mm(y0), mm(y0 + kFlightWidth)}
                 : std::array<double, 4>{mm(-kHeadLanding - run), mm(-kHeadLanding), mm(y0), mm(y0 + kFlightWidth)};
    h.stairs.push_back(s);
  }
}
// Each doorway's leaf (not the stairwells' archways), open flat against the wall inside the room
// it opens into, beside the opening on whichever side has room for it.
void add_door_leaves(House& h, std::vector<std::vector<Rect>>* keep_clear, Rng& rng) {
  const double t = h.wall_thickness / 2;
  const size_t doors = h.doors.size();
  for (size_t i = 0; i < doors; ++i) {
    const HouseDoor d = h.doors[i];
    const HouseRoom& into = h.rooms[size_t(d.room_b)];
    if (into.type == "staircase" || h.rooms[size_t(d.room_a)].type == "staircase") continue;
    const HouseWall& w = h.walls[size_t(d.wall)];
    const bool ax = along_x(w);
    const double c = ax ? d.centre[0] : d.centre[1], line = ax ? d.centre[1] : d.centre[0];
    const double room_lo = ax ? into.box[0] : into.box[2], room_hi = ax ? into.box[1] : into.box[3];
    const double inward = ((ax ? (into.box[2] + into.box[3]) / 2 : (into.box[0] + into.box[1]) / 2) > line) ? 1 : -1;
    // Other openings on this wall line, so a leaf never covers one.
    std::vector<std::array<double, 2>> taken;
    const double start = ax ? w.from[0] : w.from[1];
    for (auto& o : w.openings) taken.push_back({start + o[0], start + o[1]});
    for (auto& o : w.windows) taken.push_back({start + o[0], start + o[1]});
    for (int side : {1, -1}) {
      const double a = side > 0 ? c + d.width / 2 + 0.03 : c - d.width / 2 - 0.03 - d.width, b = a + d.width;
      bool ok = a > room_lo + t + 0.1 && b < room_hi - t - 0.1;
      for (auto& o : taken) ok = ok && (b < o[0] || a > o[1] || (o[0] <= c && c <= o[1]));
      if (!ok) continue;
      const double f0 = line + inward * (t + 0.01), f1 = line + inward * (t + 0.05);
      const Rect leaf = ax ? Rect{a, b, std::min(f0, f1), std::max(f0, f1)} : Rect{std::min(f0, f1), std::max(f0, f1), a, b};
      const double z0 = h.floor_z(into.floor);
      const char* colour = rng.uniform() < 0.6 ? "white" : (rng.uniform() < 0.5 ? "brown" : "grey");
      const NamedColour& nc = object_colour(colour);
      HouseObject obj{"door", nc.name, rgb4(nc.rgb), d.room_b, {}, {}, {}};
      obj.parts.push_back({"leaf", {mm(leaf.x0), mm(leaf.y0), mm(z0)}, {mm(leaf.x1), mm(leaf.y1), mm(z0 + h.door_height - 0.02)}, obj.rgb, ""});
      const double hu = side > 0 ? b - 0.12 : a + 0.06, g0 = line + inward * (t + 0.05), g1 = line + inward * (t + 0.1);
      const Rect handle = ax ? Rect{hu, hu + 0.06, std::min(g0, g1), std::max(g0, g1)} : Rect{std::min(g0, g1), std::max(g0, g1), hu, hu + 0.06};
      obj.parts.push_back({"handle", {mm(handle.x0), mm(handle.y0), mm(z0 + 0.9)}, {mm(handle.x1), mm(handle.y1), mm(z0 + 1.05)},
                           rgb4({0.62f, 0.62f, 0.65f}), ""});
      set_bounds(obj);
      (*keep_clear)[size_t(into.floor)].push_back(leaf.grown(0.05));
      h.objects.push_back(std::move(obj));
      break;
    }
  }
}

// A balustrade round each stairwell opening on the floor above (along the flight's open side and
// across its foot), so nobody walks into the well.
void add_railings(House& h) {
  for (auto& s : h.stairs) {
    const double z0 = h.floor_z(h.rooms[size_t(s.room_high)].floor);
    const auto& b = s.box;
    const double foot = s.direction < 0 ? b[1] : b[0], out = s.direction < 0 ? 0.04 : -0.04;
    const NamedColour& c = object_colour("brown");
    HouseObject obj{"railing", c.name, rgb4(c.rgb), s.room_high, {}, {}, {}};
    const Rect side{b[0], b[1], b[3], b[3] + 0.04}, across{std::min(foot, foot + out), std::max(foot, foot + out), b[2], b[3] + 0.04};
    for (const Rect& r : {side, across}) {
      obj.parts.push_back({"panel", {mm(r.x0), mm(r.y0), mm(z0)}, {mm(r.x1), mm(r.y1), mm(z0 + 0.95)}, rgb4({0.9f, 0.9f, 0.88f}), ""});
      obj.parts.push_back({"handrail", {mm(r.x0 - 0.01), mm(r.y0 - 0.01), mm(z0 + 0.95)}, {mm(r.x1 + 0.01), mm(r.y1 + 0.01), mm(z0 + 1.0)}, obj.rgb, ""});
    }
    set_bounds(obj);
    h.objects.push_back(std::move(obj));
  }
}
}  // namespace

int House::floor_at(double z) const {
  return std::clamp(int(std::floor((z + 0.5) / storey())), 0, std::max(0, floors - 1));
}

int House::room_at(double x, double y, double z) const {
  const int f = floor_at(z);
  for (size_t i = 0; i < rooms.size(); ++i) {
    const auto& b = rooms[i].box;
    if (rooms[i].floor == f && x >= b[0] && x <= b[1] && y >= b[2] && y <= b[3]) return int(i);
  }
  return -1;
}

House generate_house(const std::string& scan, uint64_t seed, const HouseOptions& o) {
  if (o.min_floors < 1 || o.max_floors < o.min_floors || o.max_floors > 9)
    throw InputError("", "floors", "need 1 <= min <= max <= 9");
  if (o.min_rooms < 2 || o.max_rooms < o.min_rooms || o.max_rooms > 12)
    throw InputError("", "rooms", "need 2 <= min <= max <= 12");
  Rng rng(hash_string(scan, seed));
  House h;
  h.scan = scan;
  h.floors = o.min_floors + int(rng.below(size_t(o.max_floors - o.min_floors + 1)));
  h.ceiling = mm(2.6 + 0.4 * rng.uniform());
  std::vector<int> rooms_per_floor;
  for (int f = 0; f < h.floors; ++f) rooms_per_floor.push_back(o.min_rooms + int(rng.below(size_t(o.max_rooms - o.min_rooms + 1))));
  const int most = *std::max_element(rooms_per_floor.begin(), rooms_per_floor.end());
  Footprint fp;
  fp.bottom = most >= 4 || rng.uniform() < 0.5 ? mm(3.4 + 1.8 * rng.uniform()) : 0;
  fp.hall = mm(1.6 + 0.6 * rng.uniform());
  fp.top = mm(3.4 + 1.8 * rng.uniform());
  const int widest = fp.bottom > 0 ? (most + 1) / 2 : most;
  fp.length = mm(std::max(8.0, widest * (3.4 + 1.0 * rng.uniform())));

  std::vector<int> hallways;
  for (int f = 0; f < h.floors; ++f) add_floor(h, fp, f, rooms_per_floor[size_t(f)], o, rng, &hallways);
  for (int f = 0; f < h.floors; ++f) add_doors_and_windows(h, f, hallways[size_t(f)], o, rng);
  add_stairs(h, fp);
  for (auto& r : h.rooms) {
    // Floors by type, from the materials a room of that type has (the first without variation).
    static const std::map<std::string, std::vector<std::string>> by_type = {
        {"kitchen", {"tiles", "large tiles", "stone"}},   {"bathroom", {"tiles", "large tiles", "stone"}},
        {"laundry room", {"tiles", "concrete"}},           {"gym", {"concrete", "carpet"}},
        {"bedroom", {"carpet", "wood", "parquet"}},        {"nursery", {"carpet", "wood"}},
        {"closet", {"carpet", "wood"}},                    {"office", {"carpet", "wood", "parquet"}},
        {"library", {"parquet", "wood", "carpet"}},        {"staircase", {"wood", "stone"}}};
    const auto it = by_type.find(r.type);
    const std::vector<std::string> floors = it != by_type.end() ? it->second : std::vector<std::string>{"wood", "parquet", "stone"};
    r.floor_material = o.material_variation > 0 ? floors[rng.below(floors.size())] : floors[0];
    const float j = float(1 + o.material_variation * 0.2 * (rng.uniform() - 0.5));
    const std::map<std::string, std::array<float, 3>> tint = {
        {"tiles", {0.85f, 0.85f, 0.82f}}, {"large tiles", {0.8f, 0.78f, 0.74f}}, {"stone", {0.62f, 0.6f, 0.56f}},
        {"concrete", {0.6f, 0.6f, 0.6f}}, {"carpet", {0.62f, 0.55f, 0.45f}},     {"wood", {0.6f, 0.42f, 0.26f}},
        {"parquet", {0.66f, 0.48f, 0.3f}}};
    const auto c = tint.at(r.floor_material);
    r.floor_rgb = rgb4({c[0] * j, c[1] * j, c[2] * j});
  }
  light_house(h, o, rng);

  // Furniture, floor by floor: kept out of every doorway's approach (the opening ±0.3 m, 1.2 m
  // deep on both sides), the open door leaves and the stairwells.
  std::vector<std::vector<Rect>> keep_clear(size_t(h.floors));
  for (auto& d : h.doors) {
    const HouseWall& w = h.walls[size_t(d.wall)];
    const double half = d.width / 2 + 0.3, depth = 1.2;
    keep_clear[size_t(w.floor)].push_back(along_x(w) ? Rect{d.centre[0] - half, d.centre[0] + half, d.centre[1] - depth, d.centre[1] + depth}
                                                     : Rect{d.centre[0] - depth, d.centre[0] + depth, d.centre[1] - half, d.centre[1] + half});
  }
  for (auto& r : h.rooms)
    if (r.type == "staircase") keep_clear[size_t(r.floor)].push_back({r.box[0], r.box[1], r.box[2], r.box[3]});
  if (o.decor) add_door_leaves(h, &keep_clear, rng);
  add_railings(h);
  for (size_t r = 0; r < h.rooms.size(); ++r) furnish_room(h, int(r), keep_clear[size_t(h.rooms[r].floor)], o, rng);
  return h;
}

}  // namespace navforge
