#pragma once
// --agent discretized|continuous: the one switch between the agent models (formats/conventions.h) for every
// tool that turns trajectories into steps. Tools record the choice in their provenance.
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "navforge/formats/conventions.h"

namespace navforge {

inline CLI::Option* add_agent_option(CLI::App& app, AgentModel* agent) {
  static const std::map<std::string, AgentModel> names{{"discretized", AgentModel::kDiscretized},
                                                       {"continuous", AgentModel::kContinuous}};
  return app
      .add_option("--agent", *agent,
                  "discretized: MatterSim's discretized agent, as every MatterSim-based tool's data (docs/conventions.md); "
                  "continuous: the start heading, then the direction of each hop")
      ->transform(CLI::CheckedTransformer(names))
      ->default_str(agent_model_name(*agent));
}

}  // namespace navforge
