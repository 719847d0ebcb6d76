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

#include "sim_board/apps/erm_sim/erm_bus_mode.hpp"
#include "sim_board/apps/erm_sim/erm_scenario.hpp"

namespace {
int Usage(const char* why) {
  std::fprintf(stderr,
               "erm_sim: %s\nusage: erm_sim --scenario FILE.json [--log FILE.csv] [--summary] [--seed N] [--bus IFACE [--realtime]]\n",
               why);
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string scenario, log, bus;
  bool summary = false;
  bool realtime = false;
  long long seed = -1;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&](std::string* out) {
      if (i + 1 >= argc) return false;
      *out = argv[++i];
      return true;
    };
    std::string v;
    if (a == "--scenario") {
      if (!value(&scenario)) return Usage("--scenario needs a file");
    } else if (a == "--log") {
      if (!value(&log)) return Usage("--log needs a file");
    } else if (a == "--bus") {
      if (!value(&bus)) return Usage("--bus needs an interface");
    } else if (a == "--seed") {
      if (!value(&v)) return Usage("--seed needs a number");
      char* end = nullptr;
      seed = std::strtoll(v.c_str(), &end, 10);
      if (end == v.c_str() || *end != '\0' || seed < 0) return Usage("--seed needs a non-negative integer");
    } else if (a == "--summary") {
      summary = true;
    } else if (a == "--realtime") {
      realtime = true;
    } else if (a == "-h" || a == "--help") {
      Usage("help");
      return 0;
    } else {
      return Usage(("unknown argument " + a).c_str());
    }
  }
  if (scenario.empty()) return Usage("--scenario is required");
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
    if (!csv) return Usage(("cannot write " + log).c_str());
    o.csv = &csv;
  }
  erm_sim::RunResult r;
  if (realtime && bus.empty()) return Usage("--realtime needs --bus");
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
