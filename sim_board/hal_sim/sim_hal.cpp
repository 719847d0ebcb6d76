#include "sim_board/hal_sim/sim_hal.hpp"

namespace sim {

uint32_t SimEncoder::RawCount() const {
  const uint8_t bits = CounterBits();
  const uint32_t mask = bits >= 32 ? 0xFFFFFFFFu : ((1u << bits) - 1u);
  return (latched_ + static_cast<uint32_t>(glitch_)) & mask;
}

}  // namespace sim
