#pragma once
// What every navforge executable shares (in the spirit of llama.cpp's common/ and samtools'
// sam_opts): exit codes, --version, memory settings, and the option sets in this folder
// (agent_option.h, resume_option.h; the scale-out stages' --shard in navforge/dist/dist.h). No library links this.
//
// Exit codes: 0 success, 1 bad input or usage (message names file, record, problem),
// 2 internal error.
#include <functional>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "navforge/formats/parallel.h"

namespace navforge {

// Adds --version; parses; runs body. Maps InputError and usage errors to exit 1 with
// "<tool>: error: <message>", anything else to exit 2. An OptionError names the tool's flag:
// flag_of[option] where given (a flag spelt otherwise than the option), else "--" + the option
// with '-' for '_' where the tool has that flag, else the option's own name.
int tool_main(CLI::App& app, int argc, char** argv, const std::function<void()>& body,
              const std::map<std::string, std::string>& flag_of = {});

}  // namespace navforge
