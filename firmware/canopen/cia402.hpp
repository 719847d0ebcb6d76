#pragma once
#include <cstdint>

// CiA 402 (IEC 61800-7-201) drive state machine: controlword 0x6040 in, statusword 0x6041 out.
//
//             Start --0--> Not ready to switch on --1--> Switch on disabled <---------+
//                                                 2 |  ^ 7       ^ 9,10,12  15 |     |
//                                                   v  |         |             |     |
//   13 (any state, on a fault)              Ready to switch on   |           Fault   |
//     -> Fault reaction active --14-->          3 |  ^ 6, 8       |             ^     |
//        (PWM 0, brake) ------------------------- v  |           |             |     |
//                                             Switched on -------+      Fault reaction
//                                                4 |  ^ 5                active
//                                                  v  |
//                                           Operation enabled --11--> Quick stop active
//                                                      ^---------16------------+
//
// Commands (controlword bits 7, 3..0; 'x' = don't care):
//   Shutdown           0 x 1 1 0   -> transitions 2, 6, 8
//   Switch on          0 0 1 1 1   -> 3 (and 5 = "disable operation" from Operation enabled)
//   Enable operation   0 1 1 1 1   -> 4, 16
//   Disable voltage    0 x x 0 x   -> 7, 9, 10, 12
//   Quick stop         0 x 0 1 x   -> 7, 10, 11
//   Fault reset        rising edge of bit 7 -> 15
//
// One controlword moves the drive at most one state along the diagram, with the one exception
// CiA 402 defines: Enable operation in Ready to switch on is transitions 3 + 4 together (what
// masters that send 0x06 -> 0x0F rely on).  Any other command that is a valid CiA 402 command
// but would skip states from the present one (e.g. Enable operation in Switch on disabled) is
// refused: the state does not change and the caller counts it.
namespace canopen {

enum class Cia402State : uint8_t {
  kNotReadyToSwitchOn = 0,
  kSwitchOnDisabled = 1,
  kReadyToSwitchOn = 2,
  kSwitchedOn = 3,
  kOperationEnabled = 4,
  kQuickStopActive = 5,
  kFaultReactionActive = 6,
  kFault = 7,
};

enum class Cia402Command : uint8_t {
  kDisableVoltage = 0,
  kQuickStop,
  kShutdown,
  kSwitchOn,        // also "disable operation"
  kEnableOperation,
  kFaultReset,      // bit 7 set (a reset only on its rising edge, in Fault)
};

namespace controlword {
constexpr uint16_t kSwitchOnBit = 0x0001;
constexpr uint16_t kEnableVoltageBit = 0x0002;
constexpr uint16_t kQuickStopBit = 0x0004;   // 0 = quick stop
constexpr uint16_t kEnableOperationBit = 0x0008;
constexpr uint16_t kFaultResetBit = 0x0080;
constexpr uint16_t kHaltBit = 0x0100;
// The canonical words a master sends.
constexpr uint16_t kShutdown = 0x0006;
constexpr uint16_t kSwitchOn = 0x0007;
constexpr uint16_t kEnableOperation = 0x000F;
constexpr uint16_t kDisableVoltage = 0x0000;
constexpr uint16_t kQuickStop = 0x0002;
constexpr uint16_t kFaultReset = 0x0080;
}  // namespace controlword

namespace statusword {
constexpr uint16_t kReadyToSwitchOn = 0x0001;
constexpr uint16_t kSwitchedOn = 0x0002;
constexpr uint16_t kOperationEnabled = 0x0004;
constexpr uint16_t kFault = 0x0008;
constexpr uint16_t kVoltageEnabled = 0x0010;  // set while voltage is commanded (no DC-link sense)
constexpr uint16_t kQuickStop = 0x0020;       // 0 = quick stop active
constexpr uint16_t kSwitchOnDisabled = 0x0040;
constexpr uint16_t kWarning = 0x0080;
constexpr uint16_t kRemote = 0x0200;          // controlword is obeyed from the network
constexpr uint16_t kTargetReached = 0x0400;
constexpr uint16_t kInternalLimit = 0x0800;
constexpr uint16_t kCspFollowing = 0x1000;    // CSP: drive follows the command value
constexpr uint16_t kCspFollowingError = 0x2000;
constexpr uint16_t kEstopOpen = 0x4000;       // manufacturer-specific bit 14: e-stop chain open
// Masks that identify the state (CiA 402 Table 30).
constexpr uint16_t kStateMaskShort = 0x004F;
constexpr uint16_t kStateMaskLong = 0x006F;
}  // namespace statusword

Cia402Command DecodeControlword(uint16_t cw);

// Cia402Step::transition for Enable operation in Ready to switch on (3 then 4).
constexpr uint8_t kTransition3And4 = 34;

struct Cia402Step {
  Cia402State next;
  uint8_t transition;  // CiA 402 transition number, 0 = none (held)
  bool refused;        // a state-skipping command: state unchanged, to be counted
};

// The transition a controlword asks for in `present`.  `previous_cw` gives the fault-reset
// edge.  Automatic transitions (0, 1, 13, 14) are the caller's; in Not ready to switch on and
// Fault reaction active every controlword is held.
Cia402Step Cia402Apply(Cia402State present, uint16_t cw, uint16_t previous_cw);

// Statusword state bits (0..6) of a state.
uint16_t Cia402StateBits(Cia402State s);
// Decodes the state from a statusword (for masters and tests); kNotReadyToSwitchOn if the
// pattern is none of the eight.
Cia402State Cia402FromStatusword(uint16_t sw);

const char* Cia402StateName(Cia402State s);

// For a master: the controlword that moves a drive reported in `present` one step towards
// Operation enabled (goal_enabled) or towards Switch on disabled (otherwise), following the
// one-step rule above.  In Fault it alternates 0x0000 / 0x0080 so that bit 7 rises: pass the
// previously sent word in `previous_cw`.  In the goal state it returns the word that holds it.
uint16_t Cia402ControlwordToward(Cia402State present, bool goal_enabled, uint16_t previous_cw);

// Modes of operation (0x6060): the only one we support.
constexpr int8_t kModeCyclicSyncPosition = 8;

}  // namespace canopen
