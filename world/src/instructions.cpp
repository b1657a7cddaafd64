#include "navforge/world/instructions.h"

#include <algorithm>
#include <cmath>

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
std::string object_name(const HouseObject& o) { return o.colour + " " + o.category; }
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

int viewpoint_room(const House& house, const HouseGraph& g, int viewpoint) {
  const Vec3& p = g.position(viewpoint);
  return house.room_at(p[0], p[1], p[2] - kCameraHeight);
}

std::string house_instruction(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                              const std::vector<StepAction>& steps, Rng& rng) {
  auto pick = [&](std::initializer_list<const char*> options) {
    return std::string(*(options.begin() + rng.below(options.size())));
  };
  // Runs of consecutive steps in one room: (room, first step, last step); a flight of stairs
  // (a stairwell's run followed by the stairwell on the next floor) is one run that changes floor.
  struct Run {
    int room;
    size_t first, last;
    int to_floor = -1;  // the floor a flight arrives at, else -1
  };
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
  std::vector<std::string> clauses;
  auto room_name = [&](int r) { return the(house.rooms[size_t(r)].name()); };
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
  auto turn_words = [&](Turn t) -> std::string {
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
    return (up ? pick({"go up the staircase", "climb the staircase", "walk up the staircase", "take the staircase up"})
               : pick({"go down the staircase", "walk down the staircase", "take the staircase down", "descend the staircase"})) +
           " to the " + floor_name(run.to_floor);
  };

  const Turn first_turn = turn_of(steps.front().rel_heading);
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
      const Turn t = turn_of(steps[runs[k - 1].last].rel_heading);
      const bool hall = house.rooms[size_t(run.room)].type == "hallway";
      std::string c;
      if (run.to_floor >= 0) c = (t == Turn::kStraight ? "" : turn_words(t) + " and ") + flight(run);
      else if (t == Turn::kStraight) c = pick({"go straight into ", "continue into ", "walk into ", "enter "}) + room_name(run.room);
      else if (hall && k + 1 < runs.size()) c = turn_words(t) + pick({" into ", " down "}) + room_name(run.room);
      else c = turn_words(t) + pick({" into ", " and enter ", " and go into "}) + room_name(run.room);
      clauses.push_back(c);
      if (k + 1 < runs.size()) {
        if (const HouseObject* o = passed_object(run); o && rng.uniform() < 0.6)
          clauses.push_back(pick({"walk past ", "pass ", "go past ", "continue past "}) + the(object_name(*o)));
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
    stop = pick({"stop next to ", "wait by ", "stop in front of ", "stop beside ", "wait next to "}) + the(object_name(*near));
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
