#pragma once
// What every navforge executable shares: exit codes, --version, threads, timing.
//
// Exit codes: 0 success, 1 bad input or usage (message names file, record, problem),
// 2 internal error.
#include <cstdint>
#include <functional>
#include <string>

#include <CLI/CLI.hpp>

namespace navforge {

// Adds --version; parses; runs body. Maps InputError and usage errors to exit 1 with
// "<tool>: error: <message>", anything else to exit 2.
int tool_main(CLI::App& app, int argc, char** argv, const std::function<void()>& body);

// Calls fn(i) for i in [0, n) on `threads` threads (dynamic scheduling). The first exception
// thrown by any call is rethrown here after all threads stop. fn must not depend on the order.
void parallel_for(size_t n, int threads, const std::function<void(size_t)>& fn);

double now_seconds();

}  // namespace navforge
