#pragma once
// Why a command was refused: the controller's and the master's answer to one command, apart
// from fw::Fault, which is what the firmware latches (and must be reset before anything
// moves).  A refusal latches nothing and stops nothing: the command is counted per reason
// (ErmRejections) and dropped, and the next valid command is followed.  The numbers are on the
// wire (master TPDO2 b4 "last refusal", b6 "last result", 0x2211 sub 4 / 6) and never change
// meaning; a new reason takes the next free number, a retired one is never reused.
#include <cstdint>

namespace erm {

enum class Refusal : uint8_t {
  kNone = 0,                // accepted (no refusal)
  kNotFinite = 1,           // a NaN or infinite target or deflection
  kOutOfRange = 2,          // outside the task range (alpha, beta, rho limits; |deflection| > 1)
  kInsertionLimit = 3,      // deeper than the insertion limit allows (estimate + margin); the
                            // master's latched fw::Fault::kInsertionLimit is another thing: the
                            // measured depth past the limit
  kIkUnreachable = 4,       // the target or the move's midpoint has no arm solution
  kUnknownWord = 5,         // a voice word (or host voice code) the interpreter does not know
  kPresetInvalid = 6,       // preset slot out of range, or recalled while empty
  kDeadmanTimeout = 7,      // the joystick stream stopped for joystick_timeout_s: as if the
                            // dead-man were released (the motion stops where it is)
  kNotRunning = 8,          // master: the drives are not enabled (not in Run; enable or
                            // disable in a state where it means nothing)
  kMalformedCommand = 9,    // master: malformed host command (DLC, RTR, type, dead-man byte)
  kQueueFull = 10,          // master: the host command queue is full
  kEstopOpen = 11,          // master: fault reset while the e-stop chain is open
  kFaultLatched = 12,       // a fault is latched (the fault itself: TPDO2 b0 first fault)
  kNotConfigured = 13,      // controller: its configuration failed Init (and the latch was reset)
};

// One past the highest number: ErmRejections' per-reason table has this many entries.
constexpr uint8_t kRefusalCount = 14;

// Short stable name for telemetry decoding and logs ("out_of_range"); "none" for kNone,
// "unknown" for a number no reason has.
constexpr const char* RefusalName(Refusal r) {
  switch (r) {
    case Refusal::kNone: return "none";
    case Refusal::kNotFinite: return "not_finite";
    case Refusal::kOutOfRange: return "out_of_range";
    case Refusal::kInsertionLimit: return "insertion_limit";
    case Refusal::kIkUnreachable: return "ik_unreachable";
    case Refusal::kUnknownWord: return "unknown_word";
    case Refusal::kPresetInvalid: return "preset_invalid";
    case Refusal::kDeadmanTimeout: return "deadman_timeout";
    case Refusal::kNotRunning: return "not_running";
    case Refusal::kMalformedCommand: return "malformed_command";
    case Refusal::kQueueFull: return "queue_full";
    case Refusal::kEstopOpen: return "estop_open";
    case Refusal::kFaultLatched: return "fault_latched";
    case Refusal::kNotConfigured: return "not_configured";
  }
  return "unknown";
}

// The name of a telemetry byte (any value, a number no reason has included).
constexpr const char* RefusalName(uint8_t wire) { return RefusalName(static_cast<Refusal>(wire)); }

// The name of a command's result (TPDO2 b6): "accepted" for kNone, else the refusal's name.
constexpr const char* ResultName(uint8_t wire) { return wire == 0 ? "accepted" : RefusalName(wire); }

}  // namespace erm
