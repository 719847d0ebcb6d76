#pragma once
// GIRU closed-loop scenarios on the virtual board (host only): an operator's Cartesian
// trajectory -> firmware controller (float, giru::CtcStep) -> arm plant (double, eq. 5).
// Scenario files are JSON (sim_board/scenarios/giru_*.json); see LoadGiruScenario for keys.
#include <array>
#include <cstdint>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "firmware/giru/giru_ctc.hpp"
#include "sim_board/giru/giru_plant.hpp"

namespace sim {

struct GiruWaypoint {
  double t_s;
  double x_m[3];
};

// A sinusoidal dither added to the command on [start_s, end_s): the operator's hand
// hovering at a face (the chatter test).
struct GiruDither {
  double start_s = 0, end_s = 0, frequency_hz = 0;
  double amplitude_m[3] = {0, 0, 0};
};

struct GiruScenario {
  std::string name;
  double duration_s = 10.0;
  double rate_hz = 1000.0;
  giru::CtcConfig ctc;
  GiruPlantConfig plant;
  double home_q_rad[giru::kDof] = {0.5, 0.0, 1.8, 0.0};  // picks the start IK branch
  std::vector<GiruWaypoint> waypoints;  // piecewise-linear operator command, held after the last
  double q4_cmd_rad = 0.0;
  // Moving-average window over the piecewise-linear path (s): a hand has finite
  // acceleration, so the corners are rounded over this time; 0 keeps sharp corners.
  double smoothing_s = 0.0;
  std::vector<GiruDither> dithers;
  std::vector<std::array<double, 2>> nan_windows_s;  // command replaced by NaN on [t0, t1)
};

struct GiruSummary {
  std::string name;
  uint32_t periods = 0;
  double rate_hz = 0;
  double max_cart_error_constrained_m = 0;  // |x_d - x| while in automatic mode
  double rms_cart_error_constrained_m = 0;
  double max_xy_error_constrained_m = 0;
  double max_cart_error_free_m = 0;         // tracking of the command in free mode
  double max_boundary_violation_m = 0;      // how far the end effector left the cube
  double max_correction_m = 0;              // |x_cmd - x_d|: the rule base's action
  double max_lag_m = 0;                     // |x_d - rule base's point|: the braking's lag
  double time_automatic_s = 0;
  // Energy the rendered wall puts in (J), summed over periods with the force held over each:
  //   tool:     F[k] . (x[k+1] - x[k]), x the plant's end-effector point (ground truth), the
  //             tool the operator's hand is on;
  //   operator: F[k] . (x_cmd[k+1] - x_cmd[k]), the sampled-data virtual wall seen from the
  //             command's side (Colgate's energy leak of a spring under zero-order hold).
  // Passive: <= 0.  The _max_ fields are the largest value each running sum takes.
  double wall_work_j = 0;
  double wall_work_max_j = 0;
  double wall_work_operator_j = 0;
  double wall_work_operator_max_j = 0;
  uint32_t braked_periods = 0;
  double peak_force_n = 0;
  uint32_t mode_switches = 0;
  uint32_t rejected_commands = 0;
  uint32_t held_setpoints = 0;
  uint32_t saturated_periods = 0;
  bool safe_hold = false;
  bool plant_healthy = true;
  double max_abs_torque_nm[giru::kDof] = {0, 0, 0, 0};
  double min_q_rad[giru::kDof] = {1e9, 1e9, 1e9, 1e9};
  double max_q_rad[giru::kDof] = {-1e9, -1e9, -1e9, -1e9};
  std::map<std::string, int> fault_counts;  // by FaultName, only those raised
  std::vector<std::string> faults_active;
};

// Reads and parses a scenario file (sim_board/scenario's reader); on error returns false with a
// message naming the path (e.g. "cube.min_m: must be an array of 3 numbers").
bool LoadGiruScenario(const std::string& path, GiruScenario* out, std::string* error);

// The operator's command at time t (NaN inside a NaN window).
void GiruOperatorCommand(const GiruScenario& s, double t, double x_m[3]);

// Runs the scenario; writes one CSV row per period to csv if not null.
GiruSummary RunGiruScenario(const GiruScenario& s, std::ostream* csv);

// The summary as one JSON object (text).
std::string GiruSummaryJson(const GiruSummary& s);

}  // namespace sim
