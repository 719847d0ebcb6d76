#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/core/static_vector.hpp"
#include "hal/clock.hpp"

namespace fw {

// What the scheduler does when a task runs longer than its cycle budget.
enum class OverrunPolicy : uint8_t {
  kCount = 0,         // count it, raise (latch) kTaskOverrun, keep running
  kLatchAndStop = 1,  // raise kTaskOverrun, call the safe-state hook once, run nothing more
};

using TaskFn = void (*)(void* context);

// One row of a node application's task table.
struct TaskSpec {
  const char* name;
  uint32_t period_ticks;   // runs every period_ticks base ticks (>= 1)
  uint32_t phase_ticks;    // offset within the period, to spread tasks over ticks
  uint32_t budget_cycles;  // execution budget per run, in hal::CycleCounter cycles
  TaskFn fn;
  void* context;
};

struct TaskStats {
  uint32_t last_cycles = 0;
  uint32_t min_cycles = UINT32_MAX;
  uint32_t max_cycles = 0;
  uint64_t total_cycles = 0;  // for the mean: total_cycles / runs
  uint32_t runs = 0;
  uint32_t overruns = 0;
};

// Fixed-rate cooperative scheduler.  The board calls Tick() from its timer interrupt (on
// target) or from the lockstep loop (on the host); every task whose period divides the tick
// number runs to completion in table order, timed with the cycle counter.
class Scheduler {
 public:
  static constexpr size_t kMaxTasks = 12;

  Scheduler(const hal::CycleCounter* cycles, FaultLatch* faults, uint32_t tick_hz,
            OverrunPolicy policy = OverrunPolicy::kCount)
      : cycles_(cycles), faults_(faults), tick_hz_(tick_hz), policy_(policy) {}

  // Adds a task; false if the table is full or the row is invalid (period 0, phase >= period,
  // no function).  Tasks are added at init, before the first tick.
  bool AddTask(const TaskSpec& spec);

  // Called once if the policy stops the scheduler, so the application can put its outputs in
  // a safe state (PWM off, brake on).
  void SetSafeStateHook(TaskFn fn, void* context) {
    safe_fn_ = fn;
    safe_ctx_ = context;
  }

  void Tick();

  // Clears the stop (after the fault latch was reset by the application).
  void ResetStop() { stopped_ = false; }

  bool Stopped() const { return stopped_; }
  uint64_t TickCount() const { return ticks_; }
  uint32_t TickHz() const { return tick_hz_; }
  size_t TaskCount() const { return tasks_.size(); }
  const TaskSpec& Spec(size_t i) const { return tasks_[i].spec; }
  const TaskStats& Stats(size_t i) const { return tasks_[i].stats; }
  // Index of the task with this name, or -1.
  int Find(const char* name) const;
  void ClearStats();

 private:
  struct Task {
    TaskSpec spec;
    TaskStats stats;
  };

  const hal::CycleCounter* cycles_;
  FaultLatch* faults_;
  uint32_t tick_hz_;
  OverrunPolicy policy_;
  StaticVector<Task, kMaxTasks> tasks_;
  TaskFn safe_fn_ = nullptr;
  void* safe_ctx_ = nullptr;
  uint64_t ticks_ = 0;
  volatile bool in_tick_ = false;
  bool stopped_ = false;
};

}  // namespace fw
