#include "sim_board/apps/erm_sim/erm_bus_mode.hpp"

namespace erm_sim {

bool RunScenarioOnBus(const Scenario&, const std::string&, const char*, const RunOptions&, RunResult*,
                      std::string* error) {
  *error = "separate-process mode is not implemented yet";
  return false;
}

}  // namespace erm_sim
