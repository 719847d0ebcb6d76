#include "firmware/core/fault.hpp"

namespace fw {

const char* FaultName(Fault f) {
  switch (f) {
    case Fault::kNone: return "none";
    case Fault::kTaskOverrun: return "task_overrun";
    case Fault::kSchedulerTickMissed: return "scheduler_tick_missed";
    case Fault::kWatchdogNotKicked: return "watchdog_not_kicked";
    case Fault::kEmergencyStop: return "emergency_stop";
    case Fault::kConfigInvalid: return "config_invalid";
    case Fault::kSetpointNotFinite: return "setpoint_not_finite";
    case Fault::kSetpointOutOfRange: return "setpoint_out_of_range";
    case Fault::kEncoderJump: return "encoder_jump";
    case Fault::kEncoderSignal: return "encoder_signal";
    case Fault::kPwmDriverFault: return "pwm_driver_fault";
    case Fault::kFollowingError: return "following_error";
    case Fault::kCommandTimeout: return "command_timeout";
    case Fault::kMasterHeartbeatLost: return "master_heartbeat_lost";
    case Fault::kJointLimitExceeded: return "joint_limit_exceeded";
    case Fault::kMeasurementNotFinite: return "measurement_not_finite";
    case Fault::kCanBusOff: return "can_bus_off";
    case Fault::kCanRxOverrun: return "can_rx_overrun";
    case Fault::kPdoLength: return "pdo_length";
    case Fault::kDriveHeartbeatLost: return "drive_heartbeat_lost";
    case Fault::kDriveFault: return "drive_fault";
    case Fault::kBootTimeout: return "boot_timeout";
    case Fault::kSdoConfigFailed: return "sdo_config_failed";
    case Fault::kCanTxFull: return "can_tx_full";
    case Fault::kDriveStateUnexpected: return "drive_state_unexpected";
    case Fault::kTrackingErrorAlpha: return "tracking_error_alpha";
    case Fault::kTrackingErrorBeta: return "tracking_error_beta";
    case Fault::kTrackingErrorRho: return "tracking_error_rho";
    case Fault::kInsertionLimit: return "insertion_limit";
    case Fault::kRhoEstimateOutOfRange: return "rho_estimate_out_of_range";
    case Fault::kRhoCovarianceBlowUp: return "rho_covariance_blow_up";
    case Fault::kIkUnreachable: return "ik_unreachable";
    case Fault::kActuatorSaturation: return "actuator_saturation";
    case Fault::kPa10WrenchInvalid: return "pa10_wrench_invalid";
    case Fault::kPa10WrenchSaturated: return "pa10_wrench_saturated";
    case Fault::kPa10PoseUnreachable: return "pa10_pose_unreachable";
    case Fault::kPa10VelocityClamped: return "pa10_velocity_clamped";
    case Fault::kPa10JointLimit: return "pa10_joint_limit";
    case Fault::kGiruCommandInvalid: return "giru_command_invalid";
    case Fault::kGiruOutsideWorkspace: return "giru_outside_workspace";
    case Fault::kGiruJointLimit: return "giru_joint_limit";
    case Fault::kGiruTorqueSaturated: return "giru_torque_saturated";
  }
  return "unknown";
}

void FaultLatch::Raise(Fault f) {
  const auto n = static_cast<uint8_t>(f);
  if (n == 0 || n > kMaxFaultNumber) return;
  if (!Any()) first_ = f;
  active_[n >> 6] |= uint64_t{1} << (n & 63u);
  if (counts_[n] != 0xFFFF) ++counts_[n];
}

bool FaultLatch::Active(Fault f) const {
  const auto n = static_cast<uint8_t>(f);
  if (n == 0 || n > kMaxFaultNumber) return false;
  return (active_[n >> 6] >> (n & 63u)) & 1u;
}

uint16_t FaultLatch::Count(Fault f) const {
  const auto n = static_cast<uint8_t>(f);
  return n > kMaxFaultNumber ? 0 : counts_[n];
}

int FaultLatch::Reset() {
  int n = __builtin_popcountll(active_[0]) + __builtin_popcountll(active_[1]);
  active_[0] = active_[1] = 0;
  first_ = Fault::kNone;
  return n;
}

}  // namespace fw
