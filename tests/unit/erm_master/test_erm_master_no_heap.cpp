// The master never touches the heap at run time: boot, configuration, enable, and three
// seconds of operation with every host command kind, a bad frame, an e-stop and its reset,
// against the real drives, the plant and the wrist node on the in-process bus.
#include "CppUTest/TestHarness.h"
#include "tests/unit/alloc/alloc_counter.hpp"
#include "tests/unit/erm_master/erm_rig.hpp"

using erm_master::HostCommand;
using erm_master::HostCommandType;
using erm_master::MasterState;

TEST_GROUP(ErmMasterNoHeap) {
  void teardown() override { alloc_counter::Disarm(); }
};

TEST(ErmMasterNoHeap, WholeSessionWithoutAllocation) {
  // The rig itself (bus, plant, nodes, controller tables) is built before counting.
  static erm_test::Rig r;
  r.record_host = false;
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Host(HostCommand::Voice(1, erm::VoiceWord::kLeft));
  r.Seconds(0.5);
  r.Host(HostCommand::PresetSave(2, 1));
  r.Host(HostCommand::Target(3, 5.0F, -45.0F, 200.0F));
  r.Seconds(0.5);
  for (int i = 0; i < 6; ++i) {
    r.Host(HostCommand::Joystick(static_cast<uint8_t>(4 + i), 0, 60, 0, true));
    r.Seconds(0.05);
  }
  r.Host(HostCommand::Simple(10, HostCommandType::kStop));
  hal::CanFrame bad = erm_master::EncodeHostCommand(1, HostCommand::Voice(11, erm::VoiceWord::kUp));
  bad.dlc = 3;
  r.HostRaw(bad);
  r.Host(HostCommand::PresetRecall(12, 1));
  r.Seconds(0.5);
  r.estop.Drive(true);
  r.Seconds(0.1);
  r.estop.Drive(false);
  r.Host(HostCommand::Simple(13, HostCommandType::kFaultReset));
  r.Seconds(0.5);
  r.Host(HostCommand::Simple(14, HostCommandType::kDisable));
  r.Seconds(0.1);
  r.Host(HostCommand::Simple(15, HostCommandType::kEnable));
  r.Seconds(0.3);
  alloc_counter::Disarm();
  LONGS_EQUAL(0, alloc_counter::Allocations());
  LONGS_EQUAL(0, alloc_counter::Frees());
  CHECK_TRUE(r.master.state() == MasterState::kRun);
  CHECK_TRUE(r.master.counters().periods_run > 1000);
  LONGS_EQUAL(1, r.master.counters().fault_resets);
}
