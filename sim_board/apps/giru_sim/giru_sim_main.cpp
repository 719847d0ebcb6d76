// giru_sim --scenario FILE [--log CSV] [--summary] [--rate HZ]
// Runs a GIRU haptic scenario (operator trajectory -> virtual cube -> computed-torque
// control -> arm dynamics).  Exit 0 on success, 2 on bad arguments or a bad scenario file
// (the message names the JSON path), 1 if the run faulted the plant.
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <string>

#include "sim_board/giru/giru_scenario.hpp"

namespace {
int Usage() {
  std::fprintf(stderr, "usage: giru_sim --scenario FILE [--log CSV] [--summary] [--rate HZ]\n"
                       "  --rate HZ  overrides control.rate_hz (100..100000)\n");
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  std::string scenario_path, log_path;
  bool summary = false;
  double rate_hz = 0.0;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--scenario") == 0 && i + 1 < argc) {
      scenario_path = argv[++i];
    } else if (std::strcmp(argv[i], "--log") == 0 && i + 1 < argc) {
      log_path = argv[++i];
    } else if (std::strcmp(argv[i], "--rate") == 0 && i + 1 < argc) {
      char* end = nullptr;
      rate_hz = std::strtod(argv[++i], &end);
      if (end == nullptr || *end != '\0' || !(rate_hz >= 100.0 && rate_hz <= 100000.0)) return Usage();
    } else if (std::strcmp(argv[i], "--summary") == 0) {
      summary = true;
    } else {
      return Usage();
    }
  }
  if (scenario_path.empty()) return Usage();
  sim::GiruScenario s;
  std::string error;
  if (!sim::LoadGiruScenario(scenario_path, &s, &error)) {
    std::fprintf(stderr, "giru_sim: %s: %s\n", scenario_path.c_str(), error.c_str());
    return 2;
  }
  if (rate_hz > 0.0) s.rate_hz = rate_hz;
  std::ofstream log;
  if (!log_path.empty()) {
    log.open(log_path);
    if (!log) {
      std::fprintf(stderr, "giru_sim: cannot write %s\n", log_path.c_str());
      return 2;
    }
    log.precision(10);
  }
  const sim::GiruSummary sum = sim::RunGiruScenario(s, log_path.empty() ? nullptr : &log);
  if (summary) std::cout << sim::GiruSummaryJson(sum) << "\n";
  return sum.plant_healthy ? 0 : 1;
}
