#pragma once
// Work on several threads, and a clock, for every library (the executables' own plumbing —
// options, exit codes — is in common/, navforge/common/tool.h).
#include <cstddef>
#include <functional>
#include <string>

namespace navforge {

// Calls fn(i) for i in [0, n) on `threads` threads (dynamic scheduling). The first exception
// thrown by any call is rethrown here after all threads stop. fn must not depend on the order.
void parallel_for(size_t n, int threads, const std::function<void(size_t)>& fn);

// Produces items 0 .. n − 1 on `threads` workers, each into one of a few reused buffers, and
// hands them to consume on the calling thread in order, while the items after them are still
// being produced: output formatted in parallel and written in sequence, the writing overlapped
// with the formatting. An exception from either stops the rest and is rethrown here.
void ordered_pipeline(size_t n, int threads, const std::function<void(size_t, std::string&)>& produce,
                      const std::function<void(size_t, const std::string&)>& consume);

double now_seconds();

}  // namespace navforge
