#include <cmath>
#include <cstdio>

#include "CppUTest/TestHarness.h"
#include "sim_board/hal_sim/sim_hal.hpp"
#include "sim_board/joint_demo/joint_step_demo.hpp"

TEST_GROUP(JointStep) { sim::SimCycleCounter cycles; };

// A 1 rad step of the output shaft, closed loop on the DC motor plant, must settle
// within one encoder count with overshoot under 5 %.
TEST(JointStep, OneRadianStepSettlesWithinOneCountAndLowOvershoot) {
  sim::JointStepExperiment e(&cycles, 1.0F);
  e.Run(20000);  // 2 s
  const float count = e.EncoderResolution();
  const float overshoot = (e.PeakPosition() - 1.0F) / 1.0F;
  std::printf("\npeak %.6f final %.6f true %.6f count %.3g overshoot %.3f%%\n",
              static_cast<double>(e.PeakPosition()), static_cast<double>(e.FinalPosition()),
              static_cast<double>(e.TruePosition()), static_cast<double>(count),
              100.0 * static_cast<double>(overshoot));
  CHECK_TRUE(overshoot < 0.05F);
  CHECK_TRUE(std::fabs(e.FinalPosition() - 1.0F) <= count * 1.0001F);
  CHECK_FALSE(e.faults().Any());
}

TEST(JointStep, NegativeStepIsSymmetric) {
  sim::JointStepExperiment e(&cycles, -1.0F);
  e.Run(20000);
  CHECK_TRUE(std::fabs(e.FinalPosition() + 1.0F) <= e.EncoderResolution() * 1.0001F);
}
