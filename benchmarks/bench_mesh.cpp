// bench-mesh: the synthetic world's hot paths. Generates houses, reads them back through
// assimp, and times
//  - graph construction per house (mesh-graph's build_graph);
//  - skybox rendering in rays/s through Embree, on 1 and on all threads, against a brute-force
//    ray caster (every triangle tested, Möller–Trumbore) run in the same process: the ratio is
//    what the BVH buys;
//  - the same renders on the meshes subdivided (every triangle into 4^k), to show how rays/s
//    holds up at HM3D-like triangle counts (~10^5–10^6).
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <thread>

#include "navforge/common/tool.h"
#include "navforge/mesh/navgraph.h"
#include "navforge/mesh/render.h"
#include "navforge/sampler/geometry.h"
#include "navforge/world/house.h"

using namespace navforge;

namespace {
// Closest hit over every triangle: the reference.
int brute_force_hit(const TriangleMesh& m, const Vec3f& o, const Vec3f& d) {
  float best = INFINITY;
  int hit = -1;
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const auto &a = m.vertices[m.triangles[i][0]], &b = m.vertices[m.triangles[i][1]], &c = m.vertices[m.triangles[i][2]];
    const float e1[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, e2[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const float p[3] = {d[1] * e2[2] - d[2] * e2[1], d[2] * e2[0] - d[0] * e2[2], d[0] * e2[1] - d[1] * e2[0]};
    const float det = e1[0] * p[0] + e1[1] * p[1] + e1[2] * p[2];
    if (std::abs(det) < 1e-12f) continue;
    const float s[3] = {o[0] - a[0], o[1] - a[1], o[2] - a[2]};
    const float u = (s[0] * p[0] + s[1] * p[1] + s[2] * p[2]) / det;
    if (u < 0 || u > 1) continue;
    const float q[3] = {s[1] * e1[2] - s[2] * e1[1], s[2] * e1[0] - s[0] * e1[2], s[0] * e1[1] - s[1] * e1[0]};
    const float v = (d[0] * q[0] + d[1] * q[1] + d[2] * q[2]) / det;
    if (v < 0 || u + v > 1) continue;
    const float t = (e2[0] * q[0] + e2[1] * q[1] + e2[2] * q[2]) / det;
    if (t > 0 && t < best) best = t, hit = int(i);
  }
  return hit;
}

TriangleMesh subdivide(const TriangleMesh& m) {
  TriangleMesh out = m;
  out.triangles.clear();
  out.material_of.clear();
  for (size_t i = 0; i < m.triangles.size(); ++i) {
    const auto t = m.triangles[i];
    uint32_t mid[3];
    for (int k = 0; k < 3; ++k) {
      const auto &a = m.vertices[t[size_t(k)]], &b = m.vertices[t[size_t((k + 1) % 3)]];
      const auto &ua = m.uvs[t[size_t(k)]], &ub = m.uvs[t[size_t((k + 1) % 3)]];
      mid[k] = uint32_t(out.vertices.size());
      out.vertices.push_back({(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2});
      out.uvs.push_back({(ua[0] + ub[0]) / 2, (ua[1] + ub[1]) / 2});
    }
    const std::array<std::array<uint32_t, 3>, 4> parts = {
        {{t[0], mid[0], mid[2]}, {mid[0], t[1], mid[1]}, {mid[2], mid[1], t[2]}, {mid[0], mid[1], mid[2]}}};
    for (auto& p : parts) {
      out.triangles.push_back(p);
      out.material_of.push_back(m.material_of[i]);
    }
  }
  return out;
}

// Rays/s of rendering every viewpoint's skybox (face n) on `threads` threads.
double render_rate(const RayScene& scene, const Connectivity& c, int n, int threads) {
  const double t0 = now_seconds();
  parallel_for(c.viewpoints.size(), threads, [&](size_t i) { (void)render_skybox(scene, c.viewpoints[i].pose, n); });
  return double(c.viewpoints.size()) * 6 * n * n / (now_seconds() - t0);
}
}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Benchmark graph construction and skybox rendering on synthetic houses.", "bench-mesh"};
  int houses = 15, face = 128, threads = int(std::thread::hardware_concurrency()), subdivisions = 5;
  std::string dir = "/tmp/navforge-bench-mesh";
  app.add_option("--houses", houses, "houses")->capture_default_str();
  app.add_option("--face-size", face, "skybox face size")->capture_default_str();
  app.add_option("--threads", threads, "threads for the parallel runs")->capture_default_str();
  app.add_option("--subdivisions", subdivisions, "also render with every triangle split into 4^k")->capture_default_str();
  app.add_option("--dir", dir, "scratch folder")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    std::filesystem::remove_all(dir);
    std::vector<TriangleMesh> meshes;
    for (int i = 0; i < houses; ++i) {
      char scan[32];
      std::snprintf(scan, sizeof scan, "bench%03d", i);
      write_house(dir, generate_house(scan, 1));
      meshes.push_back(load_mesh(find_scan_mesh(dir, scan)));
    }
    // Graphs, one thread (the per-house figure users scale by), then all threads.
    std::vector<Connectivity> graphs;
    double graph_1 = 0, graph_n = 0;
    size_t viewpoints = 0, triangles = 0;
    for (auto& m : meshes) {
      const RayScene scene(m);
      GraphOptions o;
      o.seed = 1;
      o.threads = 1;
      double t0 = now_seconds();
      graphs.push_back(build_graph(scene, "bench", o));
      graph_1 += now_seconds() - t0;
      o.threads = threads;
      t0 = now_seconds();
      (void)build_graph(scene, "bench", o);
      graph_n += now_seconds() - t0;
      viewpoints += graphs.back().viewpoints.size();
      triangles += m.triangles.size();
    }
    std::printf("houses: %d, %.0f triangles and %.1f viewpoints per house\n", houses, double(triangles) / houses,
                double(viewpoints) / houses);
    std::printf("graph construction: %.1f ms per house on 1 thread, %.1f ms on %d threads (%.2fx)\n",
                1e3 * graph_1 / houses, 1e3 * graph_n / houses, threads, graph_1 / graph_n);

    // Rendering: Embree on 1 and all threads; brute force on a sample of the same rays.
    double rays = 0, secs1 = 0, secsn = 0;
    for (size_t h = 0; h < meshes.size(); ++h) {
      const RayScene scene(meshes[h]);
      const double r1 = render_rate(scene, graphs[h], face, 1), rn = render_rate(scene, graphs[h], face, threads);
      const double n = double(graphs[h].viewpoints.size()) * 6 * face * face;
      rays += n;
      secs1 += n / r1;
      secsn += n / rn;
    }
    const double embree_1 = rays / secs1, embree_n = rays / secsn;
    // The reference: brute force over the first house's triangles, 20,000 of its rays.
    const TriangleMesh& m0 = meshes[0];
    const RayScene s0(m0);
    const auto& vp = graphs[0].viewpoints[0];
    const Vec3f origin = {float(vp.pose[3]), float(vp.pose[7]), float(vp.pose[11])};
    const int sample = 20000;
    int agree = 0;
    double t0 = now_seconds();
    std::vector<int> brute(size_t(sample), -1);
    for (int i = 0; i < sample; ++i) {
      const double a = 2 * kPi * i / sample, e = std::asin(2.0 * ((i * 7919) % sample) / sample - 1);
      const Vec3f d = {float(std::cos(e) * std::sin(a)), float(std::cos(e) * std::cos(a)), float(std::sin(e))};
      brute[size_t(i)] = brute_force_hit(m0, origin, d);
    }
    const double brute_rate = sample / (now_seconds() - t0);
    t0 = now_seconds();
    for (int i = 0; i < sample; ++i) {
      const double a = 2 * kPi * i / sample, e = std::asin(2.0 * ((i * 7919) % sample) / sample - 1);
      const Vec3f d = {float(std::cos(e) * std::sin(a)), float(std::cos(e) * std::cos(a)), float(std::sin(e))};
      agree += s0.intersect(origin, d).triangle == brute[size_t(i)];
    }
    const double embree_hits = sample / (now_seconds() - t0);
    std::printf("render (skybox faces %d², shading included): %.2f Mrays/s on 1 thread, %.2f Mrays/s on %d threads\n", face,
                embree_1 / 1e6, embree_n / 1e6, threads);
    std::printf("closest hit only, 1 thread, %zu triangles: Embree %.2f Mrays/s, brute force %.3f Mrays/s: ratio %.0fx "
                "(same triangle for %.2f%% of rays)\n",
                m0.triangles.size(), embree_hits / 1e6, brute_rate / 1e6, embree_hits / brute_rate, 100.0 * agree / sample);
    std::printf("panoramas per second (6 faces of %d²) on %d threads: %.0f\n", face, threads, embree_n / (6.0 * face * face));

    // Larger meshes: the first house subdivided.
    TriangleMesh big = m0;
    for (int k = 1; k <= subdivisions; ++k) {
      big = subdivide(big);
      const RayScene scene(big);
      const double r = render_rate(scene, graphs[0], face, threads);
      // Brute force on fewer rays as the mesh grows (it is 4x slower per level).
      const int few = std::max(100, sample >> (2 * k));
      const double tb = now_seconds();
      long checksum = 0;  // consumed below, so the compiler keeps the work
      for (int i = 0; i < few; ++i) {
        const double a = 2 * kPi * i / few;
        checksum += brute_force_hit(big, origin, {float(std::sin(a)), float(std::cos(a)), 0.1f});
      }
      const double brute_big = few / (now_seconds() - tb);
      const double te = now_seconds();
      for (int i = 0; i < few * 100; ++i) {
        const double a = 2 * kPi * i / (few * 100);
        checksum -= scene.intersect(origin, {float(std::sin(a)), float(std::cos(a)), 0.1f}).triangle;
      }
      if (checksum == 42) std::printf(" ");
      const double embree_big = few * 100 / (now_seconds() - te);
      std::printf("subdivided x%d: %zu triangles, render %.2f Mrays/s on %d threads (%.2f of the original mesh's); "
                  "closest hit 1 thread: Embree %.2f Mrays/s, brute force %.4f Mrays/s, ratio %.0fx\n",
                  1 << (2 * k), big.triangles.size(), r / 1e6, threads, r / embree_n, embree_big / 1e6, brute_big / 1e6,
                  embree_big / brute_big);
    }
    std::filesystem::remove_all(dir);
  });
}
