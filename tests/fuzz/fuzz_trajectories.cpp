// eval-nav's input: an R2R submission, read and scored against a split on a small world of
// three viewpoints in a row (tests/fuzz/world).
#include "fuzz_util.h"
#include "navforge/nav/metrics.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string f = fuzz::scratch_file("submission.json", data, size);
  fuzz::refusals_are_input_errors([&] { (void)read_submission(f); });
  fuzz::refusals_are_input_errors([&] {
    (void)evaluate_navigation(NAVFORGE_FUZZ_WORLD, {{"fuzz", NAVFORGE_FUZZ_WORLD "/split.json"}}, f);
  });
  return 0;
}
