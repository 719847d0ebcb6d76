// STM32F4 self-test image (until the drive node image of the target-board work replaces it):
// the 10 kHz SysTick interrupt runs the joint loop scheduler against the motor model held on
// the chip, DWT times each tick, and the result is left in g_selftest for a debugger.
// Runs on the chip's reset clock (HSI 16 MHz) since the PLL set-up comes with the drivers.
#include "board/stm32f4/dwt_counter.hpp"
#include "board/stm32f4/systick_tick.hpp"
#include "sim_board/joint_demo/joint_step_demo.hpp"

struct SelfTestResult {
  volatile uint32_t ticks;
  volatile float final_position;
  volatile float peak_position;
  volatile uint32_t pid_max_cycles;
  volatile uint32_t done;
};
extern "C" {
SelfTestResult g_selftest = {0, 0.0F, 0.0F, 0, 0};
}

namespace {
constexpr uint32_t kHsiHz = 16000000u;
constexpr uint32_t kTicks = 20000;
board::DwtCycleCounter g_cycles;
board::SysTickTimer g_timer;

void OnTick(void* context) {
  auto* e = static_cast<sim::JointStepExperiment*>(context);
  if (g_selftest.ticks >= kTicks) return;
  e->Run(1);
  g_selftest.ticks = g_selftest.ticks + 1u;
}
}  // namespace

int main() {
  g_cycles.Start();
  static sim::JointStepExperiment e(&g_cycles, 1.0F);
  // 1 kHz at HSI: the plant model in double precision is far heavier than the firmware.
  g_timer.Start(kHsiHz, 1000u, OnTick, &e);
  while (g_selftest.ticks < kTicks) {
    __asm volatile("wfi");
  }
  g_selftest.final_position = e.FinalPosition();
  g_selftest.peak_position = e.PeakPosition();
  g_selftest.pid_max_cycles = e.PidTaskStats().max_cycles;
  g_selftest.done = 1;
  for (;;) {
    __asm volatile("wfi");
  }
}
