#pragma once
#include <cstdint>

#include "board/stm32f4/poll.hpp"
#include "board/stm32f4/rm0090.hpp"
#include "hal/watchdog.hpp"

namespace board {

// Timeout = 4 x 2^PR x (RLR + 1) / f_LSI (RM0090 21.3.3).
struct IwdgTiming {
  uint8_t pr = 0;    // 0 (/4) .. 6 (/256)
  uint16_t rlr = 0;  // 0 .. 4095
};

// The smallest prescaler that reaches timeout_ms (finest resolution), reload rounded to the
// nearest count.  At 32 kHz: 0.125 ms .. 32768 ms.  False outside that range.  The LSI is
// specified 17..47 kHz on the F405, so the real timeout is only known to -32 %/+88 %; the
// firmware must kick well inside it.
bool ComputeIwdgTiming(uint32_t timeout_ms, uint32_t lsi_hz, IwdgTiming* out);
// The timeout the timing gives, in microseconds.
uint32_t IwdgTimeoutMicros(const IwdgTiming& t, uint32_t lsi_hz);

enum class IwdgStatus : uint8_t { kOk = 0, kBadTimeout, kUpdateTimeout };

class Iwdg final : public hal::Watchdog {
 public:
  explicit Iwdg(volatile uint32_t* iwdg = rm0090::Periph(rm0090::IWDG_BASE)) : iwdg_(iwdg) {}
  void SetPollHook(const PollHook& hook) { hook_ = hook; }

  // Key sequence: 0xCCCC (start; this also starts the LSI, which the PR/RLR update needs),
  // 0x5555 (unlock PR/RLR), PR, RLR, wait until SR.PVU/RVU clear, 0xAAAA (reload with the
  // new value).  Once started it cannot be stopped except by a reset.  Until the first
  // start the reset values give 512 ms.
  IwdgStatus Start(uint32_t timeout_ms, uint32_t lsi_hz = 32000u, uint32_t max_polls = 100000u);
  void Kick() override { rm0090::Reg(iwdg_, rm0090::IWDG_KR) = rm0090::IWDG_KR_RELOAD; }

 private:
  volatile uint32_t* iwdg_;
  PollHook hook_;
};

}  // namespace board
