// erm_sim: runs one ERM scenario on the virtual board.
//   erm_sim --scenario FILE.json [--log FILE.csv] [--summary] [--seed N] [--bus IFACE [--realtime]]
// In-process lockstep by default; --bus: separate processes over SocketCAN, SYNC-paced
// lockstep, or with --realtime paced by the monotonic clock.  Exit status: 0 done, 1 run failed, 2 bad arguments or a bad
// scenario file (the message names the JSON path).
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "sim_board/apps/cli/cli.hpp"
#include "sim_board/apps/erm_sim/erm_bus_mode.hpp"
#include "sim_board/apps/erm_sim/erm_scenario.hpp"

int main(int argc, char** argv) {
  cli::ScenarioOptions so;
  std::string bus;
  bool realtime = false;
  long long seed = -1;
  CLI::App app{"Runs one ERM scenario on the virtual board (README: the ERM scenario runner).\n"
               "Exit status: 0 ran, 1 the run failed (never reached Run, or --bus failed), 2 bad arguments\n"
               "or a bad scenario file (the message names the path, e.g. commands[3].word).",
               "erm_sim"};
  cli::AddScenarioOptions(app, &so, "CSV log, one row per log period");
  app.add_option("--seed", seed, "placement draws (overrides the file's seed)")->check(cli::Integer(0, INT64_MAX));
  app.add_option("--bus", bus, "run the master here and erm_robot over this SocketCAN interface");
  app.add_flag("--realtime", realtime, "with --bus: pace by the monotonic clock instead of SYNC lockstep");
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  const std::string& scenario = so.scenario;
  const std::string& log = so.log;
  const bool summary = so.summary;
  if (realtime && bus.empty()) {
    std::fprintf(stderr, "erm_sim: --realtime needs --bus\n");
    return 2;
  }
  erm_sim::Scenario s;
  try {
    s = erm_sim::LoadScenarioFile(scenario, seed);
  } catch (const erm_sim::ScenarioError& e) {
    std::fprintf(stderr, "erm_sim: %s: %s\n", scenario.c_str(), e.message.c_str());
    return 2;
  }
  std::ofstream csv;
  erm_sim::RunOptions o;
  if (!log.empty()) {
    csv.open(log);
    if (!csv) {
      std::fprintf(stderr, "erm_sim: cannot write %s\n", log.c_str());
      return 2;
    }
    o.csv = &csv;
  }
  erm_sim::RunResult r;
  o.realtime = realtime;
  if (!bus.empty()) {
    std::string error;
    if (!erm_sim::RunScenarioOnBus(s, bus, argv[0], o, &r, &error)) {
      std::fprintf(stderr, "erm_sim: --bus %s: %s\n", bus.c_str(), error.c_str());
      return 1;
    }
  } else {
    r = erm_sim::RunScenario(s, o);
  }
  if (summary) std::cout << r.summary.dump() << "\n";
  return r.run_start_s < 0.0 ? 1 : 0;
}
