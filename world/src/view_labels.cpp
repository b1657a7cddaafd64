#include "navforge/world/view_labels.h"

#include <cmath>
#include <cstdlib>

#include "house_internal.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

const std::vector<std::string>& view_room_types() {
  static const std::vector<std::string> t = {"hallway", "staircase", "living room", "kitchen", "bedroom",
                                             "bathroom", "dining room", "office", "laundry room", "closet",
                                             "nursery", "gym", "library", "music room"};
  return t;
}
const std::vector<std::string>& view_wall_patterns() { return house_detail::kWallPatterns; }
const std::vector<std::string>& view_categories() {
  static const std::vector<std::string> c = [] {
    std::vector<std::string> out = house_detail::furniture_categories();
    for (const char* decor : {"rug", "painting", "mirror", "door", "railing"}) out.push_back(decor);
    return out;
  }();
  return c;
}

namespace {
int index_of(const std::vector<std::string>& v, const std::string& s) {
  for (size_t i = 0; i < v.size(); ++i)
    if (v[i] == s) return int(i);
  return -1;
}
// "room12_..." -> 12, "object7_..." -> 7 for the prefix given; -1 otherwise.
int numbered(const std::string& name, const char* prefix) {
  const size_t n = std::char_traits<char>::length(prefix);
  if (name.compare(0, n, prefix) != 0 || name.size() <= n || !std::isdigit(static_cast<unsigned char>(name[n]))) return -1;
  return std::atoi(name.c_str() + n);
}
}  // namespace

ViewLabeller::ViewLabeller(const House& house, const TriangleMesh& mesh) : house_(house), mesh_(mesh), scene_(mesh) {
  for (auto& m : mesh.materials) {
    const int r = numbered(m.name, "room"), o = numbered(m.name, "object");
    material_room_.push_back(r >= 0 && r < int(house.rooms.size()) ? r : -1);
    material_object_.push_back(o >= 0 && o < int(house.objects.size()) ? o : -1);
  }
  for (auto& o : house.objects) object_category_.push_back(index_of(view_categories(), o.category));
}

std::vector<ViewLabels> ViewLabeller::label(const std::array<double, 16>& pose, double vfov_deg, double aspect, int grid) const {
  const Vec3f eye = Vec3f(float(pose[3]), float(pose[7]), float(pose[11]));
  const double ty = std::tan(vfov_deg * kPi / 360), tx = ty * aspect;
  std::vector<ViewLabels> out(kNumViews);
  for (int ix = 0; ix < 36; ++ix) {
    const double h = view_heading(ix), e = view_elevation(ix);
    // The view's frame in the world: forward, right, up.
    const Vec3 f(std::sin(h) * std::cos(e), std::cos(h) * std::cos(e), std::sin(e));
    const Vec3 right(std::cos(h), -std::sin(h), 0), up(-std::sin(h) * std::sin(e), -std::cos(h) * std::sin(e), std::cos(e));
    auto cast = [&](double x, double y) {  // x, y in [-1, 1] across the view
      const Vec3 d = (f + x * tx * right + y * ty * up).normalized();
      return scene_.intersect(eye, d.cast<float>());
    };
    ViewLabels& l = out[size_t(ix)];
    l.categories.assign(view_categories().size(), 0);
    const RayHit centre = cast(0, 0);
    if (centre.hit()) {
      const int m = mesh_.material_of[size_t(centre.triangle)];
      int room = material_room_[size_t(m)];
      const int object = material_object_[size_t(m)];
      if (object >= 0) room = house_.objects[size_t(object)].room;
      if (room < 0) {  // a frame or the outside: the room the point lies in
        const Vec3f p = eye + centre.t * Vec3f(f.cast<float>());
        room = house_.room_at(p[0], p[1], p[2] - 1.0);
      }
      if (room >= 0) l.room_type = index_of(view_room_types(), house_.rooms[size_t(room)].type);
      const std::string& name = mesh_.materials[size_t(m)].name;
      if (material_room_[size_t(m)] >= 0 && name.size() > 5 && name.compare(name.size() - 5, 5, "_wall") == 0)
        l.wall_pattern = index_of(view_wall_patterns(), house_.rooms[size_t(material_room_[size_t(m)])].wall_pattern);
    }
    for (int gy = 0; gy < grid; ++gy)
      for (int gx = 0; gx < grid; ++gx) {
        const RayHit hit = cast(-1 + (2 * gx + 1.0) / grid, -1 + (2 * gy + 1.0) / grid);
        if (!hit.hit()) continue;
        const int object = material_object_[size_t(mesh_.material_of[size_t(hit.triangle)])];
        if (object >= 0 && object_category_[size_t(object)] >= 0) l.categories[size_t(object_category_[size_t(object)])] = 1;
      }
  }
  return out;
}

}  // namespace navforge
