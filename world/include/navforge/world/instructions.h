#pragma once
// R2R-style template instructions for paths in annotated houses: the rooms a path passes
// through (by their colour and type), the turns between them computed from the geometry, the
// furniture it passes and where it stops ("Leave the blue bedroom, turn left into the hallway,
// walk past the white lamp and stop in the kitchen."). They stand in for human instructions when
// the speaker is trained on the synthetic world, and are a baseline generator in their own right.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "navforge/formats/r2r.h"
#include "navforge/formats/random.h"
#include "navforge/sampler/geometry.h"
#include "navforge/sampler/house_graph.h"
#include "navforge/world/house.h"

namespace navforge {

// The ways an instruction names room r, each naming no other room of the house: "the blue
// bedroom" (colour and type), "the bedroom with the striped walls", "the kitchen with the tiled
// floor" (when no other room of its type has them), "the office with the piano" (a piece of
// furniture no other room holds), "the bedroom with the green rug" (no other room of its type has
// a rug of that colour), each with the type's and the landmark's other names ("the lounge with the
// striped wallpaper"); a stairwell is "the staircase" or "the stairwell".
std::vector<std::string> room_descriptions(const House& house, int r);

// The room a viewpoint stands in (by its floor position), -1 outside every room.
int viewpoint_room(const House& house, const HouseGraph& g, int viewpoint);

// The room types an instruction names, in its order, by the names house_instruction gives them
// ("the lounge": "living room"; "the stairwell": "staircase"); an object's name ("the kitchen
// counter") names no room. How a speaker's instructions are scored against the rooms a path
// really starts and ends in (eval-house-instructions).
std::vector<std::string> named_room_types(const std::string& instruction);

// How often instructions name the rooms their paths start and end in: the first room type each
// names against its path's start viewpoint's room, the last against the goal's. Counted over the
// instructions that name a room, beside what always naming the most common start (goal) type of
// those paths would score. InputError naming `instructions_file` and the path whose viewpoint is
// not in its scan's graph.
struct RoomNaming {
  size_t instructions = 0;  // scored
  size_t naming = 0;        // of them, naming a room
  size_t start_named = 0, goal_named = 0;        // of those, first (last) named type right
  size_t start_majority = 0, goal_majority = 0;  // the most common start (goal) type's count among those
};
RoomNaming score_room_naming(const std::string& houses_dir, const std::string& connectivity_dir,
                             const std::string& instructions_file,
                             const std::vector<std::pair<const R2RPath*, std::string>>& instructions);

// One instruction for the walk (graph indices) whose steps are trajectory_actions(g, walk, heading).
// rng picks among phrasings: the same rng state gives the same text. name_turns false: no turn
// words at all; the rooms, objects and floors along the way say where to go.
std::string house_instruction(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                              const std::vector<StepAction>& steps, Rng& rng, bool name_turns = true);

// What house_instruction's turn words say of a walk, as letters: the first turn, the turn on
// entering each next room, each flight's direction (L, R, A(round), U(p), D(own); straight unsaid).
std::string turn_skeleton(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                          const std::vector<StepAction>& steps);

// The rule that keeps template instructions from being followed by turn counting alone: does the
// walk's turn skeleton tell its goal apart from every other goal 2 to 8 hops from its start
// (more than 3 m from it, the success radius), when each is reached by its shortest path? When it
// does, make-house-instructions describes the walk without turn words (docs/mesh.md).
bool turns_identify_goal(const House& house, const HouseGraph& g, const AllPairs& paths, const std::vector<int>& walk,
                         double heading);

// The loop every template writer shares (house and grid instructions): each path of the R2R file
// `paths_file` gets `per_path` instructions describe(path, graph, walk, steps, rng), with steps
// along the path's own direction of travel (the continuous agent) and rng seeded by
// (seed, path_id); the paths are written with them to `out`. graph_of(scan) gives a scan's graph.
// Returns the number of paths. InputError naming the file and record of a path that is not a walk
// in its graph.
using DescribePath = std::function<std::string(const R2RPath& path, const HouseGraph& g, const std::vector<int>& walk,
                                               const std::vector<StepAction>& steps, Rng& rng)>;
size_t write_path_instructions(const std::string& paths_file, const std::string& out, int per_path, uint64_t seed,
                             const std::function<const HouseGraph&(const std::string& scan)>& graph_of,
                             const DescribePath& describe);

}  // namespace navforge
