#include "navforge/common/provenance_options.h"

#include <algorithm>
#include <stdexcept>

namespace navforge {

std::string ProvenanceOptions::argument_name(const CLI::Option& option) {
  std::string name = option.get_single_name();  // the long name, without its dashes
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

void ProvenanceOptions::add(std::string name, std::function<nlohmann::ordered_json()> value) {
  for (const auto& a : arguments_)
    if (a.first == name) throw std::logic_error("provenance argument '" + name + "' recorded twice");
  arguments_.emplace_back(std::move(name), std::move(value));
}

Provenance ProvenanceOptions::provenance() const {
  Provenance p;
  p.tool = app_->get_name();
  for (const auto& [name, value] : arguments_) p.arguments[name] = value();
  return p;
}

}  // namespace navforge
