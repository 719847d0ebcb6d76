// libFuzzer target: the whole ERM master node (erm_master::ErmMasterNode) under any
// interleaving of frames, ticks, e-stop input and emulated nodes (tools/fuzz erm_master).
// Invariants checked after every step (a violation aborts, which libFuzzer reports):
//   * every frame the master sends is a valid classic frame;
//   * after a Tick, a latched fault means MasterState::kFault (no motion state with a fault);
//   * in kFault the drives only ever get hold words (0x0F, 0x02 or 0x00) and, in the words
//     that keep a bridge powered (0x0F, 0x02), a target that stays the same for as long as the
//     fault lasts (the frozen hold position);
//   * in kRun every RPDO carries controlword 0x0F;
//   * the controller re-plans at most once per master Step (one motion command per SYNC
//     period, erm_master.cpp HandleMasterCommands), never in the Step that runs the PI update
//     (ErmController::ReadyForCommand), and neither re-plans nor samples on a frame alone.
//     (Not "a PI sample between any two re-plans": a command refused after its re-plan starts
//     no move, and the PI loop keeps its own schedule; the unit test
//     RefusedCommandStreamNeitherDelaysThePiLoopNorSharesItsStep checks that.)
// Input records (op byte, then operands):
//   op&3 == 0  a frame: id from kIds by (op>>2)&15 (15 = id from the input), see fuzz::ReadFrame
//   op&3 == 1  1 + ((op>>2)&63) steps of 100 us, the emulated drives and wrist answering
//              (boot-ups, SDO, CiA 402 state machines, TPDOs at SYNC) so Run is reachable
//   op&3 == 2  1 + ((op>>2)&63) steps of 100 us with the nodes silent
//   op&3 == 3  bit 2: e-stop input := bit 3; else a time jump of U16 microseconds
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <new>

#include "firmware/apps/erm_master.hpp"
#include "sim_board/can/can_bits.hpp"
#include "sim_board/can/scripted_port.hpp"
#include "sim_board/erm_system/erm_emulated_nodes.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {


constexpr uint16_t kIds[15] = {0x201, 0x182, 0x183, 0x184, 0x185, 0x082, 0x083, 0x085,
                               0x582, 0x585, 0x702, 0x705, 0x601, 0x080, 0x000};

class Input final : public hal::DigitalInput {
 public:
  bool Read() const override { return pressed; }
  bool pressed = false;
};

// The master's bus: what it sends is recorded (checked, then answered by the emulated nodes),
// what the nodes and the input produce is received.  Room for every frame of one Step.
using Port = sim::ScriptedCanPort<64, 64>;

erm_master::ErmMasterConfig SmallConfig() {
  erm_master::ErmMasterConfig c;
  c.controller.psi_grid_theta2 = 3;  // Init per input must be cheap
  c.controller.psi_grid_theta3 = 3;
  return c;
}

sim::ErmEmulatedNodes Nodes() {
  sim::ErmEmulatedNodes n(SmallConfig());
  for (sim::ErmEmulatedDrive& d : n.drives) d.position = 100000;
  n.wrist_rad[1] = 0.8F;  // theta5 0.8 rad: beta -45.8 deg
  return n;
}

struct World {
  Port port;
  Input estop;
  erm_master::ErmMasterNode master{SmallConfig(), &port, &estop};
  sim::ErmEmulatedNodes nodes = Nodes();
  bool booted_nodes = false;
  uint64_t now = 0;

  int32_t hold[3] = {0, 0, 0};
  bool have_hold[3] = {false, false, false};
  // replans0: the controller's re-plan count before the master call just made.
  void CheckReplans(uint32_t replans0, uint32_t pi0) {
    const uint32_t replans = master.controller().state().replans;
    const uint32_t pi = master.controller().state().pi_samples;
    // A fault reset, or a disable and enable, re-initialises the controller: its counters
    // start again from 0 (a disable and an enable in one period do it without leaving kRun).
    const bool restarted = replans < replans0 || pi < pi0;
    const uint32_t dr = replans - (restarted ? 0 : replans0);
    const uint32_t dp = pi - (restarted ? 0 : pi0);
    FUZZ_REQUIRE(dr <= 1);
    FUZZ_REQUIRE(dr == 0 || dp == 0);  // a re-plan and the PI update never share a Step
  }
  void StepMaster() {
    const uint32_t replans0 = master.controller().state().replans;
    const uint32_t pi0 = master.controller().state().pi_samples;
    port.ClearSent();
    master.Step(now);
    CheckSent();
    FUZZ_REQUIRE(!master.faults().Any() || master.state() == erm_master::MasterState::kFault);
    CheckReplans(replans0, pi0);
  }
  void HandleFrame(const hal::CanFrame& f) {
    const uint32_t replans0 = master.controller().state().replans;
    const uint32_t pi0 = master.controller().state().pi_samples;
    port.ClearSent();
    master.HandleFrame(f, now);
    CheckSent();
    FUZZ_REQUIRE(master.controller().state().replans == replans0);
    FUZZ_REQUIRE(master.controller().state().pi_samples == pi0);
  }

  void CheckSent() {
    using erm_master::MasterState;
    if (master.state() != MasterState::kFault) have_hold[0] = have_hold[1] = have_hold[2] = false;
    FUZZ_REQUIRE(!port.SentFull());  // so every frame sent was recorded, and is checked here
    for (int i = 0; i < port.sent_count(); ++i) {
      const hal::CanFrame& f = port.sent(i);
      FUZZ_REQUIRE(sim::CanFrameValid(f));
      const uint8_t id = static_cast<uint8_t>(f.id & 0x7F);
      if ((f.id & 0x780) != canopen::kCobRpdo1Base || id < 2 || id > 4) continue;
      canopen::Rpdo1 p;
      FUZZ_REQUIRE(canopen::DecodeRpdo1(f, id, &p) == canopen::PdoDecode::kOk);
      if (master.state() == MasterState::kFault) {
        FUZZ_REQUIRE(p.controlword == 0x0F || p.controlword == 0x02 || p.controlword == 0x00);
        // The hold target is frozen for as long as the fault lasts, in every word that keeps
        // the bridge powered (0x0F hold, 0x02 quick stop).  With 0x00 the bridge is off and the
        // target moves nothing: before a drive has reported (an e-stop during boot) it is
        // where the master last heard the drive was, and it becomes the hold on the first TPDO.
        if (p.controlword != 0x00) {
          if (have_hold[id - 2]) FUZZ_REQUIRE(p.target_position == hold[id - 2]);
          hold[id - 2] = p.target_position;
          have_hold[id - 2] = true;
        }
      }
      if (master.state() == MasterState::kRun) FUZZ_REQUIRE(p.controlword == 0x0F);
    }
  }
  void Steps(int k, bool emulate) {
    for (int i = 0; i < k; ++i) {
      now += 100;
      if (emulate && !booted_nodes) {
        nodes.PushBootups(&port);
        booted_nodes = true;
      } else if (emulate && now % 50000 == 0) {
        nodes.PushHeartbeats(&port);
      }
      StepMaster();
      if (emulate) nodes.Answer(&port);
    }
  }
};

alignas(World) unsigned char g_storage[sizeof(World)];

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  World* w = new (g_storage) World();
  w->master.Boot(0);
  fuzz::Reader r{data, size};
  while (!r.Empty()) {
    const uint8_t op = r.U8();
    switch (op & 3) {
      case 0: {
        const uint8_t sel = (op >> 2) & 15;
        const hal::CanFrame f = fuzz::ReadFrame(&r, sel < 15 ? kIds[sel] : 0xFFFF);  // DLC 9..15 too
        w->HandleFrame(f);
        break;
      }
      case 1: w->Steps(1 + ((op >> 2) & 63), true); break;
      case 2: w->Steps(1 + ((op >> 2) & 63), false); break;
      default:
        if ((op & 4) != 0) {
          w->estop.pressed = (op & 8) != 0;
        } else {
          w->now += r.U16();
          w->Steps(1, false);
        }
        break;
    }
  }
  // FUZZ_STATE=1: print where each input ended (to check the seeds reach Run).
  static const bool print = std::getenv("FUZZ_STATE") != nullptr;
  if (print) {
    const erm::ErmControllerState& cs = w->master.controller().state();
    const erm_master::MasterCounters& mc = w->master.counters();
    std::fprintf(stderr, "end state %s, replans %u, pi_samples %u, host accepted %u rejected %u deferred %u\n",
                 erm_master::MasterStateName(w->master.state()), static_cast<unsigned>(cs.replans),
                 static_cast<unsigned>(cs.pi_samples), static_cast<unsigned>(mc.host_accepted),
                 static_cast<unsigned>(mc.host_rejected), static_cast<unsigned>(mc.host_deferred));
  }
  w->~World();
  return 0;
}
