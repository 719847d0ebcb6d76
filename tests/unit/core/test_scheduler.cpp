#include "CppUTest/TestHarness.h"
#include "firmware/core/scheduler.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"

namespace {
struct Work {
  sim::SimCycleCounter* counter;
  uint32_t cost;  // cycles each run "takes"
  int runs = 0;
};
void DoWork(void* ctx) {
  auto* w = static_cast<Work*>(ctx);
  w->counter->Advance(w->cost);
  ++w->runs;
}
int g_safe_calls = 0;
void Safe(void*) { ++g_safe_calls; }
}  // namespace

TEST_GROUP(Scheduler) {
  sim::SimCycleCounter cycles;
  fw::FaultLatch faults;
};

TEST(Scheduler, RunsEachTaskAtItsPeriodAndPhase) {
  fw::Scheduler s(&cycles, &faults, 10000);
  Work fast{&cycles, 100};
  Work slow{&cycles, 100};
  CHECK_TRUE(s.AddTask({"fast", 1, 0, 1000, DoWork, &fast}));
  CHECK_TRUE(s.AddTask({"slow", 10, 3, 1000, DoWork, &slow}));
  for (int i = 0; i < 100; ++i) s.Tick();
  LONGS_EQUAL(100, fast.runs);
  LONGS_EQUAL(10, slow.runs);
  LONGS_EQUAL(1, s.Find("slow"));
  LONGS_EQUAL(-1, s.Find("nope"));
}

TEST(Scheduler, RecordsLastMinMaxCycles) {
  fw::Scheduler s(&cycles, &faults, 1000);
  Work w{&cycles, 50};
  s.AddTask({"w", 1, 0, 1000, DoWork, &w});
  s.Tick();
  w.cost = 80;
  s.Tick();
  w.cost = 20;
  s.Tick();
  const fw::TaskStats& st = s.Stats(0);
  LONGS_EQUAL(20, st.last_cycles);
  LONGS_EQUAL(20, st.min_cycles);
  LONGS_EQUAL(80, st.max_cycles);
  LONGS_EQUAL(150, st.total_cycles);
  LONGS_EQUAL(3, st.runs);
}

TEST(Scheduler, OverrunCountPolicyKeepsRunning) {
  fw::Scheduler s(&cycles, &faults, 1000, fw::OverrunPolicy::kCount);
  Work w{&cycles, 2000};
  s.AddTask({"w", 1, 0, 1000, DoWork, &w});
  for (int i = 0; i < 5; ++i) s.Tick();
  LONGS_EQUAL(5, s.Stats(0).overruns);
  LONGS_EQUAL(5, w.runs);
  CHECK_TRUE(faults.Active(fw::Fault::kTaskOverrun));
  CHECK_FALSE(s.Stopped());
}

TEST(Scheduler, OverrunLatchPolicyStopsAndCallsSafeState) {
  g_safe_calls = 0;
  fw::Scheduler s(&cycles, &faults, 1000, fw::OverrunPolicy::kLatchAndStop);
  s.SetSafeStateHook(Safe, nullptr);
  Work w{&cycles, 2000};
  s.AddTask({"w", 1, 0, 1000, DoWork, &w});
  for (int i = 0; i < 5; ++i) s.Tick();
  LONGS_EQUAL(1, w.runs);
  LONGS_EQUAL(1, g_safe_calls);
  CHECK_TRUE(s.Stopped());
  // Stays stopped until the application resets explicitly.
  w.cost = 10;
  faults.Reset();
  s.Tick();
  LONGS_EQUAL(1, w.runs);
  s.ResetStop();
  s.Tick();
  LONGS_EQUAL(2, w.runs);
}

TEST(Scheduler, RejectsInvalidRows) {
  fw::Scheduler s(&cycles, &faults, 1000);
  Work w{&cycles, 1};
  CHECK_FALSE(s.AddTask({"p0", 0, 0, 1, DoWork, &w}));
  CHECK_FALSE(s.AddTask({"phase", 4, 4, 1, DoWork, &w}));
  CHECK_FALSE(s.AddTask({"nofn", 1, 0, 1, nullptr, &w}));
  for (size_t i = 0; i < fw::Scheduler::kMaxTasks; ++i) CHECK_TRUE(s.AddTask({"t", 1, 0, 1, DoWork, &w}));
  CHECK_FALSE(s.AddTask({"extra", 1, 0, 1, DoWork, &w}));
}
