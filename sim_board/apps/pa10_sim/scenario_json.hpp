#pragma once
// JSON scenario files of pa10_sim (format: docs/pa10.md).  Errors name the JSON path.
#include <string>

#include <nlohmann/json.hpp>

#include "sim_board/pa10/scenario.hpp"

namespace sim {

// Parses j into *s; false and *error = "<json path>: <what>" on a bad file.
bool ParseScenario(const nlohmann::json& j, Scenario* s, std::string* error);
// Applies a --solver override: adaptive | pinv | dls; false if unknown.
bool ApplySolverName(const std::string& name, pa10::ControllerConfig* c);

}  // namespace sim
