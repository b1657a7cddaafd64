#pragma once
// R2R-style template instructions for paths in annotated houses: the rooms a path passes
// through (by their colour and type), the turns between them computed from the geometry, the
// furniture it passes and where it stops ("Leave the blue bedroom, turn left into the hallway,
// walk past the white lamp and stop in the kitchen."). They stand in for human instructions when
// the speaker is trained on the synthetic world, and are a baseline generator in their own right.
#include <string>
#include <vector>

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

}  // namespace navforge
