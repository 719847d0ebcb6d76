// erm_master_period: one SYNC period of the ERM master node in Run, i.e. the ErmMasterNode::Step
//                    at which a SYNC falls due: PollCan of the period's frames (three drive TPDO1
//                    and the wrist TPDO), the host command queue, ErmController::Step (eq. 14,
//                    trapezoid, eq. 6 state generator, path generator, PRR IK with rates; the
//                    RLS update and dead-beat PIs one period in 30; a voice word every second
//                    and, between them, a burst of kHostQueueDepth words, taken one per period),
//                    the three RPDO1 and the SYNC out, telemetry every 10th period.
// erm_master_idle:   one Step between SYNCs (timeouts and heartbeat bookkeeping only).
// The bus is an in-file fake that stands in for the drives and the wrist, untimed, between
// calls: drives follow their CiA 402 state machine (canopen::Cia402Apply) and reach their
// targets exactly; the wrist angles come from a fixed true fulcrum 40 mm off the estimate
// (erm::WristFromFulcrum), so the loops and the estimator do real work.  500 Hz SYNC.
#include <new>

#include "board/mps2_an386/bench/bench.hpp"
#include "firmware/apps/erm_master.hpp"
#include "firmware/erm/erm_kinematics.hpp"

namespace {

constexpr int kQueue = 32;

// The bus seen from the master: what it sends is kept for the emulator, what the emulator
// produces is received.
class EmuPort final : public hal::CanPort {
 public:
  bool Send(const hal::CanFrame& f) override {
    if (out_n < kQueue) out[out_n++] = f;
    return true;
  }
  bool Receive(hal::CanFrame* f) override {
    if (in_head == in_n) return false;
    *f = in[in_head++];
    return true;
  }
  hal::CanBusState BusState() const override { return hal::CanBusState::kErrorActive; }
  hal::CanErrorCounters ErrorCounters() const override { return {}; }
  void Push(const hal::CanFrame& f) {
    if (in_head == in_n) in_head = in_n = 0;
    if (in_n < kQueue) in[in_n++] = f;
  }
  hal::CanFrame out[kQueue];
  int out_n = 0;
  hal::CanFrame in[kQueue];
  int in_head = 0;
  int in_n = 0;
};

struct EmuDrive {
  uint8_t id = 0;
  canopen::Cia402State state = canopen::Cia402State::kSwitchOnDisabled;
  uint16_t last_cw = 0;
  bool pending = false;
  canopen::Rpdo1 rpdo;
  int32_t position = 0;
};

struct MasterBench {
  EmuPort port;
  erm_master::ErmMasterNode* node = nullptr;
  EmuDrive drives[3];
  erm::ErmRobot robot;
  erm::Vec3<float> fulcrum;
  uint64_t now = 0;

  erm::ArmJoints<float> Joints() const {
    return {static_cast<float>(drives[0].position) * 1.0e-3F, canopen::FromWirePosition(drives[1].position),
            canopen::FromWirePosition(drives[2].position)};
  }
  // Untimed: answers what the master sent since the last call.
  void Emulate() {
    for (int i = 0; i < port.out_n; ++i) {
      const hal::CanFrame& f = port.out[i];
      const uint8_t node_id = static_cast<uint8_t>(f.id & 0x7F);
      const uint16_t fn = static_cast<uint16_t>(f.id & 0x780);
      if (fn == canopen::kCobSdoRxBase && node_id >= 2 && node_id <= 5) {
        hal::CanFrame r = canopen::MakeFrame(static_cast<uint16_t>(canopen::kCobSdoTxBase + node_id), 8);
        r.data[0] = 0x60;  // download response
        r.data[1] = f.data[1];
        r.data[2] = f.data[2];
        r.data[3] = f.data[3];
        port.Push(r);
      } else if (fn == canopen::kCobRpdo1Base && node_id >= 2 && node_id <= 4) {
        EmuDrive& d = drives[node_id - 2];
        canopen::DecodeRpdo1(f, node_id, &d.rpdo);
        d.pending = true;
      } else if (f.id == canopen::kCobSync) {
        for (EmuDrive& d : drives) {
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
          port.Push(canopen::EncodeTpdo1(d.id, t));
        }
        float t4 = 0.0F, t5 = 0.0F;
        erm::WristFromFulcrum(robot, Joints(), fulcrum, &t4, &t5);
        hal::CanFrame w = canopen::MakeFrame(0x185, 8);
        canopen::PutLe(w.data, static_cast<uint32_t>(canopen::ToWirePosition(t4)), 4);
        canopen::PutLe(w.data + 4, static_cast<uint32_t>(canopen::ToWirePosition(t5)), 4);
        port.Push(w);
      }
    }
    port.out_n = 0;
  }
  void Heartbeats() {
    for (uint8_t id = 2; id <= 5; ++id) port.Push(canopen::EncodeHeartbeat(id, canopen::NmtState::kOperational));
  }
};
MasterBench g_master;
alignas(erm_master::ErmMasterNode) unsigned char g_master_storage[sizeof(erm_master::ErmMasterNode)];
erm_master::ErmMasterConfig g_master_config;

void MasterStep(void* ctx) {
  auto* b = static_cast<MasterBench*>(ctx);
  b->node->Step(b->now);
}

}  // namespace

void RunBenchApps(bench::Reporter& r) {
  (void)r;
  MasterBench& b = g_master;
  b.node = new (g_master_storage) erm_master::ErmMasterNode(g_master_config, &b.port, nullptr);
  // Arm at d1 250 mm, theta2 -0.4, theta3 1.5 rad; optic at alpha 0.2, beta -48.1 deg; true
  // rho 240 mm against the default estimate of 200 mm.
  const erm::ArmJoints<float> q0{250.0F, -0.4F, 1.5F};
  b.drives[0].position = canopen::ToWirePosition(q0.d1_mm * 1.0e-3F);
  b.drives[1].position = canopen::ToWirePosition(q0.theta2_rad);
  b.drives[2].position = canopen::ToWirePosition(q0.theta3_rad);
  for (uint8_t i = 0; i < 3; ++i) b.drives[i].id = static_cast<uint8_t>(2 + i);
  const erm::Vec3<float> w = erm::WristCentre(b.robot, q0);
  b.fulcrum = erm::Sub(w, erm::Scale(erm::OpticDirection(0.2F, -48.1F * erm::kDegToRad), 240.0F));

  b.node->Boot(0);
  for (uint8_t id = 2; id <= 5; ++id) b.port.Push(canopen::EncodeBootup(id));
  // Boot, configure, start, enable: untimed, 100 us steps, until Run (at most 2 s).
  for (int k = 0; k < 20000 && b.node->state() != erm_master::MasterState::kRun; ++k) {
    b.now += 100;
    b.node->Step(b.now);
    b.Emulate();
    if (k % 500 == 0) b.Heartbeats();
  }
  bench::Accumulator period;
  bench::Accumulator idle;
  const erm::VoiceWord words[] = {erm::VoiceWord::kDown, erm::VoiceWord::kLeft, erm::VoiceWord::kUp,
                                  erm::VoiceWord::kRight};
  // 4 s: 2000 SYNC periods of 20 steps; a voice word every second and a burst of words.
  for (uint32_t k = 0; k < 40000; ++k) {
    b.now += 100;
    // Host frames arrive just before a step on which a SYNC falls due (k % 20 == 19), the
    // worst moment for the period.
    if (k % 10000 == 19) {  // a voice word every second: the camera is always moving
      b.port.Push(erm_master::EncodeHostCommand(
          1, erm_master::HostCommand::Voice(static_cast<uint8_t>(k / 10000), words[(k / 10000) % 4])));
    }
    if (k % 10000 == 5019) {
      // Half a second later a burst that fills the host queue (up, down, up, ...: no net
      // motion).  The master takes one motion command per period, so the worst period is one
      // command's, whatever the host sends.
      for (uint8_t j = 0; j < erm_master::kHostQueueDepth; ++j) {
        const erm::VoiceWord word = j % 2 == 0 ? erm::VoiceWord::kUp : erm::VoiceWord::kDown;
        b.port.Push(erm_master::EncodeHostCommand(1, erm_master::HostCommand::Voice(static_cast<uint8_t>(100 + j), word)));
      }
    }
    if (k % 500 == 250) b.Heartbeats();
    if (b.now % g_master_config.sync_period_us == 0) {
      period.Time(MasterStep, &b);  // the SYNC falls due on this step (phase from Boot(0))
    } else {
      idle.Time(MasterStep, &b);
    }
    b.Emulate();
  }
  period.Report(b.node->state() == erm_master::MasterState::kRun ? "erm_master_period" : "erm_master_period_NOT_RUNNING");
  idle.Report("erm_master_idle");
}
