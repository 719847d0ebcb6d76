// Closed-loop GIRU scenarios: the firmware controller (float) on the arm plant (double).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/giru/giru_plant.hpp"
#include "sim_board/giru/giru_scenario.hpp"

namespace {

sim::GiruScenario Load(const char* name) {
  sim::GiruScenario s;
  std::string err;
  const std::string path = std::string(GIRU_SCENARIO_DIR) + "/" + name;
  if (!sim::LoadGiruScenario(path, &s, &err)) FAIL(err.c_str());
  return s;
}

int FaultCount(const sim::GiruSummary& s, const char* name) {
  auto it = s.fault_counts.find(name);
  return it == s.fault_counts.end() ? 0 : it->second;
}

void Print(const sim::GiruSummary& s) { std::printf("\n%s\n", sim::GiruSummaryJson(s).c_str()); }

}  // namespace

TEST_GROUP(GiruSim){};

TEST(GiruSim, Test1InsideTheCubeIsFreeMotionWithNoControlAction) {
  const sim::GiruSummary s = sim::RunGiruScenario(Load("giru_test1.json"), nullptr);
  Print(s);
  CHECK(s.plant_healthy);
  LONGS_EQUAL(0, s.mode_switches);
  DOUBLES_EQUAL(0.0, s.time_automatic_s, 0.0);
  DOUBLES_EQUAL(0.0, s.peak_force_n, 0.0);
  CHECK(s.max_correction_m < 1e-7);  // the rule base never altered the command (float round-off)
  CHECK(s.max_cart_error_free_m < 1e-5);
  CHECK(s.fault_counts.empty());
}

TEST(GiruSim, Test2CollidingHoldsTheBoundaryWithoutChatter) {
  const sim::GiruSummary s = sim::RunGiruScenario(Load("giru_test2.json"), nullptr);
  Print(s);
  CHECK(s.plant_healthy);
  // Paper: 3.5e-4 m; required <= 4e-4 m.
  CHECK(s.max_cart_error_constrained_m <= 2.0e-4);
  CHECK(s.max_boundary_violation_m <= 2.0e-4);
  // Two contact episodes (a slide along x = 0.15 and y = 0.25, then a hover with a 0.5 mm
  // dither across x = 0.15, about 12 raw crossings): exactly 2 entries and 2 exits.
  LONGS_EQUAL(4, s.mode_switches);
  CHECK(s.time_automatic_s > 6.0);
  CHECK(s.peak_force_n > 5.0);
  CHECK(s.peak_force_n <= 10.0 + 1e-3);
  CHECK(s.max_correction_m > 0.05);
  // Only torque saturation at the wall impacts (a velocity step); nothing rejected.
  LONGS_EQUAL(0, s.rejected_commands);
  LONGS_EQUAL(0, s.held_setpoints);
  CHECK(s.saturated_periods < 20);
  LONGS_EQUAL(static_cast<long>(s.fault_counts.size()), FaultCount(s, "giru_torque_saturated") > 0 ? 1 : 0);
  CHECK_FALSE(s.safe_hold);
}

TEST(GiruSim, Test2AtFiveKilohertz) {
  // At 5 kHz the wall impact asks for a 5x larger one-period impulse: with the stated
  // motor limits the residual error is set by the torque limits (stopping distance), not by
  // the period.  Still within the requirement; and with limits that do not bind, the error
  // drops well below the 1 kHz figure.
  sim::GiruScenario sc = Load("giru_test2.json");
  const sim::GiruSummary s1 = sim::RunGiruScenario(sc, nullptr);
  sc.rate_hz = 5000.0;
  sc.plant.substeps = 4;
  const sim::GiruSummary s5 = sim::RunGiruScenario(sc, nullptr);
  Print(s5);
  CHECK(s5.max_cart_error_constrained_m <= 4.0e-4);
  LONGS_EQUAL(4, s5.mode_switches);
  for (int j = 0; j < giru::kDof; ++j) sc.ctc.torque_limit_nm[j] = 20.0F;
  const sim::GiruSummary s5u = sim::RunGiruScenario(sc, nullptr);
  Print(s5u);
  CHECK(s5u.max_cart_error_constrained_m < 0.5 * s1.max_cart_error_constrained_m);
  LONGS_EQUAL(4, s5u.mode_switches);
}

TEST(GiruSim, WithoutHysteresisTheFlagChatters) {
  // The same run with the band and the dwell removed: the dither toggles the flag.
  sim::GiruScenario sc = Load("giru_test2.json");
  sc.ctc.cube.exit_band_m = 0.0F;
  sc.ctc.cube.exit_periods = 0;
  const sim::GiruSummary s = sim::RunGiruScenario(sc, nullptr);
  CHECK(s.mode_switches > 10);
}

TEST(GiruSim, BadInputIsCountedAndSafe) {
  const sim::GiruScenario sc = Load("giru_bad_input.json");
  std::ostringstream csv;
  const sim::GiruSummary s = sim::RunGiruScenario(sc, &csv);
  Print(s);
  CHECK(s.plant_healthy);
  // NaN command for 0.2 s at 1 kHz: every sample rejected and counted.
  LONGS_EQUAL(200, FaultCount(s, "giru_command_invalid"));
  LONGS_EQUAL(200, s.rejected_commands);
  // A jump to (0.30, 0.30): outside the reach R2 + R5, held for 0.5 s.
  LONGS_EQUAL(500, FaultCount(s, "giru_outside_workspace"));
  // A slow approach to |p| = 0.085 m needs q3 > 150 deg: refused at the soft limit.
  CHECK(FaultCount(s, "giru_joint_limit") > 100);
  CHECK(s.max_q_rad[2] < giru::kJointMax[2] + 0.5 * giru::kDeg);
  CHECK_FALSE(s.safe_hold);  // the hard limit was never reached
  // No motion from the bad samples: during the NaN window and the unreachable jump the end
  // effector stays within 1 mm of where it was when the bad input began.
  std::istringstream in(csv.str());
  std::string line;
  std::getline(in, line);
  double x_nan0[2] = {NAN, NAN}, x_out0[2] = {NAN, NAN};
  double move_nan = 0, move_out = 0;
  while (std::getline(in, line)) {
    double v[10];
    std::istringstream ls(line);
    std::string cell;
    for (int i = 0; i < 10 && std::getline(ls, cell, ','); ++i) v[i] = std::stod(cell);
    const double t = v[0], x = v[7], y = v[8];
    if (t >= 1.0 && t < 1.2) {
      if (std::isnan(x_nan0[0])) {
        x_nan0[0] = x;
        x_nan0[1] = y;
      }
      move_nan = std::fmax(move_nan, std::hypot(x - x_nan0[0], y - x_nan0[1]));
    }
    if (t >= 3.001 && t < 3.5) {
      if (std::isnan(x_out0[0])) {
        x_out0[0] = x;
        x_out0[1] = y;
      }
      move_out = std::fmax(move_out, std::hypot(x - x_out0[0], y - x_out0[1]));
    }
  }
  std::printf("moved during NaN window %.2e m, during unreachable jump %.2e m\n", move_nan, move_out);
  CHECK(move_nan < 1e-3);
  CHECK(move_out < 1e-4);
}

TEST(GiruSim, BadScenarioFilesNameTheJsonPath) {
  const char* cases[][2] = {
      {"{\"cube\": {\"min_m\": [0.08, 0.1], \"max_m\": [0.15, 0.25, 0.5]}}", "cube.min_m"},
      {"{\"cube\": {\"min_m\": [0.08, 0.1, 0], \"max_m\": [0.15, 0.25, 0.5]}, \"operator\": {\"waypoints\": [[0, 0.1, \"a\", 0]]}}",
       "operator.waypoints[0][2]"},
      {"{\"cube\": {\"min_m\": [0.08, 0.1, 0], \"max_m\": [0.15, 0.25, 0.5]}, \"contrl\": {}}", "contrl"},
      {"{\"control\": {\"rate_hz\": 5}, \"cube\": {}}", "control.rate_hz"},
      {"{\"cube\": {\"min_m\": [0.08, 0.1, -0.5], \"max_m\": [0.15, 0.25, 0.5]}, \"operator\": {\"waypoints\": [[0, 0.5, 0.5, 0]]}}",
       "operator.waypoints[0]"},
      {"{ not json", "(top level)"},
  };
  for (const auto& c : cases) {
    const std::string path = "giru_bad_case.json";
    {
      std::ofstream f(path);
      f << c[0];
    }
    sim::GiruScenario s;
    std::string err;
    CHECK_FALSE(sim::LoadGiruScenario(path, &s, &err));
    std::printf("  %s\n", err.c_str());
    CHECK_TEXT(err.rfind(c[1], 0) == 0, err.c_str());
    std::remove(path.c_str());
  }
}

TEST(GiruSim, PlantConservesEnergyUnforced) {
  sim::GiruPlantConfig pc;
  sim::GiruPlant p(pc);
  const double q[4] = {0.3, 0.9, 1.1, 0.2};
  const double qd[4] = {0.5, -1.0, 2.0, 1.0};
  p.SetState(q, qd);
  const double e0 = p.Energy();
  const double zero[4] = {0, 0, 0, 0};
  for (int k = 0; k < 2000; ++k) p.Step(zero, 1e-3);
  DOUBLES_EQUAL(e0, p.Energy(), 1e-9);
  // With viscous friction the energy only decreases.
  pc.viscous_nm_s_per_rad[1] = 0.01;
  sim::GiruPlant pf(pc);
  pf.SetState(q, qd);
  double last = pf.Energy();
  for (int k = 0; k < 2000; ++k) {
    pf.Step(zero, 1e-3);
    CHECK(pf.Energy() <= last + 1e-12);
    last = pf.Energy();
  }
}
