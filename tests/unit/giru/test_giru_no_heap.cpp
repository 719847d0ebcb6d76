#include <cmath>

#include "CppUTest/TestHarness.h"
#include "firmware/giru/giru_ctc.hpp"
#include "sim_board/giru/giru_plant.hpp"
#include "tests/unit/alloc/alloc_counter.hpp"

TEST_GROUP(GiruNoHeap) {
  void teardown() override { alloc_counter::Disarm(); }
};

// 5,000 haptic periods (1 kHz) across a cube face, with NaN samples and an unreachable
// jump among them, plus the plant between periods: zero heap allocations.
TEST(GiruNoHeap, ControlPeriodsDoNotAllocate) {
  static giru::Dynamics<float> model;
  giru::CtcConfig cfg;
  cfg.cube.max_m[0] = 0.15F;
  cfg.cube.max_m[1] = 0.25F;
  giru::CtcState st;
  sim::GiruPlantConfig pc;
  pc.substeps = 2;
  sim::GiruPlant plant(pc);
  const double q0[4] = {0.5513, 0.0, 1.8323, 0.0};
  const double zero[4] = {0, 0, 0, 0};
  plant.SetState(q0, zero);
  float qf[4];
  for (int j = 0; j < 4; ++j) qf[j] = static_cast<float>(q0[j]);
  giru::CtcInit(&st, qf);
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  for (int k = 0; k < 5000; ++k) {
    const float a = 0.002F * static_cast<float>(k);
    giru::CtcInput in;
    in.x_cmd_m[0] = 0.13F + 0.03F * std::cos(a);
    in.x_cmd_m[1] = 0.18F + 0.03F * std::sin(a);
    in.x_cmd_m[2] = 0.0F;
    if (k % 997 == 0) in.x_cmd_m[1] = NAN;
    if (k % 1499 == 0) in.x_cmd_m[0] = 0.5F;
    in.q4_cmd_rad = 0.0F;
    for (int j = 0; j < 4; ++j) {
      in.q_rad[j] = static_cast<float>(plant.q()[j]);
      in.qd_rad_s[j] = static_cast<float>(plant.qd()[j]);
    }
    giru::CtcOutput out;
    giru::CtcStep(cfg, &st, model, in, 1e-3F, &out);
    const double tau[4] = {out.tau_nm[0], out.tau_nm[1], out.tau_nm[2], out.tau_nm[3]};
    plant.Step(tau, 1e-3);
  }
  alloc_counter::Disarm();
  LONGS_EQUAL(0, alloc_counter::Allocations());
  CHECK(st.faults.Count(fw::Fault::kGiruCommandInvalid) > 0);  // the bad samples happened
  CHECK(st.cube.switches > 0);                                 // and the face was crossed
  CHECK(plant.healthy());
}
