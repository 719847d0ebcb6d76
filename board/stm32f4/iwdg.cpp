#include "board/stm32f4/iwdg.hpp"

namespace board {

using namespace rm0090;

bool ComputeIwdgTiming(uint32_t timeout_ms, uint32_t lsi_hz, IwdgTiming* out) {
  if (timeout_ms == 0u || lsi_hz == 0u) return false;
  for (uint32_t pr = 0; pr <= 6u; ++pr) {
    const uint64_t divider = 4ull << pr;
    // counts = timeout * lsi / (1000 * divider), rounded to nearest.
    const uint64_t den = 1000ull * divider;
    const uint64_t counts = (static_cast<uint64_t>(timeout_ms) * lsi_hz + den / 2u) / den;
    if (counts >= 1u && counts <= 4096u) {
      out->pr = static_cast<uint8_t>(pr);
      out->rlr = static_cast<uint16_t>(counts - 1u);
      return true;
    }
  }
  return false;
}

uint32_t IwdgTimeoutMicros(const IwdgTiming& t, uint32_t lsi_hz) {
  const uint64_t ticks = (4ull << t.pr) * (t.rlr + 1ull);
  return static_cast<uint32_t>(ticks * 1000000u / lsi_hz);
}

IwdgStatus Iwdg::Start(uint32_t timeout_ms, uint32_t lsi_hz, uint32_t max_polls) {
  IwdgTiming t;
  if (!ComputeIwdgTiming(timeout_ms, lsi_hz, &t)) return IwdgStatus::kBadTimeout;
  volatile uint32_t& kr = Reg(iwdg_, IWDG_KR);
  kr = IWDG_KR_START;
  kr = IWDG_KR_UNLOCK;
  Reg(iwdg_, IWDG_PR) = t.pr;
  Reg(iwdg_, IWDG_RLR) = t.rlr;
  // The values cross into the LSI domain (up to 5 LSI periods); until then a reload would
  // use the old ones.  On timeout the watchdog still runs, with the old (or reset) values.
  volatile uint32_t& sr = Reg(iwdg_, IWDG_SR);
  const bool updated =
      WaitUntil([&] { return (sr & (IWDG_SR_PVU | IWDG_SR_RVU)) == 0u; }, max_polls, hook_);
  kr = IWDG_KR_RELOAD;
  return updated ? IwdgStatus::kOk : IwdgStatus::kUpdateTimeout;
}

}  // namespace board
