#pragma once
// Lighting for meshes that come with it: the synthetic houses' `<scan>_lighting.json` (schema
// navforge.lighting, docs/formats.md), written by make-houses beside the mesh and read by
// render-skyboxes. A mesh without one is shaded by the fixed sky-light rule (render.h).
//
// A house is lit by a sun (a direction towards it and a colour; it reaches a surface only where
// a shadow ray leaves the house unobstructed: through windows and open doorways to windows), by
// one point light per room (a colour times intensity, lighting only the points inside its room's
// bounds, with shadows), an ambient share of each room light, and a sky seen through windows.
#include <array>
#include <string>
#include <vector>

#include "navforge/mesh/mesh.h"

namespace navforge {

struct PointLight {
  Vec3f position = Vec3f::Zero();
  std::array<float, 3> rgb{1, 1, 1};  // colour × intensity, linear
  std::array<float, 3> lo{}, hi{};    // the box of points it lights (its room)
};

struct Lighting {
  std::string scan;
  Vec3f sun = Vec3f(0, 0, 1);            // unit, towards the sun
  std::array<float, 3> sun_rgb{0, 0, 0};
  float ambient = 0.35f;                 // the share of a room light's colour that reaches every point in its box
  std::array<float, 3> outside_ambient{0.3f, 0.3f, 0.3f};  // where no room light's box holds the point
  std::array<float, 3> sky_zenith{0.45f, 0.62f, 0.92f}, sky_horizon{0.86f, 0.9f, 0.95f}, ground{0.36f, 0.4f, 0.3f};
  std::vector<PointLight> lights;
};

// <dir>/<scan>/<scan>_lighting.json.
std::string lighting_file(const std::string& dir, const std::string& scan);
void write_lighting(const std::string& file, const Lighting& l);
// InputError naming the file and record (light 3, ...) when it is not a valid lighting file.
Lighting read_lighting(const std::string& file);

}  // namespace navforge
