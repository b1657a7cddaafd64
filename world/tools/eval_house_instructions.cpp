// eval-house-instructions: how often instructions for paths in synthetic houses (a speaker's, or
// make-house-instructions' own) name the rooms their paths start and end in, against the house
// files' truth (score_room_naming in navforge/world/instructions.h). BLEU (eval-speaker) says how
// much an instruction reads like the references; this says whether it is right about the rooms.
#include <cstdio>

#include "navforge/common/options.h"
#include "navforge/common/tool.h"
#include "navforge/formats/error.h"
#include "navforge/formats/r2r.h"
#include "navforge/world/instructions.h"

using namespace navforge;

int main(int argc, char** argv) {
  CLI::App app{"Score the rooms instructions name against the rooms their paths start and end in (synthetic houses).",
               "eval-house-instructions"};
  std::string houses, connectivity, instructions;
  bool first_only = false;
  app.add_option("--instructions", instructions, "R2R file of instructions (synth-instructions or make-house-instructions output)")
      ->required();
  app.add_option("--houses", houses, "make-houses' output folder (<scan>/<scan>_house.json)")->required();
  add_connectivity_option(app, &connectivity);
  app.add_flag("--first", first_only, "score the first instruction of each path only (as eval-speaker does), not every one");
  return tool_main(app, argc, argv, [&] {
    const std::vector<R2RPath> paths = read_r2r(instructions);
    std::vector<std::pair<const R2RPath*, std::string>> spoken;
    for (const R2RPath& p : paths)
      for (size_t k = 0; k < (first_only ? std::min<size_t>(1, p.instructions.size()) : p.instructions.size()); ++k)
        spoken.emplace_back(&p, p.instructions[k]);
    if (spoken.empty()) throw InputError(instructions, "", "holds no instructions");
    const RoomNaming r = score_room_naming(houses, connectivity, instructions, spoken);
    const auto rate = [&](size_t n) { return r.naming ? double(n) / double(r.naming) : 0.0; };
    std::printf("rooms: the start room named first %.4f, the goal room named last %.4f (%zu of %zu instructions name a "
                "room; always the most common type: start %.4f, goal %.4f)\n",
                rate(r.start_named), rate(r.goal_named), r.naming, r.instructions, rate(r.start_majority),
                rate(r.goal_majority));
  });
}
