#pragma once
// What the house sources share (house_layout.cpp, furniture.cpp, house_mesh.cpp, house_json.cpp):
// the rounding rules that keep the JSON, the OBJ and the MTL saying the same numbers, the named
// colours, and 2D rectangles.
#include <algorithm>
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "navforge/formats/random.h"
#include "navforge/world/house.h"

namespace navforge::house_detail {

// Geometry in whole millimetres and colours in steps of 1e-4, so the JSON, the OBJ (%.5f) and
// the MTL (%.4f) state the same numbers.
inline double mm(double x) { return std::round(x * 1000) / 1000; }
// A wall runs along x when its two ends share y (walls are axis-aligned).
inline bool along_x(const HouseWall& w) { return w.from[1] == w.to[1]; }
inline std::array<float, 3> rgb4(std::array<float, 3> c) {
  for (auto& v : c) v = float(std::round(double(std::clamp(v, 0.0f, 1.0f)) * 1e4) / 1e4);
  return c;
}

struct NamedColour {
  const char* name;
  std::array<float, 3> rgb;
};
// Wall colours: a (colour, type) pair names one room of a house ("the blue bedroom").
extern const std::vector<NamedColour> kWallColours;
// Objects' main colours.
extern const std::vector<NamedColour> kObjectColours;
const NamedColour& object_colour(const std::string& name);

// An axis-aligned rectangle in the floor plane.
struct Rect {
  double x0, x1, y0, y1;
  // The gap between two rectangles (0 when they touch or overlap).
  double gap(const Rect& o) const {
    const double dx = std::max({0.0, o.x0 - x1, x0 - o.x1}), dy = std::max({0.0, o.y0 - y1, y0 - o.y1});
    return std::max(dx, dy);
  }
  bool overlaps(const Rect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  Rect grown(double m) const { return {x0 - m, x1 + m, y0 - m, y1 + m}; }
};

// Groups of furniture stand at least this far apart, so the floor between them stays walkable.
constexpr double kFurnitureGap = 1.0;

// Furnishes room r (appends to h.objects): its type's rules (furniture.cpp), every piece out of
// `keep_clear` (doorway approaches, door leaves, stairs) and kFurnitureGap from the others.
void furnish_room(House& h, int r, const std::vector<Rect>& keep_clear, const HouseOptions& o, Rng& rng);

// An object's box: the bounds of its parts.
void set_bounds(HouseObject& o);

// Where an object's size (its footprint's longer side) lies in its category's range, 0 (the
// smallest the catalogue makes) to 1 (the largest); -1 for decor, which has no range. The
// instructions call the quarter at either end "small" and "large".
double furniture_size_fraction(const HouseObject& o);

// Every object category the furnishing rules can place (for docs and tests).
std::vector<std::string> furniture_categories();

// The texture names a house's materials may use (house_mesh.cpp makes each), by kind.
extern const std::vector<std::string> kWallPatterns, kFloorMaterials, kRugPatterns, kPaintings;

}  // namespace navforge::house_detail
