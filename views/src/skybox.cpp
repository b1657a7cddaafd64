#include "navforge/views/skybox.h"

#include <cmath>
#include <cstring>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/error.h"
#include "navforge/formats/parallel.h"
#include "navforge/sampler/geometry.h"

namespace navforge {
namespace fs = std::filesystem;

std::string skybox_dir(const std::string& images_dir, const std::string& scan) {
  return (fs::path(images_dir) / scan / "matterport_skybox_images").string();
}

bool skybox_layout_from_name(const std::string& name, SkyboxLayout* out) {
  if (name == "auto") *out = SkyboxLayout::kAuto;
  else if (name == "faces") *out = SkyboxLayout::kFaces;
  else if (name == "strip") *out = SkyboxLayout::kStrip;
  else return false;
  return true;
}

namespace {
std::string face_file(const std::string& dir, const std::string& pano, int i) {
  return (fs::path(dir) / (pano + "_skybox" + std::to_string(i) + "_sami.jpg")).string();
}
std::string strip_file(const std::string& dir, const std::string& pano) {
  return (fs::path(dir) / (pano + "_skybox_small.jpg")).string();
}

cv::Mat read_image(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path, "", "skybox image is missing");
  cv::Mat m = cv::imread(path, cv::IMREAD_COLOR);
  if (m.empty()) throw InputError(path, "", "not a readable image (corrupt or truncated?)");
  return m;
}

// Matterport face number → the OpenGL cube face it is bound to, as (axis, sign).
// +X = 2, −X = 4, +Y = 0, −Y = 5, +Z = 1, −Z = 3 (docs/featurize.md).
constexpr int kFaceAxis[6] = {1, 2, 0, 2, 0, 1};
constexpr int kFaceSign[6] = {+1, +1, +1, -1, -1, -1};

cv::Vec3b sample_bilinear(const cv::Mat& face, double x, double y) {
  const int n = face.cols;
  x = std::clamp(x, 0.0, double(n - 1));
  y = std::clamp(y, 0.0, double(n - 1));
  const int x0 = std::min(int(x), n - 2), y0 = std::min(int(y), n - 2), x1 = x0 + 1, y1 = y0 + 1;  // n >= 2
  const double fx = x - x0, fy = y - y0;
  cv::Vec3b out;
  for (int c = 0; c < 3; ++c) {
    double top = face.at<cv::Vec3b>(y0, x0)[c] * (1 - fx) + face.at<cv::Vec3b>(y0, x1)[c] * fx;
    double bot = face.at<cv::Vec3b>(y1, x0)[c] * (1 - fx) + face.at<cv::Vec3b>(y1, x1)[c] * fx;
    out[c] = cv::saturate_cast<uint8_t>(top * (1 - fy) + bot * fy);
  }
  return out;
}
}  // namespace

std::vector<std::string> skybox_files(const std::string& dir, const std::string& pano, SkyboxLayout layout) {
  if (layout == SkyboxLayout::kAuto)
    layout = fs::exists(face_file(dir, pano, 0)) || !fs::exists(strip_file(dir, pano)) ? SkyboxLayout::kFaces
                                                                                        : SkyboxLayout::kStrip;
  if (layout == SkyboxLayout::kStrip) return {strip_file(dir, pano)};
  std::vector<std::string> files;
  for (int i = 0; i < 6; ++i) files.push_back(face_file(dir, pano, i));
  return files;
}

Skybox load_skybox(const std::string& dir, const std::string& pano, SkyboxLayout layout) {
  std::vector<std::string> files = skybox_files(dir, pano, layout);
  Skybox sky;
  if (files.size() == 1) {
    cv::Mat strip = read_image(files[0]);
    if (strip.cols != 6 * strip.rows)
      throw InputError(files[0], "", "a skybox strip must be six square faces side by side (width = 6 × height), not " +
                                         std::to_string(strip.cols) + "×" + std::to_string(strip.rows));
    const int n = strip.rows;
    for (int i = 0; i < 6; ++i) sky.faces[i] = strip(cv::Rect(i * n, 0, n, n)).clone();
  } else {
    for (int i = 0; i < 6; ++i) {
      sky.faces[i] = read_image(files[i]);
      if (sky.faces[i].cols != sky.faces[i].rows || sky.faces[i].size() != sky.faces[0].size())
        throw InputError(files[i], "", "skybox faces must be square and all of one size");
    }
  }
  if (sky.faces[0].rows < 2) throw InputError(files[0], "", "skybox faces are too small");
  return sky;
}

void write_skybox(const std::string& dir, const std::string& pano, const Skybox& sky, SkyboxLayout layout,
                  int quality) {
  auto write_jpeg = [&](const std::string& path, const cv::Mat& img) {
    std::vector<uint8_t> bytes;
    if (!cv::imencode(".jpg", img, bytes, {cv::IMWRITE_JPEG_QUALITY, quality})) throw std::runtime_error("JPEG encoding failed");
    write_file_atomic(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
  };
  if (layout == SkyboxLayout::kFaces)
    for (int f = 0; f < 6; ++f) write_jpeg(face_file(dir, pano, f), sky.faces[size_t(f)]);
  else
    write_jpeg(strip_file(dir, pano), skybox_strip(sky));
}

cv::Mat skybox_strip(const Skybox& sky) {
  cv::Mat strip;
  cv::hconcat(std::vector<cv::Mat>(sky.faces.begin(), sky.faces.end()), strip);
  return strip;
}

Vec3 cube_direction(int face, double s, double t) {
  const double sc = 2 * s - 1, tc = 2 * t - 1;
  const int axis = kFaceAxis[face], sign = kFaceSign[face];
  if (axis == 0) return {double(sign), -tc, -sign * sc};  // ±x: sc = ∓z, tc = −y
  if (axis == 1) return {sc, double(sign), sign * tc};    // +y: sc = x, tc = z; −y: sc = x, tc = −z
  return {sign * sc, -tc, double(sign)};                  // +z: sc = x, tc = −y; −z: sc = −x, tc = −y
}

CubeHit cube_lookup(double x, double y, double z) {
  const double ax = std::abs(x), ay = std::abs(y), az = std::abs(z);
  double sc, tc, ma;
  int face;
  if (ax >= ay && ax >= az) {
    ma = ax;
    if (x > 0) { face = 2; sc = -z; tc = -y; } else { face = 4; sc = z; tc = -y; }
  } else if (ay >= az) {
    ma = ay;
    if (y > 0) { face = 0; sc = x; tc = z; } else { face = 5; sc = x; tc = -z; }
  } else {
    ma = az;
    if (z > 0) { face = 1; sc = x; tc = -y; } else { face = 3; sc = -x; tc = -y; }
  }
  return {face, 0.5 * (sc / ma + 1), 0.5 * (tc / ma + 1)};
}

ViewRenderer::ViewRenderer(ViewGeometry g) : g_(g) {
  if (g_.width <= 0 || g_.height <= 0 || !(g_.vfov_deg > 0 && g_.vfov_deg < 180))
    throw InputError("", "options", "view width and height must be positive and the vertical FOV in (0, 180) degrees");
  const double tan_v = std::tan(g_.vfov_deg * kPi / 360), tan_h = tan_v * g_.width / g_.height;
  // Row r of the image is row r of the OpenGL viewport as glReadPixels stores it (bottom first):
  // MatterSim returns that buffer unflipped, and its views come out upright that way.
  ray_x_.resize(size_t(g_.width));
  ray_y_.resize(size_t(g_.height));
  for (int c = 0; c < g_.width; ++c) ray_x_[size_t(c)] = float((2 * (c + 0.5) / g_.width - 1) * tan_h);
  for (int r = 0; r < g_.height; ++r) ray_y_[size_t(r)] = float((2 * (r + 0.5) / g_.height - 1) * tan_v);
}

namespace {
uint32_t float_bits(float f) {
  uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}
float bits_float(uint32_t u) {
  float f;
  std::memcpy(&f, &u, sizeof f);
  return f;
}

// v's texel row or column clamped to [0, hi] (NaN to 0), for addresses that are only prefetched.
int clamped_texel(float v, int hi) { return v >= 0 ? (v < float(hi) ? int(v) : hi) : 0; }

// The remap coordinates of one image row: each eye ray (ray_x[c], ray_y, −1) rotated into the
// cube's frame, its face and texel coordinate s·n − ½ (texel centres at integers), shifted into
// the face's atlas slot. Branch-free, so the compiler runs it in SIMD lanes (an AVX2 clone
// where the CPU has it; no FMA, so every lane does the same float operations as scalar code and
// the pixels do not depend on the CPU).
__attribute__((target_clones("avx2", "default")))
void cube_coordinates(const float* m, const float* __restrict ray_x, float ray_y, size_t width, float half,
                      float slot, float* __restrict map_x, float* __restrict map_y) {
  const float m0 = m[0], m1 = m[1], m2 = m[2], m3 = m[3], m4 = m[4], m5 = m[5], m6 = m[6], m7 = m[7], m8 = m[8];
  constexpr uint32_t kSign = 0x80000000u;
  for (size_t k = 0; k < width; ++k) {
    const float dx = ray_x[k], dy = ray_y;
    const float x = m0 * dx + m1 * dy + m2 * -1.0f;
    const float y = m3 * dx + m4 * dy + m5 * -1.0f;
    const float z = m6 * dx + m7 * dy + m8 * -1.0f;
    const float ax = std::abs(x), ay = std::abs(y), az = std::abs(z);
    // The major axis: x where |x| is largest (ties to x, then y), as the cube-map rule says.
    // Each face's answer is computed and one chosen by a select (on_x and on_y exclude each
    // other), in the form GCC 12 if-converts: a branch would keep the loop scalar. The major
    // component is never 0 (a ray has length), so "v > 0" is "v's sign bit clear", and the
    // negations those tests pick are sign-bit flips: bit operations, not selects.
    const int on_x = (ax >= ay) & (ax >= az);
    const int on_y = (1 - on_x) & (ay >= az);
    float ma = on_x ? ax : az;
    ma = on_y ? ay : ma;
    const uint32_t bx = float_bits(x), by = float_bits(y), bz = float_bits(z);
    const float sc_x = bits_float(bz ^ (~bx & kSign));  // x > 0 ? −z : z
    const float sc_z = bits_float(bx ^ (bz & kSign));   // z > 0 ? x : −x
    float sc = on_x ? sc_x : sc_z;
    sc = on_y ? x : sc;
    const float tc_y = bits_float(bz ^ (by & kSign));   // y > 0 ? z : −z
    const float tc = on_y ? tc_y : -y;
    // Faces: +x 2, −x 4, +y 0, −y 5, +z 1, −z 3 (the order of Matterport's skybox files, as cube_lookup).
    const float face_x = 4.0f - 2.0f * float(x > 0), face_y = 5.0f - 5.0f * float(y > 0),
                face_z = 3.0f - 2.0f * float(z > 0);
    float face = on_x ? face_x : face_z;
    face = on_y ? face_y : face;
    const float inv = half / ma;
    map_x[k] = face * slot + 0.5f + (sc * inv + half);
    map_y[k] = 0.5f + (tc * inv + half);
  }
}
}  // namespace

cv::Mat ViewRenderer::make_atlas(const Skybox& sky, int threads) {
  const int n = sky.faces[0].rows, slot = n + 2;
  // Not cleared first: every texel of every slot is written below (the face, then its border).
  cv::Mat atlas(n + 2, 6 * slot, CV_8UC3);
  parallel_for(6, threads, [&](size_t face) {
    const int f = int(face);
    sky.faces[f].copyTo(atlas(cv::Rect(f * slot + 1, 1, n, n)));
    // The border: each texel takes the colour the neighbouring face has in that direction.
    for (int j = -1; j <= n; ++j)
      for (int i = -1; i <= n; i += (j == -1 || j == n) ? 1 : n + 1) {  // the ring only
        const Vec3 v = cube_direction(f, (i + 0.5) / n, (j + 0.5) / n);
        CubeHit h = cube_lookup(v[0], v[1], v[2]);
        atlas.at<cv::Vec3b>(j + 1, f * slot + 1 + i) = sample_bilinear(sky.faces[h.face], h.s * n - 0.5, h.t * n - 0.5);
      }
  });
  return atlas;
}

std::array<float, 9> ViewRenderer::cube_rotation(const std::array<double, 16>& pose, double heading,
                                                 double elevation) {
  const Eigen::Matrix<double, 3, 3, Eigen::RowMajor> r = CameraPose::from_matrix(pose).eye_to_cube(heading, elevation);
  std::array<float, 9> out;
  for (int i = 0; i < 9; ++i) out[size_t(i)] = float(r.data()[i]);
  return out;
}

void ViewRenderer::remap_coordinates(int n, const std::array<float, 9>& rotation, int row0, int rows, cv::Mat* map_x,
                                     cv::Mat* map_y) const {
  map_x->create(rows, g_.width, CV_32FC1);
  map_y->create(rows, g_.width, CV_32FC1);
  for (int r = 0; r < rows; ++r)
    cube_coordinates(rotation.data(), ray_x_.data(), ray_y_[size_t(row0 + r)], ray_x_.size(), 0.5f * n, float(n + 2),
                     map_x->ptr<float>(r), map_y->ptr<float>(r));
}

void ViewRenderer::remap_atlas(const cv::Mat& atlas, const cv::Mat& map_x, const cv::Mat& map_y, cv::Mat view_rows) {
  // The band's source lines are prefetched first (the top and bottom texel of every 4th pixel):
  // cv::remap then finds them arriving instead of missing them one at a time, the atlas (19 MB
  // at 1024² faces) being out of cache and a view's walk across it not one the hardware
  // prefetcher follows. The medians of alternating runs rose 22-30% with it; the pixels are the same.
  const size_t step = atlas.step[0];
  for (int r = 0; r < map_x.rows; ++r) {
    const float *mx = map_x.ptr<float>(r), *my = map_y.ptr<float>(r);
    for (int k = 0; k < map_x.cols; k += 4) {
      const uint8_t* texel = atlas.ptr<uint8_t>(clamped_texel(my[k], atlas.rows - 2)) + 3 * clamped_texel(mx[k], atlas.cols - 1);
      __builtin_prefetch(texel);
      __builtin_prefetch(texel + step);
    }
  }
  cv::remap(atlas, view_rows, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
}

cv::Mat ViewRenderer::render(const cv::Mat& atlas, int n, const std::array<double, 16>& pose, double heading,
                             double elevation) const {
  // Each pixel depends only on its own coordinates, so rendering by bands gives the pixels of
  // one whole-view remap.
  const std::array<float, 9> rotation = cube_rotation(pose, heading, elevation);
  cv::Mat view(g_.height, g_.width, CV_8UC3), map_x, map_y;
  for (int r0 = 0; r0 < g_.height; r0 += kBandRows) {
    const int rows = std::min(kBandRows, g_.height - r0);
    remap_coordinates(n, rotation, r0, rows, &map_x, &map_y);
    remap_atlas(atlas, map_x, map_y, view.rowRange(r0, r0 + rows));
  }
  return view;
}

std::vector<cv::Mat> ViewRenderer::render_views(const Skybox& sky, const std::array<double, 16>& pose,
                                                int threads) const {
  const cv::Mat atlas = make_atlas(sky, threads);
  const int n = sky.faces[0].rows;
  std::vector<cv::Mat> views(kNumViews);
  parallel_for(kNumViews, threads, [&](size_t ix) {
    views[ix] = render(atlas, n, pose, view_heading(int(ix)), view_elevation(int(ix)));
  });
  return views;
}

cv::Mat contact_sheet(const std::vector<cv::Mat>& views, int cell_width) {
  if (views.size() != size_t(kNumViews) || views[0].empty()) throw InputError("", "views", "a contact sheet needs the 36 views");
  const int cw = std::max(16, cell_width), ch = std::max(12, cw * views[0].rows / views[0].cols), pad = 2;
  cv::Mat sheet(3 * (ch + pad) + pad, 12 * (cw + pad) + pad, CV_8UC3, cv::Scalar::all(32));
  for (int ix = 0; ix < kNumViews; ++ix) {
    const int col = ix % 12, row = 2 - ix / 12;  // elevation +30° on the top row
    cv::Mat cell = sheet(cv::Rect(pad + col * (cw + pad), pad + row * (ch + pad), cw, ch));
    cv::resize(views[ix], cell, cell.size(), 0, 0, cv::INTER_AREA);
    const std::string label = std::to_string(ix);
    cv::putText(cell, label, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(0), 3);
    cv::putText(cell, label, {4, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar::all(255), 1);
  }
  return sheet;
}

}  // namespace navforge
