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

Connectivity build_graph(const RayScene& scene, const std::string& scan, const GraphOptions& o, GraphReport* report) {
  const double t0 = now_seconds();
  if (!(o.grid > 0) || !(o.min_spacing > 0) || !(o.max_edge > 0) || !(o.clearance >= 0) || o.min_component < 1)
    throw InputError("", "graph options", "need --grid, --min-spacing, --max-edge > 0, --clearance >= 0, --min-component >= 1");
  const Builder b(scene, o);
  const auto box = scene.mesh().bounds();
  const float top = box[1][2] + 1.0f;
  const long nx = long(std::floor((box[1][0] - box[0][0]) / o.grid)) + 1;
  const long ny = long(std::floor((box[1][1] - box[0][1]) / o.grid)) + 1;

  // 1-2. Free floor points, per grid row in parallel, concatenated in row order.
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
  std::vector<Vec3f> all_free;
  std::vector<std::pair<long, long>> cell_of;  // (ix, iy) of each free point
  size_t n_floor = 0;
  for (long iy = 0; iy < ny; ++iy) {
    n_floor += floors[size_t(iy)].size();
    all_free.insert(all_free.end(), free_rows[size_t(iy)].begin(), free_rows[size_t(iy)].end());
    for (long ix : free_cols[size_t(iy)]) cell_of.emplace_back(ix, iy);
  }
  // Free regions: free points joined to their 8 grid neighbours when the floor between them
  // steps at most max_step. Regions smaller than min_region_area (bed and sofa tops, table tops)
  // get no viewpoints, so they neither shadow the floor beside them nor become islands.
  std::vector<Vec3f> pts;
  {
    std::unordered_map<uint64_t, std::vector<int>> at_cell;
    auto cell_key = [](long x, long y) { return (uint64_t(uint32_t(x)) << 32) | uint32_t(y); };
    for (size_t i = 0; i < all_free.size(); ++i) at_cell[cell_key(cell_of[i].first, cell_of[i].second)].push_back(int(i));
    UnionFind regions;
    for (size_t i = 0; i < all_free.size(); ++i) regions.add();
    const long dxs[4] = {1, 0, 1, -1}, dys[4] = {0, 1, 1, 1};
    for (size_t i = 0; i < all_free.size(); ++i)
      for (int k = 0; k < 4; ++k)
        if (auto it = at_cell.find(cell_key(cell_of[i].first + dxs[k], cell_of[i].second + dys[k])); it != at_cell.end())
          for (int j : it->second)
            if (std::abs(all_free[size_t(j)][2] - all_free[i][2]) <= o.max_step) regions.unite(int(i), j);
    std::unordered_map<int, size_t> region_size;
    for (size_t i = 0; i < all_free.size(); ++i) ++region_size[regions.find(int(i))];
    for (size_t i = 0; i < all_free.size(); ++i)
      if (double(region_size[regions.find(int(i))]) * o.grid * o.grid >= o.min_region_area) pts.push_back(all_free[i]);
  }
  // A seeded order of the free points (a pure function of seed and position in the grid order).
  std::vector<uint64_t> key(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) key[i] = hash_combine(o.seed, uint64_t(i));
  std::vector<size_t> order(pts.size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::sort(order.begin(), order.end(), [&](size_t a, size_t c) { return key[a] != key[c] ? key[a] < key[c] : a < c; });

  // 3. Poisson disk.
  std::vector<Vec3f> vps;
  PointGrid grid(o.min_spacing);
  auto far_from_all = [&](const Vec3f& p, double r) {
    bool ok = true;
    grid.near(p, r, [&](int id) { ok = ok && dist3(vps[size_t(id)], p) >= r; });
    return ok;
  };
  for (size_t i : order)
    if (far_from_all(pts[i], o.min_spacing)) {
      grid.add(int(vps.size()), pts[i]);
      vps.push_back(pts[i]);
    }

  // 4. Edges among them (each pair once, i < j, in parallel over i).
  std::vector<std::vector<int>> adj_rows(vps.size());
  parallel_for(vps.size(), o.threads, [&](size_t i) {
    grid.near(vps[i], o.max_edge, [&](int j) {
      if (size_t(j) > i && b.is_edge(vps[i], vps[size_t(j)])) adj_rows[i].push_back(j);
    });
    std::sort(adj_rows[i].begin(), adj_rows[i].end());
  });
  std::vector<std::vector<int>> adj(vps.size());
  UnionFind uf;
  for (size_t i = 0; i < vps.size(); ++i) uf.add();
  for (size_t i = 0; i < vps.size(); ++i)
    for (int j : adj_rows[i]) {
      adj[i].push_back(j);
      adj[size_t(j)].push_back(int(i));
      uf.unite(int(i), j);
    }

  // 5. Bridges, in the same seeded order: a free point becomes a viewpoint when it links two
  // viewpoints that are in different components, or whose way through the graph is more than
  // `bridge_detour` times longer than through it (a doorway between two rooms that were already
  // joined elsewhere).
  size_t bridges = 0;
  auto distance_within = [&](int from, double cutoff) {  // Dijkstra bounded by cutoff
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
  };
  for (size_t i : order) {
    const Vec3f& p = pts[i];
    if (!far_from_all(p, o.min_spacing / 2)) continue;
    std::vector<int> links;
    grid.near(p, o.max_edge, [&](int j) { links.push_back(j); });
    std::sort(links.begin(), links.end());
    std::vector<int> kept;
    for (int j : links)
      if (b.is_edge(p, vps[size_t(j)])) kept.push_back(j);
    if (kept.size() < 2) continue;
    bool useful = false;
    for (size_t x = 0; x < kept.size() && !useful; ++x)
      for (size_t y = x + 1; y < kept.size() && !useful; ++y) useful = uf.find(kept[x]) != uf.find(kept[y]);
    double farthest = 0;
    for (int j : kept) farthest = std::max(farthest, double(dist3(p, vps[size_t(j)])));
    for (size_t x = 0; x < kept.size() && !useful; ++x) {
      const double via_x = dist3(p, vps[size_t(kept[x])]);
      const auto dist = distance_within(kept[x], o.bridge_detour * (via_x + farthest));
      for (size_t y = 0; y < kept.size() && !useful; ++y) {
        if (y == x) continue;
        const auto it = dist.find(kept[y]);
        useful = it == dist.end() || it->second > o.bridge_detour * (via_x + dist3(p, vps[size_t(kept[y])]));
      }
    }
    if (!useful) continue;
    const int id = int(vps.size());
    vps.push_back(p);
    grid.add(id, p);
    adj.emplace_back();
    uf.add();
    for (int j : kept) {
      adj[size_t(id)].push_back(j);
      adj[size_t(j)].push_back(id);
      uf.unite(id, j);
    }
    ++bridges;
  }

  // 6. Drop small components; keep the survivors in selection order.
  std::unordered_map<int, int> size_of;
  for (size_t i = 0; i < vps.size(); ++i) ++size_of[uf.find(int(i))];
  std::vector<int> new_index(vps.size(), -1);
  std::vector<size_t> kept;
  size_t components = 0;
  for (auto& [root, count] : size_of) components += count >= o.min_component;
  for (size_t i = 0; i < vps.size(); ++i)
    if (size_of[uf.find(int(i))] >= o.min_component) {
      new_index[i] = int(kept.size());
      kept.push_back(i);
    }
  if (kept.empty())
    throw InputError("", scan, "no navigable viewpoints (" + std::to_string(pts.size()) + " free floor points, " +
                                   std::to_string(vps.size()) + " viewpoints, all in components smaller than " +
                                   std::to_string(o.min_component) + ")");

  // 7. The connectivity records.
  Connectivity c;
  c.scan = scan;
  const size_t n = kept.size();
  size_t edges = 0;
  double edge_length = 0;
  for (size_t k = 0; k < n; ++k) {
    const Vec3f& p = vps[kept[k]];
    Viewpoint v;
    v.image_id = viewpoint_id(scan, o.seed, k);
    const double yaw = 2 * kPi * unit_double(hash_combine(hash_string(scan, o.seed ^ 0x796177ull), uint64_t(k)));
    v.pose = CameraPose::upright(Vec3(p[0], p[1], p[2] + o.camera_height), yaw).matrix();
    v.height = o.camera_height;
    v.included = true;
    v.visible.assign(n, false);
    v.unobstructed.assign(n, false);
    for (int j : adj[kept[k]]) {
      v.unobstructed[size_t(new_index[size_t(j)])] = true;
      if (size_t(new_index[size_t(j)]) > k) {
        ++edges;
        edge_length += dist3(p, vps[size_t(j)]);
      }
    }
    c.viewpoints.push_back(std::move(v));
  }
  std::vector<std::vector<uint8_t>> vis(n, std::vector<uint8_t>(n, 0));
  parallel_for(n, o.threads, [&](size_t i) {
    for (size_t j = i + 1; j < n; ++j) {
      const Vec3f a = lifted(vps[kept[i]], o.camera_height), e = lifted(vps[kept[j]], o.camera_height);
      vis[i][j] = dist3(a, e) <= o.max_visible && scene.line_of_sight(a, e);
    }
  });
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j)
      if (vis[i][j] || c.viewpoints[i].unobstructed[j]) c.viewpoints[i].visible[j] = c.viewpoints[j].visible[i] = true;

  if (report) {
    report->floor_points = n_floor;
    report->free_points = all_free.size();
    report->walkable_points = pts.size();
    report->viewpoints = n;
    report->bridges = bridges;
    report->dropped = vps.size() - n;
    report->components = components;
    report->edges = edges;
    report->mean_edge_length = edges ? edge_length / double(edges) : 0;
    report->seconds = now_seconds() - t0;
  }
  return c;
}

}  // namespace navforge
