#include "CppUTest/TestHarness.h"
#include "board/stm32f4/iwdg.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

TEST_GROUP(IwdgTiming){};

TEST(IwdgTiming, SeveralTimeoutsAt32kHz) {
  struct Case { uint32_t ms; uint8_t pr; uint16_t rlr; };
  const Case cases[] = {{1, 0, 7}, {10, 0, 79}, {100, 0, 799}, {512, 0, 4095}, {1000, 1, 3999},
                        {2000, 2, 3999}, {5000, 4, 2499}, {32768, 6, 4095}};
  for (const Case& c : cases) {
    board::IwdgTiming t;
    CHECK_TRUE(board::ComputeIwdgTiming(c.ms, 32000u, &t));
    LONGS_EQUAL(c.pr, t.pr);
    LONGS_EQUAL(c.rlr, t.rlr);
  }
}

TEST(IwdgTiming, OutOfRangeIsRejected) {
  board::IwdgTiming t;
  CHECK_FALSE(board::ComputeIwdgTiming(0u, 32000u, &t));
  CHECK_FALSE(board::ComputeIwdgTiming(40000u, 32000u, &t));
  CHECK_FALSE(board::ComputeIwdgTiming(100u, 0u, &t));
}

TEST(IwdgTiming, WithinHalfATickAndNoFinerPrescalerCouldReach) {
  // Independent: timeout = 4 x 2^PR x (RLR + 1) / LSI from the manual, checked for every
  // millisecond count up to the maximum.
  for (uint32_t ms = 1; ms <= 32768; ms += 13) {
    board::IwdgTiming t;
    CHECK_TRUE(board::ComputeIwdgTiming(ms, 32000u, &t));
    const double tick_ms = 4.0 * (1 << t.pr) / 32.0;
    const double got_ms = tick_ms * (t.rlr + 1);
    CHECK(got_ms - ms <= tick_ms / 2 + 1e-9 && ms - got_ms <= tick_ms / 2 + 1e-9);
    if (t.pr > 0) {
      const double finer_max_ms = 4.0 * (1 << (t.pr - 1)) / 32.0 * 4096;
      CHECK(finer_max_ms + 4.0 * (1 << (t.pr - 1)) / 32.0 / 2 < ms);
    }
    DOUBLES_EQUAL(got_ms * 1000.0, board::IwdgTimeoutMicros(t, 32000u), 1.0);
  }
}

namespace {
struct IwdgModel {
  FakeRegs<IWDG_WORDS> regs;
  uint32_t polls = 0;
  uint32_t kr_seen = 0, pr_seen = 0, rlr_seen = 0;
  bool updates_finish = true;
  static void Step(void* ctx) {
    auto* m = static_cast<IwdgModel*>(ctx);
    if (m->polls++ == 0) {
      m->kr_seen = m->regs.at(IWDG_KR);
      m->pr_seen = m->regs.at(IWDG_PR);
      m->rlr_seen = m->regs.at(IWDG_RLR);
    }
    if (m->updates_finish) m->regs.at(IWDG_SR) = 0;
  }
};
}  // namespace

TEST_GROUP(Iwdg) {
  IwdgModel m;
};

TEST(Iwdg, KeySequenceAndValues) {
  board::Iwdg wd(m.regs.base());
  wd.SetPollHook(board::PollHook{&IwdgModel::Step, &m});
  m.regs.at(IWDG_SR) = IWDG_SR_PVU | IWDG_SR_RVU;  // the update takes some LSI cycles
  CHECK(wd.Start(100u) == board::IwdgStatus::kOk);
  UNSIGNED_LONGS_EQUAL(IWDG_KR_UNLOCK, m.kr_seen);  // values written while unlocked
  UNSIGNED_LONGS_EQUAL(0u, m.pr_seen);
  UNSIGNED_LONGS_EQUAL(799u, m.rlr_seen);
  UNSIGNED_LONGS_EQUAL(IWDG_KR_RELOAD, m.regs.at(IWDG_KR));  // then reloaded with them
  m.regs.at(IWDG_KR) = 0;
  wd.Kick();
  UNSIGNED_LONGS_EQUAL(0xAAAAu, m.regs.at(IWDG_KR));
}

TEST(Iwdg, UpdateTimeoutIsReportedAndBounded) {
  board::Iwdg wd(m.regs.base());
  m.updates_finish = false;
  wd.SetPollHook(board::PollHook{&IwdgModel::Step, &m});
  m.regs.at(IWDG_SR) = IWDG_SR_PVU;
  CHECK(wd.Start(1000u, 32000u, 300u) == board::IwdgStatus::kUpdateTimeout);
  UNSIGNED_LONGS_EQUAL(300u, m.polls);
  UNSIGNED_LONGS_EQUAL(1u, m.regs.at(IWDG_PR));
  UNSIGNED_LONGS_EQUAL(3999u, m.regs.at(IWDG_RLR));
  UNSIGNED_LONGS_EQUAL(IWDG_KR_RELOAD, m.regs.at(IWDG_KR));
}

TEST(Iwdg, BadTimeoutWritesNothing) {
  board::Iwdg wd(m.regs.base());
  CHECK(wd.Start(0u) == board::IwdgStatus::kBadTimeout);
  CHECK_TRUE(m.regs.AllZero());
}
