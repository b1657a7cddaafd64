// The synthetic world and graphs/renders from meshes, checked against what is known
// independently: the houses' true free space (their JSON walls, openings and objects, with
// 2D geometry), a brute-force ray caster over the OBJ file parsed here (not by assimp, not by
// Embree), and the walls' colours expected in each direction.
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <set>
#include <queue>
#include <sstream>

#include <assimp/Exporter.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/mesh/navgraph.h"
#include "navforge/mesh/render.h"
#include "navforge/sampler/house_graph.h"
#include "navforge/views/skybox.h"
#include "navforge/world/house.h"
#include "navforge/world/instructions.h"
#include "navforge/world/view_labels.h"

#include "test_util.h"

using namespace navforge;
using navforge::test::run;
using navforge::test::TempDir;

namespace {
struct Built {
  House house;
  TriangleMesh mesh;
  Connectivity graph;
  GraphReport report;
};

// Houses written to disk and read back through assimp, as the tools do.
const std::vector<Built>& built_houses() {
  static const std::vector<Built> houses = [] {
    static TempDir dir;
    std::vector<Built> out;
    for (int i = 0; i < 8; ++i) {
      const std::string scan = "test" + std::to_string(i);
      write_house(dir.path().string(), generate_house(scan, 7));
      Built b;
      b.house = read_house(house_file(dir.path().string(), scan));
      b.mesh = load_mesh(find_scan_mesh(dir.path().string(), scan));
      const RayScene scene(b.mesh);
      GraphOptions o;
      o.seed = 3;
      o.threads = 2;
      b.graph = build_graph(scene, scan, o, &b.report);
      out.push_back(std::move(b));
    }
    return out;
  }();
  return houses;
}

std::array<double, 2> xy(const Viewpoint& v) { return {v.pose[3], v.pose[7]}; }
// The height of the floor a viewpoint stands on, and the house floor that is.
double floor_z(const Viewpoint& v) { return v.pose[11] - v.height; }
int floor_of(const House& h, const Viewpoint& v) { return h.floor_at(floor_z(v)); }
// Is the viewpoint on a floor (not part-way up a flight)?
// (within 0.1 m: a rug, a mat or a shower tray is floor to walk on).
bool on_a_floor(const House& h, const Viewpoint& v) { return std::abs(floor_z(v) - h.floor_z(floor_of(h, v))) < 0.1; }
// Objects one bumps into: not flat (rugs, mats), reaching between the knee and the head.
bool obstacle(const House& h, const HouseObject& o, int floor) {
  const double z = h.floor_z(floor);
  return h.rooms[size_t(o.room)].floor == floor && o.max[2] - o.min[2] > 0.05 && o.min[2] < z + 1.9 && o.max[2] > z + 0.05;
}

// Does the segment p–q pass through the solid part of the wall (a slab of the wall's thickness)?
bool crosses_wall(const House& h, const HouseWall& w, std::array<double, 2> p, std::array<double, 2> q) {
  const bool along_x = w.from[1] == w.to[1];
  const int a = along_x ? 1 : 0, b = along_x ? 0 : 1;  // a: across the wall, b: along it
  const double line = w.from[a], half = h.wall_thickness / 2;
  const double start = w.from[b] - half, end = w.to[b] + half;
  // The part of the segment inside the slab |coord_a − line| <= half, sampled finely.
  for (int i = 0; i <= 2000; ++i) {
    const double f = i / 2000.0;
    const double ca = p[size_t(a)] + f * (q[size_t(a)] - p[size_t(a)]), cb = p[size_t(b)] + f * (q[size_t(b)] - p[size_t(b)]);
    if (std::abs(ca - line) > half || cb < start || cb > end) continue;
    bool in_opening = false;
    for (auto& o : w.openings) in_opening = in_opening || (cb - w.from[b] > o[0] && cb - w.from[b] < o[1]);
    if (!in_opening) return true;
  }
  return false;
}

// Does the segment p–q (on a floor at height z) pass through a part of the object that stands
// between the knee and the head (3 cm inside its edges: a ray may graze a corner)?
bool crosses_box(const HouseObject& o, std::array<double, 2> p, std::array<double, 2> q, double z) {
  for (auto& part : o.parts) {
    if (part.max[2] < z + GraphOptions{}.knee_height - 0.05 || part.min[2] > z + GraphOptions{}.headroom) continue;
    const double m = std::min({0.03, (part.max[0] - part.min[0]) / 4, (part.max[1] - part.min[1]) / 4});
    for (int i = 0; i <= 2000; ++i) {
      const double f = i / 2000.0, x = p[0] + f * (q[0] - p[0]), y = p[1] + f * (q[1] - p[1]);
      if (x > part.min[0] + m && x < part.max[0] - m && y > part.min[1] + m && y < part.max[1] - m) return true;
    }
  }
  return false;
}

// Rooms of a floor holding a point, with a tolerance: a viewpoint in a doorway belongs to both rooms.
std::vector<int> rooms_of(const House& h, int floor, std::array<double, 2> p, double tol = 0.1) {
  std::vector<int> out;
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    const auto& b = h.rooms[r].box;
    if (h.rooms[r].floor == floor && p[0] >= b[0] - tol && p[0] <= b[1] + tol && p[1] >= b[2] - tol && p[1] <= b[3] + tol)
      out.push_back(int(r));
  }
  return out;
}
// The rooms a viewpoint stands in: on a flight, both stairwells it climbs between.
std::vector<int> rooms_of(const House& h, const Viewpoint& v) {
  std::vector<int> out = rooms_of(h, floor_of(h, v), xy(v));
  if (!on_a_floor(h, v))
    for (auto& s : h.stairs) {
      const auto p = xy(v);
      if (p[0] >= s.box[0] - 0.1 && p[0] <= s.box[1] + 0.1 && p[1] >= s.box[2] - 0.1 && p[1] <= s.box[3] + 0.1) {
        out.push_back(s.room_low);
        out.push_back(s.room_high);
      }
    }
  return out;
}
}  // namespace

TEST(SyntheticHouse, RoomsDoorsAndObjectsAreConsistent) {
  std::set<std::string> categories, types;
  std::set<int> floors;
  for (auto& b : built_houses()) {
    const House& h = b.house;
    floors.insert(h.floors);
    ASSERT_GE(h.rooms.size(), 3u);
    EXPECT_EQ(h.rooms[0].type, "hallway");
    std::set<std::string> names;
    size_t named = 0;
    for (auto& r : h.rooms) {
      types.insert(r.type);
      if (r.type == "staircase") continue;
      names.insert(r.name());
      ++named;
    }
    EXPECT_EQ(names.size(), named) << "a room's colour and type name one room of the house";
    // Every room is reached through doorways from its floor's hallway, and every floor through the stairs.
    std::vector<std::vector<int>> links(h.rooms.size());
    for (auto& d : h.doors) links[size_t(d.room_a)].push_back(d.room_b), links[size_t(d.room_b)].push_back(d.room_a);
    for (auto& s : h.stairs) {
      EXPECT_EQ(h.rooms[size_t(s.room_low)].type, "staircase");
      EXPECT_EQ(h.rooms[size_t(s.room_high)].floor, h.rooms[size_t(s.room_low)].floor + 1);
      links[size_t(s.room_low)].push_back(s.room_high), links[size_t(s.room_high)].push_back(s.room_low);
    }
    EXPECT_EQ(int(h.stairs.size()), h.floors - 1);
    std::vector<char> seen(h.rooms.size(), 0);
    std::vector<int> todo = {0};
    seen[0] = 1;
    while (!todo.empty()) {
      const int r = todo.back();
      todo.pop_back();
      for (int n : links[size_t(r)])
        if (!seen[size_t(n)]) seen[size_t(n)] = 1, todo.push_back(n);
    }
    for (size_t r = 0; r < h.rooms.size(); ++r) EXPECT_TRUE(seen[r]) << h.scan << " room " << r << " (" << h.rooms[r].name() << ") is not reached";
    for (auto& o : h.objects) {
      categories.insert(o.category);
      const auto& box = h.rooms[size_t(o.room)].box;
      EXPECT_GE(o.min[0], box[0]) << o.category;
      EXPECT_LE(o.max[0], box[1]) << o.category;
      EXPECT_GE(o.min[1], box[2]) << o.category;
      EXPECT_LE(o.max[1], box[3]) << o.category;
      EXPECT_GE(o.min[2], h.floor_z(h.rooms[size_t(o.room)].floor) - 1e-9) << o.category;
      EXPECT_FALSE(o.parts.empty()) << o.category;
    }
    EXPECT_EQ(house_to_json(h).dump(), house_to_json(generate_house(h.scan, 7)).dump()) << "JSON round trip";
  }
  // What the world issue asks of the generator, over these 8 houses.
  EXPECT_GE(types.size(), 10u);
  EXPECT_GE(categories.size(), 30u);
  EXPECT_GE(*floors.rbegin(), 2);
}

TEST(MeshGraph, NoEdgeCrossesAWallOrFurniture) {
  size_t edges = 0, climbing = 0;
  for (auto& b : built_houses()) {
    const House& h = b.house;
    const auto& vps = b.graph.viewpoints;
    for (size_t i = 0; i < vps.size(); ++i) {
      const auto p = xy(vps[i]);
      const int f = floor_of(h, vps[i]);
      EXPECT_FALSE(rooms_of(h, vps[i]).empty()) << h.scan << " viewpoint " << i << " is outside the house";
      for (auto& o : h.objects) {
        if (!obstacle(h, o, f) || !on_a_floor(h, vps[i])) continue;
        for (auto& part : o.parts) {  // the parts, not the object's box: a table's legs stand apart
          const double z = floor_z(vps[i]);
          if (part.max[2] < z + GraphOptions{}.knee_height - 0.05 || part.min[2] > z + GraphOptions{}.headroom) continue;
          const double dx = std::max({part.min[0] - p[0], 0.0, p[0] - part.max[0]}), dy = std::max({part.min[1] - p[1], 0.0, p[1] - part.max[1]});
          EXPECT_GE(std::hypot(dx, dy), GraphOptions{}.clearance - 0.02)  // 64 rays, not a disc
              << h.scan << " viewpoint " << i << " stands in or on the " << o.category << "'s " << part.name;
        }
      }
      for (size_t j = i + 1; j < vps.size(); ++j) {
        if (!vps[i].unobstructed[j]) continue;
        ++edges;
        const auto q = xy(vps[j]);
        if (!on_a_floor(h, vps[i]) || !on_a_floor(h, vps[j]) || floor_of(h, vps[j]) != f) {
          // A climbing edge runs over a flight (or from its foot or head): within a stairwell.
          ++climbing;
          for (auto e : {p, q}) {
            double nearest = 1e9;  // to a flight's footprint
            for (auto& s : h.stairs)
              nearest = std::min(nearest, std::hypot(std::max({s.box[0] - e[0], 0.0, e[0] - s.box[1]}), std::max({s.box[2] - e[1], 0.0, e[1] - s.box[3]})));
            EXPECT_LE(nearest, GraphOptions{}.max_edge) << h.scan << " edge " << i << "-" << j << " climbs away from every flight: floors at "
                                    << floor_z(vps[i]) << " and " << floor_z(vps[j]) << ", at " << e[0] << ", " << e[1];
          }
          continue;
        }
        for (auto& w : h.walls) {
          if (w.floor != f) continue;
          EXPECT_FALSE(crosses_wall(h, w, p, q)) << h.scan << " edge " << i << "-" << j;
        }
        for (auto& o : h.objects) {
          if (!obstacle(h, o, f)) continue;
          EXPECT_FALSE(crosses_box(o, p, q, floor_z(vps[i]))) << h.scan << " edge " << i << "-" << j << " through the " << o.category;
        }
      }
    }
  }
  EXPECT_GT(edges, 200u);
  EXPECT_GT(climbing, 0u);
}

TEST(MeshGraph, DoorwayConnectedRoomsAreConnected) {
  for (auto& b : built_houses()) {
    const House& h = b.house;
    const auto& vps = b.graph.viewpoints;
    std::vector<std::vector<int>> in_rooms(vps.size());
    for (size_t i = 0; i < vps.size(); ++i) in_rooms[i] = rooms_of(h, vps[i]);
    for (size_t r = 0; r < h.rooms.size(); ++r) {
      size_t n = 0;
      for (auto& rs : in_rooms) n += std::count(rs.begin(), rs.end(), int(r));
      EXPECT_GT(n, 0u) << h.scan << " room " << r << " (" << h.rooms[r].name() << ") has no viewpoint";
    }
    // Through the doorway itself: a path from room a to room b that stays in a and b.
    for (auto& d : h.doors) {
      auto in = [&](size_t i, int r) { return std::count(in_rooms[i].begin(), in_rooms[i].end(), r) > 0; };
      std::vector<char> seen(vps.size(), 0);
      std::queue<size_t> todo;
      for (size_t i = 0; i < vps.size(); ++i)
        if (in(i, d.room_a)) seen[i] = 1, todo.push(i);
      bool reached = false;
      while (!todo.empty() && !reached) {
        const size_t i = todo.front();
        todo.pop();
        reached = in(i, d.room_b);
        for (size_t j = 0; j < vps.size(); ++j)
          if (vps[i].unobstructed[j] && !seen[j] && (in(j, d.room_a) || in(j, d.room_b))) seen[j] = 1, todo.push(j);
      }
      EXPECT_TRUE(reached) << h.scan << ": no way through the doorway between " << h.rooms[size_t(d.room_a)].name()
                           << " and " << h.rooms[size_t(d.room_b)].name();
    }
    EXPECT_EQ(b.report.components, 1u) << h.scan;  // furniture tops are dropped, not kept as islands
  }
}

TEST(MeshGraph, SpacingWithinBounds) {
  const GraphOptions o;
  double nn_sum = 0;
  size_t nn_count = 0;
  for (auto& b : built_houses()) {
    const auto& vps = b.graph.viewpoints;
    size_t close_pairs = 0;
    for (size_t i = 0; i < vps.size(); ++i) {
      double nearest = 1e9;
      for (size_t j = 0; j < vps.size(); ++j) {
        if (i == j) continue;
        const double d = std::hypot(std::hypot(vps[i].pose[3] - vps[j].pose[3], vps[i].pose[7] - vps[j].pose[7]),
                                    vps[i].pose[11] - vps[j].pose[11]);
        nearest = std::min(nearest, d);
        EXPECT_GE(d, o.min_spacing / 2 - 1e-4) << b.house.scan;
        if (j > i && d < o.min_spacing - 1e-4) ++close_pairs;
        if (vps[i].unobstructed[j]) {
          EXPECT_LE(d, o.max_edge + 1e-4);
        }
      }
      nn_sum += nearest;
      ++nn_count;
      EXPECT_NEAR(vps[i].height, o.camera_height, 1e-4);
    }
    // Only bridges stand closer than min_spacing, each to at most a few viewpoints.
    EXPECT_LE(close_pairs, 6 * b.report.bridges) << b.house.scan;
    // Coverage: every point of the true free space (independently: inside a room, clear of walls
    // and furniture by clearance + 0.2 m) has a viewpoint within min_spacing + a grid diagonal.
    const House& h = b.house;
    for (auto& room : h.rooms) {
      if (room.type == "staircase") continue;  // its flight and opening are not in the objects
      const double m = h.wall_thickness / 2 + o.clearance + 0.2;
      for (double x = room.box[0] + m; x <= room.box[1] - m; x += 0.5)
        for (double y = room.box[2] + m; y <= room.box[3] - m; y += 0.5) {
          bool clear = true;
          for (auto& ob : h.objects)
            clear = clear && !(obstacle(h, ob, room.floor) && x > ob.min[0] - m && x < ob.max[0] + m && y > ob.min[1] - m && y < ob.max[1] + m);
          if (!clear) continue;
          double best = 1e9;
          for (auto& v : vps)
            if (on_a_floor(h, v) && floor_of(h, v) == room.floor) best = std::min(best, std::hypot(v.pose[3] - x, v.pose[7] - y));
          EXPECT_LE(best, o.min_spacing + o.grid * std::sqrt(0.5) + 1e-3) << h.scan << " (" << x << ", " << y << ")";
        }
    }
  }
  const double mean_nn = nn_sum / double(nn_count);
  EXPECT_GT(mean_nn, 1.4);  // Matterport's scans: about 2 m between neighbouring panoramas
  EXPECT_LT(mean_nn, 2.5);
}

TEST(MeshGraph, DeterministicWhateverTheThreads) {
  TempDir dir;
  write_house(dir.path().string(), generate_house("det", 11));
  const TriangleMesh mesh = load_mesh(find_scan_mesh(dir.path().string(), "det"));
  const RayScene scene(mesh);
  GraphOptions o;
  o.seed = 5;
  o.threads = 1;
  const std::string one = connectivity_to_json(build_graph(scene, "det", o));
  o.threads = 2;
  EXPECT_EQ(one, connectivity_to_json(build_graph(scene, "det", o)));
  o.seed = 6;
  EXPECT_NE(one, connectivity_to_json(build_graph(scene, "det", o)));
}

namespace {
// An independent reading of our OBJ + MTL + textures and a brute-force ray caster over it.
struct ObjScene {
  std::vector<std::array<double, 3>> v;
  std::vector<std::array<double, 2>> vt;
  struct Tri {
    int a, b, c, ta, tb, tc;
    int material;
  };
  std::vector<Tri> tris;
  std::vector<std::array<double, 3>> kd;  // rgb
  std::vector<cv::Mat> map;

  explicit ObjScene(const std::string& obj) {
    const std::string dir = std::filesystem::path(obj).parent_path().string();
    std::map<std::string, int> mats;
    std::ifstream f(obj);
    std::string line;
    int current = -1;
    while (std::getline(f, line)) {
      std::istringstream s(line);
      std::string k;
      s >> k;
      if (k == "mtllib") {
        std::string name;
        s >> name;
        std::ifstream m(dir + "/" + name);
        std::string l2;
        while (std::getline(m, l2)) {
          std::istringstream s2(l2);
          std::string k2;
          s2 >> k2;
          if (k2 == "newmtl") {
            std::string n;
            s2 >> n;
            mats[n] = int(kd.size());
            kd.push_back({1, 1, 1});
            map.emplace_back();
          } else if (k2 == "Kd") {
            s2 >> kd.back()[0] >> kd.back()[1] >> kd.back()[2];
          } else if (k2 == "map_Kd") {
            std::string t;
            s2 >> t;
            map.back() = cv::imread(dir + "/" + t, cv::IMREAD_COLOR);
          }
        }
      } else if (k == "v") {
        std::array<double, 3> p;
        s >> p[0] >> p[1] >> p[2];
        v.push_back(p);
      } else if (k == "vt") {
        std::array<double, 2> p;
        s >> p[0] >> p[1];
        vt.push_back(p);
      } else if (k == "usemtl") {
        std::string n;
        s >> n;
        current = mats.at(n);
      } else if (k == "f") {
        int idx[3][2];
        for (auto& c : idx) {
          std::string tok;
          s >> tok;
          std::sscanf(tok.c_str(), "%d/%d", &c[0], &c[1]);
        }
        tris.push_back({idx[0][0] - 1, idx[1][0] - 1, idx[2][0] - 1, idx[0][1] - 1, idx[1][1] - 1, idx[2][1] - 1, current});
      }
    }
  }

  struct Hit {
    double t = 1e30, u = 0, v = 0;
    int tri = -1;
  };
  // Möller–Trumbore against every triangle: the nearest hit beyond tnear.
  Hit nearest(const std::array<double, 3>& o, const std::array<double, 3>& d, double tnear = 0) const {
    Hit best;
    for (size_t i = 0; i < tris.size(); ++i) {
      const auto &a = v[size_t(tris[i].a)], &b = v[size_t(tris[i].b)], &c = v[size_t(tris[i].c)];
      const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      const double p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
      const double det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
      if (std::abs(det) < 1e-12) continue;
      const double s[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
      const double u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
      if (u < 0 || u > 1) continue;
      const double q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
      const double w = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
      if (w < 0 || u + w > 1) continue;
      const double t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
      if (t > tnear && t < best.t) best = {t, u, w, int(i)};
    }
    return best;
  }
  std::array<double, 3> unit_normal(int tri) const {
    const Tri& tr = tris[size_t(tri)];
    const auto &a = v[size_t(tr.a)], &b = v[size_t(tr.b)], &c = v[size_t(tr.c)];
    const double e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    std::array<double, 3> n = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (auto& x : n) x /= len;
    return n;
  }
  // Material colour × texture (bilinear, wrapping), BGR 0..255.
  std::array<double, 3> base(const Hit& h) const {
    const Tri& tr = tris[size_t(h.tri)];
    std::array<double, 3> rgb = kd[size_t(tr.material)];
    std::array<double, 3> tex = {255, 255, 255};  // bgr
    if (const cv::Mat& m = map[size_t(tr.material)]; !m.empty()) {
      const auto &ta = vt[size_t(tr.ta)], &tb = vt[size_t(tr.tb)], &tc = vt[size_t(tr.tc)];
      const double su = (1 - h.u - h.v) * ta[0] + h.u * tb[0] + h.v * tc[0], sv = (1 - h.u - h.v) * ta[1] + h.u * tb[1] + h.v * tc[1];
      const double x = su * m.cols - 0.5, y = (1 - sv) * m.rows - 0.5;
      const double fx = std::floor(x), fy = std::floor(y);
      auto at = [&](double yy, double xx) {
        const int r = int(((long(yy) % m.rows) + m.rows) % m.rows), cc = int(((long(xx) % m.cols) + m.cols) % m.cols);
        return m.at<cv::Vec3b>(r, cc);
      };
      for (int k = 0; k < 3; ++k)
        tex[size_t(k)] = (1 - (y - fy)) * ((1 - (x - fx)) * at(fy, fx)[k] + (x - fx) * at(fy, fx + 1)[k]) +
                         (y - fy) * ((1 - (x - fx)) * at(fy + 1, fx)[k] + (x - fx) * at(fy + 1, fx + 1)[k]);
    }
    return {rgb[2] * tex[0], rgb[1] * tex[1], rgb[0] * tex[2]};
  }
  static cv::Vec3b bgr(const std::array<double, 3>& base, const std::array<double, 3>& light_rgb) {
    cv::Vec3b out;
    for (int k = 0; k < 3; ++k) out[k] = uint8_t(std::lround(std::clamp(base[size_t(k)] * light_rgb[size_t(2 - k)], 0.0, 255.0)));
    return out;
  }

  // The fixed sky-light rule of render.h.
  cv::Vec3b trace(const std::array<double, 3>& o, const std::array<double, 3>& d) const {
    const Hit h = nearest(o, d);
    if (h.tri < 0) return {0, 0, 0};
    const auto n = unit_normal(h.tri);
    const ShadeOptions so;
    const double lit = so.ambient + (1 - so.ambient) * std::abs(n[0] * so.light[0] + n[1] * so.light[1] + n[2] * so.light[2]);
    return bgr(base(h), {lit, lit, lit});
  }

  // The lit rule of render.h, from a house's <scan>_lighting.json read here with nlohmann.
  cv::Vec3b trace_lit(const nlohmann::json& l, const std::array<double, 3>& o, const std::array<double, 3>& d) const {
    auto vec = [](const nlohmann::json& a) { return std::array<double, 3>{a[0].get<double>(), a[1].get<double>(), a[2].get<double>()}; };
    const Hit h = nearest(o, d);
    if (h.tri < 0) {
      const auto zen = vec(l["sky"]["zenith"]), hor = vec(l["sky"]["horizon"]), gr = vec(l["sky"]["ground"]);
      std::array<double, 3> c;
      for (size_t k = 0; k < 3; ++k) c[k] = d[2] <= 0 ? gr[k] : hor[k] + std::sqrt(d[2]) * (zen[k] - hor[k]);
      return bgr({255, 255, 255}, c);
    }
    auto n = unit_normal(h.tri);
    if (n[0] * d[0] + n[1] * d[1] + n[2] * d[2] > 0)
      for (auto& x : n) x = -x;
    const std::array<double, 3> p = {o[0] + h.t * d[0], o[1] + h.t * d[1], o[2] + h.t * d[2]};
    const std::array<double, 3> from = {p[0] + 2e-3 * n[0], p[1] + 2e-3 * n[1], p[2] + 2e-3 * n[2]};
    auto blocked = [&](const std::array<double, 3>& dir, double dist) { return nearest(from, dir, 0).t < dist; };
    std::array<double, 3> acc = {0, 0, 0};
    bool in_room = false;
    const double ambient = l["ambient"].get<double>();
    for (auto& light : l["lights"]) {
      const auto lo = vec(light["lo"]), hi = vec(light["hi"]), at = vec(light["position"]), c = vec(light["rgb"]);
      if (p[0] < lo[0] || p[0] > hi[0] || p[1] < lo[1] || p[1] > hi[1] || p[2] < lo[2] || p[2] > hi[2]) continue;
      in_room = true;
      std::array<double, 3> to = {at[0] - p[0], at[1] - p[1], at[2] - p[2]};
      const double dist = std::sqrt(to[0] * to[0] + to[1] * to[1] + to[2] * to[2]);
      for (auto& x : to) x /= dist;
      const double cosine = n[0] * to[0] + n[1] * to[1] + n[2] * to[2];
      const double direct = cosine > 0 && !blocked(to, dist - 2e-3) ? cosine / (1 + (dist / 3) * (dist / 3)) : 0;
      for (size_t k = 0; k < 3; ++k) acc[k] += c[k] * (ambient + direct);
    }
    if (!in_room) acc = vec(l["outside_ambient"]);
    const auto sun = vec(l["sun"]["direction"]), sun_rgb = vec(l["sun"]["rgb"]);
    const double cosine = n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2];
    if (cosine > 0 && !blocked(sun, 1e4))
      for (size_t k = 0; k < 3; ++k) acc[k] += sun_rgb[k] * cosine;
    return bgr(base(h), acc);
  }
};

// The fraction of a skybox's texels within 2 of what the brute-force caster gives.
double agreement(const Connectivity& c, const RayScene& scene, const ObjScene& reference, const ShadeOptions& so,
                 const nlohmann::json* lighting, size_t* texels) {
  const int n = 24;
  size_t close = 0, total = 0;
  for (size_t k = 0; k < c.viewpoints.size(); k += std::max<size_t>(1, c.viewpoints.size() / 4)) {
    const auto& pose = c.viewpoints[k].pose;
    const Skybox sky = render_skybox(scene, pose, n, so);
    for (int f = 0; f < 6; ++f)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const auto u = cube_direction(f, (x + 0.5) / n, (y + 0.5) / n);
          std::array<double, 3> w;
          for (int i = 0; i < 3; ++i) w[size_t(i)] = -(pose[size_t(4 * i)] * u[0] + pose[size_t(4 * i + 1)] * u[1] + pose[size_t(4 * i + 2)] * u[2]);
          const double len = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
          for (auto& e : w) e /= len;
          const std::array<double, 3> o = {pose[3], pose[7], pose[11]};
          const cv::Vec3b want = lighting ? reference.trace_lit(*lighting, o, w) : reference.trace(o, w);
          const cv::Vec3b got = sky.faces[size_t(f)].at<cv::Vec3b>(y, x);
          ++total;
          close += std::abs(want[0] - got[0]) <= 2 && std::abs(want[1] - got[1]) <= 2 && std::abs(want[2] - got[2]) <= 2;
        }
  }
  *texels = total;
  return double(close) / double(total);
}
}  // namespace

TEST(MeshRender, SkyboxMatchesABruteForceRayCaster) {
  // A one-floor house (the caster is brute force: every triangle for every ray), shaded by the
  // fixed rule and by the house's own lighting (room lights, sun, shadows, sky through windows).
  TempDir dir;
  HouseOptions ho;
  ho.max_floors = 1;
  ho.max_rooms = 5;
  write_house(dir.path().string(), generate_house("render", 21, ho));
  const std::string obj = find_scan_mesh(dir.path().string(), "render");
  const TriangleMesh mesh = load_mesh(obj);
  const RayScene scene(mesh);
  const Connectivity c = build_graph(scene, "render", GraphOptions{});
  const ObjScene reference(obj);
  ASSERT_EQ(reference.tris.size(), mesh.triangles.size());
  size_t texels = 0;
  // Rays grazing an edge may pick the neighbouring surface; nothing else may differ.
  EXPECT_GE(agreement(c, scene, reference, ShadeOptions{}, nullptr, &texels), 0.995);
  EXPECT_GT(texels, 10000u);
  const nlohmann::json lit_file = nlohmann::json::parse(read_file(lighting_file(dir.path().string(), "render")));
  const Lighting lit = read_lighting(lighting_file(dir.path().string(), "render"));
  ShadeOptions so;
  so.lighting = &lit;
  // Shadow rays that graze an edge may also flip: a little more room than the fixed rule.
  EXPECT_GE(agreement(c, scene, reference, so, &lit_file, &texels), 0.99);
}

namespace {
// What a horizontal ray at height z sees first, from the house's description alone: "room<r>_"
// (the wall of room r, the room the ray is in when it reaches it) or "object<i>_"; nullopt when
// it leaves through a doorway or window, enters a stairwell (its flight is not in the
// description) or passes near an edge (0.1 m + 4% of the distance), an opening or an object.
std::optional<std::string> expected_surface(const House& h, double x, double y, double heading, double z) {
  const double dx = std::sin(heading), dy = std::cos(heading);
  const int floor = h.floor_at(z - 1.5);
  int last_room = h.room_at(x, y, z - 1.5);
  for (double t = 0.05; t < 30; t += 0.005) {
    const double m = 0.1 + 0.04 * t;  // the ambiguous band around edges grows with distance (texels, filtering)
    const double px = x + t * dx, py = y + t * dy;
    for (size_t i = 0; i < h.objects.size(); ++i) {
      const HouseObject& o = h.objects[i];
      if (h.rooms[size_t(o.room)].floor != floor || z > o.max[2] + 0.1 || z < o.min[2] - 0.1) continue;
      const bool near = px > o.min[0] - m && px < o.max[0] + m && py > o.min[1] - m && py < o.max[1] + m;
      if (near && (z > o.max[2] - 0.1 || z < o.min[2] + 0.1)) return std::nullopt;  // grazing its top or bottom
      if (px > o.min[0] && px < o.max[0] && py > o.min[1] && py < o.max[1]) {
        if (o.parts.size() > 1) return std::nullopt;  // parts may leave gaps (legs, shelves): only whole boxes are sure
        const double qx = px - 0.005 * dx;
        const bool x_face = qx <= o.min[0] || qx >= o.max[0];
        const double ex = x_face ? std::min(std::abs(py - o.min[1]), std::abs(py - o.max[1]))
                                 : std::min(std::abs(px - o.min[0]), std::abs(px - o.max[0]));
        if (ex < m) return std::nullopt;
        return "object" + std::to_string(i) + "_";
      }
      if (near && o.parts.size() > 1) return std::nullopt;
    }
    for (auto& w : h.walls) {
      if (w.floor != floor) continue;
      const bool along_x = w.from[1] == w.to[1];
      const double across = along_x ? py - w.from[1] : px - w.from[0];
      const double along = along_x ? px - w.from[0] : py - w.from[1];
      const double len = along_x ? w.to[0] - w.from[0] : w.to[1] - w.from[1];
      if (std::abs(across) > h.wall_thickness / 2 + 0.03 || along < -h.wall_thickness / 2 || along > len + h.wall_thickness / 2) continue;
      bool open = false;
      std::vector<std::array<double, 4>> holes;
      for (auto& o : w.openings) holes.push_back({o[0], o[1], 0, h.door_height});
      for (auto& o : w.windows) holes.push_back({o[0], o[1], o[2], o[3]});
      const double zf = z - h.floor_z(floor);
      for (auto& o : holes) {
        if (along > o[0] - m - 0.07 && along < o[1] + m + 0.07 && !(along > o[0] + m && along < o[1] - m)) return std::nullopt;
        open = open || (along > o[0] && along < o[1] && zf > o[2] && zf < o[3]);
        if (along > o[0] && along < o[1] && (std::abs(zf - o[2]) < 0.15 || std::abs(zf - o[3]) < 0.15)) return std::nullopt;
      }
      if (open) return std::nullopt;  // through a doorway or window: only the room's own walls are checked
      if (std::abs(across) > h.wall_thickness / 2) continue;
      if (along < m || along > len - m) return std::nullopt;  // a corner
      for (auto& r : h.rooms)  // where another wall meets this one
        if (r.floor == floor)
          for (double e : along_x ? std::array<double, 2>{r.box[0], r.box[1]} : std::array<double, 2>{r.box[2], r.box[3]})
            if (std::abs((along_x ? px : py) - e) < m) return std::nullopt;
      if (last_room < 0) return std::nullopt;
      return "room" + std::to_string(last_room) + "_";
    }
    if (const int r = h.room_at(px, py, z - 1.5); r >= 0) {
      if (h.rooms[size_t(r)].type == "staircase") return std::nullopt;
      last_room = r;
    }
  }
  return std::nullopt;
}
}  // namespace

TEST(MeshRender, RaysAtCameraHeightMeetTheSurfacesTheHouseFileDescribes) {
  // The mesh against the house file: what each horizontal ray from a viewpoint hits first (its
  // triangle's material names the room whose wall, or the object, it belongs to) is what the
  // file's walls, openings, windows and objects say it must be.
  size_t checked = 0;
  for (auto& b : built_houses()) {
    const RayScene scene(b.mesh);
    for (size_t k = 0; k < b.graph.viewpoints.size(); k += 3) {
      const Viewpoint& v = b.graph.viewpoints[k];
      if (!on_a_floor(b.house, v)) continue;
      for (int ix = 0; ix < 12; ++ix) {
        const double heading = ix * M_PI / 6;
        const auto want = expected_surface(b.house, v.pose[3], v.pose[7], heading, v.pose[11]);
        if (!want) continue;
        const RayHit hit = scene.intersect(Vec3f(float(v.pose[3]), float(v.pose[7]), float(v.pose[11])),
                                           Vec3f(float(std::sin(heading)), float(std::cos(heading)), 0));
        ASSERT_TRUE(hit.hit()) << b.house.scan << " viewpoint " << k << " heading " << ix;
        const std::string& got = b.mesh.materials[size_t(b.mesh.material_of[size_t(hit.triangle)])].name;
        ++checked;
        EXPECT_EQ(got.rfind(*want, 0), 0u) << b.house.scan << " viewpoint " << k << " heading " << ix * 30 << ": hit " << got
                                           << ", the house file says " << *want;
      }
    }
  }
  EXPECT_GT(checked, 300u);
}

TEST(HouseInstructions, NameTheRoomsThePathPassesInOrder) {
  TempDir dir;
  const std::string houses = dir.file("houses"), graphs = dir.file("graphs");
  ASSERT_EQ(run(test::tool("make-houses") + " --houses 3 --seed 4 -o " + houses).exit_code, 0);
  auto r = run(test::tool("mesh-graph") + " --meshes " + houses + " --seed 1 -o " + graphs);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(test::tool("sample-paths") + " --connectivity " + graphs + " -n 60 --seed 2 -o " + dir.file("paths.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run(test::tool("make-house-instructions") + " --houses " + houses + " --connectivity " + graphs + " --paths " +
          dir.file("paths.json") + " -k 2 --seed 3 -o " + dir.file("instr.json"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<R2RPath> paths = read_r2r(dir.file("instr.json"));
  ASSERT_EQ(paths.size(), 60u);
  std::map<std::string, House> hs;
  for (auto& p : paths) {
    if (!hs.count(p.scan)) hs[p.scan] = read_house(house_file(houses, p.scan));
    const House& h = hs[p.scan];
    const Connectivity c = read_connectivity(connectivity_file(graphs, p.scan), p.scan);
    // The rooms along the path, independently: each viewpoint's room from its position.
    std::vector<int> rooms;
    for (auto& id : p.path)
      for (auto& v : c.viewpoints)
        if (v.image_id == id) {
          const int room = h.room_at(v.pose[3], v.pose[7], v.pose[11] - v.height);
          if (room >= 0 && (rooms.empty() || h.rooms[size_t(rooms.back())].name() != h.rooms[size_t(room)].name()))
            rooms.push_back(room);
        }
    ASSERT_FALSE(rooms.empty());
    for (int r : rooms) {  // every way of naming a room names it alone
      for (auto& name : room_descriptions(h, r))
        for (size_t other = 0; other < h.rooms.size(); ++other)
          if (int(other) != r && h.rooms[other].type != "staircase") {
            const auto others = room_descriptions(h, int(other));
            EXPECT_EQ(std::count(others.begin(), others.end(), name), 0) << name << " names two rooms of " << p.scan;
          }
    }
    for (auto& text : p.instructions) {
      size_t at = 0;
      for (int r : rooms) {  // one of the room's names, after the last room's (a flight: any word for stairs)
        size_t found = std::string::npos;
        std::vector<std::string> names = room_descriptions(h, r);
        if (h.rooms[size_t(r)].type == "staircase") names = {"staircase", "stairwell", "stairs", "steps", "flight"};
        for (auto& name : names) found = std::min(found, text.find(name, at));
        EXPECT_NE(found, std::string::npos) << "room " << h.rooms[size_t(r)].name() << " not named in order in: " << text;
        if (found != std::string::npos) at = found;
      }
      EXPECT_EQ(text.back(), '.');
    }
  }
  // eval-house-instructions reads the same rooms out of the templates: the first named is where a
  // path starts, the last where it ends (all but a path that starts or ends outside every room's
  // floor); given each path another's instructions, it finds far fewer.
  const auto rooms_line = [&](const std::string& predictions) {
    auto e = run(test::tool("eval-house-instructions") + " --instructions " + predictions + " --houses " + houses +
                 " --connectivity " + graphs);
    EXPECT_EQ(e.exit_code, 0) << e.output;
    double start = 0, goal = 0;
    const size_t at = e.output.find("rooms: ");
    EXPECT_NE(at, std::string::npos) << e.output;
    if (at != std::string::npos) {
      EXPECT_EQ(std::sscanf(e.output.c_str() + at, "rooms: the start room named first %lf, the goal room named last %lf",
                            &start, &goal), 2) << e.output;
    }
    return std::make_pair(start, goal);
  };
  const auto [start, goal] = rooms_line(dir.file("instr.json"));
  EXPECT_GE(start, 0.9);
  EXPECT_GE(goal, 0.9);
  std::vector<R2RPath> swapped = paths;
  for (size_t i = 0; i < swapped.size(); ++i) swapped[i].instructions = paths[(i + 1) % paths.size()].instructions;
  write_r2r(dir.file("swapped.json"), swapped);
  const auto [start_swapped, goal_swapped] = rooms_line(dir.file("swapped.json"));
  EXPECT_LT(start_swapped, start - 0.3);
  EXPECT_LT(goal_swapped, goal - 0.3);
  // A viewpoint its scan lacks is named with its path.
  swapped[3].path.front() = "no_such_viewpoint";
  write_r2r(dir.file("unknown.json"), swapped);
  auto bad = run(test::tool("eval-house-instructions") + " --instructions " + dir.file("unknown.json") + " --houses " +
                 houses + " --connectivity " + graphs);
  EXPECT_EQ(bad.exit_code, 1) << bad.output;
  EXPECT_NE(bad.output.find("no_such_viewpoint"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("unknown.json"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("path_id " + std::to_string(swapped[3].path_id)), std::string::npos) << bad.output;
  // Bad input names the file.
  write_file_atomic(dir.file("broken.obj"), "this is not a mesh\n");
  r = run(test::tool("mesh-graph") + " --mesh " + dir.file("broken.obj") + " --scan x -o " + dir.file("g2"));
  EXPECT_EQ(r.exit_code, 1) << r.output;
  EXPECT_NE(r.output.find("broken.obj"), std::string::npos) << r.output;
  write_file_atomic(dir.file("bad_house.json"), R"({"schema": "navforge.house", "version": 1, "scan": "x", "ceiling": 2.7,
    "wall_thickness": 0.1, "door_height": 2.1, "rooms": [{"type": "hall"}], "walls": [], "doors": [], "objects": []})");
  EXPECT_THROW(read_house(dir.file("bad_house.json")), InputError);
}

// named_room_types reads a room type by each of its names, longest name first, and skips the
// objects whose names hold a room's ("the kitchen counter", "the study table").
TEST(HouseInstructions, NamedRoomTypesReadEveryNameAndNoObject) {
  EXPECT_EQ(named_room_types("Leave the Lounge, walk past the kitchen counter and the study table, then stop in the stairwell."),
            (std::vector<std::string>{"living room", "staircase"}));
  EXPECT_EQ(named_room_types("exit the sleeping quarters into the passageway ; wait by the laundry area"),
            (std::vector<std::string>{"bedroom", "hallway", "laundry room"}));
  EXPECT_EQ(named_room_types("the studio's kitchenette. the officer"), (std::vector<std::string>{"music room", "kitchen"}));
  EXPECT_TRUE(named_room_types("turn left and stop by the sofa").empty());
}

// Every number of a house file is typed and range-checked: the old reader narrowed with
// nlohmann's get<int>/get<float> (a float index or a colour of 2 accepted, 8.9e121 as a version
// undefined behaviour; fuzz_house found the last).
TEST(HouseFile, FieldsAreTypedAndRangeChecked) {
  TempDir dir;
  write_house(dir.path().string(), generate_house("h", 3));
  const std::string good = house_file(dir.path().string(), "h");
  const nlohmann::json j = nlohmann::json::parse(read_file(good));
  ASSERT_NO_THROW(read_house(good));
  auto refused = [&](const std::string& name, const std::function<void(nlohmann::json&)>& edit, const std::string& field) {
    nlohmann::json k = j;
    edit(k);
    const std::string f = dir.file(name + ".json");
    write_file_atomic(f, k.dump());
    const std::string msg = test::input_error_of([&] { read_house(f); });
    EXPECT_NE(msg.find(f), std::string::npos) << name << ": " << msg;
    EXPECT_NE(msg.find(field), std::string::npos) << name << ": " << msg;
  };
  refused("version", [](nlohmann::json& k) { k["version"] = 8.88889e121; }, "version");
  refused("rgb", [](nlohmann::json& k) { k["rooms"][0]["wall_rgb"][1] = 2.0; }, "wall_rgb");
  refused("rgb_type", [](nlohmann::json& k) { k["rooms"][0]["floor_rgb"][0] = "red"; }, "floor_rgb");
  refused("door_room", [](nlohmann::json& k) { k["doors"][0]["rooms"][1] = 0.5; }, "door 0");
  refused("door_wall", [](nlohmann::json& k) { k["doors"][0]["wall"] = 1e30; }, "wall");
  refused("object_room", [](nlohmann::json& k) { k["objects"][0]["room"] = -1; }, "object 0");
  refused("corner", [](nlohmann::json& k) { k["rooms"][0]["polygon"][2][0] = 1e300; }, "polygon");
  refused("ceiling", [](nlohmann::json& k) { k["ceiling"] = -2.7; }, "ceiling");
  refused("exterior", [](nlohmann::json& k) { k["walls"][0]["exterior"] = 1; }, "exterior");
}

TEST(MeshGraph, AGlbWithYUpGivesTheSameGraphAndRendersAsTheObj) {
  // HM3D ships y-up glb files: export our OBJ as one (turned to y up) through assimp's glTF 2
  // exporter, read it back with --up y, and expect the same graph and the same skyboxes.
  TempDir dir;
  write_house(dir.path().string(), generate_house("glb", 5));
  const std::string obj = find_scan_mesh(dir.path().string(), "glb");
  const std::string glb = dir.file("glb/glb_y_up.glb");
  {
    Assimp::Importer importer;
    const aiScene* s = importer.ReadFile(obj, aiProcess_Triangulate);
    ASSERT_NE(s, nullptr);
    aiScene* scene = const_cast<aiScene*>(s);
    for (unsigned i = 0; i < scene->mNumMeshes; ++i)
      for (unsigned v = 0; v < scene->mMeshes[i]->mNumVertices; ++v) {
        aiVector3D& p = scene->mMeshes[i]->mVertices[v];
        p = aiVector3D(p.x, p.z, -p.y);  // z up -> y up
      }
    Assimp::Exporter exporter;
    ASSERT_EQ(exporter.Export(scene, "glb2", glb), AI_SUCCESS) << exporter.GetErrorString();
  }
  const TriangleMesh from_obj = load_mesh(obj), from_glb = load_mesh(glb, UpAxis::kY);
  EXPECT_EQ(from_glb.triangles.size(), from_obj.triangles.size());
  const RayScene a(from_obj), b(from_glb);
  GraphOptions o;
  o.seed = 2;
  const Connectivity ca = build_graph(a, "glb", o), cb = build_graph(b, "glb", o);
  EXPECT_EQ(connectivity_to_json(ca), connectivity_to_json(cb));
  size_t same = 0, total = 0;
  for (size_t k = 0; k < ca.viewpoints.size(); k += 5) {
    const Skybox sa = render_skybox(a, ca.viewpoints[k].pose, 32), sb = render_skybox(b, ca.viewpoints[k].pose, 32);
    for (int f = 0; f < 6; ++f) {
      cv::Mat diff;
      cv::absdiff(sa.faces[size_t(f)], sb.faces[size_t(f)], diff);
      for (int y = 0; y < 32; ++y)
        for (int x = 0; x < 32; ++x) {
          const cv::Vec3b d = diff.at<cv::Vec3b>(y, x);
          same += d[0] <= 2 && d[1] <= 2 && d[2] <= 2;
          ++total;
        }
    }
  }
  EXPECT_GE(double(same) / double(total), 0.99) << same << " of " << total << " texels agree";
}

TEST(MeshGraph, TwoFloorsJoinedByAStaircaseOnly) {
  // A mesh the generator does not make: a ground floor, an upper floor 3 m above it (a 0.2 m slab)
  // with a stairwell, and a staircase of 12 steps (0.25 m up, 0.25 m deep) from one to the other.
  // Viewpoints must stand on both floors and the stairs, one component, and every edge that climbs
  // must run over the staircase: no edge jumps between the floors through the stairwell.
  TriangleMesh m;
  m.materials.push_back({"all", {0.7f, 0.7f, 0.7f}, -1});
  auto box = [&](float x0, float x1, float y0, float y1, float z0, float z1) { m.add_box(x0, x1, y0, y1, z0, z1, {0, 0, 0, 0, 0, 0}); };

  box(0, 10, 0, 6, -0.2f, 0);                // ground floor
  box(0, 10, 1.5f, 6, 2.8f, 3.0f);           // upper floor, open over y < 1.5 ...
  box(0, 4, 0, 1.5f, 2.8f, 3.0f);            // ... except the stairwell x in [4, 10]
  for (int k = 0; k < 12; ++k)               // the stairs, x from 4 to 7, in the well
    box(4 + 0.25f * float(k), 4 + 0.25f * float(k + 1), 0, 1.5f, 0, 0.25f * float(k + 1));
  box(7, 10, 0, 1.5f, 2.8f, 3.0f);           // a landing at the top
  const RayScene scene(m);
  GraphOptions o;
  o.seed = 4;
  GraphReport r;
  const Connectivity c = build_graph(scene, "stairs", o, &r);
  EXPECT_EQ(r.components, 1u);
  size_t ground = 0, upper = 0, stairs = 0;
  for (auto& v : c.viewpoints) {
    const Vec3f f = floor_point(v);
    if (std::abs(f[2]) < 0.01) ++ground;
    else if (std::abs(f[2] - 3.0f) < 0.01) ++upper;
    else {
      ++stairs;
      EXPECT_TRUE(f[0] >= 4 && f[0] <= 7 && f[1] <= 1.5) << "off the floors and off the stairs: " << f[0] << ", " << f[1] << ", " << f[2];
    }
  }
  EXPECT_GT(ground, 5u);
  EXPECT_GT(upper, 5u);
  EXPECT_GT(stairs, 0u);
  size_t climbing = 0;
  for (size_t i = 0; i < c.viewpoints.size(); ++i)
    for (size_t j = i + 1; j < c.viewpoints.size(); ++j) {
      if (!c.viewpoints[i].unobstructed[j]) continue;
      const Vec3f a = floor_point(c.viewpoints[i]), b = floor_point(c.viewpoints[j]);
      if (std::abs(a[2] - b[2]) < 0.3) continue;
      ++climbing;
      // Both ends on the staircase or at its foot or head (within 1.5 m of it, in its width).
      for (const Vec3f& p : {a, b}) {
        EXPECT_GE(p[0], 4 - 1.5);
        EXPECT_LE(p[0], 7 + 1.5);
        EXPECT_LE(p[1], 1.5 + 0.3);
      }
    }
  EXPECT_GT(climbing, 0u);
}

TEST(ViewLabels, TheCentreOfAHorizonViewLandsWhereTheHouseFileSays) {
  // The labeller names a view by the material its centre ray meets; the 2D march over the house
  // file (expected_surface) says independently which room's wall or which object that is.
  size_t checked = 0;
  for (auto& b : built_houses()) {
    const ViewLabeller labeller(b.house, b.mesh);
    for (size_t k = 0; k < b.graph.viewpoints.size(); k += 4) {
      const Viewpoint& v = b.graph.viewpoints[k];
      if (!on_a_floor(b.house, v)) continue;
      const std::vector<ViewLabels> labels = labeller.label(v.pose);
      ASSERT_EQ(labels.size(), 36u);
      for (int ix = 12; ix < 24; ++ix) {
        const auto want = expected_surface(b.house, v.pose[3], v.pose[7], (ix % 12) * M_PI / 6, v.pose[11]);
        if (!want) continue;
        const bool object = want->rfind("object", 0) == 0;
        const int n = std::stoi(want->substr(object ? 6 : 4));
        const int room = object ? b.house.objects[size_t(n)].room : n;
        ASSERT_GE(labels[size_t(ix)].room_type, 0);
        EXPECT_EQ(view_room_types()[size_t(labels[size_t(ix)].room_type)], b.house.rooms[size_t(room)].type)
            << b.house.scan << " viewpoint " << k << " view " << ix;
        if (!object) {
          ASSERT_GE(labels[size_t(ix)].wall_pattern, 0);
          EXPECT_EQ(view_wall_patterns()[size_t(labels[size_t(ix)].wall_pattern)], b.house.rooms[size_t(room)].wall_pattern);
        } else {
          const auto cat = std::find(view_categories().begin(), view_categories().end(), b.house.objects[size_t(n)].category);
          ASSERT_NE(cat, view_categories().end());
          EXPECT_EQ(labels[size_t(ix)].categories[size_t(cat - view_categories().begin())], 1) << "the object at the centre is in the view";
        }
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 200u);
}
