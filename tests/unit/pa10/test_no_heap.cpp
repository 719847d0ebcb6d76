// DESIGN.md §4: no heap in the control period.  10,000 cooperative-mode periods of the PA10
// controller (float, as on target) with the allocation counter armed must see zero calls.
#include "CppUTest/TestHarness.h"
#include "firmware/pa10/controller.hpp"
#include "tests/unit/alloc/alloc_counter.hpp"

TEST_GROUP(Pa10NoHeap) {
  void teardown() override { alloc_counter::Disarm(); }
};

TEST(Pa10NoHeap, TenThousandControlPeriods) {
  static pa10::ControllerConfig cfg = pa10::DefaultConfig();
  static pa10::ControllerState st;
  static pa10::ControllerInputs in;
  static pa10::ControllerOutputs out;
  pa10::ControllerInit(&st);
  pa10::SetMode(&st, pa10::Mode::kCooperative);
  in.q << 0.3F, 0.4F, -0.2F, 0.5F, 0.2F, 0.9F, 0.0F;
  in.wrench.force << 3.0F, -6.0F, 4.0F;
  in.wrench.torque << 0.1F, 0.0F, 0.05F;
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  for (int k = 0; k < 10000; ++k) {
    pa10::ControllerStep(cfg, &st, in, 0.002F, &out);
    in.q += out.qdot_cmd * 0.002F;
  }
  alloc_counter::Disarm();
  LONGS_EQUAL(0, alloc_counter::Allocations());
  CHECK_FALSE(out.inhibited);
}
