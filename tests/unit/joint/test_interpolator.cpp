#include "CppUTest/TestHarness.h"
#include "firmware/joint/setpoint_interpolator.hpp"

TEST_GROUP(Interpolator) { fw::SetpointInterpolatorState s; };

TEST(Interpolator, RampsToEachTargetOverOnePeriod) {
  fw::InterpolatorHold(&s, 0.0F);
  fw::InterpolatorNewTarget(&s, 1.0F, 1e-3F);  // 1 kHz command, 10 kHz loop
  for (int i = 1; i <= 10; ++i) {
    const fw::InterpolatedSetpoint sp = fw::InterpolatorStep(&s, 1e-4F);
    DOUBLES_EQUAL(0.1 * i, sp.position, 1e-5);
    DOUBLES_EQUAL(1000.0, sp.velocity, 1e-2);  // steady feed-forward up to the ramp end
  }
  // No new target: hold with zero velocity.
  const fw::InterpolatedSetpoint held = fw::InterpolatorStep(&s, 1e-4F);
  DOUBLES_EQUAL(1.0, held.position, 1e-6);
  DOUBLES_EQUAL(0.0, held.velocity, 1e-9);
}

TEST(Interpolator, EarlyTargetContinuesFromPresentPointWithoutJump) {
  fw::InterpolatorHold(&s, 0.0F);
  fw::InterpolatorNewTarget(&s, 1.0F, 1e-3F);
  for (int i = 0; i < 5; ++i) fw::InterpolatorStep(&s, 1e-4F);  // at 0.5
  fw::InterpolatorNewTarget(&s, 0.5F, 1e-3F);
  const fw::InterpolatedSetpoint sp = fw::InterpolatorStep(&s, 1e-4F);
  DOUBLES_EQUAL(0.5, sp.position, 1e-5);
  DOUBLES_EQUAL(0.0, sp.velocity, 1e-3);
}

TEST(Interpolator, ZeroPeriodIsAStep) {
  fw::InterpolatorHold(&s, 0.0F);
  fw::InterpolatorNewTarget(&s, 2.0F, 0.0F);
  DOUBLES_EQUAL(2.0, fw::InterpolatorStep(&s, 1e-4F).position, 1e-9);
}
