#pragma once
// erm_sim --bus IFACE: the master in this process, the robot (drives, wrist node, plant) in a
// child process (erm_robot), over a SocketCAN interface.
#include <string>

#include "sim_board/apps/erm_sim/erm_scenario.hpp"

namespace erm_sim {

// argv0: this executable's path (erm_robot is looked for beside it).  False with *error set if
// the interface or the robot process could not be used.
bool RunScenarioOnBus(const Scenario& s, const std::string& bus, const char* argv0, const RunOptions& o,
                      RunResult* r, std::string* error);

}  // namespace erm_sim
