#include <initializer_list>
#include <cmath>
#include <limits>

#include "CppUTest/TestHarness.h"
#include "board/stm32f4/hbridge_pwm.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

namespace {
// Counter sequence of centre-aligned mode as RM0090 describes it (0 .. ARR-1 up, overflow,
// ARR .. 1 down, underflow; figure "Center-aligned PWM waveforms (ARR=8)" shows
// 0 1 .. 8 7 .. 1 0): clocks between two underflows.  So one period is 2 x ARR clocks and
// 20 kHz at 168 MHz needs ARR = 4200 (4199 is the edge-aligned "ARR + 1" habit).
uint32_t CentreAlignedPeriodClocks(uint32_t arr) {
  uint32_t cnt = 0, clocks = 0;
  bool up = true;
  int underflows = 0;
  while (underflows < 2) {
    if (underflows >= 1) ++clocks;  // one clock per step from the first underflow on
    if (up) {
      if (cnt == arr - 1) { up = false; cnt = arr; } else { ++cnt; }
    } else {
      if (cnt == 1) { up = true; cnt = 0; ++underflows; } else { --cnt; }
    }
  }
  return clocks;
}
}  // namespace

TEST_GROUP(DeadTime){};

TEST(DeadTime, OneExampleInEachOfTheFourRanges) {
  uint8_t dtg = 0;
  // 168 MHz: tDTS = 5.95 ns.
  CHECK_TRUE(board::DeadTimeDtg(168000000u, 100u, &dtg));  // 16.8 -> 17 tDTS
  UNSIGNED_LONGS_EQUAL(17u, dtg);
  CHECK_TRUE(board::DeadTimeDtg(168000000u, 1000u, &dtg));  // 168 = (64 + 20) x 2
  UNSIGNED_LONGS_EQUAL(0x80u | 20u, dtg);
  CHECK_TRUE(board::DeadTimeDtg(168000000u, 2000u, &dtg));  // 336 = (32 + 10) x 8
  UNSIGNED_LONGS_EQUAL(0xC0u | 10u, dtg);
  CHECK_TRUE(board::DeadTimeDtg(168000000u, 5000u, &dtg));  // 840 -> 848 = (32 + 21) x 16
  UNSIGNED_LONGS_EQUAL(0xE0u | 21u, dtg);
  CHECK_TRUE(board::DeadTimeDtg(168000000u, 6000u, &dtg));  // 1008: the top of range 4
  UNSIGNED_LONGS_EQUAL(0xFFu, dtg);
  CHECK_FALSE(board::DeadTimeDtg(168000000u, 6001u, &dtg));
  CHECK_TRUE(board::DeadTimeDtg(168000000u, 0u, &dtg));
  UNSIGNED_LONGS_EQUAL(0u, dtg);
}

TEST(DeadTime, SmallestCodeThatCoversTheRequestAgainstAllCodes) {
  // Independent: decode all 256 codes with the manual's formulas, pick the least dead time
  // that is not shorter than asked.
  for (uint32_t hz : {168000000u, 84000000u}) {
    for (uint32_t ns = 0; ns <= 12000; ns += 7) {
      const double need = ns * 1e-9 * hz;
      double best = std::numeric_limits<double>::infinity();
      for (uint32_t code = 0; code < 256; ++code) {
        double t;
        if (code < 128) t = code;
        else if (code < 192) t = (64 + (code & 63)) * 2.0;
        else if (code < 224) t = (32 + (code & 31)) * 8.0;
        else t = (32 + (code & 31)) * 16.0;
        if (t >= need - 1e-9 && t < best) best = t;
      }
      uint8_t dtg = 0;
      const bool ok = board::DeadTimeDtg(hz, ns, &dtg);
      CHECK_EQUAL(std::isfinite(best), ok);
      if (ok) DOUBLES_EQUAL(best, board::DtgTicks(dtg), 0.0);
    }
  }
}

TEST_GROUP(HBridgePwm) {
  FakeRegs<TIM_WORDS> tim;
  board::HBridgePwm pwm{tim.base()};
};

TEST(HBridgePwm, CentreAligned20kHzWithComplementaryOutputsAndBreak) {
  CHECK_TRUE(pwm.Init());
  UNSIGNED_LONGS_EQUAL(4200u, tim.at(TIM_ARR));
  UNSIGNED_LONGS_EQUAL(4200u, pwm.Arr());
  // The period from the manual's counting sequence, scaled to a small ARR and then 4200.
  UNSIGNED_LONGS_EQUAL(12u, CentreAlignedPeriodClocks(6));
  UNSIGNED_LONGS_EQUAL(8400u, CentreAlignedPeriodClocks(4200));
  DOUBLES_EQUAL(20000.0, 168e6 / CentreAlignedPeriodClocks(4200), 0.0);
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_PSC));
  UNSIGNED_LONGS_EQUAL(1u, tim.at(TIM_RCR));
  UNSIGNED_LONGS_EQUAL(TIM_CR1_CMS_CENTER1 | TIM_CR1_ARPE | TIM_CR1_CEN, tim.at(TIM_CR1));
  UNSIGNED_LONGS_EQUAL(0x6868u, tim.at(TIM_CCMR1));  // OC1M = OC2M = PWM1, preload on
  UNSIGNED_LONGS_EQUAL(0x55u, tim.at(TIM_CCER));     // CC1E CC1NE CC2E CC2NE, active high
  // 500 ns = 84 tDTS; BKE, BKP = 0 (fault active low), OSSR, OSSI, LOCK 1, MOE off.
  UNSIGNED_LONGS_EQUAL(84u | TIM_BDTR_BKE | TIM_BDTR_OSSR | TIM_BDTR_OSSI | (1u << 8), tim.at(TIM_BDTR));
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CR2));  // idle: all gates off
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1) | tim.at(TIM_CCR2));
  CHECK_FALSE(pwm.Enabled());
}

TEST(HBridgePwm, BreakPolarityOption) {
  board::HBridgePwmConfig c;
  c.break_active_high = true;
  CHECK_TRUE(pwm.Init(c));
  CHECK(tim.at(TIM_BDTR) & TIM_BDTR_BKP);
}

TEST(HBridgePwm, RejectsImpossibleConfigs) {
  board::HBridgePwmConfig c;
  c.pwm_hz = 1000;  // ARR 84000 > 16 bits
  CHECK_FALSE(pwm.Init(c));
  c = board::HBridgePwmConfig{};
  c.dead_time_ns = 10000;
  CHECK_FALSE(pwm.Init(c));
  c = board::HBridgePwmConfig{};
  c.pwm_hz = 0;
  CHECK_FALSE(pwm.Init(c));
  CHECK_TRUE(tim.AllZero());
}

TEST(HBridgePwm, SignedDutyToTheTwoLegs) {
  pwm.Init();
  pwm.SetDuty(0.5F);
  UNSIGNED_LONGS_EQUAL(2100u, tim.at(TIM_CCR1));
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR2));
  pwm.SetDuty(-0.25F);
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1));
  UNSIGNED_LONGS_EQUAL(1050u, tim.at(TIM_CCR2));
  pwm.SetDuty(1.7F);
  UNSIGNED_LONGS_EQUAL(4200u, tim.at(TIM_CCR1));
  pwm.SetDuty(-3.0F);
  UNSIGNED_LONGS_EQUAL(4200u, tim.at(TIM_CCR2));
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1));
  pwm.SetDuty(0.0F);
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1) | tim.at(TIM_CCR2));
  LONGS_EQUAL(0, pwm.RejectedDuties());
}

TEST(HBridgePwm, MeanBridgeVoltageFollowsDuty) {
  // Independent of the register mapping: leg A high for CCR1/ARR of the period, leg B for
  // CCR2/ARR; the motor sees (A - B) x Vbus on average.
  pwm.Init();
  for (float d = -1.0F; d <= 1.0F; d += 0.125F) {
    pwm.SetDuty(d);
    const double va = static_cast<double>(tim.at(TIM_CCR1)) / pwm.Arr();
    const double vb = static_cast<double>(tim.at(TIM_CCR2)) / pwm.Arr();
    DOUBLES_EQUAL(d, va - vb, 0.5 / pwm.Arr());
  }
}

TEST(HBridgePwm, NanDutyIsRejectedAndCounted) {
  pwm.Init();
  pwm.SetDuty(0.8F);
  pwm.SetDuty(std::numeric_limits<float>::quiet_NaN());
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1) | tim.at(TIM_CCR2));
  pwm.SetDuty(std::numeric_limits<float>::infinity());
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1) | tim.at(TIM_CCR2));
  LONGS_EQUAL(2, pwm.RejectedDuties());
}

TEST(HBridgePwm, EnableSetsMoeAndDisableClearsItAndTheCompares) {
  pwm.Init();
  pwm.Enable(true);
  CHECK(tim.at(TIM_BDTR) & TIM_BDTR_MOE);
  CHECK_TRUE(pwm.Enabled());
  pwm.SetDuty(0.3F);
  pwm.Enable(false);
  CHECK_FALSE(tim.at(TIM_BDTR) & TIM_BDTR_MOE);
  UNSIGNED_LONGS_EQUAL(0u, tim.at(TIM_CCR1) | tim.at(TIM_CCR2));
  CHECK_FALSE(pwm.Enabled());
  CHECK_FALSE(pwm.DriverFault());
}

TEST(HBridgePwm, BreakInputIsTheDriverFaultAndLatches) {
  pwm.Init();
  pwm.Enable(true);
  CHECK_FALSE(pwm.DriverFault());
  // The gate driver pulls BKIN: hardware sets BIF and clears MOE.
  tim.at(TIM_SR) |= TIM_SR_BIF;
  tim.at(TIM_BDTR) &= ~TIM_BDTR_MOE;
  CHECK_TRUE(pwm.DriverFault());
  CHECK_FALSE(pwm.Enabled());
  pwm.Enable(false);
  CHECK_TRUE(pwm.DriverFault());  // latched: disabling is not a reset
  pwm.Enable(true);               // the explicit reset: clears BIF, sets MOE again
  CHECK_FALSE(tim.at(TIM_SR) & TIM_SR_BIF);
  CHECK_FALSE(pwm.DriverFault());
  // Hardware refuses MOE while the break is still active: seen as a fault while enabled.
  tim.at(TIM_BDTR) &= ~TIM_BDTR_MOE;
  CHECK_TRUE(pwm.DriverFault());
}
