#pragma once
// JSON scenario files of pa10_sim (format: docs/pa10.md), read by sim_board/scenario's reader:
// unknown keys, wrong types and out-of-range numbers are refused, the message naming the path.
#include <string>

#include <nlohmann/json.hpp>

#include "sim_board/pa10/scenario.hpp"
#include "sim_board/scenario/scenario_reader.hpp"

namespace sim {

// Parses j into *s; false and *error = "<path>: <what>" (e.g. "q0[3]: must be a number").
bool ParseScenario(const nlohmann::json& j, Scenario* s, std::string* error);
// Applies a --solver override: adaptive | pinv | dls; false if unknown.
bool ApplySolverName(const std::string& name, pa10::ControllerConfig* c);

}  // namespace sim
