#include "CppUTest/TestHarness.h"
#include "firmware/joint/encoder_position.hpp"

TEST_GROUP(EncoderPosition) { fw::EncoderPositionConfig cfg; fw::EncoderPositionState st; };

TEST(EncoderPosition, WrappedDeltaHandlesWrapBothWays) {
  LONGS_EQUAL(2, fw::WrappedDelta(1, 0xFFFF, 16));
  LONGS_EQUAL(-2, fw::WrappedDelta(0xFFFF, 1, 16));
  LONGS_EQUAL(5, fw::WrappedDelta(3, 0xFFFFFFFEu, 32));
  LONGS_EQUAL(-32768, fw::WrappedDelta(0x8000, 0, 16));
}

TEST(EncoderPosition, UnwrapsAcrossManyCounterWrapsOnA16BitCounter) {
  cfg.max_delta_counts = 1000;
  uint32_t raw = 65000;
  fw::UpdateEncoderPosition(cfg, &st, raw, 16);
  // Forward 5 full counter ranges in steps of 900 counts.
  int64_t moved = 0;
  for (int i = 0; i < 5 * 65536 / 900; ++i) {
    raw = (raw + 900) & 0xFFFF;
    moved += 900;
    CHECK_TRUE(fw::UpdateEncoderPosition(cfg, &st, raw, 16) == fw::EncoderUpdate::kOk);
  }
  LONGLONGS_EQUAL(65000 + moved, st.counts);
}

TEST(EncoderPosition, ScalesThroughGearAndLeadScrew) {
  // d1 of the ERM: 2000 counts/motor rev, 111:1, 20 mm/rev screw.
  cfg.units_per_output_rev = 0.020F;
  cfg.gear_ratio = 111.0F;
  cfg.counts_per_motor_rev = 2000;
  cfg.max_delta_counts = 1u << 30;
  fw::UpdateEncoderPosition(cfg, &st, 0, 32);
  fw::UpdateEncoderPosition(cfg, &st, 2000u * 111u, 32);  // one output revolution
  DOUBLES_EQUAL(0.020, fw::EncoderPositionUnits(cfg, st), 1e-7);
  DOUBLES_EQUAL(0.020 / (2000.0 * 111.0), fw::EncoderResolution(cfg), 1e-12);
}

TEST(EncoderPosition, ImplausibleJumpIsRefusedAndNotAbsorbed) {
  cfg.max_delta_counts = 100;
  fw::UpdateEncoderPosition(cfg, &st, 1000, 16);
  CHECK_TRUE(fw::UpdateEncoderPosition(cfg, &st, 1500, 16) == fw::EncoderUpdate::kJump);
  LONGLONGS_EQUAL(1000, st.counts);
  CHECK_TRUE(fw::UpdateEncoderPosition(cfg, &st, 1050, 16) == fw::EncoderUpdate::kOk);
  LONGLONGS_EQUAL(1050, st.counts);
}

TEST(EncoderPosition, OffsetDefinesZero) {
  cfg.offset_counts = 500;
  fw::UpdateEncoderPosition(cfg, &st, 500, 16);
  DOUBLES_EQUAL(0.0, fw::EncoderPositionUnits(cfg, st), 1e-9);
}
