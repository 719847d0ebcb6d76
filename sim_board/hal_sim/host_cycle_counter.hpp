#pragma once
#include "hal/clock.hpp"

namespace sim {

// The host's own time-stamp counter, in nanoseconds (reported as 1e9 "cycles" per second).
// Only for profiling on the host: the counts are wall time and vary run to run.  Instruction
// counts that mean something come from the target under QEMU (tools/bench).
class HostCycleCounter final : public hal::CycleCounter {
 public:
  uint32_t Cycles() const override;
  uint32_t CyclesPerSecond() const override { return 1000000000u; }
};

}  // namespace sim
