#pragma once
// Work on several threads, and a clock, for every library (the executables' own plumbing —
// options, exit codes — is in common/, navforge/common/tool.h).
#include <cstddef>
#include <functional>

namespace navforge {

// Calls fn(i) for i in [0, n) on `threads` threads (dynamic scheduling). The first exception
// thrown by any call is rethrown here after all threads stop. fn must not depend on the order.
void parallel_for(size_t n, int threads, const std::function<void(size_t)>& fn);

double now_seconds();

}  // namespace navforge
