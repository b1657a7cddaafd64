#include "navforge/common/resume_option.h"

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "navforge/formats/error.h"
#include "navforge/formats/json_io.h"
#include "navforge/formats/shard.h"

namespace navforge {

CLI::Option* add_resume_option(CLI::App& app, std::string* path) {
  return app.add_option("--resume", *path,
                        "continue a run from its last.safetensors (or its folder); model options given with it must "
                        "equal the checkpoint's");
}

void check_resume_options(const CLI::App& app, std::string* path, const std::vector<ResumeCheckedOption>& checked) {
  if (path->empty()) return;
  namespace fs = std::filesystem;
  if (fs::is_directory(*path)) {
    const std::string last = (fs::path(*path) / "last.safetensors").string();
    if (!fs::exists(last)) throw InputError(*path, "", "is a folder without last.safetensors: --resume takes a run's last.safetensors");
    *path = last;
  }
  if (!fs::exists(*path)) throw InputError(*path, "", "does not exist (--resume takes a run's last.safetensors)");
  const ShardReader r(*path);
  const nlohmann::json config = parse_json_text(r.metadata("config"), *path);
  for (const ResumeCheckedOption& c : checked) {
    const CLI::Option* opt = app.get_option_no_throw(c.flag);
    if (!opt || opt->count() == 0) continue;
    const std::string given = c.value.empty() ? opt->as<std::string>() : c.value;
    const std::string given_text =
        c.flag + " " + opt->as<std::string>() + (c.value.empty() ? "" : " (" + c.config_key + " " + c.value + ")");
    if (!config.contains(c.config_key)) continue;
    const nlohmann::json& stored = config[c.config_key];
    bool same;
    std::string stored_text;
    if (stored.is_number()) {
      stored_text = stored.dump();
      try {
        same = std::fabs(std::stod(given) - stored.get<double>()) <= 1e-12 * std::max(1.0, std::fabs(stored.get<double>()));
      } catch (const std::exception&) {
        same = false;
      }
    } else {
      stored_text = stored.is_string() ? stored.get<std::string>() : stored.dump();
      same = given == stored_text;
    }
    if (!same)
      throw InputError(*path, c.config_key,
                       "the checkpoint has " + c.config_key + " " + stored_text + ", the command line " + given_text +
                           ": resume without " + c.flag + " or start a new run");
  }
}

}  // namespace navforge
