#pragma once
// The ERM master node (CANopen node 1): NMT master of the three joint drives (d1, theta2,
// theta3: nodes 2, 3, 4) and the passive-wrist encoder node (5), SYNC producer at the control
// rate, and the ERM Cartesian controller (erm::ErmController) closing the loop over the bus.
//
// Time is the caller's (microseconds from its hal::Clock), exactly as canopen::DriveNode: the
// node never reads a clock, never blocks, never allocates.  Call Step(now_us) at a fixed rate
// well above the SYNC rate (every 100 us in the lockstep simulation and the Linux process; a
// timer interrupt on target).  PollCan and Tick share state without locks: one context.
// The SYNC phase is set by Boot(now): SYNCs fall at now + k * sync_period_us.
//
// Units on the bus (canopen/pdo.hpp): the drives' positions are micro-units of their joint
// unit, so the d1 drive must work in metres (encoder units_per_output_rev = lead in m: wire
// micrometres, converted here to the controller's mm) and theta2/theta3 in rad (wire urad).
// Lockstep use (tests/unit/erm_master/erm_rig.hpp): every 100 us, master.Step(now), each
// drive's Step(now), the wrist node's Step(now), then the plant; host commands either as 0x201
// frames on the bus or through SubmitHostCommand().
//
// Sequence (MasterState); kWaitBoot to kEnable are canopen::NetworkBringup's phases
// (firmware/canopen/network_bringup.hpp), this node says what is written and when to go on:
//   kWaitBoot   wait for the boot-up (or a heartbeat) of every node: 2, 3, 4 and 5.  SYNC is
//               produced from Boot() on.  None within boot_timeout_us -> fw::Fault::kBootTimeout.
//   kConfigure  expedited SDO downloads to each node, one at a time (SDO client with
//               sdo_timeout_us and sdo_retries re-sends; an abort, or no answer after the
//               retries -> kSdoConfigFailed, the failing object in MasterCounters):
//                 drives: 0x1016/1 consumer of the master's heartbeat (master id,
//                 drive_master_timeout_ms), 0x1017 producer heartbeat (node_heartbeat_ms),
//                 0x1006 cycle period (= SYNC period), 0x6060 = 8 (CSP), 0x6065 following
//                 error window, 0x607D/1, /2 joint limits from the robot description
//                 (erm::ErmRobot: d1 stroke in um, theta2 range, theta3 +-|theta3|max in
//                 urad), then the drive's extra writes (gains 0x2000 ... from the config);
//                 wrist: 0x1017.
//   kStart      NMT start of each node; wait until every drive's TPDO1 and the wrist TPDO
//               arrived after a SYNC (start_timeout_us, else kBootTimeout).
//   kEnable     at each SYNC, RPDO1 to each drive with the controlword that moves it one
//               step towards Operation enabled (Switch on disabled -> 0x06 shutdown, Ready ->
//               0x07 switch on, Switched on -> 0x0F enable operation), read back in the
//               drive's TPDO1 statusword; the target is always the drive's own actual
//               position, so nothing moves.  A drive in Fault gets the fault-reset edge (0x80)
//               only after a host fault reset, once per drive per reset: a drive found in
//               Fault at any other time (after the master's own boot, or one that faults again
//               after its reset) latches kDriveFault and stays in Fault, because only an
//               operator may clear a drive's latch.  Not all enabled within
//               enable_timeout_us -> kDriveFault (kDriveHeartbeatLost if a node is silent).
//   kRun        per SYNC period (see Tick): latest drive TPDO1 positions (um -> mm for d1,
//               urad -> rad) and the wrist TPDO (theta4, theta5) -> ErmController::Step with the
//               host commands received since the previous period -> RPDO1 to each drive
//               (controlword 0x0F, target in wire units) -> SYNC.
//   kFault      something latched (below): hold (e-stop: power off, below).  Drives that are
//               enabled stay enabled with
//               their target frozen at the position measured when the fault latched (d1
//               keeps carrying gravity under servo; no drop onto the brake mid-motion), and the
//               controller holds.  With kEmergencyStop latched every drive instead gets 0x00
//               (disable voltage: bridge off, brake on; IEC 60204-1 stop category 0) at the
//               next SYNC.  Faulted drives stay in Fault (the drive itself has already
//               cut its PWM and engaged its brake).  Host fault reset: refused while the e-stop
//               chain is open (the master's input, or a drive's statusword bit 14); otherwise the latch (shared with the controller) is cleared,
//               nodes that rebooted are reconfigured (kConfigure, kStart: the drives still
//               enabled keep getting the hold so their command watchdog stays fed), then kEnable
//               resets faulted drives (bit-7 edge) and re-enables them; the controller
//               re-initialises from the measurement.  A node still silent after the reset
//               ends in kBootTimeout at kStart.
//   kDisabled   after a host disable: controlword 0x06 (Ready to switch on: power stage off,
//               brakes engaged) with targets = actual positions; host enable -> kEnable.
//
// Faults (one fw::FaultLatch, shared with the controller; latched until a host fault reset;
// first fault and count in telemetry TPDO2):
//   kBootTimeout, kSdoConfigFailed        as above
//   kDriveHeartbeatLost                   a node's heartbeat consumer timed out (a drive or the
//                                         wrist, once heard), or a node booted again unasked
//   kDriveFault                           a drive's statusword shows Fault in kRun, or
//                                         an EMCY other than "error reset" from any node, or
//                                         a drive in Fault with no host reset asked (kEnable)
//   kDriveStateUnexpected                 in kRun a drive's statusword is not Operation
//                                         enabled (and not Fault): a state the master did not
//                                         command (e.g. a rogue 0x0006); the other drives hold
//                                         (seen in the TPDO after the next SYNC: <= 2 periods)
//   kEmergencyStop                        the e-stop input (hal::DigitalInput, true = pressed),
//                                         read every Tick, or a drive's statusword showing its
//                                         chain open (bit 14); every drive is powered off
//   kInsertionLimit                       estimated insertion depth (optic length - the fulcrum
//                                         estimate's rho) beyond max_insertion_mm +
//                                         insertion_margin_mm, once the estimate is confident
//                                         (targets beyond the limit on the deepest plausible
//                                         depth are already refused by the controller, with
//                                         another reason: erm::Refusal::kInsertionLimit)
//   kTrackingErrorAlpha/Beta/Rho,         latched by the controller itself (|desired -
//   kRhoEstimateOutOfRange,               measured| at each PI sample; RLS estimate outside
//   kRhoCovarianceBlowUp, kIkUnreachable, its range or numerically broken): not duplicated
//   kMeasurementNotFinite                 here, surfaced through the shared latch
//   kCommandTimeout                       no TPDO1 from a drive or the wrist for
//                                         stale_tpdo_periods SYNCs
//                                         while running (the drive's data is too old to close
//                                         the loop on)
// Bad input, counted and never acted on (MasterCounters): host frames with DLC != 8 / RTR /
// unknown type; host commands the master or the controller refuses (an erm::Refusal,
// erm_refusal.hpp, in telemetry: never a fw::Fault, which is what latches);
// drive or wrist PDOs of the wrong length; frames with unknown COB-IDs.
#include <cstdint>
#include <cstring>

#include "firmware/apps/erm_host_protocol.hpp"
#include "firmware/apps/host_command_queue.hpp"
#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/cia402.hpp"
#include "firmware/canopen/emcy.hpp"
#include "firmware/canopen/master_od.hpp"
#include "firmware/canopen/network_bringup.hpp"
#include "firmware/canopen/nmt.hpp"
#include "firmware/canopen/pdo.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "firmware/canopen/sync.hpp"
#include "firmware/core/fault.hpp"
#include "firmware/core/reset_reason.hpp"
#include "firmware/erm/erm_controller.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/digital_io.hpp"

namespace erm_master {

enum class MasterState : uint8_t {
  kOff = 0,  // before Boot()
  kWaitBoot = 1,
  kConfigure = 2,
  kStart = 3,
  kEnable = 4,
  kRun = 5,
  kFault = 6,
  kDisabled = 7,
};
const char* MasterStateName(MasterState s);

// Joint order of the drives (the controller's ArmJoints order).
enum DriveIndex : uint8_t { kDriveD1 = 0, kDriveTheta2 = 1, kDriveTheta3 = 2, kDriveCount = 3 };

constexpr int kMaxExtraSdo = 8;
// Host commands wait in a queue of this depth; a command beyond it is refused (Refusal::kQueueFull).
constexpr int kHostQueueDepth = 8;
// Motion commands (words, targets, presets, joystick, stop) handed to the controller per SYNC
// period.  One: a command makes its period the costliest (re-plan, target and reachability
// checks), so one per period is what bounds the worst period; later ones wait their turn.
constexpr int kMotionCommandsPerPeriod = 1;
constexpr int kMaxFramesPerPoll = 32;

using SdoWrite = canopen::SdoWrite;

struct DriveSetup {
  uint8_t node_id = 0;
  // Written after the standard objects (e.g. PID gains 0x2000/1..4 as REAL32 bit patterns).
  SdoWrite extra[kMaxExtraSdo];
  uint8_t extra_count = 0;
};

// Appends the drive's PID gains (drive object 0x2000/1..4: kp, ki, kd, kff as REAL32 bit
// patterns, in the drive's units: duty per m for d1, per rad for theta) to its extra writes.
// All four or none: false if they do not fit.  The one place gains become SDO writes (node
// images, the whole-ERM simulation, the master executable and the tests all come here).
inline bool AddDriveGains(DriveSetup* d, float kp, float ki, float kd, float kff) {
  if (d->extra_count + 4 > kMaxExtraSdo) return false;
  const float g[4] = {kp, ki, kd, kff};
  for (uint8_t k = 0; k < 4; ++k) {
    SdoWrite& w = d->extra[d->extra_count++];
    w.index = canopen::od::kDriveGains;
    w.sub = static_cast<uint8_t>(k + 1);
    w.size = 4;
    std::memcpy(&w.value, &g[k], sizeof w.value);
  }
  return true;
}

// Drive i's joint range in the drive's own unit (m for d1, rad for theta2/theta3), from the
// robot description: what the master writes to the drive's 0x607D, and, widened by the
// drive's hard-limit margin, the travel the drive accepts for 0x607D (DriveHardwareConfig).
inline void DriveJointRange(const erm::ErmRobot& r, int i, float* lo, float* hi) {
  switch (i) {
    case kDriveD1:  // the robot description is in mm
      *lo = r.d1_min_mm * 1.0e-3F;
      *hi = r.d1_max_mm * 1.0e-3F;
      break;
    case kDriveTheta2:
      *lo = r.theta2_min_rad;
      *hi = r.theta2_max_rad;
      break;
    default:  // theta3: either elbow; the controller keeps |theta3| >= its minimum
      *lo = -r.theta3_abs_max_rad;
      *hi = r.theta3_abs_max_rad;
      break;
  }
}

struct ErmMasterConfig {
  uint8_t node_id = kDefaultMasterId;
  DriveSetup drives[kDriveCount] = {{2, {}, 0}, {3, {}, 0}, {4, {}, 0}};  // d1, theta2, theta3
  uint8_t wrist_id = 5;
  uint32_t sync_period_us = 2000;      // 500 Hz; 1000 for 1 kHz.  Also the controller's dt.
  uint8_t telemetry_divider = 10;      // telemetry every n-th SYNC (1..240)
  uint16_t heartbeat_ms = 50;          // master producer (0x1017)
  uint16_t node_heartbeat_ms = 50;     // written to each node's 0x1017
  uint16_t node_heartbeat_timeout_ms = 250;  // master's consumer time for each node (0x1016)
  uint16_t drive_master_timeout_ms = 200;    // written to each drive's 0x1016/1
  uint32_t boot_timeout_us = 5000000;
  uint32_t sdo_timeout_us = 100000;
  uint8_t sdo_retries = 2;             // re-sends of a timed-out SDO request before failing
  uint32_t start_timeout_us = 500000;
  uint32_t enable_timeout_us = 1000000;
  uint32_t following_window_d1_um = 5000;       // 0x6065 of the d1 drive (5 mm)
  uint32_t following_window_theta_urad = 50000;  // 0x6065 of theta2/theta3 (50 mrad)
  uint16_t stale_tpdo_periods = 5;     // a drive or the wrist silent this many SYNCs while running
  float insertion_margin_mm = 5.0F;
  // Controller; control_period_s is overwritten with sync_period_us by Boot().
  erm::ErmControllerConfig controller;
};

// The SDO configuration's counters (sdo_transfers, sdo_aborts, sdo_timeouts, last_sdo_*) come
// from the bring-up (canopen::NetworkBringup).
struct MasterCounters : canopen::SdoConfigCounters {
  uint32_t frames_received = 0;
  uint32_t syncs_sent = 0;
  uint32_t periods_run = 0;          // controller Steps
  uint32_t host_frames = 0;          // frames on the host COB-ID
  uint32_t host_bad_frames = 0;      // DLC / RTR / unknown type (also in rejections)
  uint32_t host_accepted = 0;        // handed to the controller or acted on
  uint32_t host_rejected = 0;        // every refusal: decode, master and controller
  uint32_t host_overflow = 0;        // the host queue (kHostQueueDepth) was full (refused)
  uint32_t host_deferred = 0;        // periods that left motion commands waiting for the next
  uint32_t pdo_bad_length = 0;       // drive TPDO1 / wrist TPDO of the wrong length
  uint32_t unknown_cob_id = 0;
  uint32_t bad_dlc = 0;              // heartbeat / EMCY / SDO frames of the wrong length
  uint32_t emcy_received = 0;
  uint32_t tx_failed = 0;
  uint32_t telemetry_sent = 0;
  uint32_t fault_resets = 0;
  uint32_t fault_resets_refused = 0;  // e-stop still active
  uint32_t unexpected_bootups = 0;
};

// What the master knows of one node.
using NodeView = canopen::RemoteNode;

// What the master keeps across its own resets: a RAM block the reset does not clear (a
// .noinit section on target; the harness's object in simulation), valid when magic and
// checksum match.  Holds the faults latched at the reset (restored latched: a watchdog reset
// in Fault comes back in Fault), the boot count and the last EMCYs received (0x2230).  A
// power-on reset, or a block that fails its check, starts it afresh.
struct MasterRetained {  // trivial: no constructor runs at start-up (a .noinit section)
  static constexpr uint32_t kMagic = 0x45524D31u;  // "ERM1"
  static constexpr int kEmcyHistory = 8;
  uint32_t magic;
  uint32_t boots;
  uint32_t active[4];  // fw::FaultLatch::ActiveMask, 32-bit halves
  uint32_t first_fault;
  uint32_t emcy_count;
  uint32_t emcy[kEmcyHistory];  // node << 24 | fault << 16 | code, newest first
  uint32_t checksum;
};
// The check word of a block (over every field but checksum).
uint32_t MasterRetainedChecksum(const MasterRetained& r);

// The master's own SDO server (0x600 + id) answers reads of its object dictionary
// (canopen::kMasterOd, eds/master.eds): 0x2200 is the last host command received, 0x2210 /
// 0x2211 the telemetry as it would be sent now, 0x1006 / 0x1016 / 0x1017 / 0x1800-1 sub 2 the
// configured values.  Writes are refused with 0x08000022: the configuration is the
// ErmMasterConfig given at construction.
class ErmMasterNode : private canopen::OdHooks, private canopen::BringupHooks {
 public:
  // estop may be nullptr (no input wired).
  ErmMasterNode(const ErmMasterConfig& config, hal::CanPort* can, const hal::DigitalInput* estop);

  // Power-on: controller Init (workspace sweep), objects to defaults, boot-up frame, SYNC and
  // heartbeat production start, kWaitBoot.  False (kConfigInvalid latched, kFault) if the
  // configuration is invalid.
  // `reason` is the board's reset cause (0x2020): on kPowerOn the retained block starts afresh.
  bool Boot(uint64_t now_us, fw::ResetReason reason = fw::ResetReason::kPowerOn);
  // The block kept across resets (nullptr: none; call before Boot).
  void AttachRetained(MasterRetained* r) { retained_ = r; }
  // Drains up to kMaxFramesPerPoll frames (HandleFrame each).
  void PollCan(uint64_t now_us);
  // Timeouts, heartbeat, and when a SYNC is due: the period's work, the RPDOs, the SYNC, and
  // every telemetry_divider-th period the telemetry.
  void Tick(uint64_t now_us);
  // The step on which a SYNC falls due runs the control period on what was received before
  // it; frames that arrived meanwhile wait one tick in the receive queue.  The control
  // period's work then never includes the reception of a burst of frames, which bounds it
  // (the 6,000-instruction period budget, tools/bench); the drives' TPDOs, sent on the SYNC, arrive in the ticks after it anyway.
  void Step(uint64_t now_us) {
    if (!sync_.Due(now_us)) PollCan(now_us);
    Tick(now_us);
  }
  void HandleFrame(const hal::CanFrame& f, uint64_t now_us);

  // The host command path without a bus (a harness may use it instead of sending 0x201):
  // queued for the next period exactly as a decoded frame.
  void SubmitHostCommand(const HostCommand& c);

  MasterState state() const { return state_; }
  const fw::FaultLatch& faults() const { return faults_; }
  const erm::ErmController& controller() const { return controller_; }
  const MasterCounters& counters() const { return counters_; }
  const NodeView& drive(int i) const { return nodes_[i < 0 || i >= kDriveCount ? 0 : i]; }
  const NodeView& wrist() const { return nodes_[kDriveCount]; }
  const ErmMasterConfig& config() const { return config_; }
  // Latest measurements the controller was (or will be) given: d1 mm, theta rad.
  const erm::ArmJoints<float>& measured_joints() const { return measured_; }
  float theta4_rad() const { return theta4_rad_; }
  float theta5_rad() const { return theta5_rad_; }
  // Last controller output (setpoints sent in kRun).
  const erm::ErmOutputs& last_outputs() const { return outputs_; }
  // Telemetry as it would be sent now.
  TelemetryPose PoseTelemetry() const;
  TelemetryStatus StatusTelemetry() const;
  uint8_t last_host_seq() const { return last_seq_; }
  erm::Refusal last_host_result() const { return last_result_; }
  erm::Refusal last_rejection() const { return last_rejection_; }

 private:
  static constexpr int kNodes = kDriveCount + 1;  // drives, then the wrist
  static_assert(8 + kMaxExtraSdo <= canopen::NetworkBringup::kMaxConfigWrites, "a drive's writes fit");

  uint32_t BeforeWrite(const canopen::OdEntry& e, uint32_t raw) override;
  void AfterWrite(const canopen::OdEntry& e) override;
  void BeforeRead(const canopen::OdEntry& e) override;
  void MirrorTelemetry();
  void MirrorTelemetry(const TelemetryPose& p, const TelemetryStatus& t);
  int NodeIndex(uint8_t node_id) const;
  int ConfigWrites(int node, SdoWrite* out) const override;
  void EnterState(MasterState s, uint64_t now_us);
  void Latch(fw::Fault f);
  void Send(const hal::CanFrame& f) override;
  void OnHeartbeat(const hal::CanFrame& f, uint64_t now_us);
  void OnHostFrame(const hal::CanFrame& f);
  void QueueHost(const HostCommand& c);
  void RejectHost(uint8_t seq, erm::Refusal reason);
  // Why a command that needs the drives running is refused now: kFaultLatched or kNotRunning.
  erm::Refusal NotRunningReason() const;
  // Whatever latched (an SDO abort just received, a drive fault found in this period): hold
  // the drives where they are and enter kFault.
  void EnterFaultIfLatched(uint64_t now_us);
  void AcceptHost(uint8_t seq);
  void Period(uint64_t now_us);
  void HandleMasterCommands(uint64_t now_us);
  void RunController();
  void SendDriveRpdos();
  void SendTelemetry();
  void FreezeHold();
  int32_t HoldTarget(int i);
  void UpdateMeasurements();
  bool EstopOpen() const;
  void CheckDriveStates();
  void SaveRetained();
  // Boot's use of the retained block: validate (or start afresh), count the boot, restore.
  void RestoreRetained(fw::ResetReason reason);
  void RecordEmcy(uint8_t node, const canopen::Emcy& e);

  ErmMasterConfig config_;
  hal::CanPort* can_;
  const hal::DigitalInput* estop_;
  fw::FaultLatch faults_;
  MasterCounters counters_;
  erm::ErmController controller_;
  canopen::SyncProducer sync_;
  canopen::HeartbeatProducer hb_producer_;
  canopen::HeartbeatConsumer hb_consumers_[kNodes];
  canopen::MasterObjects od_{};
  canopen::SdoServer sdo_;

  MasterState state_ = MasterState::kOff;
  uint64_t state_since_us_ = 0;
  uint64_t now_us_ = 0;
  NodeView nodes_[kNodes];
  uint32_t period_count_ = 0;

  HostCommandQueue<kHostQueueDepth> pending_;
  erm::ErmCommand commands_[kMotionCommandsPerPeriod];
  uint8_t command_seq_[kMotionCommandsPerPeriod] = {};
  uint8_t command_count_ = 0;
  uint8_t last_seq_ = 0;
  erm::Refusal last_result_ = erm::Refusal::kNone;
  erm::Refusal last_rejection_ = erm::Refusal::kNone;
  uint16_t rejections_wire_ = 0;

  erm::ArmJoints<float> measured_;
  float theta4_rad_ = 0.0F;
  float theta5_rad_ = 0.0F;
  erm::ErmOutputs outputs_;
  int32_t hold_wire_[kDriveCount] = {0, 0, 0};
  bool hold_valid_[kDriveCount] = {false, false, false};  // hold_wire_ came from a TPDO
  MasterRetained* retained_ = nullptr;
  uint64_t saved_mask_[2] = {0, 0};  // the latch as last saved to retained_
  bool retained_dirty_ = false;      // EMCY history changed since the last save
  // Wait boot, SDO configuration, NMT start, CiA 402 enable (and the per-drive reset grant).
  canopen::NetworkBringup bringup_;
};

// Scheduler glue (as canopen::DriveNodeTask): a fw::TaskSpec whose context is an ErmMasterTask
// runs node->Step(now) with now read from clock, the one place the clock is read.  Period: one
// base tick of 100 us.  Budget: the SYNC step measured 5,661 instructions at most on the
// emulated Cortex-M4F (bench erm_master_period, with host bursts), a step between SYNCs that
// reads a burst of host frames 2,261 (erm_master_idle); 12,000 cycles (71 us at 168 MHz)
// leaves room for wait states and the CAN driver.
constexpr uint32_t kErmMasterStepBudgetCycles = 12000;
struct ErmMasterTask {
  ErmMasterNode* node;
  const hal::Clock* clock;
  static void Run(void* context) {
    auto* t = static_cast<ErmMasterTask*>(context);
    t->node->Step(t->clock->NowMicros());
  }
};

}  // namespace erm_master
