#pragma once
#include <cstdint>

#include "board/stm32f4/poll.hpp"
#include "board/stm32f4/rm0090.hpp"

namespace board {

// STM32F4 clock tree: HSE crystal -> main PLL -> SYSCLK, with the AHB/APB dividers and the
// flash wait states that frequency needs.  Defaults: 8 MHz HSE, M=8 N=336 P=2 Q=7 gives
// VCO 336 MHz, SYSCLK 168 MHz, 48 MHz for USB/SDIO; AHB 168, APB1 42 (timers 84), APB2 84
// (timers 168); 5 wait states (2.7-3.6 V), prefetch and both caches on.  The VCO input is
// 1 MHz; RM0090 6.3.2 recommends 2 MHz for less PLL jitter (M=4, N=168 gives the same
// outputs) -- both are in range, the default keeps the brief's figures.
struct ClockTreeConfig {
  uint32_t hse_hz = 8000000u;
  uint32_t pllm = 8;    // VCO input = hse / M, 1..2 MHz
  uint32_t plln = 336;  // VCO = input * N, 100..432 MHz
  uint32_t pllp = 2;    // SYSCLK = VCO / P, P in {2,4,6,8}
  uint32_t pllq = 7;    // 48 MHz domain = VCO / Q
  uint32_t ahb_div = 1;    // 1,2,4..512
  uint32_t apb1_div = 4;   // 1,2,4,8,16; APB1 <= 42 MHz
  uint32_t apb2_div = 2;   // APB2 <= 84 MHz
  uint32_t flash_wait_states = 5;
  uint32_t max_polls = 200000;  // per ready flag; HSE start-up is ~2 ms, this is >= 50 ms at 16 MHz
};

enum class ClockStatus : uint8_t {
  kOk = 0,
  kConfigInvalid,    // nothing written
  kHseTimeout,       // crystal did not start: running on HSI 16 MHz
  kPllTimeout,       // PLL did not lock: running on HSI
  kFlashLatency,     // ACR did not take the wait states: running on HSI
  kSwitchTimeout,    // SWS never showed the PLL: running on HSI
  kFallbackFailed,   // even the switch back to HSI was not confirmed
  kHsiTimeout,       // HSIRDY never seen (or SWS never showed HSI) before touching the PLL: nothing changed
};

struct ClockFrequencies {
  uint32_t sysclk_hz = 16000000u;
  uint32_t hclk_hz = 16000000u;
  uint32_t pclk1_hz = 16000000u;
  uint32_t pclk2_hz = 16000000u;
  uint32_t tim_apb1_hz = 16000000u;  // timer kernel clocks: x2 when the APB divider is not 1
  uint32_t tim_apb2_hz = 16000000u;
};

struct ClockTreeResult {
  ClockStatus status = ClockStatus::kConfigInvalid;
  bool on_pll = false;
  ClockFrequencies freq;
};

constexpr uint32_t kHsiHz = 16000000u;

// The frequencies a valid config produces (no hardware access).
ClockFrequencies PllFrequencies(const ClockTreeConfig& c);
// RM0090 6.3.2 / 3.5.1 limits: VCO input/output ranges, divider values, bus maxima, flash
// wait states >= HCLK / 30 MHz - 1 (2.7-3.6 V).
bool ClockConfigValid(const ClockTreeConfig& c);
// RCC_PLLCFGR fields for the config (the caller keeps the reserved bits).
uint32_t PllCfgrFields(const ClockTreeConfig& c);
// RCC_CFGR HPRE/PPRE1/PPRE2 fields for the config.
uint32_t CfgrPrescalerFields(const ClockTreeConfig& c);

class ClockTree {
 public:
  explicit ClockTree(volatile uint32_t* rcc = rm0090::Periph(rm0090::RCC_BASE),
                     volatile uint32_t* flash = rm0090::Periph(rm0090::FLASH_R_BASE),
                     volatile uint32_t* pwr = rm0090::Periph(rm0090::PWR_BASE))
      : rcc_(rcc), flash_(flash), pwr_(pwr) {}
  void SetPollHook(const PollHook& hook) { hook_ = hook; }

  // Brings SYSCLK to the PLL.  On any timeout it falls back to HSI (16 MHz, all buses 16 MHz)
  // and says which step failed; the caller decides whether to run degraded or stop.
  ClockTreeResult Configure(const ClockTreeConfig& c = ClockTreeConfig{});

  // Clock gates for the peripherals of the joint-drive pin map (GPIOA-E, TIM1, TIM3, CAN1, PWR).
  void EnablePeripheralClocks();

 private:
  ClockTreeResult FallBackToHsi(ClockStatus why, uint32_t max_polls);
  volatile uint32_t* rcc_;
  volatile uint32_t* flash_;
  volatile uint32_t* pwr_;
  PollHook hook_;
};

}  // namespace board
