// No heap in the whole ERM system during a scenario: master, drives, wrist node, plant and the
// in-process bus stepped through boot, a fig14 move, voice words, a joystick segment, presets,
// a stop, an e-stop and its reset, with every malloc/new of the process counted.
#include <new>

#include "CppUTest/TestHarness.h"
#include "sim_board/erm_system/erm_system.hpp"
#include "tests/unit/alloc/alloc_counter.hpp"

namespace {
// Static storage, so the counter also covers the construction and boot of the system.
alignas(sim::ErmSystem) unsigned char g_storage[sizeof(sim::ErmSystem)];
}  // namespace

using erm_master::HostCommand;
using erm_master::HostCommandType;

TEST_GROUP(ErmSystemNoHeap){};

TEST(ErmSystemNoHeap, ScenarioWithEveryCommandKind) {
  sim::ErmSystemConfig cfg;
  cfg.master.controller.rho_initial_mm = 250.0F;  // fig14's 50 mm error
  alloc_counter::ResetCounts();
  alloc_counter::Arm();
  sim::ErmSystem* sys = new (g_storage) sim::ErmSystem(cfg);
  CHECK_TRUE(sys->RunUntilRunning(1000000));
  sys->SendHost(HostCommand::PresetSave(sys->NextSeq(), 2));
  sys->RunUntil(1000000);
  sys->SendHost(HostCommand::Target(sys->NextSeq(), 0.0F, -43.1F, 250.0F));
  sys->RunUntil(5000000);
  sys->SendHost(HostCommand::Voice(sys->NextSeq(), erm::VoiceWord::kLeft));
  sys->RunUntil(8000000);
  for (int i = 0; i < 20; ++i) {  // 1 s of joystick with the dead-man held
    sys->SendHost(HostCommand::Joystick(sys->NextSeq(), 0, 60, 0, true));
    sys->RunUntil(sys->now_us() + 50000);
  }
  sys->SendHost(HostCommand::Joystick(sys->NextSeq(), 0, 0, 0, false));
  sys->RunUntil(10000000);
  sys->SendHost(HostCommand::PresetRecall(sys->NextSeq(), 2));
  sys->RunUntil(11000000);
  sys->SendHost(HostCommand::Simple(sys->NextSeq(), HostCommandType::kStop));
  sys->estop().Drive(true);
  sys->RunUntil(11500000);
  sys->estop().Drive(false);
  // The drives report the closed chain in their next TPDO: until then a reset is refused.
  sys->RunUntil(11520000);
  sys->SendHost(HostCommand::Simple(sys->NextSeq(), HostCommandType::kFaultReset));
  sys->RunUntil(13000000);
  alloc_counter::Disarm();
  LONGS_EQUAL(0, alloc_counter::Allocations());
  // It really ran: commands handled, the camera moved, the reset went through.
  CHECK_TRUE(sys->master().counters().host_accepted >= 25);
  CHECK_TRUE(sys->master().state() == erm_master::MasterState::kRun);
  CHECK_TRUE(sys->host().pose_frames > 500);
  sys->~ErmSystem();
}
