// Skybox → 36 views. The predictions here come from an independent derivation: a camera basis
// (forward, right, up) built from heading and elevation in the world frame, and the world → cube
// map v = −R_poseᵀ·w, with a per-face table of the OpenGL cube-map axes. The renderer instead
// composes docs/featurize.md's matrices Rx(−π/2 + e)·Rz(π + h)·R_pose and does its own face rule.
#include <cmath>
#include <filesystem>
#include <set>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "navforge/formats/error.h"
#include "navforge/views/skybox.h"

#include "test_util.h"

namespace navforge {
namespace {

// The pose of a real Matterport viewpoint (17DRP5sb8fy's first), and the identity.
const std::array<double, 16> kMatterportPose = {-0.934268, -0.00147015, -0.35657, -5.48891, 0.356526, -0.0200643,
                                                -0.93407,  1.4484,      -0.00578122, -0.999798, 0.0192692, 1.53509,
                                                0,         0,           0,          1};
const std::array<double, 16> kIdentityPose = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

struct Prediction {
  int face;
  double x, y;  // texel coordinates: column, row (texel centres at integers)
};

// Per Matterport face: its outward normal and the cube directions of increasing s and t.
struct FaceAxes {
  double n[3], s[3], t[3];
};
const FaceAxes kFaces[6] = {
    {{0, 1, 0}, {1, 0, 0}, {0, 0, 1}},    // 0 = +y: s = x, t = z
    {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}},   // 1 = +z: s = x, t = −y
    {{1, 0, 0}, {0, 0, -1}, {0, -1, 0}},  // 2 = +x: s = −z, t = −y
    {{0, 0, -1}, {-1, 0, 0}, {0, -1, 0}}, // 3 = −z: s = −x, t = −y
    {{-1, 0, 0}, {0, 0, 1}, {0, -1, 0}},  // 4 = −x: s = z, t = −y
    {{0, -1, 0}, {1, 0, 0}, {0, 0, -1}},  // 5 = −y: s = x, t = −z
};
double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// World direction of pixel (c, r) of a view; row 0 at the top looks upward.
void world_ray(const ViewGeometry& g, double heading, double elevation, int c, int r, double* w) {
  const double tv = std::tan(g.vfov_deg * M_PI / 360), th = tv * g.width / g.height;
  const double sh = std::sin(heading), ch = std::cos(heading), se = std::sin(elevation), ce = std::cos(elevation);
  const double fwd[3] = {sh * ce, ch * ce, se}, right[3] = {ch, -sh, 0}, up[3] = {-se * sh, -se * ch, ce};
  const double px = (2 * (c + 0.5) / g.width - 1) * th, py = (2 * (r + 0.5) / g.height - 1) * tv;
  for (int i = 0; i < 3; ++i) w[i] = fwd[i] + px * right[i] - py * up[i];
}

void cube_dir(const std::array<double, 16>& pose, const double* w, double* v) {
  for (int j = 0; j < 3; ++j) v[j] = -(pose[j] * w[0] + pose[4 + j] * w[1] + pose[8 + j] * w[2]);
}

Prediction predict(const double* v, int n) {
  int best = 0;
  for (int f = 1; f < 6; ++f)
    if (dot(v, kFaces[f].n) > dot(v, kFaces[best].n)) best = f;
  const double ma = dot(v, kFaces[best].n);
  const double s = 0.5 * (dot(v, kFaces[best].s) / ma + 1), t = 0.5 * (dot(v, kFaces[best].t) / ma + 1);
  return {best, s * n - 0.5, t * n - 0.5};
}

// Faces whose colour says where a texel is: B = 40·face + 20, G = 2·column + 20, R = 2·row + 20.
Skybox coded_skybox(int n) {
  Skybox sky;
  for (int f = 0; f < 6; ++f) {
    sky.faces[f] = cv::Mat(n, n, CV_8UC3);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) sky.faces[f].at<cv::Vec3b>(y, x) = cv::Vec3b(40 * f + 20, 2 * x + 20, 2 * y + 20);
  }
  return sky;
}

// Faces coloured by a smooth function of direction: channel k = 128 + 120·(unit direction)_k.
cv::Vec3d smooth_colour(const double* v) {
  const double len = std::sqrt(dot(v, v));
  return {128 + 120 * v[0] / len, 128 + 120 * v[1] / len, 128 + 120 * v[2] / len};
}
Skybox smooth_skybox(int n) {
  Skybox sky;
  for (int f = 0; f < 6; ++f) {
    sky.faces[f] = cv::Mat(n, n, CV_8UC3);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const double sc = 2 * (x + 0.5) / n - 1, tc = 2 * (y + 0.5) / n - 1;
        double v[3];
        for (int i = 0; i < 3; ++i) v[i] = kFaces[f].n[i] + sc * kFaces[f].s[i] + tc * kFaces[f].t[i];
        cv::Vec3d col = smooth_colour(v);
        sky.faces[f].at<cv::Vec3b>(y, x) = cv::Vec3b(cv::saturate_cast<uint8_t>(col[0]),
                                                     cv::saturate_cast<uint8_t>(col[1]),
                                                     cv::saturate_cast<uint8_t>(col[2]));
      }
  }
  return sky;
}

TEST(Skybox, CubeLookupFollowsTheOpenGLRule) {
  const double dirs[][3] = {{1, 0.2, -0.3}, {-1, 0.4, 0.1}, {0.3, 1, -0.2}, {0.1, -1, 0.5}, {-0.2, 0.3, 1}, {0.4, 0.1, -1}};
  for (auto& d : dirs) {
    CubeHit h = cube_lookup(d[0], d[1], d[2]);
    Prediction p = predict(d, 1000);
    EXPECT_EQ(h.face, p.face);
    EXPECT_NEAR(h.s * 1000 - 0.5, p.x, 1e-9);
    EXPECT_NEAR(h.t * 1000 - 0.5, p.y, 1e-9);
  }
}

TEST(Skybox, ViewCentresAndOffCentreRaysHitThePredictedTexel) {
  const int n = 100;
  const Skybox sky = coded_skybox(n);
  const ViewGeometry g{64, 48, 60};
  const ViewRenderer renderer(g);
  int checked = 0;
  for (const auto* pose : {&kMatterportPose, &kIdentityPose}) {
    const std::vector<cv::Mat> views = renderer.render_views(sky, *pose, 2);
    ASSERT_EQ(views.size(), 36u);
    for (int ix = 0; ix < 36; ++ix) {
      ASSERT_EQ(views[ix].cols, 64);
      ASSERT_EQ(views[ix].rows, 48);
      const double h = (ix % 12) * M_PI / 6, e = (ix / 12 - 1) * M_PI / 6;
      const int pixels[][2] = {{32, 24}, {31, 23}, {3, 4}, {60, 5}, {7, 44}, {58, 41}, {20, 30}};
      for (auto& px : pixels) {
        double w[3], v[3];
        world_ray(g, h, e, px[0], px[1], w);
        cube_dir(*pose, w, v);
        const Prediction p = predict(v, n);
        if (p.x < 1.5 || p.y < 1.5 || p.x > n - 2.5 || p.y > n - 2.5) continue;  // blends two faces
        const cv::Vec3b c = views[ix].at<cv::Vec3b>(px[1], px[0]);
        EXPECT_EQ(std::lround((c[0] - 20) / 40.0), p.face) << "view " << ix << " pixel " << px[0] << "," << px[1];
        EXPECT_NEAR((c[1] - 20) / 2.0, p.x, 0.35) << "view " << ix << " pixel " << px[0] << "," << px[1];
        EXPECT_NEAR((c[2] - 20) / 2.0, p.y, 0.35) << "view " << ix << " pixel " << px[0] << "," << px[1];
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 400);
}

TEST(Skybox, MatterportPoseLooksUpAtFaceZeroAndDownAtFaceFive) {
  const Skybox sky = coded_skybox(100);
  const ViewRenderer renderer({64, 48, 60});
  const cv::Mat atlas = ViewRenderer::make_atlas(sky);
  auto centre_face = [&](double e, double h) {
    cv::Mat v = renderer.render(atlas, 100, kMatterportPose, h, e);
    return std::lround((v.at<cv::Vec3b>(24, 32)[0] - 20) / 40.0);
  };
  EXPECT_EQ(centre_face(M_PI / 2 - 0.01, 0), 0);
  EXPECT_EQ(centre_face(-M_PI / 2 + 0.01, 0), 5);
  // Level views go round faces 1..4; the pose's camera axis (−z column, heading ≈ 20.9°) is face 1's centre.
  std::set<long> level;
  for (int k = 0; k < 12; ++k) level.insert(centre_face(0, k * M_PI / 6));
  EXPECT_EQ(level, (std::set<long>{1, 2, 3, 4}));
  const double cam_heading = std::atan2(-kMatterportPose[2], -kMatterportPose[6]);
  cv::Mat v = renderer.render(atlas, 100, kMatterportPose, cam_heading, 0);
  const cv::Vec3b c = v.at<cv::Vec3b>(23, 31);
  EXPECT_EQ(std::lround((c[0] - 20) / 40.0), 1);
  EXPECT_NEAR((c[1] - 20) / 2.0, 49.5, 2.0);
  EXPECT_NEAR((c[2] - 20) / 2.0, 49.5, 2.0);
}

TEST(Skybox, ViewsAreContinuousAcrossFaceSeams) {
  // Big texels (n = 16) make a seam error visible: without the atlas border a pixel beside an
  // edge is clamped to the edge texel and lands 3.7 levels off (measured); with it, ~1.2 at worst.
  const int n = 16;
  const Skybox sky = smooth_skybox(n);
  const ViewGeometry g{96, 72, 60};
  const ViewRenderer renderer(g);
  double worst = 0, worst_near_seam = 0;
  int near_seam = 0;
  for (const auto* pose : {&kMatterportPose, &kIdentityPose}) {
    const std::vector<cv::Mat> views = renderer.render_views(sky, *pose, 2);
    for (int ix = 0; ix < 36; ++ix) {
      const double h = (ix % 12) * M_PI / 6, e = (ix / 12 - 1) * M_PI / 6;
      for (int r = 0; r < g.height; ++r)
        for (int c = 0; c < g.width; ++c) {
          double w[3], v[3];
          world_ray(g, h, e, c, r, w);
          cube_dir(*pose, w, v);
          const cv::Vec3d want = smooth_colour(v);
          const cv::Vec3b got = views[ix].at<cv::Vec3b>(r, c);
          double err = 0;
          for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(got[k] - want[k]));
          worst = std::max(worst, err);
          const Prediction p = predict(v, n);
          if (p.x < 0 || p.y < 0 || p.x > n - 1 || p.y > n - 1) {  // between the last texel centre and the edge
            ++near_seam;
            worst_near_seam = std::max(worst_near_seam, err);
          }
        }
    }
  }
  EXPECT_GT(near_seam, 1000);
  std::printf("worst %.3f near seam %.3f (%d pixels)\n", worst, worst_near_seam, near_seam);
  EXPECT_LT(worst, 1.75);
  EXPECT_LT(worst_near_seam, 1.75);
}

TEST(Skybox, RenderingByBandsGivesTheWholeViewRemap) {
  // render() works in bands of rows (kBandRows); here one cv::remap over a whole view's
  // coordinates, on OpenCV's own threads, must give the same bytes, with a height (75) that
  // leaves a short last band.
  const Skybox sky = coded_skybox(100);
  const ViewRenderer renderer({100, 75, 60});
  const cv::Mat atlas = ViewRenderer::make_atlas(sky, 3);
  for (int ix : {0, 5, 14, 29, 35}) {
    const std::array<float, 9> rotation = ViewRenderer::cube_rotation(kMatterportPose, view_heading(ix), view_elevation(ix));
    cv::Mat map_x, map_y, whole;
    renderer.remap_coordinates(100, rotation, 0, 75, &map_x, &map_y);
    cv::remap(atlas, whole, map_x, map_y, cv::INTER_LINEAR, cv::BORDER_REPLICATE);
    const cv::Mat banded = renderer.render(atlas, 100, kMatterportPose, view_heading(ix), view_elevation(ix));
    ASSERT_EQ(banded.size(), whole.size());
    EXPECT_EQ(cv::norm(banded, whole, cv::NORM_INF), 0) << "view " << ix;
  }
}

TEST(Skybox, BothFileLayoutsLoadTheSameFaces) {
  test::TempDir dir;
  const Skybox sky = smooth_skybox(64);
  for (int i = 0; i < 6; ++i)
    ASSERT_TRUE(cv::imwrite(dir.file("p1_skybox" + std::to_string(i) + "_sami.jpg"), sky.faces[i],
                            {cv::IMWRITE_JPEG_QUALITY, 100}));
  ASSERT_TRUE(cv::imwrite(dir.file("p2_skybox_small.jpg"), skybox_strip(sky), {cv::IMWRITE_JPEG_QUALITY, 100}));
  EXPECT_EQ(skybox_files(dir.path().string(), "p1", SkyboxLayout::kAuto).size(), 6u);
  EXPECT_EQ(skybox_files(dir.path().string(), "p2", SkyboxLayout::kAuto).size(), 1u);
  const Skybox a = load_skybox(dir.path().string(), "p1", SkyboxLayout::kAuto);
  const Skybox b = load_skybox(dir.path().string(), "p2", SkyboxLayout::kStrip);
  for (int i = 0; i < 6; ++i) {
    ASSERT_EQ(a.faces[i].size(), cv::Size(64, 64));
    ASSERT_EQ(b.faces[i].size(), cv::Size(64, 64));
    EXPECT_LT(cv::norm(a.faces[i], sky.faces[i], cv::NORM_L1) / (64 * 64 * 3), 1.5) << "face " << i;
    EXPECT_LT(cv::norm(b.faces[i], sky.faces[i], cv::NORM_L1) / (64 * 64 * 3), 1.5) << "face " << i;
  }
}

TEST(Skybox, MissingCorruptAndMisshapenImagesAreNamed) {
  test::TempDir dir;
  const std::string d = dir.path().string();
  try {
    load_skybox(d, "nope", SkyboxLayout::kAuto);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("nope_skybox0_sami.jpg"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
  test::write_text(dir.file("bad_skybox_small.jpg"), "not a jpeg at all");
  try {
    load_skybox(d, "bad", SkyboxLayout::kAuto);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad_skybox_small.jpg"), std::string::npos) << e.what();
  }
  cv::imwrite(dir.file("wide_skybox_small.jpg"), cv::Mat(10, 50, CV_8UC3, cv::Scalar::all(9)));
  EXPECT_THROW(load_skybox(d, "wide", SkyboxLayout::kStrip), InputError);
}

TEST(Skybox, ContactSheetPutsTheUpwardViewsOnTop) {
  std::vector<cv::Mat> views;
  for (int ix = 0; ix < 36; ++ix) views.emplace_back(48, 64, CV_8UC3, cv::Scalar(ix * 7, 0, 0));
  const cv::Mat sheet = contact_sheet(views, 64);
  EXPECT_EQ(sheet.cols, 12 * 66 + 2);
  EXPECT_EQ(sheet.rows, 3 * 50 + 2);
  // bottom-right corner of the top-left cell (away from the label) is view 24's colour
  EXPECT_EQ(sheet.at<cv::Vec3b>(2 + 45, 2 + 60)[0], 24 * 7);
  EXPECT_EQ(sheet.at<cv::Vec3b>(2 + 2 * 50 + 45, 2 + 60)[0], 0);
}

}  // namespace
}  // namespace navforge
