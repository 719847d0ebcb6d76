// 10,000 ERM control periods with every kind of command, good and bad, touch no heap.
#include <cmath>
#include <new>

#include "CppUTest/TestHarness.h"
#include "firmware/erm/erm_controller.hpp"
#include "tests/unit/alloc/alloc_counter.hpp"

TEST_GROUP(ErmNoHeap) {
  void teardown() override { alloc_counter::Disarm(); }
};

TEST(ErmNoHeap, TenThousandPeriods) {
  static erm::ErmControllerConfig config;
  static fw::FaultLatch faults;
  static erm::ErmController ctl(config, &faults);
  CHECK(ctl.Init());
  erm::ArmJoints<float> q{250.0F, -0.4F, 1.5F};
  const erm::Vec3<float> w = erm::WristCentre(config.robot, q);
  const erm::Vec3<float> f = erm::Sub(w, erm::Scale(erm::OpticDirection(0.2F, -0.84F), 230.0F));
  const erm::ErmCommand cmds[] = {
      erm::ErmCommand::Voice("down"),          erm::ErmCommand::PresetSave(0),
      erm::ErmCommand::Voice("izquierda"),     erm::ErmCommand::Voice("nonsense"),
      erm::ErmCommand::Absolute(NAN, 0, 0),    erm::ErmCommand::Joystick(0.5F, 0.0F, 0.0F, true),
      erm::ErmCommand::Stop(),                 erm::ErmCommand::PresetRecall(0),
      erm::ErmCommand::Absolute(0.2F, -0.8F, 132.0F)};
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  for (int k = 0; k < 10000; ++k) {
    erm::ErmInputs in;
    in.joints = q;
    erm::WristFromFulcrum(config.robot, q, f, &in.theta4_rad, &in.theta5_rad);
    if (k % 1000 == 500) {
      in.commands = &cmds[(k / 1000) % 9];
      in.command_count = 1;
    }
    const erm::ErmOutputs o = ctl.Step(in, 0.001F);
    if (!o.hold) q = o.position;
  }
  alloc_counter::Disarm();
  LONGS_EQUAL(0, alloc_counter::Allocations());
  CHECK(!faults.Any());
  // The bad ones, each for its own reason: "nonsense", the NaN target, the target 268 mm deep,
  // and the joystick stream that stops (the stop behind it comes after the timeout).
  const erm::ErmRejections& rej = ctl.state().rejections;
  LONGS_EQUAL(1, rej.Of(erm::Refusal::kUnknownWord));
  LONGS_EQUAL(1, rej.Of(erm::Refusal::kNotFinite));
  LONGS_EQUAL(1, rej.Of(erm::Refusal::kInsertionLimit));
  LONGS_EQUAL(1, rej.Of(erm::Refusal::kDeadmanTimeout));
  LONGS_EQUAL(4, rej.total);
  CHECK(ctl.state().pi_samples > 100);
}
