// Closed-loop PA10 scenarios on the virtual board (simulated time; no wall clock).
#include <cmath>
#include <fstream>
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/apps/pa10_sim/scenario_json.hpp"
#include "sim_board/pa10/scenario.hpp"

namespace {

sim::Scenario Load(const char* file) {
  std::ifstream f(std::string(PA10_SCENARIO_DIR) + "/" + file);
  nlohmann::json j;
  f >> j;
  sim::Scenario s;
  std::string err;
  if (!sim::ParseScenario(j, &s, &err)) FAIL(err.c_str());
  return s;
}

int FaultCount(const sim::Summary& s, const char* name) {
  for (const auto& f : s.faults) {
    if (f.first == name) return f.second;
  }
  return 0;
}

// Bounds stated in docs/pa10.md.
constexpr double kMaxStepRad = 0.004;  // per 2 ms period: the elbow's 2 rad/s speed limit
}  // namespace

TEST_GROUP(Pa10Sim) {};

// Experiment 1: the elbow passes q4 = 0 with no joint jump; manipulability stays positive
// (it is exactly 0 only at the instant q4 = 0 itself, where J loses rank), and away from the
// crossing (|q4| >= 0.02 rad) it stays above 1e-3.
TEST(Pa10Sim, Exp1ElbowCrossesZeroSmoothly) {
  const sim::Scenario s = Load("pa10_exp1.json");
  double min_psi_away = 1e9;
  bool started_positive = s.q0(3) > 0;
  bool ended_negative = false;
  const sim::Summary sum = sim::RunScenario(s, [&](const sim::Sample& m) {
    if (std::fabs(m.q(3)) >= 0.02) min_psi_away = std::min(min_psi_away, m.manipulability);
    ended_negative = m.q(3) < -0.3;
  });
  CHECK_TRUE(started_positive && ended_negative);
  CHECK_TRUE(sum.q4_sign_changes >= 1);
  CHECK_TRUE(sum.max_joint_step_rad < kMaxStepRad);
  // The sampled minimum at the crossing only says how close a 2 ms sample fell to q4 = 0
  // (measured 3e-8 with the exact-kernel projector, 4e-6 before): positive is the claim.
  CHECK_TRUE(sum.min_manipulability > 0.0);
  CHECK_TRUE(min_psi_away > 1e-3);
  CHECK_EQUAL(0, sum.inhibited_periods);
  CHECK_EQUAL(0u, sum.plant_limit_hits);
  CHECK_EQUAL(0u, sum.joint_clamps);
}

// Experiment 2: constant twist towards q6 = 0; the null-space sinc keeps |q6| >= 0.25 rad while
// the pose keeps being tracked (<= 5 mm, <= 0.5 deg against the integral of the twist).
TEST(Pa10Sim, Exp2WristSingularityAvoidedWhileTracking) {
  const sim::Scenario s = Load("pa10_exp2.json");
  const sim::Summary sum = sim::RunScenario(s);
  CHECK_TRUE(sum.min_abs_q6 > 0.25);
  CHECK_EQUAL(0, sum.q6_sign_changes);
  CHECK_TRUE(sum.max_position_error_mm < 5.0);
  CHECK_TRUE(sum.max_orientation_error_deg < 0.5);
  CHECK_TRUE(sum.max_joint_step_rad < kMaxStepRad);
  CHECK_TRUE(sum.faults.empty());
}

// The same reference without the secondary task drives q6 through 0: the avoidance above is
// the null-space term's doing.
TEST(Pa10Sim, Exp2WithoutNullSpaceCrossesTheWristSingularity) {
  sim::Scenario s = Load("pa10_exp2.json");
  s.cfg.ik.null_space = false;
  const sim::Summary sum = sim::RunScenario(s);
  CHECK_TRUE(sum.q6_sign_changes >= 1);
  CHECK_TRUE(sum.min_abs_q6 < 0.01);
}

// Bad input: NaN and saturated wrench readings are counted, latch, hold the arm (speeds
// decay through the servos, no step), and only an explicit reset releases it.
TEST(Pa10Sim, BadWrenchIsCountedAndNeverAJump) {
  const sim::Scenario s = Load("pa10_bad_input.json");
  double speed_at_4s = -1, speed_at_6s = -1, speed_at_8s = -1;
  const sim::Summary sum = sim::RunScenario(s, [&](const sim::Sample& m) {
    const double sp = m.qdot_cmd.cwiseAbs().maxCoeff();
    if (std::fabs(m.t - 4.0) < 1e-9) speed_at_4s = sp;
    if (std::fabs(m.t - 6.0) < 1e-9) speed_at_6s = sp;
    if (std::fabs(m.t - 8.0) < 1e-9) speed_at_8s = sp;
  });
  CHECK_EQUAL(1, FaultCount(sum, "pa10_wrench_invalid"));
  CHECK_TRUE(FaultCount(sum, "pa10_wrench_saturated") >= 1);
  DOUBLES_EQUAL(0.0, speed_at_4s, 0.0);  // held after the NaN until the reset at 5 s
  CHECK_TRUE(speed_at_6s > 0.0);         // moving again after the reset
  DOUBLES_EQUAL(0.0, speed_at_8s, 0.0);  // held after the saturation
  CHECK_TRUE(sum.max_joint_step_rad < kMaxStepRad);
  CHECK_TRUE(sum.inhibited_periods > 0);
}

// A velocity reference 100x beyond the limits is clamped (counted) and a NaN one holds the
// arm; neither makes a joint jump.
TEST(Pa10Sim, VelocityReferenceBeyondLimitsIsClamped) {
  sim::Scenario s = Load("pa10_exp2.json");
  s.duration_s = 8.0;
  s.events.push_back({2.0, "huge_twist", 1.0});
  s.events.push_back({5.0, "nan_twist", 0.0});
  const sim::Summary sum = sim::RunScenario(s);
  CHECK_TRUE(FaultCount(sum, "pa10_velocity_clamped") >= 1);
  CHECK_TRUE(sum.cart_clamps >= 500);
  CHECK_EQUAL(1, FaultCount(sum, "setpoint_not_finite"));
  CHECK_TRUE(sum.max_joint_step_rad < kMaxStepRad);
  CHECK_TRUE(sum.inhibited_periods > 0);
}

// Planner: a reachable goal is reached; an unreachable one is refused without motion.
TEST(Pa10Sim, PlannerReachesGoalAndRefusesUnreachable) {
  const sim::Scenario s = Load("pa10_planner.json");
  sim::Vec3d p_at_12;
  sim::Vec3d p_end;
  const sim::Summary sum = sim::RunScenario(s, [&](const sim::Sample& m) {
    if (std::fabs(m.t - 11.9) < 1e-9) p_at_12 = m.p;
    p_end = m.p;
  });
  const Eigen::Vector3d goal(0.622164, 0.380433, 0.483399);
  CHECK_TRUE((p_at_12 - goal).norm() < 1e-3);
  CHECK_TRUE((p_end - p_at_12).norm() < 1e-4);
  CHECK_EQUAL(1, FaultCount(sum, "pa10_pose_unreachable"));
  CHECK_TRUE(sum.max_joint_step_rad < kMaxStepRad);
}
