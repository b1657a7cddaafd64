#include "navforge/mesh/render.h"

#include <algorithm>
#include <cmath>

namespace navforge {

namespace {
// Bilinear with wrap-around; (x, y) in texel units with texel centres at integers + ½.
std::array<float, 3> sample_texture(const cv::Mat& tex, float s, float t) {
  const int w = tex.cols, h = tex.rows;
  const float x = s * float(w) - 0.5f, y = (1 - t) * float(h) - 0.5f;  // v = 0 is the image's bottom row
  const float fx = std::floor(x), fy = std::floor(y);
  const float ax = x - fx, ay = y - fy;
  auto wrap = [](long i, int n) { return int(((i % n) + n) % n); };
  const int x0 = wrap(long(fx), w), x1 = wrap(long(fx) + 1, w), y0 = wrap(long(fy), h), y1 = wrap(long(fy) + 1, h);
  std::array<float, 3> out{};
  const cv::Vec3b &p00 = tex.at<cv::Vec3b>(y0, x0), &p01 = tex.at<cv::Vec3b>(y0, x1);
  const cv::Vec3b &p10 = tex.at<cv::Vec3b>(y1, x0), &p11 = tex.at<cv::Vec3b>(y1, x1);
  for (int k = 0; k < 3; ++k)
    out[size_t(k)] = (1 - ay) * ((1 - ax) * float(p00[k]) + ax * float(p01[k])) +
                     ay * ((1 - ax) * float(p10[k]) + ax * float(p11[k]));
  return out;
}
}  // namespace

std::array<float, 3> base_colour(const TriangleMesh& mesh, const RayHit& hit) {
  const Material& m = mesh.materials[size_t(mesh.material_of[size_t(hit.triangle)])];
  std::array<float, 3> bgr = {m.rgb[2] * 255, m.rgb[1] * 255, m.rgb[0] * 255};
  if (m.texture >= 0) {
    const auto& tri = mesh.triangles[size_t(hit.triangle)];
    const auto &a = mesh.uvs[tri[0]], &b = mesh.uvs[tri[1]], &c = mesh.uvs[tri[2]];
    const float w0 = 1 - hit.u - hit.v;
    const float s = w0 * a[0] + hit.u * b[0] + hit.v * c[0], t = w0 * a[1] + hit.u * b[1] + hit.v * c[1];
    const std::array<float, 3> texel = sample_texture(mesh.textures[size_t(m.texture)], s, t);
    for (int k = 0; k < 3; ++k) bgr[size_t(k)] *= texel[size_t(k)] / 255;
  }
  return bgr;
}

namespace {
std::array<uint8_t, 3> to_bgr(const std::array<float, 3>& base_bgr, const std::array<float, 3>& light_rgb) {
  std::array<uint8_t, 3> out{};
  for (int k = 0; k < 3; ++k)
    out[size_t(k)] = uint8_t(std::clamp(std::lround(base_bgr[size_t(k)] * light_rgb[size_t(2 - k)]), 0L, 255L));
  return out;
}

std::array<uint8_t, 3> sky(const Lighting& l, const Vec3f& dir) {
  std::array<float, 3> rgb;
  const float z = dir[2];
  for (size_t k = 0; k < 3; ++k)
    rgb[k] = z <= 0 ? l.ground[k] : l.sky_horizon[k] + std::sqrt(z) * (l.sky_zenith[k] - l.sky_horizon[k]);
  return to_bgr({255, 255, 255}, rgb);
}

bool inside(const PointLight& light, const Vec3f& p) {
  for (int k = 0; k < 3; ++k)
    if (p[k] < light.lo[size_t(k)] || p[k] > light.hi[size_t(k)]) return false;
  return true;
}

// The light reaching hit point p with normal n (turned towards the camera), rgb.
std::array<float, 3> light_at(const RayScene& scene, const Lighting& l, const Vec3f& p, const Vec3f& n) {
  std::array<float, 3> acc{0, 0, 0};
  const Vec3f from = p + 2e-3f * n;  // off the surface, so the shadow ray does not hit it
  bool in_a_room = false;
  for (const PointLight& light : l.lights) {
    if (!inside(light, p)) continue;
    in_a_room = true;
    const Vec3f to = light.position - p;
    const float d = length_in_order(to);
    const float c = d > 0 ? dot_in_order(n, to) / d : 0;
    const bool lit = c > 0 && !scene.occluded(from, to / d, 0, d - 2e-3f);
    const float direct = lit ? c / (1 + (d / 3) * (d / 3)) : 0;
    for (size_t k = 0; k < 3; ++k) acc[k] += light.rgb[k] * (l.ambient + direct);
  }
  if (!in_a_room) acc = l.outside_ambient;
  const float c = dot_in_order(n, l.sun);
  if (c > 0 && !scene.occluded(from, l.sun, 0, 1e4f))
    for (size_t k = 0; k < 3; ++k) acc[k] += l.sun_rgb[k] * c;
  return acc;
}
}  // namespace

std::array<uint8_t, 3> shade(const RayScene& scene, const Vec3f& origin, const Vec3f& dir, const RayHit& hit,
                             const ShadeOptions& o) {
  const TriangleMesh& mesh = scene.mesh();
  if (!hit.hit()) return o.lighting ? sky(*o.lighting, dir) : o.background_bgr;
  const std::array<float, 3> base = base_colour(mesh, hit);
  const Vec3f n = mesh.normal(size_t(hit.triangle));
  if (o.lighting) {
    const Vec3f towards = dot_in_order(n, dir) > 0 ? Vec3f(-n) : n;
    const Vec3f p = origin + hit.t * dir;
    return to_bgr(base, light_at(scene, *o.lighting, p, towards));
  }
  const float lit = o.ambient + (1 - o.ambient) * std::abs(dot_in_order(n, o.light));
  std::array<uint8_t, 3> out{};
  for (int k = 0; k < 3; ++k) out[size_t(k)] = uint8_t(std::clamp(std::lround(base[size_t(k)] * lit), 0L, 255L));
  return out;
}

Skybox render_skybox(const RayScene& scene, const std::array<double, 16>& pose, int n, const ShadeOptions& o) {
  Skybox sky;
  const CameraPose camera = CameraPose::from_matrix(pose);
  const Vec3f origin = camera.position.cast<float>();
  for (int f = 0; f < 6; ++f) {
    sky.faces[size_t(f)] = cv::Mat(n, n, CV_8UC3);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const Vec3 w = camera.cube_to_world(cube_direction(f, (x + 0.5) / n, (y + 0.5) / n));
        const Vec3f dir = (w / w.norm()).cast<float>();
        const std::array<uint8_t, 3> c = shade(scene, origin, dir, scene.intersect(origin, dir), o);
        sky.faces[size_t(f)].at<cv::Vec3b>(y, x) = {c[0], c[1], c[2]};
      }
  }
  return sky;
}

}  // namespace navforge
