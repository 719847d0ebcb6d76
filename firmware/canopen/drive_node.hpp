#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/cia402.hpp"
#include "firmware/canopen/drive_od.hpp"
#include "firmware/canopen/emcy.hpp"
#include "firmware/canopen/nmt.hpp"
#include "firmware/canopen/pdo.hpp"
#include "firmware/canopen/sdo_server.hpp"
#include "firmware/canopen/sync.hpp"
#include "firmware/core/fault.hpp"
#include "firmware/core/reset_reason.hpp"
#include "firmware/joint/joint_controller.hpp"
#include "firmware/joint/joint_loop.hpp"
#include "hal/can_port.hpp"
#include "hal/clock.hpp"
#include "hal/digital_io.hpp"
#include "hal/encoder.hpp"
#include "hal/pwm.hpp"

namespace canopen {

// Facts of one joint's hardware that are not on the bus (the tunable ones are objects:
// gains 0x2000, output limit 0x2001, limits 0x607D, following error window 0x6065).
struct DriveHardwareConfig {
  fw::EncoderPositionConfig encoder;
  float loop_hz = 10000.0F;          // rate at which the caller calls Tick()
  float hard_limit_margin = 0.05F;   // joint unit beyond 0x607D at which a measurement faults
  float d_cutoff_hz = 300.0F;
  float integral_limit = 0.3F;       // duty
  // Mechanical travel (joint unit): 0x607D writes must stay inside it (a safety object).
  float travel_min = -3.2F;
  float travel_max = 3.2F;
};

struct DriveNodeConfig {
  uint8_t node_id = 2;     // 1..127
  uint32_t serial = 0;     // 0x1018 sub 4
  DriveHardwareConfig hw;
};

// The joint-drive node: a CiA 402 servo drive in cyclic synchronous position mode around
// fw::JointController.
//
// Time is always the caller's: microseconds since boot from its hal::Clock (the lockstep
// clock in simulation, a timer on target).  The node never reads a clock and never blocks,
// so the same object runs
//   * in a lockstep simulation: for each simulated 100 us, for each node: node.Step(now),
//     then step the plants and deliver the bus (many nodes share one process and one bus);
//   * as a Linux process on SocketCAN: a loop that sleeps to the next 100 us boundary and
//     calls Step(clock.NowMicros());
//   * on an STM32F4: the 10 kHz timer interrupt calls Step(now) (CAN receive interrupts only
//     fill the port's queue).  Tick() and PollCan() must run in ONE context: they share the
//     node's state without locks.
//
// Per call:  PollCan  drains up to kMaxFramesPerPoll frames from the port (bounded time),
//                     answers SDOs, applies SYNC/RPDO, sends TPDO/heartbeat/EMCY;
//            Tick     one joint-loop period (encoder -> PID -> PWM), the protective checks
//                     (command watchdog, heartbeat consumer, bus-off) and the fault reaction.
//
// Protective reactions (each: fault latched, EMCY, CiA 402 Fault, PWM 0, brake engaged, in the
// same Tick in which it is detected):
//   command watchdog   no SYNC carrying a fresh RPDO for min(max(3 SYNC periods, 1 ms),
//                      0x2002 <= 10 ms) while Operation enabled / Quick stop active
//                      (fw::Fault::kCommandTimeout, EMCY 0x8250)
//   following error    |setpoint - position| > 0x6065            (kFollowingError, 0x8611)
//   encoder fault      signal fault input or count jump           (kEncoderSignal/Jump, 0x7305)
//   PWM driver fault   gate driver fault input                    (kPwmDriverFault, 0x5400)
//   master heartbeat   0x1016 timeout after a first heartbeat     (kMasterHeartbeatLost, 0x8130)
//   limits             target outside 0x607D, measured beyond it  (kSetpointOutOfRange /
//                                                                  kJointLimitExceeded, 0x8612)
//   NMT stop / pre-op / reset comm while the power stage is on: treated as a lost connection
//   (0x6007 = 1: fault), kCommandTimeout.
//   e-stop chain       the NC chain input open (hal::DigitalInput true), read at the start of
//                      every Tick in any state: stop category 0 — PWM off, bridge disabled,
//                      brake engaged in that same Tick (<= one loop period, 100 us at 10 kHz,
//                      after the chain opens), EMCY (fault byte kEmergencyStop = 4),
//                      CiA 402 Fault; statusword bit 14 shows the chain open
//                      for as long as it is open.
// Communication errors (master heartbeat lost, bus-off) then take the NMT state 0x1029/1
// says: 0 pre-operational (default, CiA 301), 1 no change, 2 stopped.
// Quick stop (0x605A): 6 holds the frozen setpoint in Quick stop active (default), 2 holds it
// 100 ms then goes to Switch on disabled (power off, brake on), 0 goes there at once.
// Faults clear only on a rising edge of controlword bit 7 in Fault (EMCY 0x0000 then), or NMT
// reset node; the fault reset is refused (counted, SDO abort 0x08000022) while the e-stop chain
// is open.
// Safety objects (kDriveSafetyObjects, drive_od.hpp): SDO writes refused with 0x08000022 while
// the power stage is on, range-checked outside it; so is an SDO write of the controlword while
// NMT operational with the power stage on (RPDO1 owns it then).  Non-latching reports: RPDO shorter than its 6 mapped bytes -> EMCY 0x8210
// (fault byte 42; longer ones are used, padding ignored), SYNC
// with DLC > 1 -> EMCY 0x8240; the frame is dropped and counted, nothing else changes.
//
// SYNC handling (NMT pre-operational or operational): the RPDO received since the previous
// SYNC (if any) is applied — controlword through the state machine, then, in Operation enabled,
// the target to JointController::SetTarget with the SYNC period (0x1006 if non-zero, else the
// measured one) so it is interpolated over the coming period — and TPDO1 is sent (operational
// only).  PDOs are processed only in NMT operational.
class DriveNode : private OdHooks {
 public:
  static constexpr int kMaxFramesPerPoll = 16;

  // estop: the e-stop chain input (true = open), or nullptr where none is wired.
  DriveNode(const DriveNodeConfig& config, hal::CanPort* can, hal::Encoder* encoder,
            hal::PwmChannel* pwm, hal::DigitalOutput* brake, const hal::DigitalInput* estop = nullptr);

  // Power-on: every object to its default, boot-up frame, NMT pre-operational, CiA 402
  // Switch on disabled (transitions 0 and 1 are immediate).  `reason` is the board's reset
  // cause, kept in 0x2020.
  void Boot(uint64_t now_us, fw::ResetReason reason = fw::ResetReason::kPowerOn);
  void PollCan(uint64_t now_us);
  void Tick(uint64_t now_us);
  void Step(uint64_t now_us) {
    PollCan(now_us);
    Tick(now_us);
  }
  // One received frame (PollCan calls this for each; tests and fuzzers may call it directly).
  void HandleFrame(const hal::CanFrame& f, uint64_t now_us);

  uint8_t node_id() const { return config_.node_id; }
  NmtState nmt_state() const { return nmt_; }
  Cia402State drive_state() const { return state_; }
  uint16_t Statusword() const;
  const fw::FaultLatch& faults() const { return faults_; }
  uint32_t counter(DriveCounter c) const { return od_.counters[c]; }
  const DriveObjects& objects() const { return od_; }
  const fw::JointController& joint() const { return joint_; }
  // Present command watchdog timeout, microseconds.
  uint32_t WatchdogTimeoutUs() const;
  // Node time at which the command watchdog trips if no command comes (UINT64_MAX while it
  // is not armed): for a host loop that sleeps between ticks.
  uint64_t WatchdogDeadlineUs() const {
    return PowerStageOn() ? last_command_us_ + WatchdogTimeoutUs() : UINT64_MAX;
  }
  // SYNC period used for interpolation, microseconds (0 = not known yet).
  uint32_t SyncPeriodUs() const;

 private:
  // OdHooks
  uint32_t BeforeWrite(const OdEntry& e, uint32_t raw) override;
  void AfterWrite(const OdEntry& e) override;
  void BeforeRead(const OdEntry& e) override;

  void ResetApplication();
  void ResetCommunication(uint64_t now_us);
  void RebuildJointConfig();
  void ApplyNmt(NmtCommand c, uint64_t now_us);
  void OnSync(const hal::CanFrame& f, uint64_t now_us);
  void OnRpdo(const hal::CanFrame& f, uint64_t now_us);
  // Returns false if the controlword was refused (counted).
  bool ApplyControlword(uint16_t cw, uint64_t now_us);
  // The chain as read at the start of the latest Tick (once per tick: the statusword and the
  // fault-reset check use this reading, at most one tick old).
  bool EstopOpen() const { return estop_open_; }
  bool PowerStageOn() const {
    return state_ == Cia402State::kOperationEnabled || state_ == Cia402State::kQuickStopActive;
  }
  void CommunicationLost();
  // 0x1029: the NMT state a communication error leads to.
  void ErrorBehaviour();
  void FaultReaction();
  void ReportNewFaults();
  // EMCY (CiA 301 7.2.7) with the inhibit time 0x1015: the first EMCY after a quiet inhibit
  // time goes out at once; later ones wait in a short queue (a report already waiting is not
  // queued twice) and Tick sends one per inhibit time.  The error register is the one at the
  // event.
  void SendEmcy(uint16_t code, uint8_t fault_number);
  void DrainEmcy();
  bool EmcyInhibitElapsed() const;
  void Send(const hal::CanFrame& f);
  void UpdateMirrors();
  void Count(DriveCounter c) { ++od_.counters[c]; }

  DriveNodeConfig config_;
  hal::CanPort* can_;
  const hal::DigitalInput* estop_;
  bool estop_open_ = false;
  fw::FaultLatch faults_;
  fw::JointControllerConfig jcfg_;
  fw::JointController joint_;
  fw::JointLoop loop_;
  DriveObjects od_{};
  SdoServer sdo_;

  NmtState nmt_ = NmtState::kInitialising;
  Cia402State state_ = Cia402State::kNotReadyToSwitchOn;
  uint16_t last_cw_ = 0;
  HeartbeatProducer hb_producer_;
  HeartbeatConsumer hb_consumer_;

  bool rpdo_pending_ = false;
  Rpdo1 pending_;
  bool have_sync_ = false;
  uint64_t last_sync_us_ = 0;
  uint32_t measured_period_us_ = 0;  // low-passed SYNC interval
  uint64_t last_command_us_ = 0;     // last SYNC that applied a fresh RPDO (watchdog feed)
  uint64_t quick_stop_since_us_ = 0; // entry into Quick stop active (0x605A = 2)
  uint64_t now_us_ = 0;

  uint64_t reported_[2] = {0, 0};  // faults already announced by EMCY
  static constexpr int kEmcyQueue = 4;
  Emcy emcy_queue_[kEmcyQueue];
  int emcy_queued_ = 0;
  bool emcy_sent_ = false;
  uint64_t last_emcy_us_ = 0;
};

// Scheduler glue: a fw::TaskSpec whose context is a DriveNodeTask runs node->Step(now) with
// now read from clock (the one place the clock is read).
struct DriveNodeTask {
  DriveNode* node;
  const hal::Clock* clock;
  static void Run(void* context) {
    auto* t = static_cast<DriveNodeTask*>(context);
    t->node->Step(t->clock->NowMicros());
  }
};

}  // namespace canopen
