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

#include "sim_board/apps/cli/cli.hpp"
#include "sim_board/giru/giru_scenario.hpp"

int main(int argc, char** argv) {
  cli::ScenarioOptions so;
  double rate_hz = 0.0;
  CLI::App app{"Runs a GIRU haptic scenario (docs/giru.md).\n"
               "Exit status: 0 ran, 1 the run faulted the plant, 2 bad arguments or a bad scenario file\n"
               "(the message names the path).",
               "giru_sim"};
  cli::AddScenarioOptions(app, &so, "CSV log, one row per period");
  app.add_option("--rate", rate_hz, "overrides control.rate_hz")->check(cli::Number(100.0, 100000.0));
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  const std::string& scenario_path = so.scenario;
  const std::string& log_path = so.log;
  const bool summary = so.summary;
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
