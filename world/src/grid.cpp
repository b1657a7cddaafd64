#include "navforge/world/grid.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>

#include <opencv2/imgcodecs.hpp>

#include "navforge/formats/atomic_file.h"
#include "navforge/formats/connectivity.h"
#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/parallel.h"
#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"
#include "navforge/sampler/house_graph.h"
#include "navforge/views/skybox.h"
#include "navforge/world/instructions.h"
#include "text_internal.h"

namespace navforge {

// ---- the world -------------------------------------------------------------------------------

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

struct BoxRoom {
  double x0, x1, y0, y1, ceiling = 2.7;
  cv::Vec3b walls[4];  // colours of the walls at x0, x1, y0, y1
};

// The colour seen from `p` along world direction w inside the box room.
cv::Vec3b room_colour(const BoxRoom& room, const double* p, const double* w) {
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
Skybox paint_skybox(const BoxRoom& room, const Viewpoint& v, int n) {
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

void write_grid_world(const std::string& out, const GridWorldOptions& o) {
  require_positive("houses", o.houses);
  require_positive("min_side", o.min_side);
  require_positive("spacing", o.spacing);
  if (o.max_side < o.min_side) throw OptionError("max_side", "is below the minimum side");
  if (o.face_size < 0 || (o.face_size > 0 && o.face_size < 2)) throw OptionError("face_size", "a face is at least 2 texels");
  if (o.layout != "strip" && o.layout != "faces") throw OptionError("layout", "'" + o.layout + "' is unknown");
  std::filesystem::create_directories(out);
  std::string scans;
  nlohmann::ordered_json rooms = nlohmann::ordered_json::object();  // per house: its box and wall colours
  for (int h = 0; h < o.houses; ++h) {
    Rng rng(hash_combine(o.seed, uint64_t(h)));
    int rows = o.min_side + int(rng.below(uint64_t(o.max_side - o.min_side + 1)));
    int cols = o.min_side + int(rng.below(uint64_t(o.max_side - o.min_side + 1)));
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
        v.pose = CameraPose::upright(Vec3(k * o.spacing, r * o.spacing, 1.5), 2 * kPi * rng.uniform()).matrix();
        v.included = rng.uniform() >= o.exclude_fraction;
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
    if (o.face_size > 0) {
      BoxRoom room{-0.8, (cols - 1) * o.spacing + 0.8, -0.8, (rows - 1) * o.spacing + 0.8, 2.7, {}};
      // Four different palette colours, for the walls at x0 (west), x1 (east), y0 (south), y1 (north).
      std::vector<int> pick(std::size(kPalette));
      for (size_t i = 0; i < pick.size(); ++i) pick[i] = int(i);
      shuffle(pick, rng);
      nlohmann::ordered_json walls = nlohmann::ordered_json::object();
      const char* sides[4] = {"west", "east", "south", "north"};
      for (int w = 0; w < 4; ++w) {
        room.walls[w] = kPalette[pick[size_t(w)]].bgr;
        walls[sides[w]] = kPalette[pick[size_t(w)]].name;
      }
      rooms[name] = {{"box", {room.x0, room.x1, room.y0, room.y1}}, {"walls", walls}};
      const std::string dir = skybox_dir(out + "/images", name);
      std::filesystem::create_directories(dir);
      parallel_for(c.viewpoints.size(), o.threads, [&](size_t i) {
        write_skybox(dir, c.viewpoints[i].image_id, paint_skybox(room, c.viewpoints[i], o.face_size),
                     o.layout == "strip" ? SkyboxLayout::kStrip : SkyboxLayout::kFaces);
      });
    }
    scans += std::string(name) + "\n";
  }
  write_file_atomic(out + "/scans.txt", scans);
  if (o.face_size > 0) write_file_atomic(out + "/rooms.json", rooms.dump(1) + "\n");
  std::fprintf(stderr, "make-grid-world: %d houses in %s\n", o.houses, out.c_str());
}

// ---- instructions ----------------------------------------------------------------------------

namespace {
struct GridHouse {
  double box[4];          // x0, x1, y0, y1
  std::string walls[4];   // west, east, south, north
};

// The wall a horizontal heading runs toward (0 west, 1 east, 2 south, 3 north).
int wall_ahead(double heading) {
  const double x = std::sin(heading), y = std::cos(heading);
  if (std::abs(x) > std::abs(y)) return x > 0 ? 1 : 0;
  return y > 0 ? 3 : 2;
}

int nearest_wall(const GridHouse& h, const Vec3& p) {
  const double d[4] = {p[0] - h.box[0], h.box[1] - p[0], p[1] - h.box[2], h.box[3] - p[1]};
  int best = 0;
  for (int i = 1; i < 4; ++i)
    if (d[i] < d[best]) best = i;
  return best;
}

using text_detail::capitalise;

// One instruction for a walk; rng picks among phrasings.
std::string instruction(const HouseGraph& g, const GridHouse& house, const std::vector<int>& walk,
                        const std::vector<StepAction>& steps, Rng& rng) {
  auto pick = [&](std::initializer_list<const char*> options) {
    return std::string(*(options.begin() + rng.below(options.size())));
  };
  std::vector<std::string> sentences;
  size_t t = 0;
  while (t + 1 < steps.size()) {
    // A turn (or none), then every following straight step: one sentence.
    const double turn = steps[t].rel_heading * 180 / kPi;
    double metres = 0;
    size_t end = t;
    do {
      metres += walk_length(g, {walk[end], walk[end + 1]});
      ++end;
    } while (end + 1 < steps.size() && std::abs(steps[end].rel_heading) < kPi / 8);
    const double move_heading = heading_between(g.position(walk[t]), g.position(walk[t + 1]));
    const std::string wall = house.walls[wall_ahead(move_heading)] + " wall";
    std::string s;
    if (std::abs(turn) < 25) s = pick({"walk forward", "go straight", "head straight", "continue forward"});
    else if (std::abs(turn) > 135) s = pick({"turn around and walk", "turn around and go"});
    else s = std::string(turn > 0 ? "turn right" : "turn left") + pick({" and walk", " and go", " and head"});
    const int metres_rounded = int(std::lround(metres));
    switch (rng.below(3)) {
      case 0: s += " toward the " + wall; break;
      case 1: s += " " + std::to_string(metres_rounded) + (metres_rounded == 1 ? " meter" : " meters"); break;
      default: s += " " + std::to_string(metres_rounded) + " meters toward the " + wall; break;
    }
    sentences.push_back(capitalise(s) + ".");
    t = end;
  }
  const Vec3& last = g.position(walk.back());
  sentences.push_back(capitalise(pick({"stop", "wait", "stop", "stand"}) +
                                 pick({" near the ", " next to the ", " close to the "}) +
                                 house.walls[nearest_wall(house, last)] + " wall."));
  std::string text;
  for (auto& s : sentences) text += (text.empty() ? "" : " ") + s;
  return text;
}
}  // namespace

void write_grid_instructions(const std::string& world, const std::string& paths_file, const std::string& out,
                             int per_path, uint64_t seed) {
  const std::string rooms_file = world + "/rooms.json";
  const nlohmann::json rooms = parse_json_file(rooms_file);
  std::map<std::string, HouseGraph> graphs;
  const size_t n = write_path_instructions(
      paths_file, out, per_path, seed,
      [&](const std::string& scan) -> const HouseGraph& {
        if (!rooms.contains(scan)) throw InputError(rooms_file, scan, "no such house (paths from another world?)");
        auto it = graphs.find(scan);
        if (it == graphs.end()) it = graphs.emplace(scan, HouseGraph::load(world, scan)).first;
        return it->second;
      },
      [&](const R2RPath& p, const HouseGraph& g, const std::vector<int>& walk, const std::vector<StepAction>& steps,
          Rng& rng) {
        GridHouse house;
        for (int k = 0; k < 4; ++k) house.box[k] = rooms[p.scan]["box"][size_t(k)].get<double>();
        const char* sides[4] = {"west", "east", "south", "north"};
        for (int k = 0; k < 4; ++k) house.walls[k] = rooms[p.scan]["walls"][sides[k]].get<std::string>();
        return instruction(g, house, walk, steps, rng);
      });
  std::fprintf(stderr, "make-grid-instructions: %d instructions for each of %zu paths -> %s\n", per_path, n, out.c_str());
}

}  // namespace navforge
