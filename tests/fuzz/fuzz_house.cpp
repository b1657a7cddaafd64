// The synthetic world's house JSON (rooms, doors, objects), as mesh-graph, render-skyboxes and
// make-house-instructions read it.
#include "fuzz_util.h"
#include "navforge/world/house.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string f = fuzz::scratch_file("fuzz_house.json", data, size);
  fuzz::refusals_are_input_errors([&] { (void)read_house(f); });
  return 0;
}
