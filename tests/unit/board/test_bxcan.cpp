#include <cmath>

#include "CppUTest/TestHarness.h"
#include "board/stm32f4/bxcan.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

namespace {

// Independent search: every prescaler/BS1/BS2 the hardware offers (8..25 tq), exact rate,
// smallest sample-point error in double precision.
bool BruteForceBestError(uint32_t pclk, uint32_t rate, double* best_err) {
  bool found = false;
  for (uint32_t p = 1; p <= 1024; ++p)
    for (uint32_t bs1 = 1; bs1 <= 16; ++bs1)
      for (uint32_t bs2 = 1; bs2 <= 8; ++bs2) {
        const uint32_t tq = 1 + bs1 + bs2;
        if (tq < 8) continue;
        if (static_cast<uint64_t>(p) * tq * rate != pclk) continue;
        const double err = std::fabs(static_cast<double>(1 + bs1) / tq - 0.875);
        if (!found || err < *best_err) *best_err = err;
        found = true;
      }
  return found;
}

// Plays the MSR handshakes: INAK follows INRQ, SLAK follows SLEEP (unless told otherwise).
struct CanModel {
  FakeRegs<CAN_WORDS> can;
  bool answers_init = true;
  bool leaves_init = true;
  uint32_t polls = 0;
  static void Step(void* ctx) {
    auto* m = static_cast<CanModel*>(ctx);
    ++m->polls;
    const uint32_t mcr = m->can.at(CAN_MCR);
    uint32_t& msr = m->can.at(CAN_MSR);
    if ((mcr & CAN_MCR_INRQ) && m->answers_init) msr |= CAN_MSR_INAK;
    if (!(mcr & CAN_MCR_INRQ) && m->leaves_init) msr &= ~CAN_MSR_INAK;
    if (mcr & CAN_MCR_SLEEP) msr |= CAN_MSR_SLAK; else msr &= ~CAN_MSR_SLAK;
  }
  board::PollHook Hook() { return board::PollHook{&CanModel::Step, this}; }
};

// How the filter hardware decides, from the bank registers (RM0090 32.7.4, 16-bit mask mode).
bool HardwareAccepts(const uint32_t* can_words, uint32_t banks_first, uint32_t banks_n, uint16_t id,
                     bool rtr, bool ide) {
  const uint32_t fa1r = can_words[CAN_FA1R / 4];
  const uint16_t frame16 = static_cast<uint16_t>((id << 5) | (rtr ? 0x10u : 0u) | (ide ? 0x8u : 0u));
  for (uint32_t b = banks_first; b < banks_first + banks_n; ++b) {
    if (!((fa1r >> b) & 1u)) continue;
    for (uint32_t half = 0; half < 2; ++half) {
      const uint32_t r = can_words[(CAN_F0R1 + 8 * b + 4 * half) / 4];
      const uint16_t fid = static_cast<uint16_t>(r & 0xFFFFu), fmask = static_cast<uint16_t>(r >> 16);
      if (((frame16 ^ fid) & fmask) == 0) return true;
    }
  }
  return false;
}

}  // namespace

TEST_GROUP(CanBitTiming){};

TEST(CanBitTiming, FortyTwoMHzOneMbit) {
  board::CanBitTiming t;
  CHECK_TRUE(board::ComputeCanBitTiming(42000000u, 1000000u, &t));
  LONGS_EQUAL(3, t.prescaler);
  LONGS_EQUAL(11, t.bs1);
  LONGS_EQUAL(2, t.bs2);
  LONGS_EQUAL(1, t.sjw);
  LONGS_EQUAL(857, board::CanSamplePointPermille(t));
  // BRP = 2, TS1 = 10, TS2 = 1, SJW = 0.
  UNSIGNED_LONGS_EQUAL(0x001A0002u, board::CanBtrValue(t));
}

TEST(CanBitTiming, OtherRatesAt42MHz) {
  board::CanBitTiming t;
  CHECK_TRUE(board::ComputeCanBitTiming(42000000u, 500000u, &t));
  UNSIGNED_LONGS_EQUAL(0x001A0005u, board::CanBtrValue(t));  // /6, 14 tq, 85.7 %
  CHECK_TRUE(board::ComputeCanBitTiming(42000000u, 250000u, &t));
  LONGS_EQUAL(21, t.prescaler);  // 8 tq, 1 + 6 + 1: exactly 87.5 %
  LONGS_EQUAL(875, board::CanSamplePointPermille(t));
  CHECK_TRUE(board::ComputeCanBitTiming(42000000u, 125000u, &t));
  LONGS_EQUAL(16, 1 + t.bs1 + t.bs2);  // 87.5 % with 16 tq beats the same with 8
  LONGS_EQUAL(875, board::CanSamplePointPermille(t));
  CHECK_FALSE(board::ComputeCanBitTiming(42000000u, 800000u, &t));  // 52.5 clocks per bit
  CHECK_FALSE(board::ComputeCanBitTiming(42000000u, 0u, &t));
}

TEST(CanBitTiming, MatchesABruteForceSearchOverEveryRegisterValue) {
  const uint32_t clocks[] = {42000000u, 36000000u, 48000000u, 16000000u, 8000000u};
  const uint32_t rates[] = {1000000u, 800000u, 500000u, 250000u, 125000u, 100000u, 50000u, 20000u, 10000u};
  int checked = 0;
  for (uint32_t pclk : clocks)
    for (uint32_t rate : rates) {
      double best = 0;
      board::CanBitTiming t;
      const bool brute = BruteForceBestError(pclk, rate, &best);
      const bool ours = board::ComputeCanBitTiming(pclk, rate, &t);
      CHECK_EQUAL(brute, ours);
      if (!ours) continue;
      const uint32_t tq = 1u + t.bs1 + t.bs2;
      UNSIGNED_LONGS_EQUAL(pclk, static_cast<uint64_t>(t.prescaler) * tq * rate);  // exact rate
      DOUBLES_EQUAL(best, std::fabs(static_cast<double>(1 + t.bs1) / tq - 0.875), 1e-12);
      CHECK(t.bs1 >= 1 && t.bs1 <= 16 && t.bs2 >= 1 && t.bs2 <= 8 && t.sjw <= t.bs2);
      ++checked;
    }
  CHECK(checked > 30);
}

TEST_GROUP(BxCan) {
  CanModel m;
  board::BxCan* can = nullptr;
  void setup() override {
    can = new board::BxCan(m.can.base(), m.can.base());
    can->SetPollHook(m.Hook());
  }
  void teardown() override { delete can; }
  void StoreRxFrame(uint32_t rir, uint32_t rdtr, uint32_t rdl, uint32_t rdh) {
    m.can.at(CAN_RI0R) = rir;
    m.can.at(CAN_RDT0R) = rdtr;
    m.can.at(CAN_RDL0R) = rdl;
    m.can.at(CAN_RDH0R) = rdh;
    m.can.at(CAN_RF0R) = 1;  // FMP0 = 1
  }
};

TEST(BxCan, InitHandshakeAndModeBits) {
  m.can.at(CAN_MCR) = 0x00010002u;  // reset value: SLEEP, DBF
  CHECK(can->Init() == board::CanStatus::kOk);
  UNSIGNED_LONGS_EQUAL(0x001A0002u, m.can.at(CAN_BTR));
  // ABOM, TXFP, RFLM; NART/AWUM/TTCM off; DBF kept at its reset value; INRQ and SLEEP released.
  UNSIGNED_LONGS_EQUAL(CAN_MCR_DBF | CAN_MCR_ABOM | CAN_MCR_TXFP | CAN_MCR_RFLM, m.can.at(CAN_MCR));
  UNSIGNED_LONGS_EQUAL(0u, m.can.at(CAN_MSR) & (CAN_MSR_INAK | CAN_MSR_SLAK));
}

TEST(BxCan, LoopbackAndSilentBits) {
  board::BxCanConfig c;
  c.loopback = true;
  c.silent = true;
  CHECK(can->Init(c) == board::CanStatus::kOk);
  UNSIGNED_LONGS_EQUAL(0x001A0002u | CAN_BTR_LBKM | CAN_BTR_SILM, m.can.at(CAN_BTR));
}

TEST(BxCan, InitAckTimeoutIsBounded) {
  m.answers_init = false;
  board::BxCanConfig c;
  c.max_polls = 200;
  CHECK(can->Init(c) == board::CanStatus::kInitAckTimeout);
  CHECK(m.polls <= 200u);
  UNSIGNED_LONGS_EQUAL(0u, m.can.at(CAN_BTR));  // never reached the timing
}

TEST(BxCan, NormalModeTimeoutWhenTheBusNeverGoesRecessive) {
  m.leaves_init = false;
  board::BxCanConfig c;
  c.max_polls = 200;
  CHECK(can->Init(c) == board::CanStatus::kNormalAckTimeout);
}

TEST(BxCan, BadBitRateWritesNothing) {
  board::BxCanConfig c;
  c.bitrate = 800000u;
  CHECK(can->Init(c) == board::CanStatus::kBadBitTiming);
  CHECK_TRUE(m.can.AllZero());
}

TEST(BxCan, SleepAndWakeHandshakes) {
  CHECK(can->Init() == board::CanStatus::kOk);
  CHECK(can->Sleep() == board::CanStatus::kOk);
  CHECK(m.can.at(CAN_MCR) & CAN_MCR_SLEEP);
  CHECK(m.can.at(CAN_MSR) & CAN_MSR_SLAK);
  CHECK(can->Wake() == board::CanStatus::kOk);
  CHECK_FALSE(m.can.at(CAN_MCR) & CAN_MCR_SLEEP);
  can->SetPollHook(board::PollHook{});  // no answer: the sleep request times out
  CHECK(can->Sleep() == board::CanStatus::kSleepAckTimeout);
}

TEST(BxCan, FilterBanksFromIdMaskRules) {
  m.can.at(CAN_FM1R) = 0xFFFFFFFu;  // list mode, 32-bit, FIFO1 everywhere: must be undone for ours
  m.can.at(CAN_FS1R) = 0xFFFFFFFu;
  m.can.at(CAN_FFA1R) = 0xFFFFFFFu;
  m.can.at(CAN_FA1R) = 0x3Cu;  // stale banks 2..5 active
  const board::CanFilterRule rules[] = {{0x181, 0x7FF}, {0x200, 0x780}, {0x080, 0x7FF}};
  CHECK(can->SetFilters(rules, 3) == board::CanStatus::kOk);
  UNSIGNED_LONGS_EQUAL(14u << 8, m.can.at(CAN_FMR));  // FINIT released, CAN2SB = 14
  UNSIGNED_LONGS_EQUAL(0x3u, m.can.at(CAN_FA1R));
  UNSIGNED_LONGS_EQUAL(0xFFFFFFCu, m.can.at(CAN_FM1R));
  UNSIGNED_LONGS_EQUAL(0xFFFFFFCu, m.can.at(CAN_FS1R));
  UNSIGNED_LONGS_EQUAL(0xFFFFFFCu, m.can.at(CAN_FFA1R));
  UNSIGNED_LONGS_EQUAL(0xFFE83020u, m.can.at(CAN_F0R1));       // mask 0x7FF<<5 | IDE, id 0x181<<5
  UNSIGNED_LONGS_EQUAL(0xF0084000u, m.can.at(CAN_F0R1 + 4));   // mask 0x780<<5 | IDE, id 0x200<<5
  UNSIGNED_LONGS_EQUAL(0xFFE81000u, m.can.at(CAN_F0R1 + 8));   // id 0x080
  UNSIGNED_LONGS_EQUAL(0xFFE81000u, m.can.at(CAN_F0R1 + 12));  // odd count: last rule repeated
}

TEST(BxCan, FilterHardwareAcceptsExactlyTheRules) {
  const board::CanFilterRule rules[] = {{0x181, 0x7FF}, {0x200, 0x780}, {0x080, 0x7FF}};
  CHECK(can->SetFilters(rules, 3) == board::CanStatus::kOk);
  int accepted = 0;
  for (uint16_t id = 0; id <= 0x7FF; ++id) {
    bool want = false;
    for (const auto& r : rules) want = want || ((id ^ r.id) & r.mask) == 0;
    for (int rtr = 0; rtr < 2; ++rtr) {
      CHECK_EQUAL(want, HardwareAccepts(m.can.w, 0, 14, id, rtr != 0, false));
      CHECK_FALSE(HardwareAccepts(m.can.w, 0, 14, id, rtr != 0, true));  // extended: never
    }
    accepted += want ? 1 : 0;
  }
  LONGS_EQUAL(2 + 128, accepted);  // 0x181, 0x080, and 0x200..0x27F
}

TEST(BxCan, EmptyListAcceptsEveryStandardFrame) {
  CHECK(can->SetFilters(nullptr, 0) == board::CanStatus::kOk);
  UNSIGNED_LONGS_EQUAL(0x1u, m.can.at(CAN_FA1R));
  for (uint16_t id = 0; id <= 0x7FF; id = static_cast<uint16_t>(id + 0x55)) {
    CHECK_TRUE(HardwareAccepts(m.can.w, 0, 14, id, false, false));
    CHECK_FALSE(HardwareAccepts(m.can.w, 0, 14, id, false, true));
  }
}

TEST(BxCan, FilterRejectionsLeaveTheBanksAlone) {
  board::CanFilterRule many[29];
  CHECK(can->SetFilters(many, 29) == board::CanStatus::kTooManyFilters);
  const board::CanFilterRule bad[] = {{0x800, 0x7FF}};
  CHECK(can->SetFilters(bad, 1) == board::CanStatus::kFilterInvalid);
  CHECK_TRUE(m.can.AllZero());
  CHECK(can->SetFilters(many, 28) == board::CanStatus::kOk);
  UNSIGNED_LONGS_EQUAL(0x3FFFu, m.can.at(CAN_FA1R));
}

TEST(BxCan, SecondControllerUsesTheUpperBanks) {
  FakeRegs<CAN_WORDS> can2;
  board::BxCan c2(can2.base(), m.can.base(), 14, 14);
  const board::CanFilterRule rules[] = {{0x701, 0x7FF}};
  CHECK(c2.SetFilters(rules, 1) == board::CanStatus::kOk);
  UNSIGNED_LONGS_EQUAL(1u << 14, m.can.at(CAN_FA1R));
  UNSIGNED_LONGS_EQUAL(14u << 8, m.can.at(CAN_FMR));
  UNSIGNED_LONGS_EQUAL((0xFFE8u << 16) | (0x701u << 5), m.can.at(CAN_F0R1 + 8 * 14));
  CHECK_TRUE(can2.AllZero());  // filters live in CAN1's block
}

TEST(BxCan, SendUsesTheFirstEmptyMailbox) {
  hal::CanFrame f;
  f.id = 0x181;
  f.dlc = 6;
  for (int i = 0; i < 8; ++i) f.data[i] = static_cast<uint8_t>(0x11 * (i + 1));
  m.can.at(CAN_TSR) = (CAN_TSR_TME0 << 1) | (CAN_TSR_TME0 << 2);  // mailbox 0 busy
  CHECK_TRUE(can->Send(f));
  UNSIGNED_LONGS_EQUAL(1u, can->LastMailbox());
  UNSIGNED_LONGS_EQUAL((0x181u << 21) | CAN_TIxR_TXRQ, m.can.at(CAN_TI0R + 0x10));
  UNSIGNED_LONGS_EQUAL(6u, m.can.at(CAN_TDT0R + 0x10));
  UNSIGNED_LONGS_EQUAL(0x44332211u, m.can.at(CAN_TDL0R + 0x10));
  UNSIGNED_LONGS_EQUAL(0x88776655u, m.can.at(CAN_TDH0R + 0x10));
  UNSIGNED_LONGS_EQUAL(0u, m.can.at(CAN_TI0R));  // mailbox 0 untouched

  m.can.at(CAN_TSR) = CAN_TSR_TME0 << 2;  // only mailbox 2
  f.id = 0x7FF;
  f.rtr = true;
  CHECK_TRUE(can->Send(f));
  UNSIGNED_LONGS_EQUAL(2u, can->LastMailbox());
  UNSIGNED_LONGS_EQUAL((0x7FFu << 21) | CAN_TIxR_RTR | CAN_TIxR_TXRQ, m.can.at(CAN_TI0R + 0x20));

  m.can.at(CAN_TSR) = 0x7u << 26;  // all empty
  CHECK_TRUE(can->Send(f));
  UNSIGNED_LONGS_EQUAL(0u, can->LastMailbox());
}

TEST(BxCan, SendIsFalseWhenAllMailboxesAreFull) {
  m.can.at(CAN_TSR) = 0;
  hal::CanFrame f;
  f.id = 0x100;
  CHECK_FALSE(can->Send(f));
  LONGS_EQUAL(1, can->TxFullRejections());
  UNSIGNED_LONGS_EQUAL(0u, m.can.at(CAN_TI0R) | m.can.at(CAN_TI0R + 0x10) | m.can.at(CAN_TI0R + 0x20));
}

TEST(BxCan, InvalidFramesAreRejectedAndCounted) {
  m.can.at(CAN_TSR) = 0x7u << 26;
  hal::CanFrame f;
  f.id = 0x800;
  CHECK_FALSE(can->Send(f));
  f.id = 0x10;
  f.dlc = 9;
  CHECK_FALSE(can->Send(f));
  LONGS_EQUAL(2, can->InvalidFrameRejections());
  UNSIGNED_LONGS_EQUAL(0u, m.can.at(CAN_TI0R));
}

TEST(BxCan, ReceiveDecodesFifo0AndReleasesIt) {
  StoreRxFrame(0x123u << 21, 8u | (3u << 8), 0x44332211u, 0x88776655u);
  hal::CanFrame f;
  CHECK_TRUE(can->Receive(&f));
  UNSIGNED_LONGS_EQUAL(0x123u, f.id);
  LONGS_EQUAL(8, f.dlc);
  CHECK_FALSE(f.rtr);
  for (int i = 0; i < 8; ++i) LONGS_EQUAL(0x11 * (i + 1), f.data[i]);
  UNSIGNED_LONGS_EQUAL(CAN_RF0R_RFOM0, m.can.at(CAN_RF0R));  // release written
  CHECK_FALSE(can->Receive(&f));  // release pending / FIFO empty: nothing read twice
}

TEST(BxCan, ReceiveRtrAndOversizedDlc) {
  StoreRxFrame((0x7FFu << 21) | CAN_TIxR_RTR, 15u, 0, 0);
  hal::CanFrame f;
  CHECK_TRUE(can->Receive(&f));
  CHECK_TRUE(f.rtr);
  LONGS_EQUAL(8, f.dlc);  // DLC 9..15 means 8 bytes
}

TEST(BxCan, ExtendedFrameIsReleasedAndCountedNotDelivered) {
  StoreRxFrame((0x1234567u << 3) | CAN_TIxR_IDE, 2u, 0, 0);
  hal::CanFrame f;
  CHECK_FALSE(can->Receive(&f));
  UNSIGNED_LONGS_EQUAL(CAN_RF0R_RFOM0, m.can.at(CAN_RF0R));
  LONGS_EQUAL(1, can->InvalidFrameRejections());
}

TEST(BxCan, FifoOverrunIsCountedAndCleared) {
  StoreRxFrame(0x10u << 21, 1u, 0xAA, 0);
  m.can.at(CAN_RF0R) = 1u | CAN_RF0R_FULL0 | CAN_RF0R_FOVR0;
  can->Poll();
  UNSIGNED_LONGS_EQUAL(1u, can->ErrorCounters().rx_overruns);
  hal::CanFrame f;
  CHECK_TRUE(can->Receive(&f));
  LONGS_EQUAL(0xAA, f.data[0]);
}

TEST(BxCan, InterruptFillsTheRingAndCountsDrops) {
  can->EnableRxInterrupt();
  CHECK(m.can.at(CAN_IER) & CAN_IER_FMPIE0);
  for (uint32_t i = 0; i < 20; ++i) {
    StoreRxFrame((0x100u + i) << 21, 1u, i, 0);
    can->OnRx0Interrupt();
    UNSIGNED_LONGS_EQUAL(CAN_RF0R_RFOM0, m.can.at(CAN_RF0R));
  }
  LONGS_EQUAL(20 - 16, can->ErrorCounters().rx_overruns);
  hal::CanFrame f;
  for (uint32_t i = 0; i < 16; ++i) {
    CHECK_TRUE(can->Receive(&f));
    UNSIGNED_LONGS_EQUAL(0x100u + i, f.id);  // oldest kept, in order
  }
  CHECK_FALSE(can->Receive(&f));
}

TEST(BxCan, ErrorStateFromEsr) {
  m.can.at(CAN_ESR) = (5u << CAN_ESR_REC_Pos) | (130u << CAN_ESR_TEC_Pos) | CAN_ESR_EPVF | CAN_ESR_EWGF;
  CHECK(can->BusState() == hal::CanBusState::kErrorPassive);
  LONGS_EQUAL(130, can->ErrorCounters().tec);
  LONGS_EQUAL(5, can->ErrorCounters().rec);
  m.can.at(CAN_ESR) = (255u << CAN_ESR_TEC_Pos) | CAN_ESR_BOFF | CAN_ESR_EPVF;
  CHECK(can->BusState() == hal::CanBusState::kBusOff);
  m.can.at(CAN_ESR) = 0;
  CHECK(can->BusState() == hal::CanBusState::kErrorActive);
}

TEST(BxCan, BusOffEntriesAreCountedOncePerEpisode) {
  m.can.at(CAN_ESR) = CAN_ESR_BOFF;
  can->Poll();
  can->Poll();
  LONGS_EQUAL(1, can->BusOffEvents());
  m.can.at(CAN_ESR) = 0;  // ABOM recovered
  can->Poll();
  m.can.at(CAN_ESR) = CAN_ESR_BOFF;
  can->Poll();
  LONGS_EQUAL(2, can->BusOffEvents());
}

TEST(BxCan, LastErrorCodeIsCountedAndRearmed) {
  m.can.at(CAN_ESR) = (3u << CAN_ESR_LEC_Pos) | (9u << CAN_ESR_TEC_Pos);  // form error
  can->Poll();
  LONGS_EQUAL(1, can->ErrorCounters().error_frames);
  LONGS_EQUAL(3, can->LastErrorCode());
  UNSIGNED_LONGS_EQUAL(7u, (m.can.at(CAN_ESR) >> CAN_ESR_LEC_Pos) & 7u);  // 7: "no new error"
  can->Poll();
  LONGS_EQUAL(1, can->ErrorCounters().error_frames);
}
