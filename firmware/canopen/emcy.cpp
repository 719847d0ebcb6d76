#include "firmware/canopen/emcy.hpp"

namespace canopen {

hal::CanFrame EncodeEmcy(const Emcy& e) {
  hal::CanFrame f = MakeFrame(static_cast<uint16_t>(kCobEmcyBase + e.node_id), 8);
  PutLe(&f.data[0], e.code, 2);
  f.data[2] = e.error_register;
  f.data[3] = e.fault_number;
  return f;
}

EmcyDecode DecodeEmcy(const hal::CanFrame& f, Emcy* out) {
  if (f.id <= kCobEmcyBase || f.id > kCobEmcyBase + kMaxNodeId) return EmcyDecode::kNotEmcy;
  if (f.rtr || f.dlc != 8) return EmcyDecode::kBadDlc;
  out->node_id = static_cast<uint8_t>(f.id - kCobEmcyBase);
  out->code = GetU16(&f.data[0]);
  out->error_register = f.data[2];
  out->fault_number = f.data[3];
  return EmcyDecode::kOk;
}

uint16_t EmcyCodeFor(fw::Fault f) {
  using fw::Fault;
  switch (f) {
    case Fault::kNone: return emcy::kNoError;
    case Fault::kTaskOverrun:
    case Fault::kSchedulerTickMissed:
    case Fault::kWatchdogNotKicked: return emcy::kSoftwareInternal;
    case Fault::kEncoderJump:
    case Fault::kEncoderSignal: return emcy::kIncrementalSensor;
    case Fault::kPwmDriverFault: return emcy::kPowerSection;
    case Fault::kFollowingError: return emcy::kFollowingError;
    case Fault::kSetpointOutOfRange:
    case Fault::kSetpointNotFinite:
    case Fault::kJointLimitExceeded: return emcy::kReferenceLimit;
    case Fault::kCommandTimeout: return emcy::kRpdoTimeout;
    case Fault::kMasterHeartbeatLost:
    case Fault::kDriveHeartbeatLost: return emcy::kHeartbeatError;
    case Fault::kCanBusOff: return emcy::kRecoveredBusOff;
    case Fault::kCanRxOverrun: return emcy::kCanOverrun;
    case Fault::kPdoLength: return emcy::kPdoLength;
    default: return emcy::kGeneric;
  }
}

uint8_t ErrorRegisterBitsFor(fw::Fault f) {
  using fw::Fault;
  switch (f) {
    case Fault::kNone: return 0;
    case Fault::kPwmDriverFault: return error_register::kGeneric | error_register::kCurrent;
    case Fault::kCommandTimeout:
    case Fault::kMasterHeartbeatLost:
    case Fault::kDriveHeartbeatLost:
    case Fault::kCanBusOff:
    case Fault::kCanRxOverrun:
    case Fault::kCanTxFull:
    case Fault::kPdoLength: return error_register::kGeneric | error_register::kCommunication;
    case Fault::kEncoderJump:
    case Fault::kEncoderSignal:
    case Fault::kFollowingError:
    case Fault::kSetpointOutOfRange:
    case Fault::kSetpointNotFinite:
    case Fault::kJointLimitExceeded: return error_register::kGeneric | error_register::kDeviceProfile;
    default: return error_register::kGeneric | error_register::kManufacturer;
  }
}

uint8_t ErrorRegisterFor(const fw::FaultLatch& faults) {
  uint8_t r = 0;
  for (int w = 0; w < 2; ++w) {
    uint64_t m = faults.ActiveMask(w);
    while (m != 0) {
      const int bit = __builtin_ctzll(m);
      m &= m - 1;
      r |= ErrorRegisterBitsFor(static_cast<fw::Fault>(w * 64 + bit));
    }
  }
  return r;
}

}  // namespace canopen
