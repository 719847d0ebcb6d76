#include "firmware/core/scheduler.hpp"

namespace fw {

namespace {
bool SameName(const char* a, const char* b) {
  while (*a != '\0' && *a == *b) {
    ++a;
    ++b;
  }
  return *a == *b;
}
}  // namespace

bool Scheduler::AddTask(const TaskSpec& spec) {
  if (spec.fn == nullptr || spec.period_ticks == 0 || spec.phase_ticks >= spec.period_ticks) {
    return false;
  }
  Task t;
  t.spec = spec;
  return tasks_.push_back(t);
}

void Scheduler::Tick() {
  if (in_tick_) {
    // The previous tick is still running (we were re-entered from the timer interrupt):
    // that tick's tasks have eaten the whole period.
    faults_->Raise(Fault::kSchedulerTickMissed);
    return;
  }
  in_tick_ = true;
  const uint64_t now = ticks_++;
  for (Task& t : tasks_) {
    if (stopped_) break;
    if (now % t.spec.period_ticks != t.spec.phase_ticks) continue;
    const uint32_t start = cycles_->Cycles();
    t.spec.fn(t.spec.context);
    const uint32_t used = cycles_->Cycles() - start;  // modular: valid across one wrap
    TaskStats& s = t.stats;
    s.last_cycles = used;
    if (used < s.min_cycles) s.min_cycles = used;
    if (used > s.max_cycles) s.max_cycles = used;
    s.total_cycles += used;
    ++s.runs;
    if (used > t.spec.budget_cycles) {
      ++s.overruns;
      faults_->Raise(Fault::kTaskOverrun);
      if (policy_ == OverrunPolicy::kLatchAndStop) {
        stopped_ = true;
        if (safe_fn_ != nullptr) safe_fn_(safe_ctx_);
      }
    }
  }
  in_tick_ = false;
}

int Scheduler::Find(const char* name) const {
  for (size_t i = 0; i < tasks_.size(); ++i) {
    if (SameName(tasks_[i].spec.name, name)) return static_cast<int>(i);
  }
  return -1;
}

void Scheduler::ClearStats() {
  for (Task& t : tasks_) t.stats = TaskStats{};
}

}  // namespace fw
