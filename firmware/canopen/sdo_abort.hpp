#pragma once
#include <cstdint>

namespace canopen {

// SDO abort codes (CiA 301 Table 22).
namespace sdo_abort {
constexpr uint32_t kToggleBit = 0x05030000;
constexpr uint32_t kTimeout = 0x05040000;
constexpr uint32_t kCommandSpecifier = 0x05040001;  // client/server command specifier invalid
constexpr uint32_t kUnsupportedAccess = 0x06010000;
constexpr uint32_t kWriteOnly = 0x06010001;          // attempt to read a write-only object
constexpr uint32_t kReadOnly = 0x06010002;           // attempt to write a read-only object
constexpr uint32_t kNoObject = 0x06020000;           // object does not exist
constexpr uint32_t kNotMappable = 0x06040041;
constexpr uint32_t kLengthMismatch = 0x06070010;     // data type length does not match
constexpr uint32_t kLengthTooHigh = 0x06070012;
constexpr uint32_t kLengthTooLow = 0x06070013;
constexpr uint32_t kNoSubIndex = 0x06090011;         // sub-index does not exist
constexpr uint32_t kValueRange = 0x06090030;         // value range of parameter exceeded
constexpr uint32_t kValueTooHigh = 0x06090031;
constexpr uint32_t kValueTooLow = 0x06090032;
constexpr uint32_t kMaxLessThanMin = 0x06090036;
constexpr uint32_t kGeneral = 0x08000000;
constexpr uint32_t kCannotStore = 0x08000020;
constexpr uint32_t kDeviceState = 0x08000022;        // not in the present device state
}  // namespace sdo_abort

}  // namespace canopen
