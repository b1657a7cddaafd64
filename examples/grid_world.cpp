// make-grid-world: small house graphs on a regular grid, written as Matterport connectivity
// files. Their geodesics are known in closed form (spacing * Manhattan distance on a full
// 4-neighbour grid), which makes them a check on the sampler, and they give `make demo`
// something to run on before the rendered synthetic world (issue 6) exists.
//
// With --skyboxes, every viewpoint also gets a Matterport skybox of its house seen as one box
// room (floor checkerboard, ceiling, four walls of the house's colours with stripes), painted
// by casting each face texel's ray against the box: views are consistent with the geometry, so
// features differ by position and direction the way real ones do. The walls' colour names go
// to <output>/rooms.json, from which make-grid-instructions writes instructions.
#include <cmath>
#include <cstdio>
#include <filesystem>

#include <opencv2/imgcodecs.hpp>

#include "navforge/common/tool.h"
#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"
#include "navforge/views/skybox.h"

using namespace navforge;

namespace {
// Wall colours come from a named palette so that instructions can name them (make-grid-instructions).
struct NamedColour {
  const char* name;
  cv::Vec3b bgr;
};
const NamedColour kPalette[] = {{"red", {40, 40, 200}},     {"green", {60, 160, 60}},  {"blue", {200, 90, 40}},
                                {"yellow", {40, 210, 230}}, {"orange", {30, 130, 240}}, {"purple", {150, 50, 130}},
                                {"pink", {180, 120, 240}},  {"teal", {150, 150, 30}},   {"grey", {140, 140, 140}},
                                {"brown", {40, 80, 130}}};

struct Room {
  double x0, x1, y0, y1, ceiling = 2.7;
  cv::Vec3b walls[4];  // colours of the walls at x0, x1, y0, y1
};

// The colour seen from `p` along world direction w inside the box room.
cv::Vec3b room_colour(const Room& room, const double* p, const double* w) {
  double t = 1e30;
  int hit = -1;  // 0..3 walls, 4 floor, 5 ceiling
  auto consider = [&](double dist, double dir, int which) {
    if (dir == 0) return;
    const double tt = dist / dir;
    if (tt > 0 && tt < t) { t = tt; hit = which; }
  };
  consider(room.x0 - p[0], w[0], 0);
  consider(room.x1 - p[0], w[0], 1);
  consider(room.y0 - p[1], w[1], 2);
  consider(room.y1 - p[1], w[1], 3);
  consider(0 - p[2], w[2], 4);
  consider(room.ceiling - p[2], w[2], 5);
  const double q[3] = {p[0] + t * w[0], p[1] + t * w[1], p[2] + t * w[2]};
  if (hit == 4) {  // 1 m checkerboard
    const bool dark = (int(std::floor(q[0])) + int(std::floor(q[1]))) & 1;
    return dark ? cv::Vec3b(40, 60, 90) : cv::Vec3b(120, 160, 200);
  }
  if (hit == 5) return cv::Vec3b(225, 225, 230);
  const double along = hit < 2 ? q[1] : q[0];
  double shade = (std::fmod(std::abs(along), 0.5) < 0.1) ? 0.55 : 1.0;  // stripes every 0.5 m
  if (std::abs(q[2] - 1.0) < 0.05) shade = 0.3;                          // a dado rail at 1 m
  const cv::Vec3b c = room.walls[hit];
  return cv::Vec3b(uint8_t(c[0] * shade), uint8_t(c[1] * shade), uint8_t(c[2] * shade));
}

// The six faces of viewpoint v's skybox; the world direction of a cube direction u is −R·u
// (docs/featurize.md's mapping inverted), so the skybox follows whatever pose the viewpoint has.
Skybox paint_skybox(const Room& room, const Viewpoint& v, int n) {
  Skybox sky;
  const CameraPose camera = CameraPose::from_matrix(v.pose);
  for (int f = 0; f < 6; ++f) {
    sky.faces[f] = cv::Mat(n, n, CV_8UC3);
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const Vec3 w = camera.cube_to_world(cube_direction(f, (x + 0.5) / n, (y + 0.5) / n));
        sky.faces[f].at<cv::Vec3b>(y, x) = room_colour(room, camera.position.data(), w.data());
      }
  }
  return sky;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Write grid-shaped house graphs in the Matterport connectivity format.", "make-grid-world"};
  std::string out;
  int houses = 3, min_side = 4, max_side = 8;
  double spacing = 2.0, exclude_fraction = 0.0;
  uint64_t seed = 0;
  int face_size = 0, threads = 1;
  std::string layout = "strip";
  app.add_option("-o,--output", out, "output folder")->required();
  app.add_option("--skyboxes", face_size, "also paint skyboxes with faces of this size into <output>/images")
      ->capture_default_str();
  app.add_option("--skybox-layout", layout, "strip (<pano>_skybox_small.jpg) or faces (<pano>_skybox<i>_sami.jpg)")
      ->capture_default_str();
  app.add_option("--threads", threads, "threads for painting")->capture_default_str();
  app.add_option("--houses", houses, "number of houses")->capture_default_str();
  app.add_option("--min-side", min_side, "fewest grid rows/columns")->capture_default_str();
  app.add_option("--max-side", max_side, "most grid rows/columns")->capture_default_str();
  app.add_option("--spacing", spacing, "metres between neighbouring viewpoints")->capture_default_str();
  app.add_option("--exclude-fraction", exclude_fraction, "fraction of viewpoints marked not included")
      ->capture_default_str();
  app.add_option("--seed", seed, "random seed")->capture_default_str();
  return tool_main(app, argc, argv, [&] {
    if (houses < 1 || min_side < 1 || max_side < min_side || !(spacing > 0))
      throw InputError("", "options", "need --houses >= 1, 1 <= --min-side <= --max-side, --spacing > 0");
    if (face_size < 0 || (face_size > 0 && face_size < 2)) throw InputError("", "--skyboxes", "a face is at least 2 texels");
    if (layout != "strip" && layout != "faces") throw InputError("", "--skybox-layout", "'" + layout + "' is unknown");
    std::filesystem::create_directories(out);
    std::string scans;
    nlohmann::ordered_json rooms = nlohmann::ordered_json::object();  // per house: its box and wall colours
    for (int h = 0; h < houses; ++h) {
      Rng rng(hash_combine(seed, uint64_t(h)));
      int rows = min_side + int(rng.below(uint64_t(max_side - min_side + 1)));
      int cols = min_side + int(rng.below(uint64_t(max_side - min_side + 1)));
      char name[32];
      std::snprintf(name, sizeof name, "grid%03d", h);
      Connectivity c;
      c.scan = name;
      const size_t n = size_t(rows * cols);
      for (int r = 0; r < rows; ++r)
        for (int k = 0; k < cols; ++k) {
          Viewpoint v;
          char id[64];
          std::snprintf(id, sizeof id, "%s_r%02d_c%02d", name, r, k);
          v.image_id = id;
          // A Matterport-like pose: a random yaw about world z, composed with the axis change of
          // Matterport's camera frame (y up) so that skybox face 0 looks up, as in real scans.
          v.pose = CameraPose::upright(Vec3(k * spacing, r * spacing, 1.5), 2 * kPi * rng.uniform()).matrix();
          v.included = rng.uniform() >= exclude_fraction;
          v.height = 1.5;
          v.visible.assign(n, false);
          v.unobstructed.assign(n, false);
          auto link = [&](int r2, int k2) {
            if (r2 < 0 || r2 >= rows || k2 < 0 || k2 >= cols) return;
            v.unobstructed[size_t(r2 * cols + k2)] = v.visible[size_t(r2 * cols + k2)] = true;
          };
          link(r - 1, k); link(r + 1, k); link(r, k - 1); link(r, k + 1);
          c.viewpoints.push_back(v);
        }
      write_connectivity(connectivity_file(out, name), c);
      if (face_size > 0) {
        Room room{-0.8, (cols - 1) * spacing + 0.8, -0.8, (rows - 1) * spacing + 0.8, 2.7, {}};
        // Four different palette colours, for the walls at x0 (west), x1 (east), y0 (south), y1 (north).
        std::vector<int> pick(std::size(kPalette));
        for (size_t i = 0; i < pick.size(); ++i) pick[i] = int(i);
        for (size_t i = pick.size(); i > 1; --i) std::swap(pick[i - 1], pick[rng.below(i)]);
        nlohmann::ordered_json walls = nlohmann::ordered_json::object();
        const char* sides[4] = {"west", "east", "south", "north"};
        for (int w = 0; w < 4; ++w) {
          room.walls[w] = kPalette[pick[size_t(w)]].bgr;
          walls[sides[w]] = kPalette[pick[size_t(w)]].name;
        }
        rooms[name] = {{"box", {room.x0, room.x1, room.y0, room.y1}}, {"walls", walls}};
        const std::string dir = skybox_dir(out + "/images", name);
        std::filesystem::create_directories(dir);
        parallel_for(c.viewpoints.size(), threads, [&](size_t i) {
          write_skybox(dir, c.viewpoints[i].image_id, paint_skybox(room, c.viewpoints[i], face_size),
                       layout == "strip" ? SkyboxLayout::kStrip : SkyboxLayout::kFaces);
        });
      }
      scans += std::string(name) + "\n";
    }
    write_file_atomic(out + "/scans.txt", scans);
    if (face_size > 0) write_file_atomic(out + "/rooms.json", rooms.dump(1) + "\n");
    std::fprintf(stderr, "make-grid-world: %d houses in %s\n", houses, out.c_str());
  });
}
