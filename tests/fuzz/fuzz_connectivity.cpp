// Matterport connectivity files, both parsers: whenever the fast path accepts a file, the careful
// path must read the same graph (the same rule for duplicate keys included).
#include <cstdlib>

#include "fuzz_util.h"
#include "navforge/formats/connectivity.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace navforge;
  const std::string text(reinterpret_cast<const char*>(data), size);
  bool fast_ok = false, careful_ok = false;
  Connectivity fast, careful;
  fuzz::refusals_are_input_errors([&] {
    fast = parse_connectivity(text, "fuzz_connectivity.json", "scan");
    fast_ok = true;
  });
  fuzz::refusals_are_input_errors([&] {
    careful = parse_connectivity_careful(text, "fuzz_connectivity.json", "scan");
    careful_ok = true;
  });
  if (fast_ok != careful_ok) std::abort();  // the two paths disagree on whether the file is good
  if (fast_ok) {
    if (fast.viewpoints.size() != careful.viewpoints.size()) std::abort();
    for (size_t i = 0; i < fast.viewpoints.size(); ++i) {
      const Viewpoint &a = fast.viewpoints[i], &b = careful.viewpoints[i];
      if (a.image_id != b.image_id || a.included != b.included || a.visible != b.visible ||
          a.unobstructed != b.unobstructed || a.pose != b.pose || a.height != b.height)
        std::abort();
    }
  }
  return 0;
}
