#include "CppUTest/TestHarness.h"
#include "board/stm32f4/timer_encoder.hpp"
#include "firmware/joint/encoder_position.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

namespace {
struct FakeInput final : hal::DigitalInput {
  bool level = false;
  bool Read() const override { return level; }
};
}  // namespace

TEST_GROUP(TimerEncoder) {
  FakeRegs<TIM_WORDS> tim;
};

TEST(TimerEncoder, EncoderModeThreeWithFilter) {
  board::TimerEncoder enc(tim.base());
  CHECK_TRUE(enc.Init());
  UNSIGNED_LONGS_EQUAL(TIM_SMCR_SMS_ENCODER3, tim.at(TIM_SMCR));
  UNSIGNED_LONGS_EQUAL(0x3131u, tim.at(TIM_CCMR1));  // CC1S = CC2S = 01 (TI1, TI2), IC1F = IC2F = 0011
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCER));
  UNSIGNED_LONGS_EQUAL(0xFFFFu, tim.at(TIM_ARR));
  UNSIGNED_LONGS_EQUAL(TIM_CR1_CEN, tim.at(TIM_CR1));
  LONGS_EQUAL(16, enc.CounterBits());
}

TEST(TimerEncoder, ReverseAndThirtyTwoBits) {
  board::TimerEncoder enc(tim.base());
  board::TimerEncoderConfig c;
  c.counter_bits = 32;
  c.reverse = true;
  c.input_filter = 15;
  CHECK_TRUE(enc.Init(c));
  UNSIGNED_LONGS_EQUAL(0xFFFFFFFFu, tim.at(TIM_ARR));
  UNSIGNED_LONGS_EQUAL(TIM_CCER_CC1P, tim.at(TIM_CCER));
  UNSIGNED_LONGS_EQUAL(0xF1F1u, tim.at(TIM_CCMR1));
  LONGS_EQUAL(32, enc.CounterBits());
}

TEST(TimerEncoder, RejectsOtherWidths) {
  board::TimerEncoder enc(tim.base());
  board::TimerEncoderConfig c;
  c.counter_bits = 24;
  CHECK_FALSE(enc.Init(c));
  c.counter_bits = 16;
  c.input_filter = 16;
  CHECK_FALSE(enc.Init(c));
  CHECK_TRUE(tim.AllZero());
}

TEST(TimerEncoder, WrapAcrossTheTopGivesTheRightMotion) {
  board::TimerEncoder enc(tim.base());
  enc.Init();
  tim.at(TIM_CNT) = 0xFFF0u;
  const uint32_t a = enc.RawCount();
  tim.at(TIM_CNT) = 0x0010u;  // 32 counts forward through the wrap
  const uint32_t b = enc.RawCount();
  LONGS_EQUAL(32, fw::WrappedDelta(b, a, enc.CounterBits()));
  tim.at(TIM_CNT) = 0xFFF6u;  // and 26 back
  LONGS_EQUAL(-26, fw::WrappedDelta(enc.RawCount(), b, enc.CounterBits()));
  tim.at(TIM_CNT) = 0xABCD1234u;  // upper half is reserved on a 16-bit timer: ignored
  UNSIGNED_LONGS_EQUAL(0x1234u, enc.RawCount());
}

TEST(TimerEncoder, ThirtyTwoBitWrap) {
  board::TimerEncoder enc(tim.base());
  board::TimerEncoderConfig c;
  c.counter_bits = 32;
  enc.Init(c);
  tim.at(TIM_CNT) = 0xFFFFFFF0u;
  const uint32_t a = enc.RawCount();
  tim.at(TIM_CNT) = 0x10u;
  LONGS_EQUAL(32, fw::WrappedDelta(enc.RawCount(), a, enc.CounterBits()));
}

TEST(TimerEncoder, UnwrappedPositionOverManyWrapsMatchesTheTrueMotion) {
  board::TimerEncoder enc(tim.base());
  enc.Init();
  fw::EncoderPositionConfig cfg;
  cfg.max_delta_counts = 200;
  fw::EncoderPositionState st;
  int64_t truth = 65500;  // starts just below the top
  tim.at(TIM_CNT) = static_cast<uint32_t>(truth) & 0xFFFFu;
  CHECK(fw::UpdateEncoderPosition(cfg, &st, enc.RawCount(), enc.CounterBits()) == fw::EncoderUpdate::kOk);
  const int64_t start = truth;
  // Forward 150 counts per tick for 3 wraps, then back 120 per tick past zero.
  for (int i = 0; i < 1400; ++i) {
    truth += 150;
    tim.at(TIM_CNT) = static_cast<uint32_t>(truth) & 0xFFFFu;
    CHECK(fw::UpdateEncoderPosition(cfg, &st, enc.RawCount(), enc.CounterBits()) == fw::EncoderUpdate::kOk);
  }
  for (int i = 0; i < 3000; ++i) {
    truth -= 120;
    tim.at(TIM_CNT) = static_cast<uint32_t>(truth) & 0xFFFFu;
    CHECK(fw::UpdateEncoderPosition(cfg, &st, enc.RawCount(), enc.CounterBits()) == fw::EncoderUpdate::kOk);
  }
  CHECK(truth < 0);
  LONGS_EQUAL(truth - start, st.counts - start);
}

TEST(TimerEncoder, SignalFaultFromTheAlarmInput) {
  FakeInput alarm;
  board::TimerEncoder enc(tim.base(), &alarm);
  CHECK_FALSE(enc.SignalFault());
  alarm.level = true;
  CHECK_TRUE(enc.SignalFault());
  board::TimerEncoder no_alarm(tim.base());
  CHECK_FALSE(no_alarm.SignalFault());
}
