#include "navforge/world/instructions.h"

#include <algorithm>
#include <cmath>
#include <map>

#include "navforge/formats/error.h"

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

// Other names a category goes by ("couch" for "sofa"), or null: an instruction draws one.
const std::vector<std::string>* category_names(const std::string& category) {
  static const std::map<std::string, std::vector<std::string>> names = {
      {"sofa", {"sofa", "couch", "settee"}}, {"armchair", {"armchair", "easy chair"}},
      {"tv", {"tv", "television", "tv screen"}}, {"plant", {"plant", "potted plant", "houseplant"}},
      {"floor lamp", {"floor lamp", "standing lamp", "lamp"}}, {"bookshelf", {"bookshelf", "bookcase", "shelf of books"}},
      {"counter", {"counter", "kitchen counter", "worktop"}}, {"fridge", {"fridge", "refrigerator"}},
      {"stove", {"stove", "cooker", "oven"}}, {"dining table", {"dining table", "table"}},
      {"reading table", {"reading table", "table", "study table"}}, {"coffee table", {"coffee table", "low table"}},
      {"bathtub", {"bathtub", "tub", "bath"}}, {"sink", {"sink", "basin", "washbasin"}},
      {"wardrobe", {"wardrobe", "armoire"}}, {"dresser", {"dresser", "chest of drawers"}},
      {"nightstand", {"nightstand", "bedside table"}}, {"desk", {"desk", "writing desk"}},
      {"office chair", {"office chair", "desk chair", "swivel chair"}}, {"washing machine", {"washing machine", "washer"}},
      {"dryer", {"dryer", "tumble dryer"}}, {"piano", {"piano", "upright piano"}}, {"drum kit", {"drum kit", "drums"}},
      {"painting", {"painting", "picture", "artwork"}}, {"rug", {"rug", "carpet", "mat"}},
      {"exercise bike", {"exercise bike", "stationary bike"}}, {"treadmill", {"treadmill", "running machine"}},
      {"crib", {"crib", "cot"}}, {"speaker", {"speaker", "loudspeaker"}}, {"console table", {"console table", "side board"}}};
  auto it = names.find(category);
  return it == names.end() ? nullptr : &it->second;
}
std::string object_name(const HouseObject& o, Rng& rng) {
  const std::vector<std::string>* names = category_names(o.category);
  return o.colour + " " + (names ? (*names)[rng.below(names->size())] : o.category);
}

// How walls of a pattern and floors of a material are spoken of.
std::string wall_words(const std::string& pattern) {
  static const std::map<std::string, std::string> w = {{"plaster", "plain walls"},     {"stripes", "striped walls"},
                                                       {"dots", "dotted walls"},       {"checks", "checked walls"},
                                                       {"diamonds", "diamond wallpaper"}, {"brick", "brick walls"},
                                                       {"panels", "panelled walls"}};
  auto it = w.find(pattern);
  return it == w.end() ? pattern + " walls" : it->second;
}
std::string floor_words(const std::string& material) {
  static const std::map<std::string, std::string> w = {{"wood", "wooden floor"}, {"parquet", "parquet floor"},
                                                       {"tiles", "tiled floor"}, {"large tiles", "large tiles"},
                                                       {"carpet", "carpeted floor"}, {"stone", "stone floor"},
                                                       {"concrete", "concrete floor"}};
  auto it = w.find(material);
  return it == w.end() ? material + " floor" : it->second;
}
std::string capitalise(std::string s) {
  if (!s.empty()) s[0] = char(std::toupper(static_cast<unsigned char>(s[0])));
  return s;
}
// mesh-graph's cameras stand 1.5 m above their floor (GraphOptions::camera_height).
constexpr double kCameraHeight = 1.5;
std::string floor_name(int floor) {
  static const char* names[] = {"ground", "second", "third", "fourth", "fifth"};
  return std::string(names[std::min(floor, 4)]) + " floor";
}
enum class Turn { kStraight, kLeft, kRight, kAround };
Turn turn_of(double rel_heading) {
  const double deg = rel_heading * 180 / kPi;
  if (std::abs(deg) < 25) return Turn::kStraight;
  if (std::abs(deg) > 135) return Turn::kAround;
  return deg > 0 ? Turn::kRight : Turn::kLeft;
}
}  // namespace

std::vector<std::string> room_descriptions(const House& house, int r) {
  const HouseRoom& room = house.rooms[size_t(r)];
  if (room.type == "staircase") return {"the staircase"};
  std::vector<std::string> out = {"the " + room.name()};  // colour and type: unique in the house
  // By its walls or floor, when no other room of its type shares them.
  bool walls = true, floors = true;
  for (size_t i = 0; i < house.rooms.size(); ++i)
    if (int(i) != r && house.rooms[i].type == room.type) {
      walls = walls && house.rooms[i].wall_pattern != room.wall_pattern;
      floors = floors && house.rooms[i].floor_material != room.floor_material;
    }
  if (walls) out.push_back("the " + room.type + " with the " + wall_words(room.wall_pattern));
  if (floors) out.push_back("the " + room.type + " with the " + floor_words(room.floor_material));
  // By a piece of furniture no other room of the house holds (not a door, rug or painting).
  for (auto& o : house.objects) {
    if (o.room != r || o.category == "door" || o.category == "rug" || o.category == "painting" || o.category == "mirror" ||
        o.category == "railing")
      continue;
    bool unique = true;
    for (auto& other : house.objects) unique = unique && (other.category != o.category || other.room == r);
    if (unique) {
      out.push_back("the " + room.type + " with the " + o.category);
      break;
    }
  }
  return out;
}

int viewpoint_room(const House& house, const HouseGraph& g, int viewpoint) {
  const Vec3& p = g.position(viewpoint);
  return house.room_at(p[0], p[1], p[2] - kCameraHeight);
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

std::string house_instruction(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                              const std::vector<StepAction>& steps, Rng& rng, bool name_turns) {
  auto pick = [&](std::initializer_list<const char*> options) {
    return std::string(*(options.begin() + rng.below(options.size())));
  };
  const std::vector<Run> runs = room_runs(house, g, walk);
  std::vector<std::string> clauses;
  auto room_name = [&](int r) {
    const std::vector<std::string> names = room_descriptions(house, r);
    return names[rng.below(names.size())];
  };
  auto passed_object = [&](const Run& run) -> const HouseObject* {
    const HouseObject* best = nullptr;
    double best_d = 1.0;
    for (auto& o : house.objects) {
      if (o.room != run.room || o.category == "rug" || o.category == "door" || o.category == "railing") continue;
      for (size_t i = run.first; i < run.last && i + 1 < walk.size(); ++i) {
        const double d = distance_to_segment(o, g.position(walk[i]), g.position(walk[i + 1]));
        if (d < best_d) best_d = d, best = &o;
      }
    }
    return best;
  };
  // Without turn words (name_turns false) every turn is "straight": the clause names where to go.
  // " on your left" / " on your right" for an object passed on a run (by the side of the step
  // nearest to it), or nothing half the time.
  auto side_of = [&](const Run& run, const HouseObject& o) -> std::string {
    if (rng.uniform() < 0.5) return "";
    const double cx = (o.min[0] + o.max[0]) / 2, cy = (o.min[1] + o.max[1]) / 2;
    double best = 1e9, cross = 0;
    for (size_t i = run.first; i < run.last && i + 1 < walk.size(); ++i) {
      const Vec3 &a = g.position(walk[i]), &b = g.position(walk[i + 1]);
      const double d = std::hypot((a[0] + b[0]) / 2 - cx, (a[1] + b[1]) / 2 - cy);
      if (d < best) best = d, cross = (b[0] - a[0]) * (cy - a[1]) - (b[1] - a[1]) * (cx - a[0]);
    }
    return cross > 0 ? pick({" on your left", " to your left"}) : pick({" on your right", " to your right"});
  };
  auto turn_words = [&](Turn t) -> std::string {
    if (!name_turns) t = Turn::kStraight;
    switch (t) {
      case Turn::kLeft: return pick({"turn left", "make a left", "go left", "take a left", "bear left"});
      case Turn::kRight: return pick({"turn right", "make a right", "go right", "take a right", "bear right"});
      case Turn::kAround: return pick({"turn around", "turn back", "head back"});
      default: return pick({"go straight", "walk forward", "continue straight", "keep going straight", "head forward"});
    }
  };
  // A flight: up or down the staircase to the floor it arrives at.
  auto flight = [&](const Run& run) {
    const int from = house.rooms[size_t(viewpoint_room(house, g, walk[run.first]))].floor;
    const bool up = run.to_floor > from;
    if (!name_turns) return pick({"take the staircase", "follow the staircase", "use the staircase"}) + std::string(" to the ") + floor_name(run.to_floor);
    return (up ? pick({"go up the staircase", "climb the staircase", "walk up the staircase", "take the staircase up"})
               : pick({"go down the staircase", "walk down the staircase", "take the staircase down", "descend the staircase"})) +
           " to the " + floor_name(run.to_floor);
  };

  const Turn first_turn = name_turns ? turn_of(steps.front().rel_heading) : Turn::kStraight;
  if (runs.size() <= 1) {
    const std::string where = runs.empty() ? "the house" : room_name(runs[0].room);
    std::string s = first_turn == Turn::kStraight ? "" : turn_words(first_turn) + " and ";
    if (!runs.empty() && runs[0].to_floor >= 0) s += flight(runs[0]);
    else s += pick({"walk across ", "go through ", "cross ", "walk through "}) + where;
    clauses.push_back(s);
  } else {
    std::string s = first_turn == Turn::kStraight ? "" : turn_words(first_turn) + " and ";
    if (runs[0].to_floor >= 0) s += flight(runs[0]);
    else s += pick({"leave ", "exit ", "walk out of ", "go out of "}) + room_name(runs[0].room);
    clauses.push_back(s);
    for (size_t k = 1; k < runs.size(); ++k) {
      const Run& run = runs[k];
      // The turn taken on entering: at the step that leaves the previous room.
      const Turn t = name_turns ? turn_of(steps[runs[k - 1].last].rel_heading) : Turn::kStraight;
      const bool hall = house.rooms[size_t(run.room)].type == "hallway";
      std::string c;
      if (run.to_floor >= 0) c = (t == Turn::kStraight ? "" : turn_words(t) + " and ") + flight(run);
      else if (t == Turn::kStraight) c = pick({"go straight into ", "continue into ", "walk into ", "enter "}) + room_name(run.room);
      else if (hall && k + 1 < runs.size()) c = turn_words(t) + pick({" into ", " down "}) + room_name(run.room);
      else c = turn_words(t) + pick({" into ", " and enter ", " and go into "}) + room_name(run.room);
      clauses.push_back(c);
      if (k + 1 < runs.size()) {
        if (const HouseObject* o = passed_object(run); o && rng.uniform() < 0.6)
          clauses.push_back(pick({"walk past ", "pass ", "go past ", "continue past ", "walk by ", "keep going past "}) +
                            the(object_name(*o, rng)) + side_of(run, *o));
      }
    }
  }
  // Where to stop: next to a piece of furniture when one is close, else in the room.
  const Vec3& end = g.position(walk.back());
  const HouseObject* near = nullptr;
  double near_d = 1.3;
  const int end_floor = house.floor_at(end[2] - kCameraHeight);
  for (auto& o : house.objects) {
    if (o.category == "rug" || o.category == "door" || o.category == "railing") continue;
    if (house.rooms[size_t(o.room)].floor != end_floor) continue;
    const double d = distance_to_box(o, end[0], end[1]);
    if (d < near_d) near_d = d, near = &o;
  }
  const int last_room = runs.empty() ? -1 : runs.back().room;
  std::string stop;
  if (near && (last_room < 0 || rng.uniform() < 0.6))
    stop = pick({"stop next to ", "wait by ", "stop in front of ", "stop beside ", "wait next to ", "stop when you reach ",
                 "stop near ", "halt beside ", "your goal is next to "}) + the(object_name(*near, rng));
  else if (last_room >= 0 && runs.size() > 1)
    stop = pick({"stop there", "stop just inside", "wait there", "stop once inside"});
  else if (last_room >= 0)
    stop = pick({"stop in ", "wait in ", "stop once you are in "}) + room_name(last_room);
  else
    stop = "stop";
  clauses.push_back(stop);

  // Two sentences when the path is long, one otherwise; clauses joined by commas, "and" before the stop.
  std::string text;
  const size_t split = clauses.size() > 3 ? clauses.size() / 2 : clauses.size();
  for (size_t i = 0; i < clauses.size(); ++i) {
    if (i == 0 || i == split) {
      if (i) text += ". ";
      text += capitalise(clauses[i]);
    } else {
      text += (i + 1 == clauses.size() ? " and " : ", ") + clauses[i];
    }
  }
  return text + ".";
}

size_t write_path_instructions(const std::string& paths_file, const std::string& out, int per_path, uint64_t seed,
                             const std::function<const HouseGraph&(const std::string& scan)>& graph_of,
                             const DescribePath& describe) {
  if (per_path < 1) throw InputError("", "--per-path", "must be positive");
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
