#pragma once
// Host <-> ERM master protocol: the command message a host (HMI, voice recogniser, joystick
// box, ermctl) sends to the master, and the telemetry PDOs the master sends back.  Plain
// CANopen PDOs of the master node (default node id 1), all 8 bytes, little-endian.  The same
// layout is in firmware/canopen/eds/master.eds (objects 0x2200, 0x2210, 0x2211).
//
// Host command: RPDO1 of the master, COB-ID 0x200 + master id (0x201), DLC 8, event-driven.
//   byte 0  type (HostCommandType)
//   byte 1  sequence number 0..255, chosen by the host; echoed in TPDO2 byte 5 once handled
//   byte 2..7  payload by type (unused bytes: send 0; they are ignored):
//     1 voice        b2 voice word code = erm::VoiceWord (1 up, 2 down, 3 left, 4 right,
//                    5 in, 6 out).  Text is parsed on the host (erm::ParseVoiceWord: English or
//                    Spanish); the master refuses code 0 and codes > 6 (unknown_word).
//     2 joystick     b2 alpha, b3 beta, b4 rho: INTEGER8 deflections, full scale +-127 (+1 =
//                    left / up / in, as erm::ErmCommand); -128 decodes as beyond full scale
//                    and the controller refuses it (out_of_range).  b5 dead-man: 0
//                    released, 1 held, anything else refused (malformed_command).  A held
//                    dead-man must be repeated faster than the controller's joystick timeout
//                    (150 ms) or motion stops: hosts repeat it every kJoystickRepeatUs (50 ms).
//                    The joystick stop is this frame with the dead-man released and zero
//                    deflections (HostCommand::JoystickStop).
//     3 target       b2..3 alpha, b4..5 beta: INTEGER16 in 0.01 deg; b6..7 rho: UNSIGNED16 in
//                    0.01 mm.  alpha/beta 0x8000 and rho 0xFFFF mean "not a number": decoded as
//                    NaN, refused by the controller (not_finite).  Out-of-range values
//                    are refused by the controller with its reason (out_of_range,
//                    insertion_limit, ik_unreachable).
//     4 preset save  b2 slot 0..9 (erm::kPresetSlots); the controller refuses others
//                    (preset_invalid, also a recall of an empty slot).
//     5 preset recall b2 slot.
//     6 stop         freeze the desired trajectory where it is.
//     7 fault reset  clear the master's latched faults, reset faulted drives (controlword bit
//                    7 edge) and re-enable them; refused while the e-stop input is active
//                    (estop_open).
//     8 enable       re-enable the drives after a disable (controlword sequence again).
//     9 disable      drives to Ready to switch on (controlword 0x06): power stage off, brakes
//                    on; the controller is re-initialised at the next enable.
// A frame with DLC != 8 or RTR, or an unknown type, is counted and dropped (malformed_command);
// it is not acknowledged (its sequence number cannot be trusted).  Motion commands while the
// drives are not enabled, and enable / disable where they mean nothing, are refused
// (not_running); a command beyond the master's queue is refused (queue_full); every command
// while a fault is latched is refused (fault_latched: the fault itself is in TPDO2 b0).
//
// Telemetry (master -> host), sent every `telemetry_divider`-th SYNC (default every 10th: 50 Hz
// at a 500 Hz SYNC), TPDO1 right after TPDO2 in the same period:
//   TPDO1 0x180 + id (0x181), DLC 8:
//     b0..1 alpha, b2..3 beta: INTEGER16, 0.01 deg, measured (ERM eq. 14), saturated
//     b4..5 rho estimate: UNSIGNED16, 0.01 mm (RLS estimate of the outer distance), saturated
//     b6 bits 0..6 controller mode (erm::ErmMode: 0 uninitialised, 1 hold, 2 profile,
//        3 joystick, 4 faulted, 5 acquire = holding while the depth is acquired); bit 7 set
//        while an acquisition wiggle runs (also during a move commanded meanwhile)
//     b7 master state (MasterState in erm_master.hpp: 1 wait boot, 2 configure, 3 start,
//        4 enable, 5 run, 6 fault, 7 disabled)
//   TPDO2 0x280 + id (0x281), DLC 8:
//     b0 first latched fault (fw::Fault number, 0 = none)
//     b1 number of active (latched) faults
//     b2..3 refused host commands, UNSIGNED16, wrapping (decode errors + master refusals +
//        controller refusals)
//     b4 reason of the last refusal (erm::Refusal number, erm_refusal.hpp; 0 = none yet)
//     b5 sequence number of the last host command handled (accepted or refused)
//     b6 result of that command (0 = accepted, else its erm::Refusal number)
//   Refusal numbers and their names (erm::RefusalName, as ermctl and the frame decoder print
//   them): 1 not_finite, 2 out_of_range, 3 insertion_limit (deeper than the estimate's
//   margin allows; not the latched fault of that name in b0), 4 ik_unreachable,
//   5 unknown_word, 6 preset_invalid, 7 deadman_timeout, 8 not_running,
//   9 malformed_command, 10 queue_full, 11 estop_open, 12 fault_latched, 13 not_configured.
//     b7 bad host frames (wrong DLC / RTR / unknown type), UNSIGNED8, wrapping
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/erm/erm_commands.hpp"
#include "firmware/erm/erm_refusal.hpp"
#include "firmware/canopen/od_index.hpp"
#include "hal/can_port.hpp"

namespace erm_master {

constexpr uint8_t kDefaultMasterId = 1;
constexpr uint16_t kHostCommandCobBase = canopen::kCobRpdo1Base;      // + master id: the master's RPDO1
constexpr uint16_t kTelemetryPoseCobBase = canopen::kCobTpdo1Base;    // + master id: TPDO1
constexpr uint16_t kTelemetryStatusCobBase = canopen::kCobTpdo2Base;  // + master id: TPDO2
constexpr uint8_t kHostFrameLength = 8;

// A held dead-man is repeated at this period, and no faster: a third of the controller's
// joystick timeout (erm::ErmControllerConfig::joystick_timeout_s, 150 ms), so one lost frame
// does not stop the motion; faster would only load the bus and the master's host queue
// (kHostQueueDepth), whose motion commands are taken one per SYNC period.
constexpr uint32_t kJoystickRepeatUs = 50000;

constexpr int16_t kCdegNotANumber = INT16_MIN;  // 0x8000
constexpr uint16_t kCmmNotANumber = 0xFFFF;

enum class HostCommandType : uint8_t {
  kNone = 0,  // never valid on the wire
  kVoice = 1,
  kJoystick = 2,
  kTarget = 3,
  kPresetSave = 4,
  kPresetRecall = 5,
  kStop = 6,
  kFaultReset = 7,
  kEnable = 8,
  kDisable = 9,
};
constexpr uint8_t kHostCommandTypeMax = 9;

// The one definition of what a command is (every type is classified here; the switches list
// each type, so a new one must be placed):
//   IsMotionCommand  it goes to the ERM controller (ToErmCommand converts exactly these); the
//                    others (fault reset, enable, disable) act on the master itself.
//   StartsMove       it asks the robot to go somewhere (voice word, joystick, target, preset
//                    recall): where a scenario's move metrics start.  Stop and preset save are
//                    motion commands that start no move.
constexpr bool IsMotionCommand(HostCommandType t) {
  switch (t) {
    case HostCommandType::kFaultReset:
    case HostCommandType::kEnable:
    case HostCommandType::kDisable: return false;
    case HostCommandType::kNone:  // refused by ToErmCommand, as a motion command
    case HostCommandType::kVoice:
    case HostCommandType::kJoystick:
    case HostCommandType::kTarget:
    case HostCommandType::kPresetSave:
    case HostCommandType::kPresetRecall:
    case HostCommandType::kStop: return true;
  }
  return true;
}
constexpr bool StartsMove(HostCommandType t) {
  switch (t) {
    case HostCommandType::kVoice:
    case HostCommandType::kJoystick:
    case HostCommandType::kTarget:
    case HostCommandType::kPresetRecall: return true;
    case HostCommandType::kNone:
    case HostCommandType::kPresetSave:
    case HostCommandType::kStop:
    case HostCommandType::kFaultReset:
    case HostCommandType::kEnable:
    case HostCommandType::kDisable: return false;
  }
  return false;
}

// One decoded host command, in wire units.
struct HostCommand {
  HostCommandType type = HostCommandType::kNone;
  uint8_t seq = 0;
  uint8_t voice_code = 0;            // kVoice: erm::VoiceWord value
  int8_t joy_alpha = 0;              // kJoystick: -127..127 full scale
  int8_t joy_beta = 0;
  int8_t joy_rho = 0;
  uint8_t deadman = 0;               // 0 released, 1 held
  int16_t alpha_cdeg = 0;            // kTarget: 0.01 deg
  int16_t beta_cdeg = 0;
  uint16_t rho_cmm = 0;              // 0.01 mm
  uint8_t slot = 0;                  // kPresetSave / kPresetRecall

  static HostCommand Voice(uint8_t seq, erm::VoiceWord w);
  static HostCommand Joystick(uint8_t seq, int8_t alpha, int8_t beta, int8_t rho, bool deadman_held);
  // Deflections as fractions of full scale, encoded by UnitToJoy.
  static HostCommand JoystickUnit(uint8_t seq, float alpha, float beta, float rho, bool deadman_held);
  // The joystick stop: dead-man released, no deflection.
  static HostCommand JoystickStop(uint8_t seq);
  // Degrees and mm, converted with rounding and saturation (NaN -> the not-a-number code).
  static HostCommand Target(uint8_t seq, float alpha_deg, float beta_deg, float rho_mm);
  static HostCommand PresetSave(uint8_t seq, uint8_t slot);
  static HostCommand PresetRecall(uint8_t seq, uint8_t slot);
  static HostCommand Simple(uint8_t seq, HostCommandType type);  // stop, reset, enable, disable
};

enum class HostDecode : uint8_t {
  kOk = 0,
  kNotHostCommand,  // another COB-ID: not for this decoder (not counted)
  kBadLength,       // DLC != 8 or RTR
  kUnknownType,     // type 0 or > kHostCommandTypeMax
};

HostDecode DecodeHostCommand(const hal::CanFrame& f, uint8_t master_id, HostCommand* out);
hal::CanFrame EncodeHostCommand(uint8_t master_id, const HostCommand& c);

// The controller command a host command stands for (voice, joystick, target, presets, stop).
// Returns kNone and fills *out, or the refusal reason: kUnknownWord (voice code 0 or > 6),
// kMalformedCommand (dead-man byte not 0/1; a master-level type such as fault reset, which
// has no controller command).  Values the controller must judge (NaN, ranges) pass through.
erm::Refusal ToErmCommand(const HostCommand& c, erm::ErmCommand* out);

// Unit conversions (saturating; NaN -> the not-a-number code).
int16_t DegToCdeg(float deg);
float CdegToDeg(int16_t cdeg);    // kCdegNotANumber -> NaN
uint16_t MmToCmm(float mm);       // negative -> 0
float CmmToMm(uint16_t cmm);      // kCmmNotANumber -> NaN
float JoyToUnit(int8_t v);        // v / 127 (so -128 is beyond full scale)
// The joystick encoding, JoyToUnit's inverse on [-1, 1]: round(u * 127), saturated to
// -127..127 (never -128, which the controller refuses); NaN -> 0, no motion.
int8_t UnitToJoy(float u);

// Telemetry TPDO1 (pose and state).
constexpr uint8_t kTelemetryAcquiringBit = 0x80;  // TPDO1 b6 bit 7

struct TelemetryPose {
  int16_t alpha_cdeg = 0;
  int16_t beta_cdeg = 0;
  uint16_t rho_estimate_cmm = 0;
  uint8_t controller_mode = 0;  // erm::ErmMode, | kTelemetryAcquiringBit while acquiring
  uint8_t master_state = 0;     // erm_master::MasterState
};

// Telemetry TPDO2 (faults and command bookkeeping).
struct TelemetryStatus {
  uint8_t first_fault = 0;       // fw::Fault
  uint8_t active_faults = 0;
  uint16_t rejections = 0;
  uint8_t last_rejection = 0;    // erm::Refusal
  uint8_t last_seq = 0;
  uint8_t last_result = 0;       // erm::Refusal, 0 = accepted
  uint8_t bad_frames = 0;
};

enum class TelemetryDecode : uint8_t { kOk = 0, kNotThisPdo, kBadLength };

hal::CanFrame EncodeTelemetryPose(uint8_t master_id, const TelemetryPose& t);
TelemetryDecode DecodeTelemetryPose(const hal::CanFrame& f, uint8_t master_id, TelemetryPose* out);
hal::CanFrame EncodeTelemetryStatus(uint8_t master_id, const TelemetryStatus& t);
TelemetryDecode DecodeTelemetryStatus(const hal::CanFrame& f, uint8_t master_id, TelemetryStatus* out);

}  // namespace erm_master
