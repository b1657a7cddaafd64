#include "navforge/mesh/navgraph.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <queue>
#include <unordered_map>

#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"

namespace navforge {

namespace {

struct UnionFind {
  std::vector<int> parent;
  int add() {
    parent.push_back(int(parent.size()));
    return parent.back();
  }
  int find(int x) {
    while (parent[size_t(x)] != x) x = parent[size_t(x)] = parent[size_t(parent[size_t(x)])];
    return x;
  }
  void unite(int a, int b) {
    a = find(a), b = find(b);
    if (a != b) parent[size_t(std::max(a, b))] = std::min(a, b);
  }
};

float dist3(const Vec3f& a, const Vec3f& b) { return length_in_order(a - b); }
Vec3f lifted(const Vec3f& p, double h) { return {p[0], p[1], float(p[2] + h)}; }

// Accepted points bucketed by cells of `cell` metres (x, y), for radius queries.
class PointGrid {
 public:
  explicit PointGrid(double cell) : cell_(cell) {}
  void add(int id, const Vec3f& p) { cells_[key(cell_of(p[0]), cell_of(p[1]))].push_back(id); }
  template <class F>
  void near(const Vec3f& p, double radius, F&& f) const {
    const long r = long(std::ceil(radius / cell_));
    const long cx = cell_of(p[0]), cy = cell_of(p[1]);
    for (long x = cx - r; x <= cx + r; ++x)
      for (long y = cy - r; y <= cy + r; ++y)
        if (auto it = cells_.find(key(x, y)); it != cells_.end())
          for (int id : it->second) f(id);
  }

 private:
  long cell_of(float v) const { return long(std::floor(v / cell_)); }
  static uint64_t key(long x, long y) { return (uint64_t(uint32_t(x)) << 32) | uint32_t(y); }
  double cell_;
  std::unordered_map<uint64_t, std::vector<int>> cells_;
};

class Builder {
 public:
  Builder(const RayScene& scene, const GraphOptions& o) : scene_(scene), o_(o) {}

  // Every up-facing surface under (x, y), top first.
  void floors_under(float x, float y, float top, std::vector<Vec3f>* out) const {
    const Vec3f down = {0, 0, -1};
    float tnear = 0;
    for (int k = 0; k < 64; ++k) {
      const RayHit h = scene_.intersect({x, y, top}, down, tnear);
      if (!h.hit()) break;
      const Vec3f n = scene_.mesh().normal(size_t(h.triangle));
      if (n[2] >= o_.min_floor_normal) out->push_back({x, y, top - h.t});
      tnear = h.t + 0.01f;
    }
  }

  // Room for a body standing at p: head-room straight up; nothing within `clearance` around it
  // (64 horizontal rays at knee, waist and camera height, fine enough for a 3 cm post); and
  // nothing over the disc it covers between the knee and the head (vertical rays on the circle,
  // for the seats, table tops and shelves that horizontal rays pass under or over).
  bool is_free(const Vec3f& p) const {
    if (scene_.occluded(lifted(p, 0.05), {0, 0, 1}, 0, float(o_.headroom - 0.05))) return false;
    const double heights[3] = {o_.knee_height, 1.0, o_.camera_height};
    for (double h : heights)
      for (int k = 0; k < 64; ++k) {
        const double a = 2 * kPi * k / 64;
        if (scene_.occluded(lifted(p, h), {float(std::cos(a)), float(std::sin(a)), 0}, 0, float(o_.clearance)))
          return false;
      }
    const float up = float(o_.headroom - o_.knee_height);
    for (int k = 0; k < 16; ++k) {
      const double a = 2 * kPi * k / 16;
      for (double r : {o_.clearance, o_.clearance / 2}) {
        const Vec3f at = {p[0] + float(r * std::cos(a)), p[1] + float(r * std::sin(a)), float(p[2] + o_.knee_height)};
        if (scene_.occluded(at, {0, 0, 1}, 0, up)) return false;
      }
    }
    return true;
  }

  // Can one walk from floor point a to floor point b?
  bool is_edge(const Vec3f& a, const Vec3f& b) const {
    if (dist3(lifted(a, o_.camera_height), lifted(b, o_.camera_height)) > o_.max_edge) return false;
    if (!scene_.line_of_sight(lifted(a, o_.camera_height), lifted(b, o_.camera_height))) return false;
    if (!scene_.line_of_sight(lifted(a, o_.knee_height), lifted(b, o_.knee_height))) return false;
    if (!scene_.line_of_sight(lifted(a, 1.0), lifted(b, 1.0))) return false;  // waist: handles, counters' edges
    // The floor under the segment, every 25 cm: found within max_climb of the straight line,
    // up-facing, and never a step higher than max_step from the last sample (no climbing onto
    // furniture, no jumping down a ledge; stairs are fine).
    const float len = std::hypot(b[0] - a[0], b[1] - a[1]);
    const int steps = std::max(1, int(std::ceil(len / 0.25)));
    float last = a[2];
    for (int s = 1; s < steps; ++s) {
      const float f = float(s) / float(steps);
      const Vec3f q = a + f * (b - a);
      const float from = q[2] + float(o_.max_climb);
      const RayHit h = scene_.intersect({q[0], q[1], from}, {0, 0, -1}, 0, float(2 * o_.max_climb));
      if (!h.hit() || scene_.mesh().normal(size_t(h.triangle))[2] < o_.min_floor_normal) return false;
      const float z = from - h.t;
      if (std::abs(z - last) > o_.max_step) return false;
      // Head-room over the way too: nobody walks under a table.
      if (scene_.occluded({q[0], q[1], z + 0.05f}, {0, 0, 1}, 0, float(o_.headroom - 0.05))) return false;
      last = z;
    }
    if (std::abs(b[2] - last) > o_.max_step) return false;
    return true;
  }

 private:
  const RayScene& scene_;
  const GraphOptions& o_;
};

std::string viewpoint_id(const std::string& scan, uint64_t seed, size_t i) {
  const uint64_t h = hash_combine(hash_string(scan, seed), uint64_t(i));
  char id[40];
  std::snprintf(id, sizeof id, "%016llx%016llx", (unsigned long long)h, (unsigned long long)splitmix64(h));
  return id;
}
}  // namespace

Vec3f floor_point(const Viewpoint& v) {
  return {float(v.pose[3]), float(v.pose[7]), float(v.pose[11] - v.height)};
}

namespace {

// 1-2. Every up-facing surface under the grid's cell centres, and those with room for a body, per
// grid row in parallel, concatenated in row order.
struct FreeFloor {
  size_t floor_points = 0;
  std::vector<Vec3f> points;
  std::vector<std::pair<long, long>> cells;  // (ix, iy) of each point
};

FreeFloor free_floor(const RayScene& scene, const Builder& b, const GraphOptions& o) {
  const auto box = scene.mesh().bounds();
  const float top = box[1][2] + 1.0f;
  const long nx = long(std::floor((box[1][0] - box[0][0]) / o.grid)) + 1;
  const long ny = long(std::floor((box[1][1] - box[0][1]) / o.grid)) + 1;
  const size_t rows = size_t(ny);
  std::vector<std::vector<Vec3f>> floors(rows), free_rows(rows);
  std::vector<std::vector<long>> free_cols(rows);
  parallel_for(size_t(ny), o.threads, [&](size_t iy) {
    for (long ix = 0; ix < nx; ++ix) {
      const float x = box[0][0] + float((ix + 0.5) * o.grid), y = box[0][1] + float((double(iy) + 0.5) * o.grid);
      std::vector<Vec3f> here;
      b.floors_under(x, y, top, &here);
      floors[iy].insert(floors[iy].end(), here.begin(), here.end());
      for (auto& p : here)
        if (b.is_free(p)) {
          free_rows[iy].push_back(p);
          free_cols[iy].push_back(ix);
        }
    }
  });
  FreeFloor f;
  for (long iy = 0; iy < ny; ++iy) {
    f.floor_points += floors[size_t(iy)].size();
    f.points.insert(f.points.end(), free_rows[size_t(iy)].begin(), free_rows[size_t(iy)].end());
    for (long ix : free_cols[size_t(iy)]) f.cells.emplace_back(ix, iy);
  }
  return f;
}

// Free regions: free points joined to their 8 grid neighbours when the floor between them steps at
// most max_step. Regions smaller than min_region_area (bed and sofa tops, table tops) get no
// viewpoints, so they neither shadow the floor beside them nor become islands.
std::vector<Vec3f> walkable_points(const FreeFloor& f, const GraphOptions& o) {
  std::unordered_map<uint64_t, std::vector<int>> at_cell;
  auto cell_key = [](long x, long y) { return (uint64_t(uint32_t(x)) << 32) | uint32_t(y); };
  const size_t n = f.points.size();
  for (size_t i = 0; i < n; ++i) at_cell[cell_key(f.cells[i].first, f.cells[i].second)].push_back(int(i));
  UnionFind regions;
  for (size_t i = 0; i < n; ++i) regions.add();
  const long dxs[4] = {1, 0, 1, -1}, dys[4] = {0, 1, 1, 1};
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 4; ++k)
      if (auto it = at_cell.find(cell_key(f.cells[i].first + dxs[k], f.cells[i].second + dys[k])); it != at_cell.end())
        for (int j : it->second)
          if (std::abs(f.points[size_t(j)][2] - f.points[i][2]) <= o.max_step) regions.unite(int(i), j);
  std::unordered_map<int, size_t> region_size;
  for (size_t i = 0; i < n; ++i) ++region_size[regions.find(int(i))];
  std::vector<Vec3f> pts;
  for (size_t i = 0; i < n; ++i)
    if (double(region_size[regions.find(int(i))]) * o.grid * o.grid >= o.min_region_area) pts.push_back(f.points[i]);
  return pts;
}

// A seeded order of n points (a pure function of seed and position in the grid order).
std::vector<size_t> seeded_order(size_t n, uint64_t seed) {
  std::vector<uint64_t> key(n);
  for (size_t i = 0; i < n; ++i) key[i] = hash_combine(seed, uint64_t(i));
  std::vector<size_t> order(n);
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t c) { return key[a] != key[c] ? key[a] < key[c] : a < c; });
  return order;
}

// The viewpoints being chosen, their edges and components, and the grid that finds them by place.
struct Draft {
  explicit Draft(double cell) : grid(cell) {}
  std::vector<Vec3f> vps;
  PointGrid grid;
  std::vector<std::vector<int>> adj;
  UnionFind components;

  bool far_from_all(const Vec3f& p, double r) const {
    bool ok = true;
    grid.near(p, r, [&](int id) { ok = ok && dist3(vps[size_t(id)], p) >= r; });
    return ok;
  }
  int add(const Vec3f& p) {
    const int id = int(vps.size());
    vps.push_back(p);
    grid.add(id, p);
    adj.emplace_back();
    components.add();
    return id;
  }
  void link(int i, int j) {
    adj[size_t(i)].push_back(j);
    adj[size_t(j)].push_back(i);
    components.unite(i, j);
  }
  // Graph distances from `from`, Dijkstra bounded by cutoff.
  std::unordered_map<int, double> distance_within(int from, double cutoff) const {
    std::unordered_map<int, double> dist{{from, 0.0}};
    std::priority_queue<std::pair<double, int>, std::vector<std::pair<double, int>>, std::greater<>> todo;
    todo.push({0.0, from});
    while (!todo.empty()) {
      const auto [d, u] = todo.top();
      todo.pop();
      if (d > dist[u]) continue;
      for (int w : adj[size_t(u)]) {
        const double nd = d + dist3(vps[size_t(u)], vps[size_t(w)]);
        if (nd > cutoff) continue;
        if (auto it = dist.find(w); it == dist.end() || nd < it->second) {
          dist[w] = nd;
          todo.push({nd, w});
        }
      }
    }
    return dist;
  }
};

// 3-4. A Poisson disk over the walkable points in the seeded order, then the edges among the
// chosen viewpoints (each pair once, i < j, tested in parallel over i).
Draft poisson_viewpoints(const std::vector<Vec3f>& pts, const std::vector<size_t>& order, const Builder& b,
                         const GraphOptions& o) {
  Draft d(o.min_spacing);
  for (size_t i : order)
    if (d.far_from_all(pts[i], o.min_spacing)) d.add(pts[i]);
  std::vector<std::vector<int>> adj_rows(d.vps.size());
  parallel_for(d.vps.size(), o.threads, [&](size_t i) {
    d.grid.near(d.vps[i], o.max_edge, [&](int j) {
      if (size_t(j) > i && b.is_edge(d.vps[i], d.vps[size_t(j)])) adj_rows[i].push_back(j);
    });
    std::sort(adj_rows[i].begin(), adj_rows[i].end());
  });
  for (size_t i = 0; i < d.vps.size(); ++i)
    for (int j : adj_rows[i]) d.link(int(i), j);
  return d;
}

// 5. Bridges, in the same seeded order: a free point becomes a viewpoint when it links two
// viewpoints that are in different components, or whose way through the graph is more than
// `bridge_detour` times longer than through it (a doorway between two rooms that were already
// joined elsewhere). Returns how many were added.
size_t add_bridges(Draft& d, const std::vector<Vec3f>& pts, const std::vector<size_t>& order, const Builder& b,
                   const GraphOptions& o) {
  size_t bridges = 0;
  for (size_t i : order) {
    const Vec3f& p = pts[i];
    if (!d.far_from_all(p, o.min_spacing / 2)) continue;
    std::vector<int> links;
    d.grid.near(p, o.max_edge, [&](int j) { links.push_back(j); });
    std::sort(links.begin(), links.end());
    std::vector<int> kept;
    for (int j : links)
      if (b.is_edge(p, d.vps[size_t(j)])) kept.push_back(j);
    if (kept.size() < 2) continue;
    bool useful = false;
    for (size_t x = 0; x < kept.size() && !useful; ++x)
      for (size_t y = x + 1; y < kept.size() && !useful; ++y)
        useful = d.components.find(kept[x]) != d.components.find(kept[y]);
    double farthest = 0;
    for (int j : kept) farthest = std::max(farthest, double(dist3(p, d.vps[size_t(j)])));
    for (size_t x = 0; x < kept.size() && !useful; ++x) {
      const double via_x = dist3(p, d.vps[size_t(kept[x])]);
      const auto dist = d.distance_within(kept[x], o.bridge_detour * (via_x + farthest));
      for (size_t y = 0; y < kept.size() && !useful; ++y) {
        if (y == x) continue;
        const auto it = dist.find(kept[y]);
        useful = it == dist.end() || it->second > o.bridge_detour * (via_x + dist3(p, d.vps[size_t(kept[y])]));
      }
    }
    if (!useful) continue;
    const int id = d.add(p);
    for (int j : kept) d.link(id, j);
    ++bridges;
  }
  return bridges;
}

// 6. The viewpoints of components of at least min_component, in selection order; new_index maps a
// draft viewpoint to its place there (-1: dropped).
struct KeptViewpoints {
  std::vector<size_t> kept;
  std::vector<int> new_index;
  size_t components = 0;
};

KeptViewpoints large_components(Draft& d, const GraphOptions& o) {
  std::unordered_map<int, int> size_of;
  for (size_t i = 0; i < d.vps.size(); ++i) ++size_of[d.components.find(int(i))];
  KeptViewpoints k;
  k.new_index.assign(d.vps.size(), -1);
  for (auto& [root, count] : size_of) k.components += count >= o.min_component;
  for (size_t i = 0; i < d.vps.size(); ++i)
    if (size_of[d.components.find(int(i))] >= o.min_component) {
      k.new_index[i] = int(k.kept.size());
      k.kept.push_back(i);
    }
  return k;
}

// 7. The connectivity records: ids and camera yaws seeded per scan, the edges as unobstructed,
// visible = unobstructed or in sight within max_visible (tested in parallel).
Connectivity connectivity_records(const RayScene& scene, const std::string& scan, const Draft& d,
                                  const KeptViewpoints& k, const GraphOptions& o, size_t* edges, double* edge_length) {
  Connectivity c;
  c.scan = scan;
  const size_t n = k.kept.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = d.vps[k.kept[i]];
    Viewpoint v;
    v.image_id = viewpoint_id(scan, o.seed, i);
    const double yaw = 2 * kPi * unit_double(hash_combine(hash_string(scan, o.seed ^ 0x796177ull), uint64_t(i)));
    v.pose = CameraPose::upright(Vec3(p[0], p[1], p[2] + o.camera_height), yaw).matrix();
    v.height = o.camera_height;
    v.included = true;
    v.visible.assign(n, false);
    v.unobstructed.assign(n, false);
    for (int j : d.adj[k.kept[i]]) {
      v.unobstructed[size_t(k.new_index[size_t(j)])] = true;
      if (size_t(k.new_index[size_t(j)]) > i) {
        ++*edges;
        *edge_length += dist3(p, d.vps[size_t(j)]);
      }
    }
    c.viewpoints.push_back(std::move(v));
  }
  std::vector<std::vector<uint8_t>> vis(n, std::vector<uint8_t>(n, 0));
  parallel_for(n, o.threads, [&](size_t i) {
    for (size_t j = i + 1; j < n; ++j) {
      const Vec3f a = lifted(d.vps[k.kept[i]], o.camera_height), e = lifted(d.vps[k.kept[j]], o.camera_height);
      vis[i][j] = dist3(a, e) <= o.max_visible && scene.line_of_sight(a, e);
    }
  });
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (vis[i][j] || c.viewpoints[i].unobstructed[j]) c.viewpoints[i].visible[j] = c.viewpoints[j].visible[i] = true;
  return c;
}

}  // namespace

Connectivity build_graph(const RayScene& scene, const std::string& scan, const GraphOptions& o, GraphReport* report) {
  const double t0 = now_seconds();
  require_positive("grid", o.grid);
  require_positive("min_spacing", o.min_spacing);
  require_positive("max_edge", o.max_edge);
  require_positive("min_component", o.min_component);
  if (!(o.clearance >= 0)) throw OptionError("clearance", "must be >= 0");
  const Builder b(scene, o);
  const FreeFloor floor = free_floor(scene, b, o);
  const std::vector<Vec3f> pts = walkable_points(floor, o);
  const std::vector<size_t> order = seeded_order(pts.size(), o.seed);
  Draft draft = poisson_viewpoints(pts, order, b, o);
  const size_t bridges = add_bridges(draft, pts, order, b, o);
  const KeptViewpoints k = large_components(draft, o);
  if (k.kept.empty())
    throw InputError("", scan, "no navigable viewpoints (" + std::to_string(pts.size()) + " free floor points, " +
                                   std::to_string(draft.vps.size()) + " viewpoints, all in components smaller than " +
                                   std::to_string(o.min_component) + ")");
  size_t edges = 0;
  double edge_length = 0;
  Connectivity c = connectivity_records(scene, scan, draft, k, o, &edges, &edge_length);
  if (report) {
    report->floor_points = floor.floor_points;
    report->free_points = floor.points.size();
    report->walkable_points = pts.size();
    report->viewpoints = k.kept.size();
    report->bridges = bridges;
    report->dropped = draft.vps.size() - k.kept.size();
    report->components = k.components;
    report->edges = edges;
    report->mean_edge_length = edges ? edge_length / double(edges) : 0;
    report->seconds = now_seconds() - t0;
  }
  return c;
}

}  // namespace navforge
