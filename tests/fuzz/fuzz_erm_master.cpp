// libFuzzer target: the whole ERM master node (erm_master::ErmMasterNode) under any
// interleaving of frames, ticks, e-stop input and emulated nodes (tools/fuzz erm_master).
// Invariants checked after every step (a violation aborts, which libFuzzer reports):
//   * every frame the master sends is a valid classic frame;
//   * after a Tick, a latched fault means MasterState::kFault (no motion state with a fault);
//   * in kFault the drives only ever get hold words (0x0F, 0x02 or 0x00) and a target that
//     stays the same for as long as the fault lasts (the frozen hold position);
//   * in kRun every RPDO carries controlword 0x0F;
//   * the controller re-plans at most once per master Step (one motion command per SYNC
//     period, erm_master.cpp HandleMasterCommands), and neither re-plans nor samples on a
//     frame alone.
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
#include "tests/fuzz/fuzz_support.hpp"

namespace {

using fuzz::Require;

constexpr uint16_t kIds[15] = {0x201, 0x182, 0x183, 0x184, 0x185, 0x082, 0x083, 0x085,
                               0x582, 0x585, 0x702, 0x705, 0x601, 0x080, 0x000};

class Input final : public hal::DigitalInput {
 public:
  bool Read() const override { return pressed; }
  bool pressed = false;
};

struct EmuDrive {
  canopen::Cia402State state = canopen::Cia402State::kSwitchOnDisabled;
  uint16_t last_cw = 0;
  bool pending = false;
  canopen::Rpdo1 rpdo;
  int32_t position = 100000;
};

class Port final : public hal::CanPort {
 public:
  bool Send(const hal::CanFrame& f) override {
    Require(f.dlc <= 8 && f.id <= 0x7FF);
    if (out_n < 32) out[out_n++] = f;
    return true;
  }
  bool Receive(hal::CanFrame* f) override {
    if (head == n) return false;
    *f = in[head++];
    return true;
  }
  hal::CanBusState BusState() const override { return hal::CanBusState::kErrorActive; }
  hal::CanErrorCounters ErrorCounters() const override { return {}; }
  void Push(const hal::CanFrame& f) {
    if (head == n) head = n = 0;
    if (n < 64) in[n++] = f;
  }
  hal::CanFrame out[32];
  int out_n = 0;
  hal::CanFrame in[64];
  int head = 0;
  int n = 0;
};

erm_master::ErmMasterConfig SmallConfig() {
  erm_master::ErmMasterConfig c;
  c.controller.psi_grid_theta2 = 3;  // Init per input must be cheap
  c.controller.psi_grid_theta3 = 3;
  return c;
}

struct World {
  Port port;
  Input estop;
  erm_master::ErmMasterNode master{SmallConfig(), &port, &estop};
  EmuDrive drives[3];
  bool booted_nodes = false;
  uint64_t now = 0;

  int32_t hold[3] = {0, 0, 0};
  bool have_hold[3] = {false, false, false};
  // replans0: the controller's re-plan count before the master call just made.
  void CheckReplans(uint32_t replans0) {
    const uint32_t replans = master.controller().state().replans;
    // A fault reset, or a disable and enable, re-initialises the controller: its counters
    // start again from 0 (a disable and an enable in one period do it without leaving kRun).
    const uint32_t base = replans < replans0 ? 0 : replans0;
    Require(replans - base <= 1);
  }
  void StepMaster() {
    const uint32_t replans0 = master.controller().state().replans;
    port.out_n = 0;
    master.Step(now);
    CheckSent();
    Require(!master.faults().Any() || master.state() == erm_master::MasterState::kFault);
    CheckReplans(replans0);
  }
  void HandleFrame(const hal::CanFrame& f) {
    const uint32_t replans0 = master.controller().state().replans;
    const uint32_t pi0 = master.controller().state().pi_samples;
    port.out_n = 0;
    master.HandleFrame(f, now);
    CheckSent();
    Require(master.controller().state().replans == replans0);
    Require(master.controller().state().pi_samples == pi0);
  }

  void CheckSent() {
    using erm_master::MasterState;
    if (master.state() != MasterState::kFault) have_hold[0] = have_hold[1] = have_hold[2] = false;
    for (int i = 0; i < port.out_n; ++i) {
      const hal::CanFrame& f = port.out[i];
      const uint8_t id = static_cast<uint8_t>(f.id & 0x7F);
      if ((f.id & 0x780) != canopen::kCobRpdo1Base || id < 2 || id > 4) continue;
      canopen::Rpdo1 p;
      Require(canopen::DecodeRpdo1(f, id, &p) == canopen::PdoDecode::kOk);
      if (master.state() == MasterState::kFault) {
        Require(p.controlword == 0x0F || p.controlword == 0x02 || p.controlword == 0x00);
        // The hold target is frozen for as long as the fault lasts.
        if (have_hold[id - 2]) Require(p.target_position == hold[id - 2]);
        hold[id - 2] = p.target_position;
        have_hold[id - 2] = true;
      }
      if (master.state() == MasterState::kRun) Require(p.controlword == 0x0F);
    }
  }
  void Emulate() {
    for (int i = 0; i < port.out_n; ++i) {
      const hal::CanFrame& f = port.out[i];
      const uint8_t id = static_cast<uint8_t>(f.id & 0x7F);
      const uint16_t fn = static_cast<uint16_t>(f.id & 0x780);
      if (fn == canopen::kCobSdoRxBase && id >= 2 && id <= 5) {
        hal::CanFrame r = canopen::MakeFrame(static_cast<uint16_t>(canopen::kCobSdoTxBase + id), 8);
        r.data[0] = 0x60;
        r.data[1] = f.data[1];
        r.data[2] = f.data[2];
        r.data[3] = f.data[3];
        port.Push(r);
      } else if (fn == canopen::kCobRpdo1Base && id >= 2 && id <= 4) {
        EmuDrive& d = drives[id - 2];
        canopen::DecodeRpdo1(f, id, &d.rpdo);
        d.pending = true;
      } else if (f.id == canopen::kCobSync) {
        for (uint8_t k = 0; k < 3; ++k) {
          EmuDrive& d = drives[k];
          if (d.pending) {
            const canopen::Cia402Step s = canopen::Cia402Apply(d.state, d.rpdo.controlword, d.last_cw);
            d.last_cw = d.rpdo.controlword;
            if (!s.refused) d.state = s.next;
            if (d.state == canopen::Cia402State::kOperationEnabled) d.position = d.rpdo.target_position;
            d.pending = false;
          }
          canopen::Tpdo1 t;
          t.statusword = static_cast<uint16_t>(canopen::Cia402StateBits(d.state) | canopen::statusword::kRemote);
          t.position_actual = d.position;
          port.Push(canopen::EncodeTpdo1(static_cast<uint8_t>(2 + k), t));
        }
        hal::CanFrame w = canopen::MakeFrame(0x185, 8);
        canopen::PutLe(w.data, 0, 4);
        canopen::PutLe(w.data + 4, 800000, 4);  // theta5 0.8 rad: beta -45.8 deg
        port.Push(w);
      }
    }
  }
  void Steps(int k, bool emulate) {
    for (int i = 0; i < k; ++i) {
      now += 100;
      if (emulate && (!booted_nodes || now % 50000 == 0)) {
        for (uint8_t id = 2; id <= 5; ++id) {
          port.Push(booted_nodes ? canopen::EncodeHeartbeat(id, canopen::NmtState::kOperational)
                                 : canopen::EncodeBootup(id));
        }
        booted_nodes = true;
      }
      StepMaster();
      if (emulate) Emulate();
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
