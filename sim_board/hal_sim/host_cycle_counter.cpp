#include "sim_board/hal_sim/host_cycle_counter.hpp"

#include <time.h>

namespace sim {

uint32_t HostCycleCounter::Cycles() const {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<uint32_t>(static_cast<uint64_t>(ts.tv_sec) * 1000000000ull +
                               static_cast<uint64_t>(ts.tv_nsec));
}

}  // namespace sim
