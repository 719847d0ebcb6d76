#include <cstring>

#include "CppUTest/TestHarness.h"
#include "firmware/core/fault.hpp"

TEST_GROUP(FaultLatch){};

TEST(FaultLatch, LatchesUntilExplicitReset) {
  fw::FaultLatch f;
  CHECK_FALSE(f.Any());
  f.Raise(fw::Fault::kEncoderJump);
  CHECK_TRUE(f.Active(fw::Fault::kEncoderJump));
  CHECK_TRUE(f.Any());
  // Raising other faults does not clear the first; First() keeps the original cause.
  f.Raise(fw::Fault::kFollowingError);
  CHECK_TRUE(f.First() == fw::Fault::kEncoderJump);
  LONGS_EQUAL(2, f.Reset());
  CHECK_FALSE(f.Any());
  CHECK_TRUE(f.First() == fw::Fault::kNone);
}

TEST(FaultLatch, CountsSurviveReset) {
  fw::FaultLatch f;
  for (int i = 0; i < 3; ++i) f.Raise(fw::Fault::kTaskOverrun);
  f.Reset();
  LONGS_EQUAL(3, f.Count(fw::Fault::kTaskOverrun));
}

TEST(FaultLatch, HighNumberedFaultsUseSecondWord) {
  fw::FaultLatch f;
  f.Raise(fw::Fault::kGiruTorqueSaturated);  // 99
  CHECK_TRUE(f.Active(fw::Fault::kGiruTorqueSaturated));
  CHECK_EQUAL(uint64_t{1} << (99 - 64), f.ActiveMask(1));
  LONGS_EQUAL(0, f.ActiveMask(0));
}

TEST(FaultLatch, NumbersAreFixed) {
  // These numbers are on the wire (EMCY, telemetry): a change here breaks every peer.
  LONGS_EQUAL(1, static_cast<int>(fw::Fault::kTaskOverrun));
  LONGS_EQUAL(16, static_cast<int>(fw::Fault::kSetpointNotFinite));
  LONGS_EQUAL(18, static_cast<int>(fw::Fault::kEncoderJump));
  LONGS_EQUAL(22, static_cast<int>(fw::Fault::kCommandTimeout));
  LONGS_EQUAL(42, static_cast<int>(fw::Fault::kPdoLength));
  STRCMP_EQUAL("encoder_jump", fw::FaultName(fw::Fault::kEncoderJump));
}
