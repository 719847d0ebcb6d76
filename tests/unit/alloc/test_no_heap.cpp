#include <cstdlib>
#include <new>

#include "CppUTest/TestHarness.h"
#include "sim_board/hal_sim/sim_hal.hpp"
#include "sim_board/joint_demo/joint_step_demo.hpp"
#include "tests/unit/alloc/alloc_counter.hpp"

TEST_GROUP(NoHeap) {
  void teardown() override { alloc_counter::Disarm(); }
};

// The counter must see what it claims to see, or a zero below would prove nothing.
TEST(NoHeap, CounterSeesMallocAndNew) {
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  // volatile: the compiler may otherwise elide a malloc/free or new/delete pair.
  void* volatile p = std::malloc(16);
  int* volatile q = new int(3);
  alloc_counter::Disarm();
  delete q;
  std::free(p);
  CHECK_TRUE(alloc_counter::Allocations() >= 2);
}

// 10,000 joint control periods (the 10 kHz PID task through the scheduler, with the plant)
// must not touch the heap.
TEST(NoHeap, TenThousandJointControlPeriods) {
  static sim::SimCycleCounter cycles;
  static sim::JointStepExperiment e(&cycles, 1.0F);  // constructed before arming
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  e.Run(10000);
  alloc_counter::Disarm();
  LONGS_EQUAL(0, alloc_counter::Allocations());
  LONGS_EQUAL(10000, e.PidTaskStats().runs);
}
