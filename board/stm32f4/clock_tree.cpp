#include "board/stm32f4/clock_tree.hpp"

namespace board {

using namespace rm0090;

namespace {

bool IsPowerOfTwo(uint32_t v) { return v != 0u && (v & (v - 1u)) == 0u; }

uint32_t Log2(uint32_t v) {
  uint32_t n = 0;
  while (v > 1u) {
    v >>= 1;
    ++n;
  }
  return n;
}

// HPRE: /1 -> 0000, /2 -> 1000 ... /512 -> 1111, with /32 absent (RM0090 7.3.3).
bool HpreBits(uint32_t div, uint32_t* bits) {
  if (div == 1u) {
    *bits = 0u;
    return true;
  }
  if (!IsPowerOfTwo(div) || div > 512u || div == 32u) return false;
  const uint32_t l = Log2(div);  // 1..9 without 5
  *bits = 0x8u | (l <= 4u ? l - 1u : l - 2u);
  return true;
}

// PPREx: /1 -> 000, /2 -> 100 ... /16 -> 111.
bool PpreBits(uint32_t div, uint32_t* bits) {
  if (div == 1u) {
    *bits = 0u;
    return true;
  }
  if (!IsPowerOfTwo(div) || div > 16u) return false;
  *bits = 0x4u | (Log2(div) - 1u);
  return true;
}

uint32_t TimerClock(uint32_t pclk, uint32_t apb_div) { return apb_div == 1u ? pclk : 2u * pclk; }

}  // namespace

ClockFrequencies PllFrequencies(const ClockTreeConfig& c) {
  ClockFrequencies f;
  const uint64_t vco = static_cast<uint64_t>(c.hse_hz) / c.pllm * c.plln;
  f.sysclk_hz = static_cast<uint32_t>(vco / c.pllp);
  f.hclk_hz = f.sysclk_hz / c.ahb_div;
  f.pclk1_hz = f.hclk_hz / c.apb1_div;
  f.pclk2_hz = f.hclk_hz / c.apb2_div;
  f.tim_apb1_hz = TimerClock(f.pclk1_hz, c.apb1_div);
  f.tim_apb2_hz = TimerClock(f.pclk2_hz, c.apb2_div);
  return f;
}

bool ClockConfigValid(const ClockTreeConfig& c) {
  if (c.hse_hz < 4000000u || c.hse_hz > 26000000u) return false;
  if (c.pllm < 2u || c.pllm > 63u || c.plln < 50u || c.plln > 432u) return false;
  if (c.pllp != 2u && c.pllp != 4u && c.pllp != 6u && c.pllp != 8u) return false;
  if (c.pllq < 2u || c.pllq > 15u) return false;
  uint32_t bits = 0;
  if (!HpreBits(c.ahb_div, &bits) || !PpreBits(c.apb1_div, &bits) || !PpreBits(c.apb2_div, &bits)) {
    return false;
  }
  if (c.hse_hz % c.pllm != 0u) return false;
  const uint32_t vco_in = c.hse_hz / c.pllm;
  if (vco_in < 1000000u || vco_in > 2000000u) return false;
  const uint64_t vco = static_cast<uint64_t>(vco_in) * c.plln;
  if (vco < 100000000u || vco > 432000000u) return false;
  if (vco / c.pllq > 48000000u) return false;
  const ClockFrequencies f = PllFrequencies(c);
  if (f.sysclk_hz > 168000000u || f.pclk1_hz > 42000000u || f.pclk2_hz > 84000000u) return false;
  // RM0090 Table 10, 2.7-3.6 V: one wait state per started 30 MHz of HCLK, minus one.
  const uint32_t needed = (f.hclk_hz + 29999999u) / 30000000u - 1u;
  return c.flash_wait_states >= needed && c.flash_wait_states <= 7u;
}

uint32_t PllCfgrFields(const ClockTreeConfig& c) {
  return (c.pllm << RCC_PLLCFGR_PLLM_Pos) | (c.plln << RCC_PLLCFGR_PLLN_Pos) |
         (((c.pllp / 2u) - 1u) << RCC_PLLCFGR_PLLP_Pos) | RCC_PLLCFGR_PLLSRC_HSE |
         (c.pllq << RCC_PLLCFGR_PLLQ_Pos);
}

uint32_t CfgrPrescalerFields(const ClockTreeConfig& c) {
  uint32_t hpre = 0, ppre1 = 0, ppre2 = 0;
  HpreBits(c.ahb_div, &hpre);
  PpreBits(c.apb1_div, &ppre1);
  PpreBits(c.apb2_div, &ppre2);
  return (hpre << RCC_CFGR_HPRE_Pos) | (ppre1 << RCC_CFGR_PPRE1_Pos) | (ppre2 << RCC_CFGR_PPRE2_Pos);
}

ClockTreeResult ClockTree::Configure(const ClockTreeConfig& c) {
  ClockTreeResult r;
  if (!ClockConfigValid(c)) {
    r.status = ClockStatus::kConfigInvalid;
    return r;
  }
  volatile uint32_t& cr = Reg(rcc_, RCC_CR);
  volatile uint32_t& cfgr = Reg(rcc_, RCC_CFGR);

  // Start from HSI so the PLL may be reprogrammed (it cannot change while it drives SYSCLK).
  cr = cr | RCC_CR_HSION;
  if (!WaitUntil([&] { return (cr & RCC_CR_HSIRDY) != 0u; }, c.max_polls, hook_)) {
    return FallBackToHsi(ClockStatus::kHsiTimeout, c.max_polls);
  }
  cfgr = (cfgr & ~RCC_CFGR_SW_Msk) | RCC_CFGR_SW_HSI;
  if (!WaitUntil([&] { return (cfgr & RCC_CFGR_SWS_Msk) == RCC_CFGR_SWS_HSI; }, c.max_polls, hook_)) {
    return FallBackToHsi(ClockStatus::kHsiTimeout, c.max_polls);
  }
  cr = cr & ~RCC_CR_PLLON;

  // Regulator scale 1: required above 144 MHz (RM0090 5.1.4).
  Reg(rcc_, RCC_APB1ENR) = Reg(rcc_, RCC_APB1ENR) | RCC_APB1ENR_PWREN;
  const uint32_t settle = Reg(rcc_, RCC_APB1ENR);  // errata ES0182: two cycles before PWR is usable
  (void)settle;
  Reg(pwr_, PWR_CR) = Reg(pwr_, PWR_CR) | PWR_CR_VOS;  // only while the PLL is off

  cr = (cr & ~RCC_CR_HSEBYP) | RCC_CR_HSEON;  // a crystal, not an external clock
  if (!WaitUntil([&] { return (cr & RCC_CR_HSERDY) != 0u; }, c.max_polls, hook_)) {
    return FallBackToHsi(ClockStatus::kHseTimeout, c.max_polls);
  }

  volatile uint32_t& pllcfgr = Reg(rcc_, RCC_PLLCFGR);
  pllcfgr = (pllcfgr & ~RCC_PLLCFGR_FIELDS) | PllCfgrFields(c);
  cr = cr | RCC_CR_PLLON;
  if (!WaitUntil([&] { return (cr & RCC_CR_PLLRDY) != 0u; }, c.max_polls, hook_)) {
    return FallBackToHsi(ClockStatus::kPllTimeout, c.max_polls);
  }

  // Wait states before the clock goes up, and confirmed by reading back (RM0090 3.5.1).
  volatile uint32_t& acr = Reg(flash_, FLASH_ACR);
  // The caches may only be reset while disabled (RM0090 3.5.2): off, flush, release, on.
  const uint32_t old_ws = acr & FLASH_ACR_LATENCY_Msk;
  acr = old_ws;
  acr = old_ws | FLASH_ACR_ICRST | FLASH_ACR_DCRST;
  acr = c.flash_wait_states;
  acr = c.flash_wait_states | FLASH_ACR_PRFTEN | FLASH_ACR_ICEN | FLASH_ACR_DCEN;
  if ((acr & FLASH_ACR_LATENCY_Msk) != c.flash_wait_states) {
    return FallBackToHsi(ClockStatus::kFlashLatency, c.max_polls);
  }

  // Bus dividers before the switch so APB1/APB2 never exceed their maxima.
  cfgr = (cfgr & ~(RCC_CFGR_HPRE_Msk | RCC_CFGR_PPRE1_Msk | RCC_CFGR_PPRE2_Msk)) | CfgrPrescalerFields(c);
  cfgr = (cfgr & ~RCC_CFGR_SW_Msk) | RCC_CFGR_SW_PLL;
  if (!WaitUntil([&] { return (cfgr & RCC_CFGR_SWS_Msk) == RCC_CFGR_SWS_PLL; }, c.max_polls, hook_)) {
    return FallBackToHsi(ClockStatus::kSwitchTimeout, c.max_polls);
  }
  r.status = ClockStatus::kOk;
  r.on_pll = true;
  r.freq = PllFrequencies(c);
  return r;
}

ClockTreeResult ClockTree::FallBackToHsi(ClockStatus why, uint32_t max_polls) {
  volatile uint32_t& cr = Reg(rcc_, RCC_CR);
  volatile uint32_t& cfgr = Reg(rcc_, RCC_CFGR);
  cr = cr | RCC_CR_HSION;
  cfgr = cfgr & ~(RCC_CFGR_SW_Msk | RCC_CFGR_HPRE_Msk | RCC_CFGR_PPRE1_Msk | RCC_CFGR_PPRE2_Msk);
  ClockTreeResult r;
  r.status = why;
  if (!WaitUntil([&] { return (cfgr & RCC_CFGR_SWS_Msk) == RCC_CFGR_SWS_HSI; }, max_polls, hook_)) {
    r.status = ClockStatus::kFallbackFailed;
  } else {
    // Only once off the PLL/HSE may they be stopped.
    cr = cr & ~(RCC_CR_PLLON | RCC_CR_HSEON);
  }
  // The wait states already written stay: more latency than needed is always safe.
  r.on_pll = false;
  r.freq = ClockFrequencies{};  // HSI 16 MHz on every bus
  return r;
}

void ClockTree::EnablePeripheralClocks() {
  Reg(rcc_, RCC_AHB1ENR) = Reg(rcc_, RCC_AHB1ENR) | 0x1Fu;  // GPIOA..GPIOE
  Reg(rcc_, RCC_APB1ENR) = Reg(rcc_, RCC_APB1ENR) | RCC_APB1ENR_TIM3EN | RCC_APB1ENR_CAN1EN | RCC_APB1ENR_PWREN;
  Reg(rcc_, RCC_APB2ENR) = Reg(rcc_, RCC_APB2ENR) | RCC_APB2ENR_TIM1EN;
  // Errata ES0182: a peripheral is not usable for two cycles after its clock is enabled;
  // the read back provides them.
  const uint32_t settle = Reg(rcc_, RCC_APB2ENR);
  (void)settle;
}

}  // namespace board
