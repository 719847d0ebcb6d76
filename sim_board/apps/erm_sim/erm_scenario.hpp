#pragma once
// Host-only: ERM scenario files (JSON, schema in sim_board/scenarios/README.md), the run of one
// scenario on sim::ErmSystem (in-process lockstep) and its summary / CSV log.
#include <cstdint>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim_board/erm_system/erm_metrics.hpp"
#include "sim_board/erm_system/erm_system.hpp"
#include "sim_board/scenario/scenario_reader.hpp"

namespace erm_sim {

enum class CmdKind {
  kVoice,
  kTarget,
  kJoystick,
  kPresetSave,
  kPresetRecall,
  kStop,
  kReset,
  kEnable,
  kDisable,
  kEstop,
};

struct ScenarioCommand {
  double time_s = 0.0;
  CmdKind kind = CmdKind::kStop;
  std::string word;                 // voice
  erm::VoiceWord voice = erm::VoiceWord::kUnknown;
  bool relative = false;            // target: offsets from the present targets
  bool has_alpha = false, has_beta = false, has_rho = false;
  double alpha_deg = 0.0, beta_deg = 0.0, rho_mm = 0.0;
  double joy_alpha = 0.0, joy_beta = 0.0, joy_rho = 0.0;  // joystick, [-1, 1]
  double duration_s = 0.0;          // joystick segment length
  int slot = 0;                     // presets
  bool pressed = false;             // estop
};

struct Scenario {
  std::string name;
  std::string file;
  double duration_s = 0.0;
  uint64_t seed = 1;
  bool random_placement = false;
  double rho_estimate_error_mm = 0.0;
  double hold_after_s = -1.0;       // metrics: holding RMS from this time (default: first move's end)
  double settle_band_deg = 0.1;
  uint32_t log_period_us = 1000;    // CSV decimation
  // Dead-man events while a joystick segment is held: the protocol's rate.
  double joystick_repeat_s = erm_master::kJoystickRepeatUs * 1e-6;
  sim::ErmSystemConfig system;
  std::vector<ScenarioCommand> commands;
};

// Parses a scenario (sim_board/scenario: the reader all scenario files share).  Throws
// ScenarioError with message "path: what" on any problem.
using ScenarioError = scenario::Error;
Scenario ParseScenario(const nlohmann::json& j, const std::string& file = "");
// Reads and parses a file; seed_override >= 0 replaces the file's seed (random placement).
Scenario LoadScenarioFile(const std::string& path, int64_t seed_override = -1);

struct RunOptions {
  std::ostream* csv = nullptr;
  bool time_tasks = true;  // host time-stamp counter on each node step
  bool realtime = false;   // --bus only: pace by the monotonic clock instead of SYNC lockstep
};

struct RunResult {
  nlohmann::json summary;
  sim::ErmMetrics metrics;
  double wall_time_s = 0.0;
  double cpu_time_s = 0.0;
  double sim_time_s = 0.0;
  double run_start_s = -1.0;  // master reached kRun
  float bus_load = 0.0F;      // measured on the in-process bus while running
  uint32_t commands_refused = 0;
};

RunResult RunScenario(const Scenario& s, const RunOptions& o = RunOptions{});

// The worst-case load of the ERM's cyclic PDO map at a SYNC rate (1 Mbit/s): per SYNC period the
// SYNC, three drive RPDO1 and TPDO1, the wrist TPDO1; plus telemetry every `telemetry_divider`
// periods and the heartbeats.
float ComputedWorstCaseLoad(double sync_hz, int telemetry_divider, double heartbeat_hz);

}  // namespace erm_sim
