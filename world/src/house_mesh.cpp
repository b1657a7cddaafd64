// house_mesh: a house's triangles, materials and procedural textures (docs/mesh.md). Every
// texture is 64×64 texels: greyscale patterns tinted by their material's colour (walls, floors,
// rugs; 1 m a repeat on walls and floors, once over a rug), colour images for paintings.
#include <map>

#include "house_internal.h"

namespace navforge {

using namespace house_detail;

namespace house_detail {
const std::vector<std::string> kWallPatterns = {"plaster", "stripes", "dots", "checks", "diamonds", "brick", "panels"};
const std::vector<std::string> kFloorMaterials = {"wood", "parquet", "tiles", "large tiles", "carpet", "stone", "concrete"};
}  // namespace house_detail

namespace {
constexpr int kTexels = 64;

double noise(uint64_t seed, int x, int y) { return unit_double(hash_combine(seed, uint64_t(y) * 131 + uint64_t(x))); }
// Value noise on a coarse lattice of `cell` texels, bilinear, wrapping: smooth blotches.
double smooth_noise(uint64_t seed, int x, int y, int cell) {
  const int n = kTexels / cell;
  const double fx = double(x) / cell, fy = double(y) / cell;
  const int x0 = int(fx), y0 = int(fy);
  const double ax = fx - x0, ay = fy - y0;
  auto at = [&](int i, int j) { return noise(seed, ((i % n) + n) % n, ((j % n) + n) % n); };
  return (1 - ay) * ((1 - ax) * at(x0, y0) + ax * at(x0 + 1, y0)) + ay * ((1 - ax) * at(x0, y0 + 1) + ax * at(x0 + 1, y0 + 1));
}

// The grey level (0..1) of pattern `name` at texel (x, y); y = 0 is the image's top row, s runs with x.
double pattern(const std::string& name, int x, int y) {
  const uint64_t seed = hash_string(name);
  if (name == "plaster") return 0.9 + 0.1 * smooth_noise(seed, x, y, 8);
  if (name == "stripes") return (x / 4) % 2 ? 1.0 : 0.8;
  if (name == "dots") {
    const int dx = x % 16 - 8, dy = y % 16 - 8;
    return dx * dx + dy * dy < 9 ? 0.68 : 1.0;
  }
  if (name == "checks") return ((x / 16 + y / 16) & 1) ? 1.0 : 0.82;
  if (name == "diamonds") return (std::abs((x % 16) - 8) + std::abs((y % 16) - 8)) == 7 ? 0.6 : 0.97;
  if (name == "brick") {
    const int row = y / 8, shift = (row & 1) * 8;
    if (y % 8 == 0 || (x + shift) % 16 == 0) return 0.62;
    return 0.82 + 0.16 * noise(seed, ((x + shift) / 16) % 4, row);
  }
  if (name == "panels") return x % 16 == 0 ? 0.55 : 0.85 + 0.1 * std::sin(x * 0.9 + 3 * smooth_noise(seed, x, y, 16));
  if (name == "wood") {
    const int plank = y / 8, joint = int(noise(seed, 0, plank) * 64);
    if (y % 8 == 0 || x == joint) return 0.5;
    return (0.8 + 0.2 * noise(seed, 1, plank)) * (0.9 + 0.1 * std::sin(x * 0.5 + 4 * smooth_noise(seed, x, y, 8)));
  }
  if (name == "parquet") {  // blocks of 4 slats, turned by 90° in a checkerboard
    const bool turned = ((x / 16 + y / 16) & 1) != 0;
    const int across = turned ? x % 16 : y % 16;
    if (across % 4 == 0 || (turned ? y : x) % 16 == 0) return 0.5;
    return 0.78 + 0.18 * noise(seed, x / 16 * 4 + across / 4, y / 16);
  }
  if (name == "tiles") return (x % 32 < 2 || y % 32 < 2) ? 0.55 : (((x / 32 + y / 32) & 1) ? 1.0 : 0.9);
  if (name == "large tiles") return (x < 2 || y < 2) ? 0.5 : 0.85 + 0.12 * smooth_noise(seed, x, y, 8);
  if (name == "carpet") return 0.82 + 0.18 * noise(seed, x, y);
  if (name == "stone") {  // flagstones of three sizes with dark joints
    const int row = y / 21, shift = row * 13;
    if (y % 21 == 0 || (x + shift) % 24 == 0) return 0.45;
    return 0.7 + 0.25 * noise(seed, ((x + shift) / 24) % 3, row) + 0.05 * smooth_noise(seed, x, y, 4);
  }
  if (name == "concrete") return 0.78 + 0.08 * smooth_noise(seed, x, y, 16) + (noise(seed, x, y) > 0.97 ? -0.2 : 0.0);
  if (name == "rug border") {
    const int e = std::min({x, y, 63 - x, 63 - y});
    return e < 3 ? 0.45 : e < 8 ? 1.0 : e < 10 ? 0.5 : 0.75 + 0.1 * ((x / 6 + y / 6) & 1);
  }
  if (name == "rug stripes") return (y / 6) % 3 == 0 ? 0.5 : (y / 6) % 3 == 1 ? 1.0 : 0.78;
  if (name == "rug checks") return ((x / 8 + y / 8) & 1) ? 1.0 : 0.55;
  return 1.0;
}

// A painting: a few rectangles and discs of colours drawn from its name, on a ground.
cv::Mat painting(const std::string& name) {
  Rng rng(hash_string(name));
  auto colour = [&] { return cv::Vec3b(uint8_t(40 + rng.below(200)), uint8_t(40 + rng.below(200)), uint8_t(40 + rng.below(200))); };
  cv::Mat t(kTexels, kTexels, CV_8UC3, colour());
  const int shapes = 3 + int(rng.below(4));
  for (int k = 0; k < shapes; ++k) {
    const cv::Vec3b c = colour();
    const int x0 = int(rng.below(48)), y0 = int(rng.below(48)), sx = 8 + int(rng.below(24)), sy = 8 + int(rng.below(24));
    const bool disc = rng.uniform() < 0.4;
    for (int y = y0; y < std::min(kTexels, y0 + sy); ++y)
      for (int x = x0; x < std::min(kTexels, x0 + sx); ++x) {
        const double u = (x - x0 - sx / 2.0) / (sx / 2.0), v = (y - y0 - sy / 2.0) / (sy / 2.0);
        if (!disc || u * u + v * v <= 1) t.at<cv::Vec3b>(y, x) = c;
      }
  }
  return t;
}

cv::Mat texture(const std::string& name) {
  if (name.rfind("art", 0) == 0) return painting(name);
  cv::Mat t(kTexels, kTexels, CV_8UC3);
  for (int y = 0; y < kTexels; ++y)
    for (int x = 0; x < kTexels; ++x) {
      const uint8_t c = uint8_t(std::lround(255 * std::clamp(pattern(name, x, y), 0.0, 1.0)));
      t.at<cv::Vec3b>(y, x) = {c, c, c};
    }
  return t;
}

std::string slug(std::string s) {
  std::replace(s.begin(), s.end(), ' ', '_');
  return s;
}

class MeshBuilder {
 public:
  explicit MeshBuilder(const House& h) : h_(h) {}

  int material(const std::string& name, std::array<float, 3> rgb, const std::string& tex = "") {
    m_.materials.push_back({name, rgb, tex.empty() ? -1 : texture_index(tex)});
    return int(m_.materials.size() - 1);
  }
  TriangleMesh& mesh() { return m_; }

  // A rectangle's floor (facing up) or ceiling (facing down) at height z, less the holes.
  void slab_face(const Rect& r, double z, bool up, int mat, const std::vector<Rect>& holes) {
    std::vector<Rect> pieces = {r};
    for (const Rect& hole : holes) {
      std::vector<Rect> next;
      for (const Rect& p : pieces) {
        if (!p.overlaps(hole)) {
          next.push_back(p);
          continue;
        }
        const Rect c{std::max(p.x0, hole.x0), std::min(p.x1, hole.x1), std::max(p.y0, hole.y0), std::min(p.y1, hole.y1)};
        if (c.y0 > p.y0) next.push_back({p.x0, p.x1, p.y0, c.y0});
        if (c.y1 < p.y1) next.push_back({p.x0, p.x1, c.y1, p.y1});
        if (c.x0 > p.x0) next.push_back({p.x0, c.x0, c.y0, c.y1});
        if (c.x1 < p.x1) next.push_back({c.x1, p.x1, c.y0, c.y1});
      }
      pieces = next;
    }
    const float zf = float(z);
    for (const Rect& p : pieces) {
      const float x0 = float(p.x0), x1 = float(p.x1), y0 = float(p.y0), y1 = float(p.y1);
      if (up) m_.add_quad({{{x0, y0, zf}, {x1, y0, zf}, {x1, y1, zf}, {x0, y1, zf}}}, mat, {{{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}}});
      else m_.add_quad({{{x0, y0, zf}, {x0, y1, zf}, {x1, y1, zf}, {x1, y0, zf}}}, mat, {{{x0, y0}, {x0, y1}, {x1, y1}, {x1, y0}}});
    }
  }

 private:
  int texture_index(const std::string& name) {
    if (auto it = textures_.find(name); it != textures_.end()) return it->second;
    m_.textures.push_back(texture(name));
    m_.texture_files.push_back("tex_" + slug(name) + ".png");
    return textures_[name] = int(m_.textures.size() - 1);
  }
  const House& h_;
  TriangleMesh m_;
  std::map<std::string, int> textures_;
};


// One wall: solid pieces between its openings, pieces under windows and over openings and
// windows, cut where the room on either side changes so each face has one room's material; with
// frames round doorways and windows.
void add_wall(MeshBuilder& b, const House& h, const HouseWall& w, const std::vector<int>& wall_mat, int exterior, int door_frame,
              int window_frame) {
  TriangleMesh& m = b.mesh();
  const bool ax = along_x(w);
  const double len = ax ? w.to[0] - w.from[0] : w.to[1] - w.from[1];
  const double t = h.wall_thickness / 2, probe = t + 0.05, z0 = h.floor_z(w.floor);
  const double top = w.exterior ? h.storey() : h.ceiling;  // outside walls also cover the slab's edge
  const BoxUv uv{BoxUv::Mode::kWorld, 1.0};
  auto side_material = [&](double along, double sign) {
    const double x = ax ? w.from[0] + along : w.from[0] + sign * probe;
    const double y = ax ? w.from[1] + sign * probe : w.from[1] + along;
    const int r = h.room_at(x, y, z0 + 1);
    return r < 0 ? exterior : wall_mat[size_t(r)];
  };
  auto piece = [&](double a, double c, double za, double zb, bool start_face, bool end_face) {
    const double mid = std::clamp((a + c) / 2, 0.0, len);
    const int plus = side_material(mid, +1), minus = side_material(mid, -1);
    const int end = plus != exterior ? plus : minus;
    const int below = za > 0 ? end : -1, above = zb < top - 1e-9 ? end : -1;
    if (ax)
      m.add_box(w.from[0] + a, w.from[0] + c, w.from[1] - t, w.from[1] + t, z0 + za, z0 + zb,
                {end_face ? end : -1, start_face ? end : -1, plus, minus, above, below}, uv);
    else
      m.add_box(w.from[0] - t, w.from[0] + t, w.from[1] + a, w.from[1] + c, z0 + za, z0 + zb,
                {plus, minus, end_face ? end : -1, start_face ? end : -1, above, below}, uv);
  };
  std::vector<double> room_edges;
  for (auto& r : h.rooms)
    if (r.floor == w.floor)
      for (double e : ax ? std::array<double, 2>{r.box[0], r.box[1]} : std::array<double, 2>{r.box[2], r.box[3]})
        room_edges.push_back(e - (ax ? w.from[0] : w.from[1]));
  std::sort(room_edges.begin(), room_edges.end());
  auto split_piece = [&](double a, double c, double za, double zb, bool ends) {
    double from = a;
    for (double e : room_edges)
      if (e > from + 1e-6 && e < c - 1e-6) {
        piece(from, e, za, zb, ends && from == a, false);
        from = e;
      }
    piece(from, c, za, zb, ends && from == a, ends);
  };
  // Holes: doorways from the floor up to the door height, windows from the sill to their top.
  std::vector<std::array<double, 4>> holes;
  for (auto& o : w.openings) holes.push_back({o[0], o[1], 0, h.door_height});
  for (auto& o : w.windows) holes.push_back({o[0], o[1], o[2], o[3]});
  std::sort(holes.begin(), holes.end());
  double at = -t;  // solid pieces reach over the corners by half a thickness
  for (auto& hole : holes) {
    split_piece(at, hole[0], 0, top, true);
    if (hole[2] > 0) split_piece(hole[0], hole[1], 0, hole[2], false);
    split_piece(hole[0], hole[1], hole[3], top, false);
    at = hole[1];
  }
  split_piece(at, len + t, 0, top, true);
  // Frames: 6 cm wide, 2 cm proud of both faces, 1 cm into the hole (so no face lies in another's plane).
  if (door_frame < 0) return;
  for (auto& hole : holes) {
    const bool window = hole[2] > 0;
    const int mat = window ? window_frame : door_frame;
    const double a = hole[0], c = hole[1], zlo = hole[2], zhi = hole[3], f = t + 0.02;
    auto frame_box = [&](double u0, double u1, double za, double zb) {
      if (ax) m.add_box(w.from[0] + u0, w.from[0] + u1, w.from[1] - f, w.from[1] + f, z0 + za, z0 + zb, {mat, mat, mat, mat, mat, mat});
      else m.add_box(w.from[0] - f, w.from[0] + f, w.from[1] + u0, w.from[1] + u1, z0 + za, z0 + zb, {mat, mat, mat, mat, mat, mat});
    };
    frame_box(a - 0.06, a + 0.01, zlo, zhi + 0.06);
    frame_box(c - 0.01, c + 0.06, zlo, zhi + 0.06);
    frame_box(a - 0.06, c + 0.06, zhi - 0.01, zhi + 0.06);
    if (window) frame_box(a - 0.08, c + 0.08, zlo - 0.04, zlo + 0.01);  // the sill
  }
}
}  // namespace

TriangleMesh house_mesh(const House& h) {
  MeshBuilder b(h);
  std::vector<int> wall_mat, floor_mat, ceiling_mat;
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    const HouseRoom& room = h.rooms[r];
    const std::string base = "room" + std::to_string(r) + "_" + slug(room.type);
    wall_mat.push_back(b.material(base + "_wall", room.wall_rgb, room.wall_pattern));
    floor_mat.push_back(b.material(base + "_floor", room.floor_rgb, room.floor_material));
    ceiling_mat.push_back(b.material(base + "_ceiling", {0.93f, 0.93f, 0.9f}, "plaster"));
  }
  const int exterior = b.material("exterior", {0.6f, 0.6f, 0.6f}, "plaster");
  bool frames = false;
  for (auto& w : h.walls) frames = frames || !w.windows.empty();
  for (auto& o : h.objects) frames = frames || o.category == "door";
  const int door_frame = frames ? b.material("door_frame", {0.92f, 0.92f, 0.9f}) : -1;
  const int window_frame = frames ? b.material("window_frame", {0.95f, 0.95f, 0.95f}) : -1;

  // Floors and ceilings, with the stairwells' openings cut out of the floor above each flight
  // and the ceiling over it, and the slab's edge round each opening.
  TriangleMesh& m = b.mesh();
  for (size_t r = 0; r < h.rooms.size(); ++r) {
    const HouseRoom& room = h.rooms[r];
    std::vector<Rect> floor_holes, ceiling_holes;
    for (auto& s : h.stairs) {
      const Rect hole{s.box[0], s.box[1], s.box[2], s.box[3]};
      if (s.room_high == int(r)) floor_holes.push_back(hole);
      if (s.room_low == int(r)) ceiling_holes.push_back(hole);
    }
    const Rect box{room.box[0], room.box[1], room.box[2], room.box[3]};
    const double z = h.floor_z(room.floor);
    b.slab_face(box, z, true, floor_mat[r], floor_holes);
    b.slab_face(box, z + h.ceiling, false, ceiling_mat[r], ceiling_holes);
  }
  for (size_t w = 0; w < h.walls.size(); ++w) add_wall(b, h, h.walls[w], wall_mat, exterior, door_frame, window_frame);
  // The flights: a solid step per riser, and the slab's edge round the opening above.
  for (auto& s : h.stairs) {
    const HouseRoom& low = h.rooms[size_t(s.room_low)];
    const int mat = b.material("room" + std::to_string(s.room_low) + "_staircase_stairs", low.floor_rgb, low.floor_material);
    const double z0 = h.floor_z(low.floor), rise = h.storey() / s.steps;
    const double foot = s.direction < 0 ? s.box[1] : s.box[0];
    for (int k = 1; k < s.steps; ++k) {
      const double a = foot + s.direction * k * s.tread, c = foot + s.direction * (k - 1) * s.tread;
      m.add_box(std::min(a, c), std::max(a, c), s.box[2], s.box[3], z0, z0 + k * rise, {mat, mat, mat, mat, mat, -1},
                BoxUv{BoxUv::Mode::kWorld, 1.0});
    }
    const float x0 = float(s.box[0]), x1 = float(s.box[1]), y0 = float(s.box[2]), y1 = float(s.box[3]);
    const float za = float(z0 + h.ceiling), zb = float(z0 + h.storey());
    m.add_quad({{{x0, y0, za}, {x0, y1, za}, {x0, y1, zb}, {x0, y0, zb}}}, mat);  // facing +x, into the opening
    m.add_quad({{{x1, y1, za}, {x1, y0, za}, {x1, y0, zb}, {x1, y1, zb}}}, mat);
    m.add_quad({{{x1, y0, za}, {x0, y0, za}, {x0, y0, zb}, {x1, y0, zb}}}, mat);
    m.add_quad({{{x0, y1, za}, {x1, y1, za}, {x1, y1, zb}, {x0, y1, zb}}}, mat);
  }
  // Objects: their parts, one material per distinct colour and texture within an object, named
  // after the object (so a ray's hit names the object it sees).
  for (size_t i = 0; i < h.objects.size(); ++i) {
    const HouseObject& o = h.objects[i];
    std::map<std::pair<std::array<float, 3>, std::string>, int> mats;
    for (const HousePart& p : o.parts) {
      auto key = std::make_pair(p.rgb, p.texture);
      auto it = mats.find(key);
      if (it == mats.end()) {
        const std::string name = "object" + std::to_string(i) + "_" + slug(o.category) + (mats.empty() ? "" : "_" + std::to_string(mats.size()));
        it = mats.emplace(key, b.material(name, p.rgb, p.texture)).first;
      }
      const int mat = it->second;
      const bool flat = p.max[2] - p.min[2] < 0.02;  // a rug: no underside
      m.add_box(p.min[0], p.max[0], p.min[1], p.max[1], p.min[2], p.max[2], {mat, mat, mat, mat, mat, flat ? -1 : mat},
                p.texture.empty() ? BoxUv{} : BoxUv{BoxUv::Mode::kFit, 1.0});
    }
  }
  return std::move(b.mesh());
}

}  // namespace navforge
