// R2R-format files (paths and instructions), the reader every stage uses, and its writer's
// round trip of what it accepted.
#include <cstdlib>

#include "fuzz_util.h"
#include "navforge/formats/r2r.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string text(reinterpret_cast<const char*>(data), size);
  fuzz::refusals_are_input_errors([&] {
    const std::vector<R2RPath> paths = parse_r2r(text, "fuzz_r2r.json");
    const std::string f = fuzz::scratch_dir() + "/roundtrip.json";
    write_r2r(f, paths);
    if (read_r2r(f).size() != paths.size()) std::abort();
  });
  return 0;
}
