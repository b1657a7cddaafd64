#include "navforge/mesh/lighting.h"

#include <cmath>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"

namespace navforge {

namespace {
// Numbers in steps of 1e-4: what the file says is what the renderer uses.
double r4(double v) { return std::round(v * 1e4) / 1e4; }
nlohmann::ordered_json triple(const std::array<float, 3>& c) { return {r4(c[0]), r4(c[1]), r4(c[2])}; }
nlohmann::ordered_json triple(const Vec3f& v) { return {r4(v[0]), r4(v[1]), r4(v[2])}; }
std::array<float, 3> floats(const std::array<double, 3>& a) { return {float(a[0]), float(a[1]), float(a[2])}; }
constexpr double kMaxCoordinate = 1e5, kMaxLight = 100;
}  // namespace

std::string lighting_file(const std::string& dir, const std::string& scan) {
  return dir + "/" + scan + "/" + scan + "_lighting.json";
}

void write_lighting(const std::string& file, const Lighting& l) {
  using J = nlohmann::ordered_json;
  J lights = J::array();
  for (auto& p : l.lights)
    lights.push_back({{"position", triple(p.position)}, {"rgb", triple(p.rgb)}, {"lo", triple(p.lo)}, {"hi", triple(p.hi)}});
  const J j = {{"schema", "navforge.lighting"},
               {"version", 1},
               {"scan", l.scan},
               {"sun", {{"direction", triple(l.sun)}, {"rgb", triple(l.sun_rgb)}}},
               {"ambient", r4(l.ambient)},
               {"outside_ambient", triple(l.outside_ambient)},
               {"sky", {{"zenith", triple(l.sky_zenith)}, {"horizon", triple(l.sky_horizon)}, {"ground", triple(l.ground)}}},
               {"lights", lights}};
  write_file_atomic(file, j.dump(1) + "\n");
}

Lighting read_lighting(const std::string& file) {
  const nlohmann::json j = parse_json_file(file);
  if (!j.is_object() || !j.contains("schema") || j["schema"] != "navforge.lighting")
    throw InputError(file, "", "not a navforge.lighting file (schema)");
  const RecordReader top(file, "", j);
  if (top.integer_in("version", 0, 1 << 30) != 1) throw InputError(file, "", "unsupported navforge.lighting version");
  Lighting l;
  l.scan = top.string("scan");
  auto colour = [&](const RecordReader& r, const nlohmann::json& v, const std::string& name) {
    return floats(numbers_in<3>(r, v, name, 0, kMaxLight));
  };
  auto point = [&](const RecordReader& r, const nlohmann::json& v, const std::string& name) {
    return floats(numbers_in<3>(r, v, name, -kMaxCoordinate, kMaxCoordinate));
  };
  const RecordReader sun(file, "sun", top.field("sun"));
  const auto d = numbers_in<3>(sun, sun.field("direction"), "direction", -1, 1);
  const double len = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (!(std::abs(len - 1) < 1e-3)) sun.fail("field 'direction' is not a unit vector");
  l.sun = Vec3f(float(d[0] / len), float(d[1] / len), float(d[2] / len));
  l.sun_rgb = colour(sun, sun.field("rgb"), "rgb");
  l.ambient = float(top.number_in("ambient", 0, kMaxLight));
  l.outside_ambient = colour(top, top.field("outside_ambient"), "outside_ambient");
  const RecordReader sky(file, "sky", top.field("sky"));
  l.sky_zenith = colour(sky, sky.field("zenith"), "zenith");
  l.sky_horizon = colour(sky, sky.field("horizon"), "horizon");
  l.ground = colour(sky, sky.field("ground"), "ground");
  const auto& lights = top.array("lights");
  for (size_t i = 0; i < lights.size(); ++i) {
    const RecordReader r(file, "light " + std::to_string(i), lights[i]);
    PointLight p;
    const auto at = point(r, r.field("position"), "position");
    p.position = Vec3f(at[0], at[1], at[2]);
    p.rgb = colour(r, r.field("rgb"), "rgb");
    p.lo = point(r, r.field("lo"), "lo");
    p.hi = point(r, r.field("hi"), "hi");
    for (int k = 0; k < 3; ++k)
      if (!(p.lo[size_t(k)] <= p.hi[size_t(k)])) r.fail("its box has lo above hi");
    l.lights.push_back(p);
  }
  return l;
}

}  // namespace navforge
