#include "navforge/common/tool.h"

#include <malloc.h>

#include <algorithm>
#include <cstdio>
#include <exception>

#include "navforge/formats/error.h"
#include "navforge/formats/version.h"

namespace navforge {

namespace {

std::string flag_for(const CLI::App& app, const std::string& option, const std::map<std::string, std::string>& flag_of) {
  if (auto it = flag_of.find(option); it != flag_of.end()) return it->second;
  std::string flag = "--" + option;
  std::replace(flag.begin(), flag.end(), '_', '-');
  return app.get_option_no_throw(flag) ? flag : option;
}

}  // namespace

int tool_main(CLI::App& app, int argc, char** argv, const std::function<void()>& body,
              const std::map<std::string, std::string>& flag_of) {
  // Stages allocate the same large buffers (batches, activations, shards) over and over. By
  // default glibc maps each block over 128 KB afresh and unmaps it on free, so every reuse pays
  // first-touch page faults (a quarter of the speaker's decoding time, measured); keeping freed
  // memory for reuse removes them.
  mallopt(M_MMAP_THRESHOLD, 512 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  app.set_version_flag("--version", std::string(app.get_name()) + " (navforge) " + NAVFORGE_VERSION);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 1;
  }
  try {
    body();
    return 0;
  } catch (const OptionError& e) {
    std::fprintf(stderr, "%s: error: %s: %s\n", app.get_name().c_str(), flag_for(app, e.option(), flag_of).c_str(),
                 e.message().c_str());
    return 1;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", app.get_name().c_str(), e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", app.get_name().c_str(), e.what());
    return 2;
  }
}

}  // namespace navforge
