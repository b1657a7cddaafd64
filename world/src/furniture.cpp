// The furniture catalogue (each category a size range, a palette and the boxes it is built of,
// so that a category is told by its shape, not only its colour) and the rules that place it by
// room type: against a wall, in the middle, chairs around a table, nightstands beside a bed, a
// chair in front of a desk; rugs, paintings and mirrors as decor. docs/mesh.md.
#include <functional>
#include <map>

#include "house_internal.h"

namespace navforge {

using namespace house_detail;

namespace house_detail {
const std::vector<NamedColour> kObjectColours = {
    {"red", {0.70f, 0.12f, 0.10f}},   {"green", {0.20f, 0.50f, 0.20f}}, {"blue", {0.12f, 0.25f, 0.65f}},
    {"yellow", {0.85f, 0.75f, 0.15f}}, {"white", {0.92f, 0.92f, 0.92f}}, {"black", {0.10f, 0.10f, 0.11f}},
    {"brown", {0.42f, 0.26f, 0.14f}}, {"grey", {0.45f, 0.45f, 0.47f}},  {"orange", {0.85f, 0.45f, 0.12f}},
    {"pink", {0.88f, 0.55f, 0.65f}},  {"purple", {0.45f, 0.2f, 0.55f}},  {"beige", {0.82f, 0.74f, 0.6f}},
    {"silver", {0.72f, 0.73f, 0.75f}}, {"teal", {0.1f, 0.5f, 0.5f}}};
const NamedColour& object_colour(const std::string& name) {
  for (auto& c : kObjectColours)
    if (name == c.name) return c;
  return kObjectColours[0];
}
const std::vector<std::string> kRugPatterns = {"rug border", "rug stripes", "rug checks"};
const std::vector<std::string> kPaintings = {"art0", "art1", "art2", "art3", "art4", "art5", "art6", "art7"};
}  // namespace house_detail

namespace {
const std::array<float, 3> kWood = {0.45f, 0.30f, 0.18f}, kDarkWood = {0.28f, 0.18f, 0.1f},
                           kMetal = {0.62f, 0.62f, 0.65f}, kBlack = {0.08f, 0.08f, 0.09f},
                           kWhite = {0.93f, 0.93f, 0.91f}, kLeaf = {0.2f, 0.45f, 0.18f},
                           kScreen = {0.04f, 0.04f, 0.06f}, kStone = {0.55f, 0.55f, 0.53f};

// An object's frame: u across its width, v from its back (a wall, or the side away from what it
// faces) to its front, z up from the floor. Every frame is axis-aligned, so a box in it is a box
// in the world.
struct Frame {
  Rect foot;   // the world footprint
  int facing;  // where its front looks: 0 +y, 1 −y, 2 +x, 3 −x
  double z0;
  double width() const { return facing < 2 ? foot.x1 - foot.x0 : foot.y1 - foot.y0; }
  double depth() const { return facing < 2 ? foot.y1 - foot.y0 : foot.x1 - foot.x0; }
  Rect world(double u0, double u1, double v0, double v1) const {
    switch (facing) {
      case 0: return {foot.x0 + u0, foot.x0 + u1, foot.y0 + v0, foot.y0 + v1};
      case 1: return {foot.x1 - u1, foot.x1 - u0, foot.y1 - v1, foot.y1 - v0};
      case 2: return {foot.x0 + v0, foot.x0 + v1, foot.y1 - u1, foot.y1 - u0};
      default: return {foot.x1 - v1, foot.x1 - v0, foot.y0 + u0, foot.y0 + u1};
    }
  }
};

// Builds one object's parts in its frame.
class Parts {
 public:
  Parts(const Frame& f, std::array<float, 3> main, Rng& rng, std::vector<HousePart>* out)
      : f_(f), main_(main), rng_(rng), out_(out) {}
  double w() const { return f_.width(); }
  double d() const { return f_.depth(); }
  std::array<float, 3> main() const { return main_; }
  std::array<float, 3> shade(double k) const { return rgb4({float(main_[0] * k), float(main_[1] * k), float(main_[2] * k)}); }
  Rng& rng() { return rng_; }
  void box(const char* name, double u0, double u1, double v0, double v1, double z0, double z1, std::array<float, 3> rgb,
           const std::string& texture = "") {
    const Rect r = f_.world(u0, u1, v0, v1);
    out_->push_back({name, {mm(r.x0), mm(r.y0), mm(f_.z0 + z0)}, {mm(r.x1), mm(r.y1), mm(f_.z0 + z1)}, rgb4(rgb), texture});
  }
  // Four legs of side s inset by `in` under a top at height z.
  void legs(double s, double in, double z, std::array<float, 3> rgb) {
    for (double u : {in, w() - in - s})
      for (double v : {in, d() - in - s}) box("leg", u, u + s, v, v + s, 0, z, rgb);
  }

 private:
  const Frame& f_;
  std::array<float, 3> main_;
  Rng& rng_;
  std::vector<HousePart>* out_;
};

struct Category {
  const char* name;
  std::array<double, 2> width, depth, height;
  std::vector<const char*> colours;
  std::function<void(Parts&, double h)> build;
};

double pick(std::array<double, 2> range, Rng& rng) { return mm(range[0] + (range[1] - range[0]) * rng.uniform()); }

// The living room: seats, tables, the tv, plants and lamps, shelves.
std::vector<Category> living_room() {
  return {
      {"sofa", {1.8, 2.4}, {0.85, 1.0}, {0.8, 0.9}, {"grey", "blue", "green", "beige", "red", "brown", "teal"},
       [](Parts& p, double h) {
         p.box("base", 0, p.w(), 0.15, p.d(), 0.1, 0.42, p.main());
         p.box("back", 0, p.w(), 0, 0.22, 0.1, h, p.main());
         p.box("arm", 0, 0.18, 0.15, p.d(), 0.1, 0.64, p.main());
         p.box("arm", p.w() - 0.18, p.w(), 0.15, p.d(), 0.1, 0.64, p.main());
         const int n = p.w() > 2.0 ? 3 : 2;
         const double cw = (p.w() - 0.36) / n;
         for (int i = 0; i < n; ++i) p.box("cushion", 0.18 + i * cw + 0.01, 0.18 + (i + 1) * cw - 0.01, 0.22, p.d() - 0.02, 0.42, 0.52, p.shade(1.12));
         p.legs(0.06, 0.04, 0.1, kDarkWood);
       }},
      {"armchair", {0.75, 0.9}, {0.75, 0.9}, {0.8, 0.95}, {"grey", "blue", "green", "beige", "red", "brown", "yellow"},
       [](Parts& p, double h) {
         p.box("base", 0, p.w(), 0.15, p.d(), 0.1, 0.42, p.main());
         p.box("back", 0, p.w(), 0, 0.2, 0.1, h, p.main());
         p.box("arm", 0, 0.15, 0.15, p.d(), 0.1, 0.62, p.main());
         p.box("arm", p.w() - 0.15, p.w(), 0.15, p.d(), 0.1, 0.62, p.main());
         p.box("cushion", 0.16, p.w() - 0.16, 0.2, p.d() - 0.02, 0.42, 0.52, p.shade(1.12));
         p.legs(0.05, 0.04, 0.1, kDarkWood);
       }},
      {"coffee table", {1.0, 1.3}, {0.5, 0.7}, {0.4, 0.48}, {"brown", "black", "white", "beige"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.04, h, p.main());
         p.box("shelf", 0.06, p.w() - 0.06, 0.06, p.d() - 0.06, 0.1, 0.12, p.shade(0.85));
         p.legs(0.05, 0.02, h - 0.04, p.shade(0.8));
       }},
      {"tv", {1.2, 1.8}, {0.4, 0.5}, {1.1, 1.3}, {"black", "brown", "white", "grey"},
       [](Parts& p, double h) {
         p.box("stand", 0, p.w(), 0, p.d(), 0, 0.5, p.main());
         p.box("foot", p.w() / 2 - 0.12, p.w() / 2 + 0.12, 0.1, 0.3, 0.5, 0.53, kBlack);
         p.box("neck", p.w() / 2 - 0.03, p.w() / 2 + 0.03, 0.16, 0.2, 0.53, 0.62, kBlack);
         p.box("screen", 0.08, p.w() - 0.08, 0.12, 0.16, 0.62, h, kScreen);
         p.box("bezel", 0.06, p.w() - 0.06, 0.1, 0.12, 0.6, h + 0.02, kBlack);
       }},
      {"plant", {0.35, 0.5}, {0.35, 0.5}, {0.8, 1.6}, {"orange", "white", "grey", "blue", "brown"},
       [](Parts& p, double h) {
         p.box("pot", 0.05, p.w() - 0.05, 0.05, p.d() - 0.05, 0, 0.35, p.main());
         p.box("stem", p.w() / 2 - 0.02, p.w() / 2 + 0.02, p.d() / 2 - 0.02, p.d() / 2 + 0.02, 0.35, h * 0.6, kDarkWood);
         p.box("leaves", 0, p.w(), 0.05, p.d() - 0.05, h * 0.45, h * 0.8, kLeaf);
         p.box("leaves", 0.05, p.w() - 0.05, 0, p.d(), h * 0.55, h * 0.9, rgb4({0.24f, 0.52f, 0.2f}));
         p.box("leaves", 0.1, p.w() - 0.1, 0.1, p.d() - 0.1, h * 0.85, h, kLeaf);
       }},
      {"floor lamp", {0.3, 0.4}, {0.3, 0.4}, {1.4, 1.7}, {"white", "beige", "yellow", "orange"},
       [](Parts& p, double h) {
         p.box("base", 0.02, p.w() - 0.02, 0.02, p.d() - 0.02, 0, 0.03, kBlack);
         p.box("pole", p.w() / 2 - 0.015, p.w() / 2 + 0.015, p.d() / 2 - 0.015, p.d() / 2 + 0.015, 0.03, h - 0.3, kBlack);
         p.box("shade", 0, p.w(), 0, p.d(), h - 0.35, h, p.main());
       }},
      {"bookshelf", {0.8, 1.2}, {0.3, 0.38}, {1.6, 2.1}, {"brown", "white", "black", "beige"},
       [](Parts& p, double h) {
         p.box("side", 0, 0.03, 0, p.d(), 0, h, p.main());
         p.box("side", p.w() - 0.03, p.w(), 0, p.d(), 0, h, p.main());
         p.box("back", 0.03, p.w() - 0.03, 0, 0.02, 0, h, p.shade(0.85));
         const int shelves = int(h / 0.36);
         for (int s = 0; s <= shelves; ++s) {
           const double z = std::min(h - 0.03, s * h / shelves);
           p.box("shelf", 0.03, p.w() - 0.03, 0.02, p.d(), z, z + 0.03, p.main());
           if (s == shelves) break;
           for (double u = 0.04; u < p.w() - 0.1;) {  // books of random widths, heights and colours
             const double bw = 0.03 + 0.04 * p.rng().uniform(), bh = 0.18 + 0.12 * p.rng().uniform();
             if (u + bw > p.w() - 0.04) break;
             const NamedColour& c = kObjectColours[p.rng().below(kObjectColours.size())];
             if (p.rng().uniform() < 0.85) p.box("book", u, u + bw, 0.04, p.d() - 0.03, z + 0.03, z + 0.03 + bh, c.rgb);
             u += bw + 0.005;
           }
         }
       }},
      {"side table", {0.4, 0.55}, {0.4, 0.55}, {0.5, 0.6}, {"brown", "white", "black"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.03, h, p.main());
         p.legs(0.04, 0.02, h - 0.03, p.shade(0.8));
       }},
  };
}

// The kitchen and the dining room.
std::vector<Category> kitchen_and_dining() {
  return {
      {"counter", {1.6, 2.6}, {0.6, 0.62}, {0.9, 0.92}, {"white", "grey", "brown", "blue", "green", "black"},
       [](Parts& p, double h) {
         p.box("plinth", 0, p.w(), 0, p.d() - 0.06, 0, 0.1, kBlack);
         p.box("cabinets", 0, p.w(), 0, p.d() - 0.02, 0.1, h - 0.04, p.main());
         p.box("worktop", 0, p.w(), 0, p.d(), h - 0.04, h, kStone);
         for (double u = 0.3; u < p.w() - 0.1; u += 0.6) p.box("handle", u - 0.08, u + 0.08, p.d() - 0.02, p.d(), h - 0.15, h - 0.13, kMetal);
         p.box("sink", p.w() * 0.55, p.w() * 0.55 + 0.5, 0.1, 0.5, h, h + 0.01, kMetal);
         p.box("tap", p.w() * 0.55 + 0.23, p.w() * 0.55 + 0.27, 0.04, 0.12, h, h + 0.3, kMetal);
       }},
      {"fridge", {0.6, 0.8}, {0.65, 0.75}, {1.7, 1.9}, {"white", "silver", "black"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d() - 0.03, 0, h, p.main());
         p.box("door", 0.01, p.w() - 0.01, p.d() - 0.03, p.d(), 0.02, h * 0.6 - 0.01, p.main());
         p.box("door", 0.01, p.w() - 0.01, p.d() - 0.03, p.d(), h * 0.6 + 0.01, h - 0.02, p.main());
         p.box("handle", p.w() - 0.08, p.w() - 0.05, p.d(), p.d() + 0.03, h * 0.35, h * 0.55, kMetal);
         p.box("handle", p.w() - 0.08, p.w() - 0.05, p.d(), p.d() + 0.03, h * 0.65, h * 0.8, kMetal);
       }},
      {"stove", {0.6, 0.75}, {0.6, 0.62}, {0.9, 0.92}, {"white", "silver", "black"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h - 0.02, p.main());
         p.box("hob", 0, p.w(), 0, p.d(), h - 0.02, h, kBlack);
         for (double u : {0.25, 0.75})
           for (double v : {0.3, 0.7}) p.box("burner", u * p.w() - 0.08, u * p.w() + 0.08, v * p.d() - 0.08, v * p.d() + 0.08, h, h + 0.01, rgb4({0.25f, 0.25f, 0.27f}));
         p.box("oven window", 0.1, p.w() - 0.1, p.d(), p.d() + 0.01, 0.25, 0.6, kScreen);
         p.box("handle", 0.1, p.w() - 0.1, p.d(), p.d() + 0.03, 0.66, 0.69, kMetal);
       }},
      {"dining table", {1.4, 2.0}, {0.8, 1.0}, {0.74, 0.78}, {"brown", "white", "black", "beige"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.04, h, p.main());
         p.legs(0.07, 0.05, h - 0.04, p.shade(0.85));
       }},
      {"reading table", {1.0, 1.4}, {0.7, 0.9}, {0.74, 0.78}, {"brown", "black", "beige"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.04, h, p.main());
         p.legs(0.06, 0.04, h - 0.04, p.shade(0.85));
         p.box("lamp base", 0.1, 0.22, 0.1, 0.22, h, h + 0.02, kMetal);
         p.box("lamp arm", 0.15, 0.17, 0.15, 0.17, h + 0.02, h + 0.4, kMetal);
         p.box("lamp shade", 0.1, 0.3, 0.1, 0.3, h + 0.32, h + 0.45, rgb4({0.2f, 0.45f, 0.25f}));
       }},
      {"chair", {0.42, 0.48}, {0.42, 0.5}, {0.85, 0.95}, {"brown", "black", "white", "red", "green", "blue"},
       [](Parts& p, double h) {
         p.box("seat", 0, p.w(), 0, p.d(), 0.42, 0.46, p.main());
         p.legs(0.04, 0.01, 0.42, p.shade(0.8));
         p.box("back", 0, p.w(), 0, 0.05, 0.46, h, p.main());
       }},
      {"dishwasher", {0.6, 0.6}, {0.6, 0.62}, {0.85, 0.87}, {"white", "silver", "black"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h - 0.08, p.main());
         p.box("panel", 0, p.w(), 0, p.d(), h - 0.08, h, kBlack);
         p.box("handle", 0.15, p.w() - 0.15, p.d(), p.d() + 0.03, h - 0.14, h - 0.11, kMetal);
       }},
  };
}

// Bedrooms and bathrooms.
std::vector<Category> bedroom_and_bathroom() {
  return {
      {"bed", {0.9, 1.8}, {1.95, 2.1}, {0.5, 0.6}, {"blue", "white", "green", "red", "beige", "grey", "purple", "yellow"},
       [](Parts& p, double h) {
         p.box("frame", 0, p.w(), 0, p.d(), 0.1, 0.3, kWood);
         p.legs(0.06, 0, 0.1, kDarkWood);
         // The mattress covers the frame: no ledge to climb onto the bed by (mesh-graph's 0.3 m step).
         p.box("mattress", 0, p.w(), 0.07, p.d(), 0.3, h - 0.06, kWhite);
         p.box("duvet", 0.01, p.w() - 0.01, 0.6, p.d() - 0.01, h - 0.06, h, p.main());
         const int n = p.w() > 1.3 ? 2 : 1;
         for (int i = 0; i < n; ++i)
           p.box("pillow", 0.08 + i * (p.w() - 0.16) / n, (i + 1) * (p.w() - 0.16) / n + 0.04, 0.1, 0.5, h - 0.06, h + 0.08, kWhite);
         p.box("headboard", 0, p.w(), 0, 0.07, 0, 1.05, kWood);
       }},
      {"nightstand", {0.4, 0.5}, {0.35, 0.45}, {0.5, 0.6}, {"brown", "white", "black", "beige"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h, p.main());
         p.box("drawer", 0.03, p.w() - 0.03, p.d(), p.d() + 0.01, h - 0.2, h - 0.04, p.shade(0.9));
         p.box("knob", p.w() / 2 - 0.02, p.w() / 2 + 0.02, p.d() + 0.01, p.d() + 0.03, h - 0.13, h - 0.11, kMetal);
         p.box("lamp base", p.w() / 2 - 0.06, p.w() / 2 + 0.06, 0.08, 0.2, h, h + 0.2, kWhite);
         p.box("lamp shade", p.w() / 2 - 0.11, p.w() / 2 + 0.11, 0.03, 0.25, h + 0.2, h + 0.38, rgb4({0.95f, 0.88f, 0.7f}));
       }},
      {"wardrobe", {1.0, 1.6}, {0.55, 0.65}, {1.9, 2.2}, {"brown", "white", "black", "beige", "grey"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d() - 0.02, 0, h, p.main());
         p.box("door", 0.01, p.w() / 2 - 0.005, p.d() - 0.02, p.d(), 0.05, h - 0.05, p.shade(0.93));
         p.box("door", p.w() / 2 + 0.005, p.w() - 0.01, p.d() - 0.02, p.d(), 0.05, h - 0.05, p.shade(0.93));
         p.box("handle", p.w() / 2 - 0.06, p.w() / 2 - 0.04, p.d(), p.d() + 0.03, h / 2 - 0.15, h / 2 + 0.15, kMetal);
         p.box("handle", p.w() / 2 + 0.04, p.w() / 2 + 0.06, p.d(), p.d() + 0.03, h / 2 - 0.15, h / 2 + 0.15, kMetal);
       }},
      {"dresser", {0.9, 1.3}, {0.45, 0.5}, {0.8, 1.0}, {"brown", "white", "black", "beige"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h, p.main());
         for (int i = 0; i < 3; ++i) {
           const double z0 = 0.06 + i * (h - 0.1) / 3, z1 = z0 + (h - 0.1) / 3 - 0.02;
           p.box("drawer", 0.03, p.w() - 0.03, p.d(), p.d() + 0.01, z0, z1, p.shade(0.9));
           p.box("handle", p.w() / 2 - 0.08, p.w() / 2 + 0.08, p.d() + 0.01, p.d() + 0.03, (z0 + z1) / 2 - 0.01, (z0 + z1) / 2 + 0.01, kMetal);
         }
       }},
      {"bathtub", {1.5, 1.7}, {0.7, 0.8}, {0.55, 0.6}, {"white", "beige"},
       [](Parts& p, double h) {
         p.box("bottom", 0, p.w(), 0, p.d(), 0, 0.12, p.main());
         p.box("side", 0, p.w(), 0, 0.1, 0.12, h, p.main());
         p.box("side", 0, p.w(), p.d() - 0.1, p.d(), 0.12, h, p.main());
         p.box("end", 0, 0.1, 0.1, p.d() - 0.1, 0.12, h, p.main());
         p.box("end", p.w() - 0.1, p.w(), 0.1, p.d() - 0.1, 0.12, h, p.main());
         p.box("tap", p.w() - 0.2, p.w() - 0.14, 0.02, 0.15, h, h + 0.15, kMetal);
       }},
      {"shower", {0.9, 1.0}, {0.9, 1.0}, {2.0, 2.1}, {"white", "blue", "green", "grey"},
       [](Parts& p, double h) {
         p.box("tray", 0, p.w(), 0, p.d(), 0, 0.08, kWhite);
         p.box("post", 0, 0.03, p.d() - 0.03, p.d(), 0.08, h, kMetal);
         p.box("post", p.w() - 0.03, p.w(), p.d() - 0.03, p.d(), 0.08, h, kMetal);
         p.box("rail", 0, p.w(), p.d() - 0.03, p.d(), h - 0.03, h, kMetal);
         p.box("curtain", 0.03, p.w() * 0.55, p.d() - 0.02, p.d() - 0.01, 0.3, h - 0.05, p.main());
         p.box("head", p.w() / 2 - 0.08, p.w() / 2 + 0.08, 0.02, 0.2, h - 0.2, h - 0.15, kMetal);
       }},
      {"sink", {0.5, 0.7}, {0.45, 0.55}, {0.85, 0.9}, {"white", "brown", "grey", "blue"},
       [](Parts& p, double h) {
         p.box("cabinet", 0.02, p.w() - 0.02, 0, p.d() - 0.02, 0, h - 0.12, p.main());
         p.box("basin", 0, p.w(), 0, p.d(), h - 0.12, h - 0.1, kWhite);
         p.box("rim", 0, p.w(), 0, 0.06, h - 0.1, h, kWhite);
         p.box("rim", 0, p.w(), p.d() - 0.06, p.d(), h - 0.1, h, kWhite);
         p.box("rim", 0, 0.06, 0.06, p.d() - 0.06, h - 0.1, h, kWhite);
         p.box("rim", p.w() - 0.06, p.w(), 0.06, p.d() - 0.06, h - 0.1, h, kWhite);
         p.box("tap", p.w() / 2 - 0.02, p.w() / 2 + 0.02, 0.01, 0.14, h, h + 0.2, kMetal);
       }},
      {"toilet", {0.38, 0.42}, {0.65, 0.7}, {0.75, 0.8}, {"white", "black", "brown"},
       [](Parts& p, double h) {
         p.box("tank", 0, p.w(), 0, 0.2, 0.4, h, kWhite);
         p.box("bowl", 0.04, p.w() - 0.04, 0.15, p.d(), 0, 0.4, kWhite);
         p.box("seat", 0.02, p.w() - 0.02, 0.2, p.d(), 0.4, 0.43, p.main());
         p.box("flush", p.w() / 2 - 0.03, p.w() / 2 + 0.03, 0.06, 0.12, h, h + 0.01, kMetal);
       }},
      {"towel rack", {0.5, 0.7}, {0.1, 0.12}, {1.0, 1.2}, {"white", "blue", "green", "red", "yellow", "pink"},
       [](Parts& p, double h) {
         p.box("post", 0, 0.03, 0, p.d(), 0, h, kMetal);
         p.box("post", p.w() - 0.03, p.w(), 0, p.d(), 0, h, kMetal);
         p.box("rail", 0, p.w(), 0.03, 0.06, h - 0.03, h, kMetal);
         p.box("towel", 0.06, p.w() - 0.06, 0.02, 0.08, h - 0.55, h, p.main());
       }},
  };
}

// The office, the laundry, storage and the hall's racks.
std::vector<Category> office_laundry_and_storage() {
  return {
      {"desk", {1.2, 1.6}, {0.6, 0.75}, {0.74, 0.76}, {"brown", "white", "black", "grey"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.03, h, p.main());
         p.box("side", 0, 0.03, 0, p.d(), 0, h - 0.03, p.main());
         p.box("drawers", p.w() - 0.42, p.w(), 0.02, p.d(), 0, h - 0.03, p.shade(0.9));
         p.box("monitor", p.w() / 2 - 0.28, p.w() / 2 + 0.28, 0.1, 0.13, h + 0.12, h + 0.45, kScreen);
         p.box("monitor stand", p.w() / 2 - 0.03, p.w() / 2 + 0.03, 0.13, 0.16, h, h + 0.12, kBlack);
         p.box("keyboard", p.w() / 2 - 0.22, p.w() / 2 + 0.22, 0.3, 0.45, h, h + 0.02, kBlack);
       }},
      {"office chair", {0.55, 0.65}, {0.55, 0.65}, {0.95, 1.1}, {"black", "grey", "blue", "red"},
       [](Parts& p, double h) {
         p.box("base", 0, p.w(), p.d() / 2 - 0.03, p.d() / 2 + 0.03, 0, 0.06, kBlack);
         p.box("base", p.w() / 2 - 0.03, p.w() / 2 + 0.03, 0, p.d(), 0, 0.06, kBlack);
         p.box("column", p.w() / 2 - 0.03, p.w() / 2 + 0.03, p.d() / 2 - 0.03, p.d() / 2 + 0.03, 0.06, 0.42, kMetal);
         p.box("seat", 0.05, p.w() - 0.05, 0.05, p.d() - 0.05, 0.42, 0.5, p.main());
         p.box("back", 0.08, p.w() - 0.08, 0.02, 0.08, 0.55, h, p.main());
       }},
      {"filing cabinet", {0.4, 0.5}, {0.55, 0.65}, {1.0, 1.3}, {"grey", "black", "white", "silver"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h, p.main());
         const int n = h > 1.15 ? 4 : 3;
         for (int i = 0; i < n; ++i) {
           const double z0 = 0.03 + i * h / n, z1 = (i + 1) * h / n - 0.02;
           p.box("drawer", 0.02, p.w() - 0.02, p.d(), p.d() + 0.01, z0, z1, p.shade(0.92));
           p.box("handle", p.w() / 2 - 0.06, p.w() / 2 + 0.06, p.d() + 0.01, p.d() + 0.03, z1 - 0.08, z1 - 0.06, kMetal);
         }
       }},
      {"washing machine", {0.6, 0.6}, {0.6, 0.62}, {0.85, 0.87}, {"white", "silver", "grey"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h, p.main());
         p.box("panel", 0.02, p.w() - 0.02, p.d(), p.d() + 0.01, h - 0.14, h - 0.03, kBlack);
         p.box("door rim", 0.1, p.w() - 0.1, p.d(), p.d() + 0.02, 0.17, h - 0.23, kMetal);
         p.box("door glass", 0.15, p.w() - 0.15, p.d() + 0.02, p.d() + 0.03, 0.22, h - 0.28, kScreen);
       }},
      {"dryer", {0.6, 0.6}, {0.6, 0.62}, {0.85, 0.87}, {"white", "silver", "grey"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h, p.main());
         p.box("vent", 0.05, p.w() - 0.05, p.d(), p.d() + 0.01, h - 0.1, h - 0.04, kBlack);
         p.box("door", 0.08, p.w() - 0.08, p.d(), p.d() + 0.02, 0.12, h - 0.2, p.shade(0.9));
         p.box("handle", p.w() / 2 - 0.1, p.w() / 2 + 0.1, p.d() + 0.02, p.d() + 0.04, h - 0.26, h - 0.23, kMetal);
       }},
      {"ironing board", {1.2, 1.4}, {0.35, 0.4}, {0.85, 0.9}, {"blue", "red", "green", "grey", "white"},
       [](Parts& p, double h) {
         p.box("board", 0, p.w(), 0, p.d(), h - 0.03, h, p.main());
         p.box("leg", 0.25, 0.28, 0.05, p.d() - 0.05, 0, h - 0.03, kMetal);
         p.box("leg", p.w() - 0.28, p.w() - 0.25, 0.05, p.d() - 0.05, 0, h - 0.03, kMetal);
         p.box("iron", p.w() - 0.25, p.w() - 0.05, 0.1, 0.22, h, h + 0.12, kWhite);
       }},
      {"laundry basket", {0.45, 0.6}, {0.35, 0.45}, {0.5, 0.6}, {"beige", "white", "brown", "blue"},
       [](Parts& p, double h) {
         p.box("bottom", 0, p.w(), 0, p.d(), 0, 0.03, p.main());
         p.box("side", 0, p.w(), 0, 0.03, 0.03, h, p.main());
         p.box("side", 0, p.w(), p.d() - 0.03, p.d(), 0.03, h, p.main());
         p.box("side", 0, 0.03, 0.03, p.d() - 0.03, 0.03, h, p.main());
         p.box("side", p.w() - 0.03, p.w(), 0.03, p.d() - 0.03, 0.03, h, p.main());
         p.box("clothes", 0.03, p.w() - 0.03, 0.03, p.d() - 0.03, 0.03, h - 0.1, kObjectColours[p.rng().below(kObjectColours.size())].rgb);
       }},
      {"storage shelf", {0.8, 1.2}, {0.4, 0.5}, {1.6, 1.9}, {"grey", "silver", "black", "white"},
       [](Parts& p, double h) {
         for (double u : {0.0, p.w() - 0.03})
           for (double v : {0.0, p.d() - 0.03}) p.box("post", u, u + 0.03, v, v + 0.03, 0, h, p.main());
         for (int s = 0; s < 4; ++s) {
           const double z = 0.1 + s * (h - 0.13) / 3;
           p.box("shelf", 0, p.w(), 0, p.d(), z, z + 0.02, p.main());
           if (s < 3 && p.rng().uniform() < 0.8) {
             const NamedColour& c = kObjectColours[p.rng().below(kObjectColours.size())];
             const double bw = 0.25 + 0.25 * p.rng().uniform();
             p.box("box", 0.05, 0.05 + bw, 0.05, p.d() - 0.05, z + 0.02, z + 0.3, c.rgb);
           }
         }
       }},
      {"shoe rack", {0.6, 1.0}, {0.3, 0.35}, {0.5, 0.9}, {"brown", "white", "black", "grey"},
       [](Parts& p, double h) {
         p.box("side", 0, 0.02, 0, p.d(), 0, h, p.main());
         p.box("side", p.w() - 0.02, p.w(), 0, p.d(), 0, h, p.main());
         const int shelves = h > 0.7 ? 3 : 2;
         for (int s = 0; s < shelves; ++s) {
           const double z = s * (h - 0.02) / (shelves - 1);
           p.box("shelf", 0.02, p.w() - 0.02, 0, p.d(), z, z + 0.02, p.main());
           if (s + 1 == shelves) break;
           for (double u = 0.05; u + 0.22 < p.w() - 0.02; u += 0.26)
             if (p.rng().uniform() < 0.7) p.box("shoes", u, u + 0.22, 0.04, p.d() - 0.02, z + 0.02, z + 0.12, kObjectColours[p.rng().below(kObjectColours.size())].rgb);
         }
       }},
      {"coat rack", {0.45, 0.55}, {0.45, 0.55}, {1.7, 1.8}, {"black", "brown", "silver"},
       [](Parts& p, double h) {
         p.box("base", 0.05, p.w() - 0.05, 0.05, p.d() - 0.05, 0, 0.03, p.main());
         p.box("pole", p.w() / 2 - 0.02, p.w() / 2 + 0.02, p.d() / 2 - 0.02, p.d() / 2 + 0.02, 0.03, h, p.main());
         p.box("hooks", 0.08, p.w() - 0.08, p.d() / 2 - 0.015, p.d() / 2 + 0.015, h - 0.12, h - 0.09, p.main());
         p.box("coat", p.w() / 2 - 0.22, p.w() / 2 + 0.02, p.d() / 2 - 0.12, p.d() / 2 + 0.12, h - 1.0, h - 0.1, kObjectColours[p.rng().below(kObjectColours.size())].rgb);
       }},
  };
}

// The nursery and the gym.
std::vector<Category> nursery_and_gym() {
  return {
      {"crib", {1.2, 1.3}, {0.65, 0.7}, {0.9, 1.0}, {"white", "brown", "beige", "pink", "blue"},
       [](Parts& p, double h) {
         for (double u : {0.0, p.w() - 0.05})
           for (double v : {0.0, p.d() - 0.05}) p.box("post", u, u + 0.05, v, v + 0.05, 0, h, p.main());
         p.box("base", 0.05, p.w() - 0.05, 0.05, p.d() - 0.05, 0.3, 0.34, p.main());
         p.box("mattress", 0.05, p.w() - 0.05, 0.05, p.d() - 0.05, 0.34, 0.44, kWhite);
         for (double v : {0.0, p.d() - 0.03}) {
           p.box("rail", 0.05, p.w() - 0.05, v, v + 0.03, h - 0.05, h, p.main());
           for (double u = 0.12; u < p.w() - 0.1; u += 0.1) p.box("slat", u, u + 0.02, v + 0.005, v + 0.025, 0.34, h - 0.05, p.main());
         }
         for (double u : {0.0, p.w() - 0.03}) p.box("end", u, u + 0.03, 0.05, p.d() - 0.05, 0.34, h, p.main());
       }},
      {"changing table", {0.8, 1.0}, {0.5, 0.6}, {0.9, 1.0}, {"white", "brown", "beige"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d(), 0, h - 0.08, p.main());
         p.box("pad", 0.03, p.w() - 0.03, 0.03, p.d() - 0.03, h - 0.08, h, rgb4({0.7f, 0.85f, 0.95f}));
         for (int i = 0; i < 2; ++i)
           p.box("drawer", 0.03, p.w() - 0.03, p.d(), p.d() + 0.01, 0.06 + i * 0.4, 0.42 + i * 0.4, p.shade(0.9));
       }},
      {"toy chest", {0.7, 0.9}, {0.4, 0.5}, {0.45, 0.55}, {"red", "blue", "yellow", "green", "orange", "pink"},
       [](Parts& p, double h) {
         p.box("chest", 0, p.w(), 0, p.d(), 0, h - 0.05, p.main());
         p.box("lid", -0.01, p.w() + 0.01, -0.01, p.d() + 0.01, h - 0.05, h, p.shade(0.8));
         p.box("toy", 0.1, 0.3, 0.1, 0.3, h, h + 0.2, kObjectColours[p.rng().below(kObjectColours.size())].rgb);
       }},
      {"rocking chair", {0.6, 0.7}, {0.8, 0.9}, {1.0, 1.1}, {"brown", "white", "black"},
       [](Parts& p, double h) {
         p.box("runner", 0.04, 0.08, 0, p.d(), 0, 0.05, p.main());
         p.box("runner", p.w() - 0.08, p.w() - 0.04, 0, p.d(), 0, 0.05, p.main());
         for (double u : {0.04, p.w() - 0.08})
           for (double v : {0.15, p.d() - 0.2}) p.box("leg", u, u + 0.04, v, v + 0.04, 0.05, 0.42, p.main());
         p.box("seat", 0, p.w(), 0.1, p.d() - 0.12, 0.42, 0.46, p.main());
         p.box("back", 0.02, p.w() - 0.02, 0.1, 0.15, 0.46, h, p.main());
         p.box("arm", 0, 0.05, 0.1, p.d() - 0.12, 0.62, 0.65, p.main());
         p.box("arm", p.w() - 0.05, p.w(), 0.1, p.d() - 0.12, 0.62, 0.65, p.main());
       }},
      {"treadmill", {0.7, 0.85}, {1.6, 1.9}, {1.3, 1.4}, {"black", "grey", "silver"},
       [](Parts& p, double h) {
         // The deck stands over the 0.3 m step mesh-graph climbs: nobody walks onto it.
         p.box("deck", 0, p.w(), 0, p.d(), 0.05, 0.33, p.main());
         p.box("belt", 0.1, p.w() - 0.1, 0.3, p.d() - 0.05, 0.33, 0.34, rgb4({0.2f, 0.2f, 0.2f}));
         p.box("upright", 0, 0.05, 0.1, 0.2, 0.33, h - 0.1, kMetal);
         p.box("upright", p.w() - 0.05, p.w(), 0.1, 0.2, 0.33, h - 0.1, kMetal);
         p.box("console", 0, p.w(), 0.05, 0.35, h - 0.15, h, kBlack);
       }},
      {"exercise bike", {0.5, 0.6}, {1.0, 1.2}, {1.1, 1.3}, {"black", "red", "grey", "blue"},
       [](Parts& p, double h) {
         p.box("base", 0.05, p.w() - 0.05, 0, 0.08, 0, 0.06, kBlack);
         p.box("base", 0.05, p.w() - 0.05, p.d() - 0.08, p.d(), 0, 0.06, kBlack);
         p.box("frame", p.w() / 2 - 0.04, p.w() / 2 + 0.04, 0.05, p.d() - 0.05, 0.06, 0.14, p.main());
         p.box("flywheel", p.w() / 2 - 0.05, p.w() / 2 + 0.05, 0.1, 0.5, 0.14, 0.55, p.main());
         p.box("handle post", p.w() / 2 - 0.03, p.w() / 2 + 0.03, 0.15, 0.21, 0.55, h - 0.1, kMetal);
         p.box("handlebar", 0.05, p.w() - 0.05, 0.15, 0.25, h - 0.1, h, kBlack);
         p.box("seat post", p.w() / 2 - 0.03, p.w() / 2 + 0.03, p.d() - 0.35, p.d() - 0.29, 0.14, 0.8, kMetal);
         p.box("seat", p.w() / 2 - 0.13, p.w() / 2 + 0.13, p.d() - 0.45, p.d() - 0.2, 0.8, 0.87, kBlack);
       }},
      {"weight bench", {0.5, 0.6}, {1.2, 1.4}, {1.2, 1.3}, {"black", "red", "blue", "grey"},
       [](Parts& p, double h) {
         p.box("pad", 0.12, p.w() - 0.12, 0.3, p.d(), 0.4, 0.48, p.main());
         p.box("leg", p.w() / 2 - 0.04, p.w() / 2 + 0.04, 0.35, 0.43, 0, 0.4, kMetal);
         p.box("leg", p.w() / 2 - 0.04, p.w() / 2 + 0.04, p.d() - 0.1, p.d() - 0.02, 0, 0.4, kMetal);
         p.box("upright", 0.02, 0.07, 0.05, 0.1, 0, h - 0.1, kMetal);
         p.box("upright", p.w() - 0.07, p.w() - 0.02, 0.05, 0.1, 0, h - 0.1, kMetal);
         p.box("bar", 0, p.w(), 0.06, 0.09, h - 0.1, h - 0.07, kMetal);
         p.box("plate", 0, 0.03, 0, 0.15, h - 0.18, h + 0.0, kBlack);
         p.box("plate", p.w() - 0.03, p.w(), 0, 0.15, h - 0.18, h + 0.0, kBlack);
       }},
      {"dumbbell rack", {1.0, 1.3}, {0.4, 0.5}, {0.8, 0.9}, {"black", "grey", "silver"},
       [](Parts& p, double h) {
         p.box("frame", 0, 0.04, 0, p.d(), 0, h, p.main());
         p.box("frame", p.w() - 0.04, p.w(), 0, p.d(), 0, h, p.main());
         for (double z : {0.35, h - 0.04}) {
           p.box("tier", 0.04, p.w() - 0.04, 0.05, p.d() - 0.05, z, z + 0.04, p.main());
           for (double u = 0.08; u + 0.1 < p.w() - 0.04; u += 0.16)
             p.box("dumbbell", u, u + 0.1, 0.08, p.d() - 0.08, z + 0.04, z + 0.14, p.rng().uniform() < 0.5 ? kBlack : kMetal);
         }
       }},
      {"yoga mat", {0.6, 0.65}, {1.7, 1.85}, {0.01, 0.01}, {"purple", "blue", "green", "pink", "teal"},
       [](Parts& p, double h) { p.box("mat", 0, p.w(), 0, p.d(), 0, h, p.main()); }},
  };
}

// The music room, the hall's benches and consoles.
std::vector<Category> studio_and_hall() {
  return {
      {"globe", {0.45, 0.55}, {0.45, 0.55}, {0.9, 1.1}, {"blue", "brown", "beige"},
       [](Parts& p, double h) {
         p.box("base", 0.05, p.w() - 0.05, 0.05, p.d() - 0.05, 0, 0.05, kDarkWood);
         p.box("stand", p.w() / 2 - 0.025, p.w() / 2 + 0.025, p.d() / 2 - 0.025, p.d() / 2 + 0.025, 0.05, h - 0.4, kDarkWood);
         const double r = 0.2, c = p.w() / 2, e = p.d() / 2, z = h - 0.2;
         p.box("sphere", c - r, c + r, e - r * 0.6, e + r * 0.6, z - r * 0.6, z + r * 0.6, p.main());
         p.box("sphere", c - r * 0.6, c + r * 0.6, e - r, e + r, z - r * 0.6, z + r * 0.6, rgb4({0.25f, 0.5f, 0.25f}));
         p.box("sphere", c - r * 0.6, c + r * 0.6, e - r * 0.6, e + r * 0.6, z - r, z + r, p.main());
       }},
      {"piano", {1.4, 1.55}, {0.55, 0.65}, {1.1, 1.3}, {"black", "brown", "white"},
       [](Parts& p, double h) {
         p.box("body", 0, p.w(), 0, p.d() - 0.25, 0, h, p.main());
         p.box("key bed", 0, p.w(), p.d() - 0.25, p.d(), 0.64, 0.7, p.main());
         p.box("white keys", 0.05, p.w() - 0.05, p.d() - 0.2, p.d() - 0.02, 0.7, 0.72, kWhite);
         p.box("black keys", 0.05, p.w() - 0.05, p.d() - 0.2, p.d() - 0.12, 0.72, 0.73, kBlack);
         p.box("leg", 0.03, 0.09, p.d() - 0.08, p.d() - 0.02, 0, 0.64, p.main());
         p.box("leg", p.w() - 0.09, p.w() - 0.03, p.d() - 0.08, p.d() - 0.02, 0, 0.64, p.main());
         p.box("music desk", 0.3, p.w() - 0.3, p.d() - 0.27, p.d() - 0.25, 0.85, 1.05, p.shade(0.8));
       }},
      {"piano bench", {0.7, 0.8}, {0.35, 0.4}, {0.48, 0.52}, {"black", "brown"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.06, h, p.main());
         p.legs(0.05, 0.02, h - 0.06, p.main());
       }},
      {"drum kit", {1.4, 1.6}, {1.2, 1.4}, {1.0, 1.2}, {"red", "black", "blue", "silver", "white"},
       [](Parts& p, double h) {
         p.box("bass drum", p.w() / 2 - 0.28, p.w() / 2 + 0.28, 0.1, 0.5, 0, 0.56, p.main());
         p.box("tom", p.w() / 2 - 0.35, p.w() / 2 - 0.05, 0.15, 0.4, 0.62, 0.8, p.main());
         p.box("tom", p.w() / 2 + 0.05, p.w() / 2 + 0.35, 0.15, 0.4, 0.62, 0.8, p.main());
         p.box("snare", p.w() / 2 - 0.5, p.w() / 2 - 0.2, 0.55, 0.85, 0.55, 0.68, kMetal);
         p.box("snare stand", p.w() / 2 - 0.37, p.w() / 2 - 0.33, 0.68, 0.72, 0, 0.55, kMetal);
         for (double u : {0.08, p.w() - 0.26}) {
           p.box("cymbal stand", u + 0.14, u + 0.18, 0.2, 0.24, 0, h - 0.02, kMetal);
           p.box("cymbal", u - 0.04, u + 0.36, 0.02, 0.42, h - 0.02, h, rgb4({0.8f, 0.65f, 0.25f}));
         }
         p.box("stool", p.w() / 2 - 0.18, p.w() / 2 + 0.18, p.d() - 0.36, p.d(), 0, 0.5, kBlack);
       }},
      {"guitar", {0.4, 0.45}, {0.3, 0.35}, {1.0, 1.1}, {"red", "brown", "black", "white", "blue", "yellow"},
       [](Parts& p, double h) {
         p.box("stand", 0.02, p.w() - 0.02, 0.02, p.d() - 0.02, 0, 0.04, kBlack);
         p.box("body", 0.02, p.w() - 0.02, p.d() / 2 - 0.05, p.d() / 2 + 0.05, 0.08, 0.52, p.main());
         p.box("neck", p.w() / 2 - 0.03, p.w() / 2 + 0.03, p.d() / 2 - 0.02, p.d() / 2 + 0.02, 0.52, h - 0.15, kDarkWood);
         p.box("head", p.w() / 2 - 0.05, p.w() / 2 + 0.05, p.d() / 2 - 0.02, p.d() / 2 + 0.02, h - 0.15, h, kDarkWood);
       }},
      {"music stand", {0.45, 0.5}, {0.35, 0.4}, {1.2, 1.3}, {"black", "silver"},
       [](Parts& p, double h) {
         p.box("base", 0.02, p.w() - 0.02, 0.05, p.d() - 0.05, 0, 0.03, p.main());
         p.box("pole", p.w() / 2 - 0.015, p.w() / 2 + 0.015, p.d() / 2 - 0.015, p.d() / 2 + 0.015, 0.03, h - 0.3, p.main());
         p.box("desk", 0, p.w(), p.d() / 2 - 0.02, p.d() / 2 + 0.02, h - 0.32, h, p.main());
         p.box("sheet music", 0.05, p.w() - 0.05, p.d() / 2 + 0.02, p.d() / 2 + 0.025, h - 0.3, h - 0.02, kWhite);
       }},
      {"speaker", {0.3, 0.4}, {0.3, 0.35}, {0.9, 1.1}, {"black", "brown", "white", "grey"},
       [](Parts& p, double h) {
         p.box("cabinet", 0, p.w(), 0, p.d(), 0, h, p.main());
         p.box("woofer", 0.04, p.w() - 0.04, p.d(), p.d() + 0.01, 0.15, 0.15 + p.w() - 0.08, kBlack);
         p.box("tweeter", p.w() / 2 - 0.05, p.w() / 2 + 0.05, p.d(), p.d() + 0.01, h - 0.2, h - 0.1, kMetal);
       }},
      {"bench", {1.0, 1.5}, {0.35, 0.45}, {0.45, 0.5}, {"brown", "black", "white", "grey"},
       [](Parts& p, double h) {
         p.box("seat", 0, p.w(), 0, p.d(), h - 0.05, h, p.main());
         p.box("end", 0.03, 0.07, 0, p.d(), 0, h - 0.05, p.shade(0.85));
         p.box("end", p.w() - 0.07, p.w() - 0.03, 0, p.d(), 0, h - 0.05, p.shade(0.85));
         p.box("cushion", 0.05, p.w() - 0.05, 0.03, p.d() - 0.03, h, h + 0.05, kObjectColours[p.rng().below(kObjectColours.size())].rgb);
       }},
      {"console table", {0.9, 1.3}, {0.3, 0.4}, {0.75, 0.85}, {"brown", "black", "white"},
       [](Parts& p, double h) {
         p.box("top", 0, p.w(), 0, p.d(), h - 0.03, h, p.main());
         p.legs(0.04, 0.02, h - 0.03, p.main());
         p.box("vase", p.w() * 0.7, p.w() * 0.7 + 0.12, 0.1, 0.22, h, h + 0.3, kObjectColours[p.rng().below(kObjectColours.size())].rgb);
       }},
  };
}

// Every category, the groups in this order (furniture_categories() lists them so).
const std::vector<Category>& catalogue() {
  static const std::vector<Category> c = [] {
    std::vector<Category> all;
    for (auto group : {living_room, kitchen_and_dining, bedroom_and_bathroom, office_laundry_and_storage, nursery_and_gym,
                       studio_and_hall})
      for (Category& category : group()) all.push_back(std::move(category));
    return all;
  }();
  return c;
}

const Category& category(const std::string& name) {
  for (auto& c : catalogue())
    if (name == c.name) return c;
  throw std::logic_error("furniture: no category " + name);
}

// How a rule places its pieces.
enum class Place { kWall, kCentre, kBeside, kAround, kFront };
struct Satellite {
  const char* category;
  int min, max;
  Place place;
};
struct Rule {
  const char* category;
  int min, max;
  Place place;
  std::vector<Satellite> satellites;
};

const std::vector<Rule>& rules_for(const std::string& type) {
  static const std::map<std::string, std::vector<Rule>> rules = {
      {"living room",
       {{"sofa", 1, 1, Place::kWall, {}}, {"tv", 1, 1, Place::kWall, {}}, {"coffee table", 0, 1, Place::kCentre, {}},
        {"armchair", 0, 2, Place::kWall, {}}, {"plant", 0, 2, Place::kWall, {}}, {"floor lamp", 0, 1, Place::kWall, {}},
        {"bookshelf", 0, 1, Place::kWall, {}}, {"side table", 0, 1, Place::kWall, {}}}},
      {"kitchen",
       {{"counter", 1, 2, Place::kWall, {}}, {"fridge", 1, 1, Place::kWall, {}}, {"stove", 1, 1, Place::kWall, {}},
        {"dining table", 0, 1, Place::kCentre, {{"chair", 2, 4, Place::kAround}}}, {"dishwasher", 0, 1, Place::kWall, {}},
        {"plant", 0, 1, Place::kWall, {}}}},
      {"bedroom",
       {{"bed", 1, 1, Place::kWall, {{"nightstand", 1, 2, Place::kBeside}}}, {"wardrobe", 0, 1, Place::kWall, {}},
        {"dresser", 0, 1, Place::kWall, {}}, {"floor lamp", 0, 1, Place::kWall, {}}, {"plant", 0, 1, Place::kWall, {}},
        {"armchair", 0, 1, Place::kWall, {}}}},
      {"bathroom",
       {{"toilet", 1, 1, Place::kWall, {}}, {"sink", 1, 1, Place::kWall, {}}, {"bathtub", 0, 1, Place::kWall, {}},
        {"shower", 0, 1, Place::kWall, {}}, {"towel rack", 0, 1, Place::kWall, {}}, {"laundry basket", 0, 1, Place::kWall, {}}}},
      {"dining room",
       {{"dining table", 1, 1, Place::kCentre, {{"chair", 4, 6, Place::kAround}}}, {"dresser", 0, 1, Place::kWall, {}},
        {"plant", 0, 2, Place::kWall, {}}, {"console table", 0, 1, Place::kWall, {}}}},
      {"office",
       {{"desk", 1, 1, Place::kWall, {{"office chair", 1, 1, Place::kFront}}}, {"bookshelf", 0, 2, Place::kWall, {}},
        {"filing cabinet", 0, 1, Place::kWall, {}}, {"plant", 0, 1, Place::kWall, {}}, {"armchair", 0, 1, Place::kWall, {}}}},
      {"laundry room",
       {{"washing machine", 1, 1, Place::kWall, {}}, {"dryer", 1, 1, Place::kWall, {}}, {"ironing board", 0, 1, Place::kWall, {}},
        {"laundry basket", 0, 2, Place::kWall, {}}, {"storage shelf", 0, 1, Place::kWall, {}}}},
      {"closet",
       {{"wardrobe", 1, 2, Place::kWall, {}}, {"shoe rack", 1, 1, Place::kWall, {}}, {"coat rack", 0, 1, Place::kWall, {}},
        {"dresser", 0, 1, Place::kWall, {}}, {"storage shelf", 0, 1, Place::kWall, {}}}},
      {"nursery",
       {{"crib", 1, 1, Place::kWall, {}}, {"changing table", 1, 1, Place::kWall, {}}, {"toy chest", 0, 1, Place::kWall, {}},
        {"rocking chair", 0, 1, Place::kWall, {}}, {"plant", 0, 1, Place::kWall, {}}}},
      {"gym",
       {{"weight bench", 1, 1, Place::kWall, {}}, {"treadmill", 0, 1, Place::kWall, {}}, {"exercise bike", 0, 1, Place::kWall, {}},
        {"dumbbell rack", 0, 1, Place::kWall, {}}, {"yoga mat", 0, 1, Place::kWall, {}}}},
      {"library",
       {{"bookshelf", 2, 4, Place::kWall, {}}, {"reading table", 0, 1, Place::kCentre, {{"chair", 1, 2, Place::kAround}}},
        {"armchair", 0, 2, Place::kWall, {}}, {"floor lamp", 0, 1, Place::kWall, {}}, {"globe", 0, 1, Place::kWall, {}}}},
      {"music room",
       {{"piano", 1, 1, Place::kWall, {{"piano bench", 1, 1, Place::kFront}}}, {"drum kit", 0, 1, Place::kWall, {}},
        {"guitar", 0, 2, Place::kWall, {}}, {"music stand", 0, 1, Place::kWall, {}}, {"speaker", 0, 2, Place::kWall, {}},
        {"armchair", 0, 1, Place::kWall, {}}}},
      {"hallway",
       {{"bench", 0, 1, Place::kWall, {}}, {"coat rack", 0, 1, Place::kWall, {}}, {"plant", 0, 1, Place::kWall, {}},
        {"console table", 0, 1, Place::kWall, {}}}},
      {"staircase", {}}};
  return rules.at(type);
}

struct Piece {
  std::string category;
  Frame frame;
  double height;
};

// Where satellites of an anchor go (its frame a): beside it along its wall, in front of it facing
// it, or around it (a table: its long sides, facing it).
std::vector<Frame> satellite_frames(const Frame& a, const Satellite& s, int n, double w, double d) {
  std::vector<Frame> out;
  const double gap = 0.05;
  auto at = [&](double u0, double u1, double v0, double v1, int facing) { out.push_back({a.world(u0, u1, v0, v1), facing, a.z0}); };
  // The facing, in the world, of a frame whose front looks back at a from a's front side (kFront)
  // or from either long side (kAround): 0 ↔ 1 and 2 ↔ 3 turn it around.
  const int back_at_a = a.facing ^ 1;
  if (s.place == Place::kBeside) {
    at(-gap - w, -gap, 0, d, a.facing);
    if (n > 1) at(a.width() + gap, a.width() + gap + w, 0, d, a.facing);
  } else if (s.place == Place::kFront) {
    at(a.width() / 2 - w / 2, a.width() / 2 + w / 2, a.depth() - 0.15, a.depth() - 0.15 + d, back_at_a);
  } else {  // around: chairs along both long sides (u), facing the table
    const int per_side = (n + 1) / 2;
    for (int i = 0; i < n; ++i) {
      const int side = i % 2, k = i / 2;
      const double slot = a.width() / per_side, u = slot * k + slot / 2;
      if (side == 0) at(u - w / 2, u + w / 2, -gap - d, -gap, a.facing);  // behind the back edge, looking at it
      else at(u - w / 2, u + w / 2, a.depth() + gap, a.depth() + gap + d, back_at_a);
    }
  }
  return out;
}
}  // namespace

namespace {
// Doorways and windows on the line of a room's side, as world intervals along it (0.1 m wider,
// for their frames).
std::vector<std::array<double, 2>> openings_along(const House& h, int floor, bool along_x, double line) {
  std::vector<std::array<double, 2>> out;
  for (auto& w : h.walls) {
    if (w.floor != floor || (w.from[1] == w.to[1]) != along_x || (along_x ? w.from[1] : w.from[0]) != line) continue;
    const double start = along_x ? w.from[0] : w.from[1];
    for (auto& o : w.openings) out.push_back({start + o[0] - 0.1, start + o[1] + 0.1});
    for (auto& o : w.windows) out.push_back({start + o[0] - 0.1, start + o[1] + 0.1});
  }
  return out;
}

// Rugs (on the floor, in the middle), paintings and mirrors (on walls, clear of openings and of
// tall furniture standing in front of them).
void decorate_room(House& h, int r, const Rect& in, Rng& rng, double density) {
  const HouseRoom& room = h.rooms[size_t(r)];
  const double z0 = h.floor_z(room.floor);
  auto add = [&](const char* cat, const char* colour, std::vector<HousePart> parts) {
    const NamedColour& c = object_colour(colour);
    HouseObject obj{cat, c.name, rgb4(c.rgb), r, {}, {}, std::move(parts)};
    set_bounds(obj);
    h.objects.push_back(std::move(obj));
  };
  static const std::vector<std::string> rugged = {"living room", "bedroom", "nursery", "library", "dining room", "office", "music room"};
  const double rw = in.x1 - in.x0, rd = in.y1 - in.y0;
  if (std::count(rugged.begin(), rugged.end(), room.type) && rw > 2.2 && rd > 2.2 && rng.uniform() < 0.8 * density) {
    const double w = mm(std::min(2.8, rw - 1.2) * (0.6 + 0.4 * rng.uniform())), d = mm(std::min(2.2, rd - 1.2) * (0.6 + 0.4 * rng.uniform()));
    const double cx = mm((in.x0 + in.x1) / 2 + (rng.uniform() - 0.5) * 0.4), cy = mm((in.y0 + in.y1) / 2 + (rng.uniform() - 0.5) * 0.4);
    const char* colour = kObjectColours[rng.below(kObjectColours.size())].name;
    add("rug", colour, {{"rug", {mm(cx - w / 2), mm(cy - d / 2), z0}, {mm(cx + w / 2), mm(cy + d / 2), mm(z0 + 0.012)},
                         object_colour(colour).rgb, kRugPatterns[rng.below(kRugPatterns.size())]}});
  }
  const bool mirrors = room.type == "bathroom" || room.type == "closet" || room.type == "gym" || room.type == "hallway";
  const int hangings = int(std::lround((mirrors ? 1 : rng.below(3)) * density));
  for (int k = 0; k < hangings; ++k)
    for (int attempt = 0; attempt < 10; ++attempt) {
      const bool mirror = mirrors && k == 0;
      const double w = mm(mirror ? 0.5 + 0.4 * rng.uniform() : 0.5 + 0.7 * rng.uniform());
      const double ht = mm(mirror ? 0.7 + 0.4 * rng.uniform() : 0.4 + 0.5 * rng.uniform());
      const double bottom = mm((mirror ? 1.0 : 1.2) + 0.3 * rng.uniform());
      const int side = int(rng.below(4));  // on the wall at y0, y1, x0, x1
      const bool along_x = side < 2;
      const double lo = along_x ? in.x0 : in.y0, hi = along_x ? in.x1 : in.y1;
      if (hi - lo < w + 0.4) continue;
      const double a = mm(lo + 0.2 + (hi - lo - w - 0.4) * rng.uniform());
      const double line = side == 0 ? room.box[2] : side == 1 ? room.box[3] : side == 2 ? room.box[0] : room.box[1];
      bool clear = true;
      for (auto& o : openings_along(h, room.floor, along_x, line)) clear = clear && (a + w < o[0] || a > o[1]);
      const double face = side == 0 ? in.y0 : side == 1 ? in.y1 : side == 2 ? in.x0 : in.x1, sign = side % 2 == 0 ? 1 : -1;
      const double t0 = std::min(face, face + sign * 0.03), t1 = std::max(face, face + sign * 0.03);
      const Rect foot = along_x ? Rect{a, a + w, t0, t1} : Rect{t0, t1, a, a + w};
      for (auto& ob : h.objects)
        if (ob.room == r && ob.max[2] - z0 > bottom - 0.1 && foot.gap({ob.min[0], ob.max[0], ob.min[1], ob.max[1]}) < 0.15) clear = false;
      if (!clear) continue;
      auto part = [&](const char* name, double inset, double z_a, double z_b, double t_a, double t_b, std::array<float, 3> rgb, std::string tex) {
        const double u0 = a + inset, u1 = a + w - inset, f0 = std::min(face + sign * t_a, face + sign * t_b), f1 = std::max(face + sign * t_a, face + sign * t_b);
        const Rect b = along_x ? Rect{u0, u1, f0, f1} : Rect{f0, f1, u0, u1};
        return HousePart{name, {mm(b.x0), mm(b.y0), mm(z0 + z_a)}, {mm(b.x1), mm(b.y1), mm(z0 + z_b)}, rgb4(rgb), tex};
      };
      if (mirror)
        add("mirror", "silver", {part("frame", 0, bottom, bottom + ht, 0, 0.02, kMetal, ""),
                                 part("glass", 0.04, bottom + 0.04, bottom + ht - 0.04, 0.02, 0.025, {0.7f, 0.78f, 0.85f}, "")});
      else {
        const char* frame = rng.uniform() < 0.5 ? "black" : "brown";
        add("painting", frame, {part("frame", 0, bottom, bottom + ht, 0, 0.025, object_colour(frame).rgb, ""),
                                part("canvas", 0.04, bottom + 0.04, bottom + ht - 0.04, 0.025, 0.03, {1, 1, 1},
                                     kPaintings[rng.below(kPaintings.size())])});
      }
      break;
    }
}

}  // namespace

void house_detail::set_bounds(HouseObject& o) {
  o.min = {1e30, 1e30, 1e30};
  o.max = {-1e30, -1e30, -1e30};
  for (auto& p : o.parts)
    for (size_t k = 0; k < 3; ++k) o.min[k] = std::min(o.min[k], p.min[k]), o.max[k] = std::max(o.max[k], p.max[k]);
}

std::vector<std::string> house_detail::furniture_categories() {
  std::vector<std::string> out;
  for (auto& c : catalogue()) out.push_back(c.name);
  return out;
}

double house_detail::furniture_size_fraction(const HouseObject& o) {
  for (auto& c : catalogue())
    if (o.category == c.name) {
      const double lo = std::max(c.width[0], c.depth[0]), hi = std::max(c.width[1], c.depth[1]);
      const double size = std::max(o.max[0] - o.min[0], o.max[1] - o.min[1]);
      return hi > lo ? std::clamp((size - lo) / (hi - lo), 0.0, 1.0) : -1;
    }
  return -1;
}

void house_detail::furnish_room(House& h, int r, const std::vector<Rect>& keep_clear, const HouseOptions& o, Rng& rng) {
  const HouseRoom& room = h.rooms[size_t(r)];
  const double half_wall = h.wall_thickness / 2 + 0.02;  // pieces stand 2 cm off the wall
  const Rect in{room.box[0] + half_wall, room.box[1] - half_wall, room.box[2] + half_wall, room.box[3] - half_wall};
  const double z0 = h.floor_z(room.floor);
  std::vector<Rect> groups;  // placed groups' footprints
  auto fits = [&](const Rect& b) {
    if (b.x0 < in.x0 - 1e-9 || b.x1 > in.x1 + 1e-9 || b.y0 < in.y0 - 1e-9 || b.y1 > in.y1 + 1e-9) return false;
    for (auto& z : keep_clear)
      if (b.gap(z) <= 0) return false;
    return true;
  };
  for (const Rule& rule : rules_for(room.type)) {
    const int wanted = int(std::lround((rule.min + double(rng.below(size_t(rule.max - rule.min + 1)))) * o.object_density));
    const Category& cat = category(rule.category);
    for (int k = 0; k < wanted; ++k) {
      for (int attempt = 0; attempt < 16; ++attempt) {
        const double w = pick(cat.width, rng), d = pick(cat.depth, rng), ht = pick(cat.height, rng);
        Frame f;
        f.z0 = z0;
        if (rule.place == Place::kCentre) {
          const double cx = mm((in.x0 + in.x1) / 2 + (rng.uniform() - 0.5) * 0.6), cy = mm((in.y0 + in.y1) / 2 + (rng.uniform() - 0.5) * 0.6);
          const bool along_x = (in.x1 - in.x0) >= (in.y1 - in.y0);
          f.facing = along_x ? 0 : 2;
          const double fx = along_x ? w : d, fy = along_x ? d : w;
          f.foot = {mm(cx - fx / 2), mm(cx + fx / 2), mm(cy - fy / 2), mm(cy + fy / 2)};
        } else {
          const int side = int(rng.below(4));  // against the wall at y0, y1, x0, x1: facing +y, −y, +x, −x
          f.facing = side;
          const double along0 = side < 2 ? in.x0 : in.y0, along1 = side < 2 ? in.x1 : in.y1;
          if (along1 - along0 < w) continue;
          const double a = mm(along0 + (along1 - along0 - w) * rng.uniform());
          if (side == 0) f.foot = {a, a + w, in.y0, mm(in.y0 + d)};
          if (side == 1) f.foot = {a, a + w, mm(in.y1 - d), in.y1};
          if (side == 2) f.foot = {in.x0, mm(in.x0 + d), a, a + w};
          if (side == 3) f.foot = {mm(in.x1 - d), in.x1, a, a + w};
        }
        std::vector<Piece> group = {{cat.name, f, ht}};
        Rect bounds = f.foot;
        bool ok = fits(f.foot);
        for (const Satellite& s : rule.satellites) {
          if (!ok) break;
          const Category& sc = category(s.category);
          const int n = s.min + int(rng.below(size_t(s.max - s.min + 1)));
          const double sw = pick(sc.width, rng), sd = pick(sc.depth, rng), sh = pick(sc.height, rng);
          for (const Frame& sf : satellite_frames(f, s, n, sw, sd)) {
            if (!fits(sf.foot)) continue;  // a satellite that does not fit is left out, not the group
            group.push_back({sc.name, sf, sh});
            bounds = {std::min(bounds.x0, sf.foot.x0), std::max(bounds.x1, sf.foot.x1), std::min(bounds.y0, sf.foot.y0),
                      std::max(bounds.y1, sf.foot.y1)};
          }
        }
        if (ok && rule.place == Place::kCentre)  // a table group keeps 1 m from the walls all round
          ok = bounds.x0 >= in.x0 + kFurnitureGap && bounds.x1 <= in.x1 - kFurnitureGap && bounds.y0 >= in.y0 + kFurnitureGap &&
               bounds.y1 <= in.y1 - kFurnitureGap;
        for (auto& g : groups) ok = ok && bounds.gap(g) >= kFurnitureGap;
        if (!ok) continue;
        for (const Piece& piece : group) {
          const Category& pc = category(piece.category);
          const NamedColour& c = object_colour(pc.colours[rng.below(pc.colours.size())]);
          HouseObject obj;
          obj.category = pc.name;
          obj.colour = c.name;
          obj.rgb = rgb4(c.rgb);
          obj.room = r;
          Parts parts(piece.frame, obj.rgb, rng, &obj.parts);
          pc.build(parts, piece.height);
          set_bounds(obj);
          h.objects.push_back(std::move(obj));
        }
        groups.push_back(bounds);
        break;
      }
    }
  }
  if (o.decor) decorate_room(h, r, in, rng, o.object_density);
}

}  // namespace navforge
