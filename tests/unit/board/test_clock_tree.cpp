#include "CppUTest/TestHarness.h"
#include "board/stm32f4/clock_tree.hpp"
#include "tests/unit/board/fake_regs.hpp"

using namespace rm0090;

namespace {
// Plays the RCC: ready flags follow their enable bits (unless that oscillator is "broken")
// and SWS follows SW, as the hardware does some cycles later.
struct RccModel {
  FakeRegs<RCC_WORDS> rcc;
  bool hse_works = true;
  bool pll_works = true;
  bool pll_switch_works = true;
  uint32_t polls = 0;
  static void Step(void* ctx) {
    auto* m = static_cast<RccModel*>(ctx);
    ++m->polls;
    uint32_t& cr = m->rcc.at(RCC_CR);
    if (cr & RCC_CR_HSION) cr |= RCC_CR_HSIRDY;
    if ((cr & RCC_CR_HSEON) && m->hse_works) cr |= RCC_CR_HSERDY;
    if ((cr & RCC_CR_PLLON) && m->pll_works) cr |= RCC_CR_PLLRDY;
    uint32_t& cfgr = m->rcc.at(RCC_CFGR);
    const uint32_t sw = cfgr & RCC_CFGR_SW_Msk;
    if (sw != RCC_CFGR_SW_PLL || m->pll_switch_works) cfgr = (cfgr & ~RCC_CFGR_SWS_Msk) | (sw << 2);
  }
  board::PollHook Hook() { return board::PollHook{&RccModel::Step, this}; }
};
}  // namespace

TEST_GROUP(ClockTree) {
  RccModel m;
  FakeRegs<FLASH_WORDS> flash;
  FakeRegs<PWR_WORDS> pwr;
  board::ClockTree* tree = nullptr;
  void setup() override {
    tree = new board::ClockTree(m.rcc.base(), flash.base(), pwr.base());
    tree->SetPollHook(m.Hook());
  }
  void teardown() override { delete tree; }
};

TEST(ClockTree, HseToPll168MHzWritesTheManualsValues) {
  const board::ClockTreeResult r = tree->Configure();
  CHECK(r.status == board::ClockStatus::kOk);
  CHECK_TRUE(r.on_pll);
  // PLLM=8 [5:0], PLLN=336 [14:6], PLLP=/2 -> 00 [17:16], PLLSRC=HSE [22], PLLQ=7 [27:24].
  UNSIGNED_LONGS_EQUAL(0x07405408u, m.rcc.at(RCC_PLLCFGR));
  // HPRE /1, PPRE1 /4 = 101, PPRE2 /2 = 100, SW = SWS = PLL.
  UNSIGNED_LONGS_EQUAL(0x940Au, m.rcc.at(RCC_CFGR));
  // 5 wait states, prefetch, I- and D-cache.
  UNSIGNED_LONGS_EQUAL(0x705u, flash.at(FLASH_ACR));
  CHECK(pwr.at(PWR_CR) & PWR_CR_VOS);
  CHECK(m.rcc.at(RCC_APB1ENR) & RCC_APB1ENR_PWREN);
  CHECK(m.rcc.at(RCC_CR) & RCC_CR_HSEON);
  CHECK(m.rcc.at(RCC_CR) & RCC_CR_PLLON);
  CHECK_FALSE(m.rcc.at(RCC_CR) & RCC_CR_HSEBYP);
  UNSIGNED_LONGS_EQUAL(168000000u, r.freq.sysclk_hz);
  UNSIGNED_LONGS_EQUAL(168000000u, r.freq.hclk_hz);
  UNSIGNED_LONGS_EQUAL(42000000u, r.freq.pclk1_hz);
  UNSIGNED_LONGS_EQUAL(84000000u, r.freq.pclk2_hz);
  UNSIGNED_LONGS_EQUAL(84000000u, r.freq.tim_apb1_hz);
  UNSIGNED_LONGS_EQUAL(168000000u, r.freq.tim_apb2_hz);
}

TEST(ClockTree, PllFieldsDecodeBackTo168MHzAnd48MHz) {
  // Independent: decode the register the way RM0090 6.3.2 reads it.
  tree->Configure();
  const uint32_t v = m.rcc.at(RCC_PLLCFGR);
  const double m_div = v & 0x3Fu, n = (v >> 6) & 0x1FFu, p = 2.0 * (((v >> 16) & 3u) + 1u), q = (v >> 24) & 0xFu;
  CHECK((v >> 22) & 1u);
  DOUBLES_EQUAL(1.0e6, 8.0e6 / m_div, 0.0);         // VCO input 1 MHz (in range 1..2)
  DOUBLES_EQUAL(336.0e6, 8.0e6 / m_div * n, 0.0);   // VCO
  DOUBLES_EQUAL(168.0e6, 8.0e6 / m_div * n / p, 0.0);
  DOUBLES_EQUAL(48.0e6, 8.0e6 / m_div * n / q, 0.0);  // USB/SDIO
}

TEST(ClockTree, ReservedPllcfgrBitsKeepTheirResetValue) {
  m.rcc.at(RCC_PLLCFGR) = 0x24003010u;  // reset value: bit 29 reserved, reads 1
  tree->Configure();
  UNSIGNED_LONGS_EQUAL(0x27405408u, m.rcc.at(RCC_PLLCFGR));
}

TEST(ClockTree, HseTimeoutFallsBackToHsiWithinTheBound) {
  m.hse_works = false;
  board::ClockTreeConfig c;
  c.max_polls = 1000;
  const board::ClockTreeResult r = tree->Configure(c);
  CHECK(r.status == board::ClockStatus::kHseTimeout);
  CHECK_FALSE(r.on_pll);
  UNSIGNED_LONGS_EQUAL(RCC_CFGR_SW_HSI, m.rcc.at(RCC_CFGR) & RCC_CFGR_SW_Msk);
  CHECK_FALSE(m.rcc.at(RCC_CR) & (RCC_CR_HSEON | RCC_CR_PLLON));
  UNSIGNED_LONGS_EQUAL(16000000u, r.freq.sysclk_hz);
  UNSIGNED_LONGS_EQUAL(16000000u, r.freq.pclk1_hz);
  CHECK(m.polls <= 1000u + 10u);  // bounded: the HSE wait gave up after max_polls
  CHECK(m.polls >= 1000u);
}

TEST(ClockTree, PllTimeoutFallsBackToHsi) {
  m.pll_works = false;
  board::ClockTreeConfig c;
  c.max_polls = 50;
  const board::ClockTreeResult r = tree->Configure(c);
  CHECK(r.status == board::ClockStatus::kPllTimeout);
  UNSIGNED_LONGS_EQUAL(RCC_CFGR_SW_HSI, m.rcc.at(RCC_CFGR) & RCC_CFGR_SW_Msk);
  UNSIGNED_LONGS_EQUAL(0u, m.rcc.at(RCC_CFGR) & (RCC_CFGR_PPRE1_Msk | RCC_CFGR_PPRE2_Msk));
  CHECK_FALSE(m.rcc.at(RCC_CR) & RCC_CR_PLLON);
}

TEST(ClockTree, SwitchTimeoutFallsBackToHsi) {
  m.pll_switch_works = false;
  board::ClockTreeConfig c;
  c.max_polls = 50;
  const board::ClockTreeResult r = tree->Configure(c);
  CHECK(r.status == board::ClockStatus::kSwitchTimeout);
  CHECK_FALSE(r.on_pll);
  UNSIGNED_LONGS_EQUAL(RCC_CFGR_SWS_HSI, m.rcc.at(RCC_CFGR) & RCC_CFGR_SWS_Msk);
}

TEST(ClockTree, NoHardwareAnswerAtAllIsReportedNotAHang) {
  // What QEMU's netduinoplus2 (RCC unimplemented, reads 0) gives: HSIRDY never rises.
  tree->SetPollHook(board::PollHook{});
  board::ClockTreeConfig c;
  c.max_polls = 100;
  board::ClockTreeResult r = tree->Configure(c);
  CHECK(r.status == board::ClockStatus::kHsiTimeout);
  UNSIGNED_LONGS_EQUAL(16000000u, r.freq.sysclk_hz);
  UNSIGNED_LONGS_EQUAL(0u, m.rcc.at(RCC_PLLCFGR));  // the PLL was never touched
  // SWS stuck on the PLL as well: not even the way back is confirmed.
  m.rcc.at(RCC_CFGR) = RCC_CFGR_SWS_PLL;
  r = tree->Configure(c);
  CHECK(r.status == board::ClockStatus::kFallbackFailed);
}

TEST(ClockTree, InvalidConfigWritesNothing) {
  board::ClockTreeConfig c;
  c.plln = 500;  // VCO 1 GHz
  CHECK(tree->Configure(c).status == board::ClockStatus::kConfigInvalid);
  CHECK_TRUE(m.rcc.AllZero());
  CHECK_TRUE(flash.AllZero());
}

TEST(ClockTree, ValidationFollowsTheManualsLimits) {
  board::ClockTreeConfig c;
  CHECK_TRUE(board::ClockConfigValid(c));
  c.flash_wait_states = 4;  // 168 MHz needs 5 at 2.7-3.6 V
  CHECK_FALSE(board::ClockConfigValid(c));
  c = board::ClockTreeConfig{};
  c.apb1_div = 2;  // APB1 84 MHz > 42
  CHECK_FALSE(board::ClockConfigValid(c));
  c = board::ClockTreeConfig{};
  c.pllp = 3;
  CHECK_FALSE(board::ClockConfigValid(c));
  c = board::ClockTreeConfig{};
  c.pllm = 2;  // VCO input 4 MHz > 2, everything else in range
  c.plln = 100;
  c.pllp = 4;
  c.pllq = 9;
  CHECK_FALSE(board::ClockConfigValid(c));
  c.pllm = 4;  // 2 MHz in, VCO 400, SYSCLK 100, 44 MHz: valid
  c.plln = 200;
  CHECK_TRUE(board::ClockConfigValid(c));
  c = board::ClockTreeConfig{};
  c.ahb_div = 32;  // not an HPRE value
  CHECK_FALSE(board::ClockConfigValid(c));
  // 120 MHz (N=240) with 3 wait states is valid: ceil(120/30) - 1 = 3.
  c = board::ClockTreeConfig{};
  c.plln = 240;
  c.pllq = 5;
  c.flash_wait_states = 3;
  CHECK_TRUE(board::ClockConfigValid(c));
}

TEST(ClockTree, PrescalerEncodings) {
  board::ClockTreeConfig c;
  UNSIGNED_LONGS_EQUAL(0x9400u, board::CfgrPrescalerFields(c));
  c.ahb_div = 2;
  c.apb1_div = 16;
  c.apb2_div = 1;
  UNSIGNED_LONGS_EQUAL((0x8u << 4) | (0x7u << 10), board::CfgrPrescalerFields(c));
  c.ahb_div = 64;  // HPRE 1100 (the code for /32 does not exist)
  UNSIGNED_LONGS_EQUAL(0xCu << 4, board::CfgrPrescalerFields(c) & RCC_CFGR_HPRE_Msk);
  c.ahb_div = 512;
  UNSIGNED_LONGS_EQUAL(0xFu << 4, board::CfgrPrescalerFields(c) & RCC_CFGR_HPRE_Msk);
}

TEST(ClockTree, PeripheralClockGates) {
  tree->EnablePeripheralClocks();
  UNSIGNED_LONGS_EQUAL(0x1Fu, m.rcc.at(RCC_AHB1ENR));
  UNSIGNED_LONGS_EQUAL(RCC_APB1ENR_TIM3EN | RCC_APB1ENR_CAN1EN | RCC_APB1ENR_PWREN, m.rcc.at(RCC_APB1ENR));
  UNSIGNED_LONGS_EQUAL(RCC_APB2ENR_TIM1EN, m.rcc.at(RCC_APB2ENR));
}
