#pragma once
#include <cstdint>

namespace fw {

// Every fault the firmware can raise, with a fixed number that appears in EMCY frames,
// telemetry and logs.  Numbers never change meaning (a retired one is never reused); new
// faults take a free number in their group.  A fault is latched; a command that is merely
// refused has a reason of its own kind (erm::Refusal), not a Fault.  Groups: 1-15 core, 16-39 joint/drive, 40-55 CAN/CANopen, 56-79 ERM master,
// 80-95 PA10, 96-111 GIRU, 112-127 reserved.
enum class Fault : uint8_t {
  kNone = 0,
  // core
  kTaskOverrun = 1,          // a periodic task exceeded its cycle budget
  kSchedulerTickMissed = 2,  // a tick arrived while the previous one was still running
  kWatchdogNotKicked = 3,
  kEmergencyStop = 4,        // e-stop input active
  kConfigInvalid = 5,        // a configuration value failed validation
  // joint / drive
  kSetpointNotFinite = 16,     // NaN or infinite setpoint
  kSetpointOutOfRange = 17,    // setpoint beyond the joint limits
  kEncoderJump = 18,           // counts moved further in one tick than physically possible
  kEncoderSignal = 19,         // encoder hardware fault input
  kPwmDriverFault = 20,        // gate driver fault input
  kFollowingError = 21,        // |setpoint - position| beyond the limit
  kCommandTimeout = 22,        // no SYNC / RPDO for too long
  kMasterHeartbeatLost = 23,
  kJointLimitExceeded = 24,    // measured position beyond the hard limit
  kMeasurementNotFinite = 25,
  // CAN / CANopen
  kCanBusOff = 40,
  kCanRxOverrun = 41,
  kPdoLength = 42,             // PDO with wrong length (EMCY 0x8210)
  kDriveHeartbeatLost = 43,    // master: a drive or the wrist node went silent
  kDriveFault = 44,            // master: a drive reports CiA 402 fault
  kBootTimeout = 45,           // master: a node did not boot up in time
  kSdoConfigFailed = 46,       // master: SDO configuration of a drive aborted or timed out
  kCanTxFull = 47,
  kDriveStateUnexpected = 48, // master: in Run a drive left Operation enabled without a fault
  // ERM master
  kTrackingErrorAlpha = 56,
  kTrackingErrorBeta = 57,
  kTrackingErrorRho = 58,
  kInsertionLimit = 59,
  kRhoEstimateOutOfRange = 60,
  kRhoCovarianceBlowUp = 61,
  // 62 retired (was kJoystickDeadman): never reused.
  kIkUnreachable = 63,
  kActuatorSaturation = 64,
  // 65..68 retired (were kErmUnknownWord, kErmPresetInvalid, kHostCommandInvalid,
  // kErmNotRunning): never reused.  They were refusals of one command, not faults; a refused
  // command's reason is an erm::Refusal (firmware/erm/erm_refusal.hpp), which latches nothing.
  // PA10
  kPa10WrenchInvalid = 80,
  kPa10WrenchSaturated = 81,
  kPa10PoseUnreachable = 82,
  kPa10VelocityClamped = 83,
  kPa10JointLimit = 84,
  // GIRU
  kGiruCommandInvalid = 96,
  kGiruOutsideWorkspace = 97,
  kGiruJointLimit = 98,
  kGiruTorqueSaturated = 99,
};

constexpr uint8_t kMaxFaultNumber = 127;

// Short stable name for logs and telemetry decoding ("task_overrun").
const char* FaultName(Fault f);

// A latch of faults.  Raise() sets a fault and counts it; a set fault stays set until
// Reset() is called explicitly (never by the passing of the condition).  Counts survive a
// reset so that how often something happened is never lost.
class FaultLatch {
 public:
  void Raise(Fault f);
  bool Active(Fault f) const;
  bool Any() const { return (active_[0] | active_[1]) != 0; }
  // Number of times f was raised since boot (saturates at 65535).
  uint16_t Count(Fault f) const;
  // The first fault raised since the last reset (kNone if none): what started the trouble.
  Fault First() const { return first_; }
  // Clears every active fault.  Returns the number of faults that were active.
  int Reset();
  // Bit i of word w set <=> fault number 64*w+i active.
  uint64_t ActiveMask(int word) const { return active_[word & 1]; }

 private:
  uint64_t active_[2] = {0, 0};
  uint16_t counts_[kMaxFaultNumber + 1] = {};
  Fault first_ = Fault::kNone;
};

}  // namespace fw
