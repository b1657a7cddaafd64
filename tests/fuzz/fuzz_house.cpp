// The synthetic world's files: the house JSON (rooms, walls, stairs, objects and their parts),
// as make-house-instructions and the tests read it, and the lighting JSON render-skyboxes reads.
// The same bytes go to both readers (the seeds hold one of each).
#include "fuzz_util.h"
#include "navforge/mesh/lighting.h"
#include "navforge/world/house.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string f = fuzz::scratch_file("fuzz_house.json", data, size);
  fuzz::refusals_are_input_errors([&] { (void)read_house(f); });
  fuzz::refusals_are_input_errors([&] { (void)read_lighting(f); });
  return 0;
}
