#pragma once
// The options that determine a stage's output, declared once: each is a command-line option and
// an argument of the run's provenance, which the manifest records and the run digest covers
// (docs/pipelines.md, "Provenance"). An argument is named by its option's long name with '-' read
// as '_' (--per-shard: per_shard), and the arguments keep the order they were declared in.
// Execution-only options (--threads, --shard, -o) are declared on the app as usual, so they stay
// out of the provenance and a run split another way has the same manifest.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "navforge/formats/manifest.h"

namespace navforge {

class ProvenanceOptions {
 public:
  explicit ProvenanceOptions(CLI::App& app) : app_(&app) {}

  // A new option of the app, its value (as given, or its default) recorded.
  template <class T>
  CLI::Option* add_option(const std::string& flags, T& value, const std::string& help) {
    return record(app_->add_option(flags, value, help), value);
  }
  CLI::Option* add_flag(const std::string& flags, bool& value, const std::string& help) {
    return record(app_->add_flag(flags, value, help), value);
  }
  // An option a shared helper declared (add_connectivity_option), its value recorded.
  template <class T>
  CLI::Option* record(CLI::Option* option, const T& value) {
    add(argument_name(*option), [&value] { return nlohmann::ordered_json(value); });
    return option;
  }
  // An argument that options determine together or through the tool's checks (a name for a
  // flag's meaning, a description of a preset after overrides), computed when the provenance is.
  void derived(std::string name, std::function<nlohmann::ordered_json()> value) { add(std::move(name), std::move(value)); }

  // The run's provenance: the tool (the app's name) and every argument's value now, after parsing
  // and the tool's own checks. The seed and the inputs are the stage's to fill.
  Provenance provenance() const;

  static std::string argument_name(const CLI::Option& option);

 private:
  void add(std::string name, std::function<nlohmann::ordered_json()> value);
  CLI::App* app_;
  std::vector<std::pair<std::string, std::function<nlohmann::ordered_json()>>> arguments_;
};

}  // namespace navforge
