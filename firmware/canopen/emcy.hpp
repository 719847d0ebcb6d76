#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"
#include "firmware/core/fault.hpp"

namespace canopen {

// Emergency error codes used by our nodes (CiA 301 Table 21, CiA 402 Annex).
namespace emcy {
constexpr uint16_t kNoError = 0x0000;            // "error reset": all errors cleared
constexpr uint16_t kGeneric = 0x1000;
constexpr uint16_t kPowerSection = 0x5400;      // gate driver fault output (CiA 402)
constexpr uint16_t kSoftwareInternal = 0x6100;  // task overrun, scheduler
constexpr uint16_t kIncrementalSensor = 0x7305; // encoder signal / count jump (CiA 402)
constexpr uint16_t kCanOverrun = 0x8110;
constexpr uint16_t kHeartbeatError = 0x8130;    // life guard / heartbeat consumer event
constexpr uint16_t kRecoveredBusOff = 0x8140;
constexpr uint16_t kPdoLength = 0x8210;         // PDO not processed due to length error
constexpr uint16_t kSyncLength = 0x8240;        // unexpected SYNC data length
constexpr uint16_t kRpdoTimeout = 0x8250;       // command watchdog
constexpr uint16_t kFollowingError = 0x8611;    // CiA 402 positioning controller
constexpr uint16_t kReferenceLimit = 0x8612;    // CiA 402: position outside the limits
constexpr uint16_t kDeviceSpecific = 0xFF00;
}  // namespace emcy

// Error register (object 0x1001) bits (CiA 301 Table 47).
namespace error_register {
constexpr uint8_t kGeneric = 0x01;
constexpr uint8_t kCurrent = 0x02;
constexpr uint8_t kVoltage = 0x04;
constexpr uint8_t kTemperature = 0x08;
constexpr uint8_t kCommunication = 0x10;
constexpr uint8_t kDeviceProfile = 0x20;
constexpr uint8_t kManufacturer = 0x80;
}  // namespace error_register

// EMCY frame, COB-ID 0x080+node, always 8 bytes:
//   byte 0..1  error code (little-endian)
//   byte 2     error register (0x1001)
//   byte 3     manufacturer: our fw::Fault number (0 with the error-reset EMCY)
//   byte 4..7  manufacturer: 0 (reserved)
struct Emcy {
  uint8_t node_id = 0;
  uint16_t code = 0;
  uint8_t error_register = 0;
  uint8_t fault_number = 0;
};

hal::CanFrame EncodeEmcy(const Emcy& e);

enum class EmcyDecode : uint8_t { kOk = 0, kNotEmcy, kBadDlc };
EmcyDecode DecodeEmcy(const hal::CanFrame& f, Emcy* out);

// The CiA error code a fault is reported with.
uint16_t EmcyCodeFor(fw::Fault f);
// The error-register bit(s) a fault sets (kGeneric is always set by any fault).
uint8_t ErrorRegisterBitsFor(fw::Fault f);
// Error register for every active fault of a latch.
uint8_t ErrorRegisterFor(const fw::FaultLatch& faults);

}  // namespace canopen
