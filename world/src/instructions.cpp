#include "navforge/world/instructions.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "navforge/formats/error.h"
#include "house_internal.h"
#include "text_internal.h"

namespace navforge {

namespace {
// Distance from point p to the axis-aligned footprint of an object.
double distance_to_box(const HouseObject& o, double x, double y) {
  const double dx = std::max({o.min[0] - x, 0.0, x - o.max[0]}), dy = std::max({o.min[1] - y, 0.0, y - o.max[1]});
  return std::hypot(dx, dy);
}
// Distance from an object's footprint to the segment a–b (sampled every 10 cm: plenty for phrasing).
double distance_to_segment(const HouseObject& o, const Vec3& a, const Vec3& b) {
  const double len = std::hypot(b[0] - a[0], b[1] - a[1]);
  const int n = std::max(1, int(len / 0.1));
  double best = 1e9;
  for (int i = 0; i <= n; ++i) {
    const double f = double(i) / n;
    best = std::min(best, distance_to_box(o, a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])));
  }
  return best;
}
std::string the(const std::string& what) { return "the " + what; }

// Rugs lie underfoot, doors and railings are the house's structure: none is a landmark to pass
// or stop by.
bool is_landmark(const HouseObject& o) { return o.category != "rug" && o.category != "door" && o.category != "railing"; }

// The synonym tables below: a key's names, each naming that key alone; `absent` when the table
// does not list it.
using NameTable = std::map<std::string, std::vector<std::string>>;
std::vector<std::string> names_in(const NameTable& table, const std::string& key, std::vector<std::string> absent) {
  auto it = table.find(key);
  return it == table.end() ? absent : it->second;
}

// Other names a category goes by ("couch" for "sofa"), its own name when none: an instruction draws one.
const NameTable& category_table() {
  static const NameTable names = {
      {"sofa", {"sofa", "couch", "settee"}}, {"armchair", {"armchair", "easy chair"}},
      {"tv", {"tv", "television", "tv screen", "flat screen"}}, {"plant", {"plant", "potted plant", "houseplant"}},
      {"floor lamp", {"floor lamp", "standing lamp", "lamp", "standard lamp"}}, {"bookshelf", {"bookshelf", "bookcase", "shelf of books"}},
      {"counter", {"counter", "kitchen counter", "worktop", "countertop"}}, {"fridge", {"fridge", "refrigerator"}},
      {"stove", {"stove", "cooker", "oven", "range"}}, {"dining table", {"dining table", "table"}},
      {"reading table", {"reading table", "table", "study table"}}, {"coffee table", {"coffee table", "low table", "tea table"}},
      {"bathtub", {"bathtub", "tub", "bath"}}, {"sink", {"sink", "basin", "washbasin", "vanity"}},
      {"wardrobe", {"wardrobe", "armoire"}}, {"dresser", {"dresser", "chest of drawers", "bureau"}},
      {"nightstand", {"nightstand", "bedside table", "night table"}}, {"desk", {"desk", "writing desk", "computer desk"}},
      {"office chair", {"office chair", "desk chair", "swivel chair"}}, {"washing machine", {"washing machine", "washer", "laundry machine"}},
      {"dryer", {"dryer", "tumble dryer"}}, {"piano", {"piano", "upright piano"}}, {"drum kit", {"drum kit", "drums", "drum set"}},
      {"painting", {"painting", "picture", "artwork", "framed picture", "canvas", "poster"}}, {"rug", {"rug", "carpet", "mat"}},
      {"exercise bike", {"exercise bike", "stationary bike"}}, {"treadmill", {"treadmill", "running machine"}},
      {"crib", {"crib", "cot", "baby bed"}}, {"speaker", {"speaker", "loudspeaker", "stereo speaker"}}, {"console table", {"console table", "side board"}},
      {"side table", {"side table", "end table", "small table"}}, {"chair", {"chair", "seat"}},
      {"bed", {"bed", "double bed"}}, {"shower", {"shower", "shower stall", "shower cubicle"}},
      {"toilet", {"toilet", "loo", "lavatory"}}, {"towel rack", {"towel rack", "towel rail", "towel holder"}},
      {"filing cabinet", {"filing cabinet", "file cabinet"}}, {"laundry basket", {"laundry basket", "clothes hamper", "hamper"}},
      {"storage shelf", {"storage shelf", "storage rack", "shelving unit"}}, {"shoe rack", {"shoe rack", "shoe shelf"}},
      {"coat rack", {"coat rack", "coat stand", "hat stand"}}, {"changing table", {"changing table", "baby changer"}},
      {"toy chest", {"toy chest", "toy box"}}, {"rocking chair", {"rocking chair", "rocker"}},
      {"weight bench", {"weight bench", "lifting bench"}}, {"dumbbell rack", {"dumbbell rack", "rack of weights"}},
      {"yoga mat", {"yoga mat", "exercise mat"}}, {"globe", {"globe", "world globe"}},
      {"piano bench", {"piano bench", "piano stool"}}, {"guitar", {"guitar", "acoustic guitar"}},
      {"music stand", {"music stand", "sheet music stand"}}, {"mirror", {"mirror", "wall mirror", "looking glass"}},
      {"dishwasher", {"dishwasher", "dish washer"}}, {"ironing board", {"ironing board", "ironing table"}}};
  return names;
}
std::vector<std::string> category_names(const std::string& category) {
  return names_in(category_table(), category, {category});
}
// A colour's names, all naming that one palette entry (furniture.cpp's kObjectColours and
// house_layout.cpp's kWallColours share the names).
std::vector<std::string> colour_names(const std::string& colour) {
  static const NameTable names = {
      {"grey", {"grey", "gray"}},        {"purple", {"purple", "violet"}}, {"teal", {"teal", "turquoise"}},
      {"beige", {"beige", "cream"}},     {"silver", {"silver", "metallic"}}, {"red", {"red", "crimson"}},
      {"orange", {"orange", "amber"}},   {"brown", {"brown", "chocolate"}},  {"pink", {"pink", "rose"}},
      {"blue", {"blue", "navy", "cobalt"}}, {"yellow", {"yellow", "mustard"}}, {"black", {"black", "charcoal"}},
      {"white", {"white", "ivory"}},     {"green", {"green", "emerald"}}};
  return names_in(names, colour, {colour});
}
std::string colour_word(const std::string& colour, Rng& rng) {
  const std::vector<std::string> names = colour_names(colour);
  return names[rng.below(names.size())];
}
// "the large green sofa": the size word only for a piece at either end of its category's range.
std::string object_name(const HouseObject& o, Rng& rng) {
  const std::vector<std::string> names = category_names(o.category);
  const double size = house_detail::furniture_size_fraction(o);
  std::string adjective;
  if (size >= 0.75) adjective = std::vector<std::string>{"large ", "big ", "wide ", "sizeable "}[rng.below(4)];
  else if (size >= 0 && size <= 0.25) adjective = std::vector<std::string>{"small ", "little ", "narrow ", "compact "}[rng.below(4)];
  // A category without other names draws nothing for its name.
  return adjective + colour_word(o.colour, rng) + " " + (names.size() > 1 ? names[rng.below(names.size())] : names[0]);
}

// How walls of a pattern and floors of a material are spoken of (each phrase names that one
// pattern or material: a room described by it stays told apart from the others); none for a
// pattern or material the tables do not know.
std::vector<std::string> wall_words(const std::string& pattern) {
  static const NameTable w = {
      {"plaster", {"plain walls", "painted walls", "bare walls"}},
      {"stripes", {"striped walls", "striped wallpaper", "stripy wallpaper"}},
      {"dots", {"dotted walls", "spotted wallpaper", "polka dot wallpaper"}},
      {"checks", {"checked walls", "chequered wallpaper", "checkered walls"}},
      {"diamonds", {"diamond wallpaper", "diamond patterned walls", "harlequin wallpaper"}},
      {"brick", {"brick walls", "exposed brick", "brickwork"}},
      {"panels", {"panelled walls", "wood panelling", "paneled walls"}}};
  return names_in(w, pattern, {});
}
std::vector<std::string> floor_words(const std::string& material) {
  static const NameTable w = {
      {"wood", {"wooden floor", "wood floor", "floorboards", "hardwood floor"}},
      {"parquet", {"parquet floor", "parquet", "herringbone floor"}},
      {"tiles", {"tiled floor", "tile floor", "floor tiles"}},
      {"large tiles", {"large tiles", "big floor tiles", "large tiled floor"}},
      {"carpet", {"carpeted floor", "carpet", "fitted carpet"}},
      {"stone", {"stone floor", "flagstones", "slate floor"}},
      {"concrete", {"concrete floor", "bare concrete", "cement floor"}}};
  return names_in(w, material, {});
}
// Other names of a room type ("lounge" for "living room"); no name is another type's or a prefix
// of one, so each names its type alone. A type not listed goes by its own name.
const NameTable& room_type_table() {
  static const NameTable names = {
      {"living room", {"living room", "lounge", "sitting room", "family room"}},
      {"kitchen", {"kitchen", "kitchenette"}},
      {"bathroom", {"bathroom", "washroom", "restroom", "powder room"}},
      {"bedroom", {"bedroom", "bedchamber", "sleeping quarters"}},
      {"dining room", {"dining room", "dining area", "breakfast room", "eating area"}},
      {"office", {"office", "study", "workroom"}},
      {"hallway", {"hallway", "corridor", "passageway"}},
      {"laundry room", {"laundry room", "utility room", "laundry area"}},
      {"closet", {"closet", "storage room", "dressing room"}},
      {"nursery", {"nursery", "baby room", "playroom", "kids room"}},
      {"gym", {"gym", "exercise room", "workout room", "fitness room"}},
      {"library", {"library", "reading room", "book room"}},
      {"music room", {"music room", "practice room", "studio", "band room"}}};
  return names;
}
std::vector<std::string> room_type_names(const std::string& type) { return names_in(room_type_table(), type, {type}); }
// The stairwell's names (room_description_groups): a room type that has no other.
const std::vector<std::string> kStaircaseNames = {"staircase", "stairwell"};
// A rug's texture (furniture.cpp's kRugPatterns) as an adjective.
std::string rug_pattern_word(const HouseObject& rug) {
  const std::string t = rug.parts.empty() ? "" : rug.parts.front().texture;
  if (t == "rug border") return "bordered ";
  if (t == "rug stripes") return "striped ";
  if (t == "rug checks") return "checked ";
  return "";
}
using text_detail::capitalise;
// mesh-graph's cameras stand 1.5 m above their floor (GraphOptions::camera_height).
constexpr double kCameraHeight = 1.5;
// A floor by its ordinal ("the second floor", "the second level"); the highest of a house of
// several is also "the top floor", the lowest "the ground level".
std::string floor_name(const House& house, int floor, Rng& rng) {
  static const char* names[] = {"second", "third", "fourth", "fifth"};
  std::vector<std::string> options;
  if (floor == 0) options = {"ground floor", "ground level", "bottom floor"};
  else for (const char* w : {" floor", " level", " storey"}) options.push_back(std::string(names[std::min(floor, 4) - 1]) + w);
  if (floor > 0 && floor == house.floors - 1) options.insert(options.end(), {"top floor", "upper floor"});
  return options[rng.below(options.size())];
}
enum class Turn { kStraight, kLeft, kRight, kAround };
Turn turn_of(double rel_heading) {
  const double deg = rel_heading * 180 / kPi;
  if (std::abs(deg) < 25) return Turn::kStraight;
  if (std::abs(deg) > 135) return Turn::kAround;
  return deg > 0 ? Turn::kRight : Turn::kLeft;
}
}  // namespace

namespace {
// The ways of naming room r, in groups: by its colour, its walls, its floor, a piece of furniture
// no other room holds, its rug; each group's phrasings (room type and landmark synonyms) name the
// same thing. An instruction picks a group, then a phrasing, so that no way of naming a room
// crowds out the others by having more synonyms.
std::vector<std::vector<std::string>> room_description_groups(const House& house, int r) {
  const HouseRoom& room = house.rooms[size_t(r)];
  if (room.type == "staircase") return {{the(kStaircaseNames[0]), the(kStaircaseNames[1])}};
  const std::vector<std::string> types = room_type_names(room.type);
  std::vector<std::vector<std::string>> out;
  auto group = [&](const std::vector<std::string>& landmarks) {  // "the <type> with the <landmark>"
    std::vector<std::string> g;
    for (auto& t : types)
      for (auto& l : landmarks)
        for (const char* with : {" with the ", " that has the ", " containing the "}) g.push_back("the " + t + with + l);
    out.push_back(std::move(g));
  };
  out.emplace_back();
  for (auto& c : colour_names(room.colour))  // colour and type: unique in the house
    for (auto& t : types) out.back().push_back("the " + c + " " + t);
  // By its walls or floor, when no other room of its type shares them.
  bool walls = true, floors = true;
  for (size_t i = 0; i < house.rooms.size(); ++i)
    if (int(i) != r && house.rooms[i].type == room.type) {
      walls = walls && house.rooms[i].wall_pattern != room.wall_pattern;
      floors = floors && house.rooms[i].floor_material != room.floor_material;
    }
  if (const auto w = wall_words(room.wall_pattern); walls && !w.empty()) group(w);
  if (const auto f = floor_words(room.floor_material); floors && !f.empty()) group(f);
  // By a piece of furniture no other room of the house holds (not a door, rug or painting).
  for (auto& o : house.objects) {
    if (o.room != r || !is_landmark(o) || o.category == "painting" || o.category == "mirror") continue;
    bool unique = true;
    for (auto& other : house.objects) unique = unique && (other.category != o.category || other.room == r);
    if (unique) {
      group(category_names(o.category));
      break;
    }
  }
  // By its rug, when no other room of its type has a rug of that colour ("the bedroom with the green rug").
  for (auto& o : house.objects) {
    if (o.room != r || o.category != "rug") continue;
    bool unique = true;
    for (auto& other : house.objects)
      unique = unique && !(other.category == "rug" && other.room != r && other.colour == o.colour &&
                           house.rooms[size_t(other.room)].type == room.type);
    if (unique) group({o.colour + " rug", o.colour + " " + rug_pattern_word(o) + "rug", o.colour + " carpet"});
    break;
  }
  return out;
}
}  // namespace

std::vector<std::string> room_descriptions(const House& house, int r) {
  std::vector<std::string> out;
  for (auto& g : room_description_groups(house, r)) out.insert(out.end(), g.begin(), g.end());
  return out;
}

int viewpoint_room(const House& house, const HouseGraph& g, int viewpoint) {
  const Vec3& p = g.position(viewpoint);
  return house.room_at(p[0], p[1], p[2] - kCameraHeight);
}

std::vector<std::string> named_room_types(const std::string& instruction) {
  // Every name an instruction may say, longest first so that "kitchen counter" (a counter) and
  // "study table" (a table) are read as the objects they are, not as a kitchen and an office.
  static const std::vector<std::pair<std::string, std::string>> names = [] {
    std::vector<std::pair<std::string, std::string>> v;  // (name, room type; "" for an object)
    for (const auto& [type, list] : room_type_table())
      for (const auto& n : list) v.emplace_back(n, type);
    for (const auto& n : kStaircaseNames) v.emplace_back(n, "staircase");
    for (const auto& [category, list] : category_table())
      for (const auto& n : list) v.emplace_back(n, "");
    std::stable_sort(v.begin(), v.end(), [](const auto& a, const auto& b) { return a.first.size() > b.first.size(); });
    return v;
  }();
  std::string text = instruction;
  for (char& c : text) c = char(std::tolower(static_cast<unsigned char>(c)));
  const auto letter = [&](size_t i) { return i < text.size() && std::isalpha(static_cast<unsigned char>(text[i])); };
  std::vector<std::string> types;
  for (size_t i = 0; i < text.size();) {
    if (!letter(i) || (i > 0 && letter(i - 1))) {  // not at a word's start
      ++i;
      continue;
    }
    size_t advance = 1;
    for (const auto& [name, type] : names)
      if (text.compare(i, name.size(), name) == 0 && !letter(i + name.size())) {
        if (!type.empty()) types.push_back(type);
        advance = name.size();
        break;
      }
    i += advance;
  }
  return types;
}

RoomNaming score_room_naming(const std::string& houses_dir, const std::string& connectivity_dir,
                             const std::string& instructions_file,
                             const std::vector<std::pair<const R2RPath*, std::string>>& instructions) {
  struct Scan {
    House house;
    HouseGraph graph;
  };
  std::map<std::string, Scan> scans;
  const auto room_type = [&](const R2RPath& p, const std::string& viewpoint) -> std::string {
    auto it = scans.find(p.scan);
    if (it == scans.end())
      it = scans.emplace(p.scan, Scan{read_house(house_file(houses_dir, p.scan)), HouseGraph::load(connectivity_dir, p.scan)}).first;
    const int v = it->second.graph.index(viewpoint);
    if (v < 0)
      throw InputError(instructions_file, "path_id " + std::to_string(p.path_id),
                       "viewpoint " + viewpoint + " is not in scan " + p.scan + " of " + connectivity_dir);
    const int r = viewpoint_room(it->second.house, it->second.graph, v);
    return r < 0 ? "" : it->second.house.rooms[size_t(r)].type;
  };
  RoomNaming score;
  std::map<std::string, size_t> starts, goals;
  for (const auto& [path, text] : instructions) {
    ++score.instructions;
    if (path->path.empty()) throw InputError(instructions_file, "path_id " + std::to_string(path->path_id), "has no viewpoints");
    const std::vector<std::string> named = named_room_types(text);
    if (named.empty()) continue;
    ++score.naming;
    const std::string start = room_type(*path, path->path.front()), goal = room_type(*path, path->path.back());
    score.start_named += named.front() == start;
    score.goal_named += named.back() == goal;
    ++starts[start];
    ++goals[goal];
  }
  for (const auto& [type, n] : starts) score.start_majority = std::max(score.start_majority, n);
  for (const auto& [type, n] : goals) score.goal_majority = std::max(score.goal_majority, n);
  return score;
}

namespace {
// Runs of consecutive steps in one room: (room, first step, last step); a flight of stairs
// (a stairwell's run followed by the stairwell on the next floor) is one run that changes floor.
struct Run {
  int room;
  size_t first, last;
  int to_floor = -1;  // the floor a flight arrives at, else -1
};
std::vector<Run> room_runs(const House& house, const HouseGraph& g, const std::vector<int>& walk) {
  std::vector<Run> runs;
  auto staircase = [&](int r) { return house.rooms[size_t(r)].type == "staircase"; };
  for (size_t i = 0; i < walk.size(); ++i) {
    const int r = viewpoint_room(house, g, walk[i]);
    if (r < 0) continue;
    if (!runs.empty() && runs.back().room == r) {
      runs.back().last = i;
    } else if (!runs.empty() && staircase(r) && staircase(runs.back().room) &&
               house.rooms[size_t(r)].floor != house.rooms[size_t(runs.back().room)].floor) {
      runs.back().last = i;
      runs.back().to_floor = house.rooms[size_t(r)].floor;
      runs.back().room = r;  // named by where it arrives
    } else {
      runs.push_back({r, i, i});
    }
  }
  return runs;
}
char turn_letter(Turn t) { return t == Turn::kLeft ? 'L' : t == Turn::kRight ? 'R' : t == Turn::kAround ? 'A' : 'S'; }
}  // namespace

std::string turn_skeleton(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                          const std::vector<StepAction>& steps) {
  const std::vector<Run> runs = room_runs(house, g, walk);
  std::string out;
  auto add = [&](Turn t) {
    if (t != Turn::kStraight) out += turn_letter(t);
  };
  auto flight = [&](const Run& r) {
    if (r.to_floor >= 0) out += r.to_floor > house.rooms[size_t(viewpoint_room(house, g, walk[r.first]))].floor ? 'U' : 'D';
  };
  if (!steps.empty()) add(turn_of(steps.front().rel_heading));
  if (!runs.empty()) flight(runs[0]);
  for (size_t k = 1; k < runs.size(); ++k) {
    add(turn_of(steps[runs[k - 1].last].rel_heading));
    flight(runs[k]);
  }
  return out;
}

bool turns_identify_goal(const House& house, const HouseGraph& g, const AllPairs& paths, const std::vector<int>& walk,
                         double heading) {
  const std::string own = turn_skeleton(house, g, walk, trajectory_actions(g, walk, heading, AgentModel::kContinuous));
  const Vec3& goal = g.position(walk.back());
  std::vector<int> other;
  for (int v = 0; v < g.size(); ++v) {
    const int hops = paths.hops(walk.front(), v);
    if (hops < 2 || hops > 8) continue;
    const Vec3& p = g.position(v);
    if (std::hypot(p[0] - goal[0], p[1] - goal[1]) <= 3 && std::abs(p[2] - goal[2]) < 1) continue;  // a success anyway
    paths.path(walk.front(), v, &other);
    if (turn_skeleton(house, g, other, trajectory_actions(g, other, heading, AgentModel::kContinuous)) == own) return false;
  }
  return true;
}

namespace {

// One instruction being written: the house, the walk and its steps, and the RNG every choice
// draws from, in the order of the code below (reordering the draws changes every instruction).
// Without turn words (name_turns false) every turn is "straight": the clauses name where to go.
class InstructionWriter {
 public:
  InstructionWriter(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                    const std::vector<StepAction>& steps, Rng& rng, bool name_turns)
      : house(house), g(g), walk(walk), steps(steps), rng(rng), name_turns(name_turns), runs(room_runs(house, g, walk)) {}

  std::string write() {
    std::vector<std::string> clauses = route_clauses();
    clauses.push_back(stop_clause());
    return joined(clauses);
  }

 private:
  std::string pick(std::initializer_list<const char*> options) {
    return std::string(*(options.begin() + rng.below(options.size())));
  }
  std::string room_name(int r) {
    const std::vector<std::vector<std::string>> groups = room_description_groups(house, r);
    const std::vector<std::string>& group = groups[rng.below(groups.size())];
    return group[rng.below(group.size())];
  }
  // The landmark passed closest (within 1 m) on a run, if any.
  const HouseObject* passed_object(const Run& run) const {
    const HouseObject* best = nullptr;
    double best_d = 1.0;
    for (auto& o : house.objects) {
      if (o.room != run.room || !is_landmark(o)) continue;
      for (size_t i = run.first; i < run.last && i + 1 < walk.size(); ++i) {
        const double d = distance_to_segment(o, g.position(walk[i]), g.position(walk[i + 1]));
        if (d < best_d) best_d = d, best = &o;
      }
    }
    return best;
  }
  // " on your left" / " on your right" for an object passed on a run (by the side of the step
  // nearest to it), or nothing half the time.
  std::string side_of(const Run& run, const HouseObject& o) {
    if (rng.uniform() < 0.5) return "";
    const double cx = (o.min[0] + o.max[0]) / 2, cy = (o.min[1] + o.max[1]) / 2;
    double best = 1e9, cross = 0;
    for (size_t i = run.first; i < run.last && i + 1 < walk.size(); ++i) {
      const Vec3 &a = g.position(walk[i]), &b = g.position(walk[i + 1]);
      const double d = std::hypot((a[0] + b[0]) / 2 - cx, (a[1] + b[1]) / 2 - cy);
      if (d < best) best = d, cross = (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]);
    }
    // Always "on/to your/the left": instruction_stats.py does not read those as turns.
    return cross > 0 ? pick({" on your left", " to your left", " on the left", " on your left hand side"})
                     : pick({" on your right", " to your right", " on the right", " on your right hand side"});
  }
  // `deg`: the turn's size, for "slight" (under 60 degrees) and "sharp" (over 110) phrasings.
  std::string turn_words(Turn t, double deg = 90) {
    if (!name_turns) t = Turn::kStraight;
    deg = std::abs(deg);
    if ((t == Turn::kLeft || t == Turn::kRight) && (deg < 60 || deg > 110) && rng.uniform() < 0.5) {
      const std::string side = t == Turn::kLeft ? "left" : "right";
      return deg < 60 ? pick({"turn slightly ", "make a slight ", "go slightly "}) + side
                      : pick({"make a sharp ", "turn sharply ", "take a sharp "}) + side;
    }
    switch (t) {
      case Turn::kLeft:
        return pick({"turn left", "make a left", "go left", "take a left", "bear left", "hang a left", "veer left", "swing left",
                     "head left", "turn left here"});
      case Turn::kRight:
        return pick({"turn right", "make a right", "go right", "take a right", "bear right", "hang a right", "veer right",
                     "swing right", "head right", "turn right here"});
      case Turn::kAround: return pick({"turn around", "turn back", "head back", "spin around", "turn yourself around"});
      default:
        return pick({"go straight", "walk forward", "continue straight", "keep going straight", "head forward",
                     "carry on ahead", "proceed forward", "move ahead", "keep walking", "walk straight ahead"});
    }
  }
  // A flight: up or down the staircase to the floor it arrives at.
  std::string flight(const Run& run) {
    const int from = house.rooms[size_t(viewpoint_room(house, g, walk[run.first]))].floor;
    const bool up = run.to_floor > from;
    const std::string to = pick({" to the ", " all the way to the "});
    if (!name_turns)
      return pick({"take the staircase", "follow the staircase", "use the staircase", "take the stairs", "use the stairs",
                   "follow the steps"}) + std::string(" to the ") + floor_name(house, run.to_floor, rng);
    return (up ? pick({"go up the staircase", "climb the staircase", "walk up the staircase", "take the staircase up",
                       "go upstairs", "head upstairs", "climb the stairs", "walk up the steps", "climb one flight"}) + to
               : pick({"go down the staircase", "walk down the staircase", "take the staircase down", "descend the staircase",
                       "go downstairs", "head downstairs", "walk down the stairs", "go down the steps",
                       "descend one flight"}) + std::string(" to the ")) +
           floor_name(house, run.to_floor, rng);
  }
  // "the middle of " when the goal is in the central third of its room's box (both ways), "the
  // corner of " when it is within 1.2 m of two of its walls, else nothing.
  std::string where_in(int r, const Vec3& end) {
    const std::array<double, 4>& b = house.rooms[size_t(r)].box;
    const double fx = (end[0] - b[0]) / (b[1] - b[0]), fy = (end[1] - b[2]) / (b[3] - b[2]);
    if (std::abs(fx - 0.5) < 1.0 / 6 && std::abs(fy - 0.5) < 1.0 / 6)
      return pick({"the middle of ", "the centre of "});
    if (std::min(end[0] - b[0], b[1] - end[0]) < 1.2 && std::min(end[1] - b[2], b[3] - end[1]) < 1.2)
      return pick({"the corner of ", "a corner of "});
    return "";
  }

  // The clauses of the way: out of the first room (or across it), then one per room entered, with
  // a landmark passed on the way now and then.
  std::vector<std::string> route_clauses() {
    std::vector<std::string> clauses;
    const Turn first_turn = name_turns ? turn_of(steps.front().rel_heading) : Turn::kStraight;
    const double first_deg = steps.front().rel_heading * 180 / kPi;
    if (runs.size() <= 1) {
      const std::string where = runs.empty() ? "the house" : room_name(runs[0].room);
      std::string s = first_turn == Turn::kStraight ? "" : turn_words(first_turn, first_deg) + " and ";
      if (!runs.empty() && runs[0].to_floor >= 0) s += flight(runs[0]);
      else s += pick({"walk across ", "go through ", "cross ", "walk through ", "make your way across ", "head across ",
                      "move through ", "travel through ", "navigate through "}) + where;
      clauses.push_back(s);
    } else {
      std::string s = first_turn == Turn::kStraight ? "" : turn_words(first_turn, first_deg) + " and ";
      if (runs[0].to_floor >= 0) s += flight(runs[0]);
      else s += pick({"leave ", "exit ", "walk out of ", "go out of ", "step out of ", "head out of ", "make your way out of ",
                      "get out of ", "depart from "}) +
                room_name(runs[0].room);
      clauses.push_back(s);
      for (size_t k = 1; k < runs.size(); ++k) {
        const Run& run = runs[k];
        // The turn taken on entering: at the step that leaves the previous room.
        const Turn t = name_turns ? turn_of(steps[runs[k - 1].last].rel_heading) : Turn::kStraight;
        const double deg = steps[runs[k - 1].last].rel_heading * 180 / kPi;
        const bool hall = house.rooms[size_t(run.room)].type == "hallway";
        std::string c;
        if (run.to_floor >= 0) c = (t == Turn::kStraight ? "" : turn_words(t, deg) + " and ") + flight(run);
        else if (t == Turn::kStraight)
          c = (rng.uniform() < 0.2 ? turn_words(Turn::kStraight) + " into "
                                   : pick({"go straight into ", "continue into ", "walk into ", "enter ", "step into ",
                                           "proceed into ", "make your way into ", "head into ", "go through the doorway into ",
                                           "pass through the door into ", "go through the entrance into ",
                                           "walk through the opening into "})) +
              room_name(run.room);
        else if (hall && k + 1 < runs.size()) c = turn_words(t, deg) + pick({" into ", " down ", " along "}) + room_name(run.room);
        else c = turn_words(t, deg) + pick({" into ", " and enter ", " and go into ", " and step into ", " through the door into "}) +
                 room_name(run.room);
        clauses.push_back(c);
        if (k + 1 < runs.size()) {
          if (const HouseObject* o = passed_object(run); o && rng.uniform() < 0.6)
            clauses.push_back(pick({"walk past ", "pass ", "go past ", "continue past ", "walk by ", "keep going past ",
                                    "go by ", "move past ", "head past ", "walk alongside ", "you will pass ",
                                    "you will see ", "you should notice ", "stroll past ", "wander past "}) +
                              the(object_name(*o, rng)) + side_of(run, *o));
        }
      }
    }
    return clauses;
  }

  // Where to stop: next to a piece of furniture when one is close, else in the room.
  std::string stop_clause() {
    const Vec3& end = g.position(walk.back());
    const HouseObject* near = nullptr;
    double near_d = 1.3;
    const int end_floor = house.floor_at(end[2] - kCameraHeight);
    for (auto& o : house.objects) {
      if (!is_landmark(o) || house.rooms[size_t(o.room)].floor != end_floor) continue;
      const double d = distance_to_box(o, end[0], end[1]);
      if (d < near_d) near_d = d, near = &o;
    }
    const int last_room = runs.empty() ? -1 : runs.back().room;
    const std::string where = last_room >= 0 ? where_in(last_room, end) : "";
    // A second piece within 1.3 m on the far side of the goal (over 120 degrees from the nearest,
    // seen from it): the goal is between them.
    const HouseObject* other_side = nullptr;
    if (near) {
      auto bearing = [&](const HouseObject& o) {
        return std::atan2((o.min[1] + o.max[1]) / 2 - end[1], (o.min[0] + o.max[0]) / 2 - end[0]);
      };
      for (auto& o : house.objects) {
        if (&o == near || !is_landmark(o) || o.category == near->category ||
            house.rooms[size_t(o.room)].floor != end_floor || distance_to_box(o, end[0], end[1]) >= 1.3)
          continue;
        const double apart = std::abs(std::remainder(bearing(o) - bearing(*near), 2 * kPi));
        if (apart > 2 * kPi / 3) {
          other_side = &o;
          break;
        }
      }
    }
    // A window within 1.3 m of the goal, on its floor (walls' windows: offsets along the wall from `from`).
    bool by_window = false;
    for (auto& w : house.walls) {
      if (w.floor != end_floor) continue;
      const double len = std::hypot(w.to[0] - w.from[0], w.to[1] - w.from[1]);
      for (auto& win : w.windows) {
        const double f = (win[0] + win[1]) / 2 / std::max(len, 1e-9);
        const double x = w.from[0] + f * (w.to[0] - w.from[0]), y = w.from[1] + f * (w.to[1] - w.from[1]);
        by_window = by_window || std::hypot(x - end[0], y - end[1]) < 1.3;
      }
    }
    std::string stop;
    if (other_side && rng.uniform() < 0.4)
      stop = pick({"stop between ", "wait between ", "stand between "}) + the(object_name(*near, rng)) + " and " +
             the(object_name(*other_side, rng));
    else if (by_window && !near && rng.uniform() < 0.6)
      stop = pick({"stop by the window", "wait next to the window", "stop in front of the window", "stand at the window"});
    else if (near && (last_room < 0 || rng.uniform() < 0.6))
      stop = pick({"stop next to ", "wait by ", "stop in front of ", "stop beside ", "wait next to ", "stop when you reach ",
                   "stop near ", "halt beside ", "your goal is next to ", "come to a stop next to ", "stand next to ",
                   "stop close to ", "pause beside ", "end up next to ", "finish beside ", "your destination is beside ",
                   "wait in front of ", "stand still beside ", "your stopping point is beside ",
                   "stop once you reach "}) + the(object_name(*near, rng));
    else if (last_room >= 0 && runs.size() > 1)
      stop = where.empty()
                 ? pick({"stop there", "stop just inside", "wait there", "stop once inside", "stop as soon as you enter",
                         "stop after entering", "wait just inside the door", "stop at the entrance",
                         "remain just inside"})
                 : pick({"stop in ", "wait in "}) + where + "the room";
    else if (last_room >= 0)
      stop = pick({"stop in ", "wait in ", "stop once you are in ", "end in ", "finish in ", "stay in "}) + where + room_name(last_room);
    else
      stop = "stop";
    return stop;
  }

  std::string joined(const std::vector<std::string>& clauses) {
    // Two sentences when the path is long, one otherwise; clauses joined by commas or "then", "and"
    // before the stop; a sentence may open with "first," / "next," and the like.
    std::string text;
    const size_t split = clauses.size() > 3 ? clauses.size() / 2 : clauses.size();
    for (size_t i = 0; i < clauses.size(); ++i) {
      if (i == 0 || i == split) {
        if (i) text += ". ";
        const std::string opener = rng.uniform() < 0.3 ? (i == 0 ? pick({"first, ", "from here, ", "starting here, ", "to begin, ",
                                                                          "okay, ", "alright, "})
                                                                 : pick({"then ", "after that, ", "next, ", "from there, ",
                                                                         "now ", "once there, "}))
                                                       : "";
        text += capitalise(opener + clauses[i]);
      } else {
        text += (i + 1 == clauses.size() ? pick({" and ", " and then ", ", and finally "})
                                         : pick({", ", ", ", ", then ", " and "})) + clauses[i];
      }
    }
    return text + ".";
  }

  const House& house;
  const HouseGraph& g;
  const std::vector<int>& walk;
  const std::vector<StepAction>& steps;
  Rng& rng;
  const bool name_turns;
  const std::vector<Run> runs;
};

}  // namespace

std::string house_instruction(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                              const std::vector<StepAction>& steps, Rng& rng, bool name_turns) {
  return InstructionWriter(house, g, walk, steps, rng, name_turns).write();
}

size_t write_path_instructions(const std::string& paths_file, const std::string& out, int per_path, uint64_t seed,
                             const std::function<const HouseGraph&(const std::string& scan)>& graph_of,
                             const DescribePath& describe) {
  if (per_path < 1) throw OptionError("per_path", "must be positive");
  std::vector<R2RPath> paths = read_r2r(paths_file);
  for (size_t i = 0; i < paths.size(); ++i) {
    R2RPath& p = paths[i];
    const std::string record = "record " + std::to_string(i) + " (path_id " + std::to_string(p.path_id) + ")";
    const HouseGraph& g = graph_of(p.scan);
    const std::vector<int> walk = g.walk(p.path, paths_file, record);
    // The template describes the path itself, so its turns follow the true direction of travel.
    const std::vector<StepAction> steps = trajectory_actions(g, walk, p.heading, AgentModel::kContinuous);
    if (steps.empty()) throw InputError(paths_file, record, "consecutive viewpoints are not neighbours");
    Rng rng(hash_combine(seed, uint64_t(p.path_id)));
    p.instructions.clear();
    for (int k = 0; k < per_path; ++k) p.instructions.push_back(describe(p, g, walk, steps, rng));
  }
  write_r2r(out, paths);
  return paths.size();
}

}  // namespace navforge
