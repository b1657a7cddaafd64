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

// The room a viewpoint stands in (by its floor position), -1 outside every room.
int viewpoint_room(const House& house, const HouseGraph& g, int viewpoint);

// One instruction for the walk (graph indices) whose steps are trajectory_actions(g, walk, heading).
// rng picks among phrasings: the same rng state gives the same text.
std::string house_instruction(const House& house, const HouseGraph& g, const std::vector<int>& walk,
                              const std::vector<StepAction>& steps, Rng& rng);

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
