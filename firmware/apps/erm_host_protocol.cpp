#include "firmware/apps/erm_host_protocol.hpp"

#include <cmath>
#include <limits>

#include "firmware/canopen/canopen.hpp"
#include "firmware/erm/erm_robot.hpp"

namespace erm_master {

namespace {
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

int16_t GetI16(const uint8_t* p) { return static_cast<int16_t>(canopen::GetU16(p)); }
void PutU16(uint8_t* p, uint16_t v) { canopen::PutLe(p, v, 2); }
void PutI16(uint8_t* p, int16_t v) { PutU16(p, static_cast<uint16_t>(v)); }
}  // namespace

int16_t DegToCdeg(float deg) {
  if (std::isnan(deg)) return kCdegNotANumber;
  const float c = std::round(deg * 100.0F);
  // INT16_MIN is reserved for NaN: saturate one above it.
  if (c <= -32767.0F) return -32767;
  if (c >= 32767.0F) return 32767;
  return static_cast<int16_t>(c);
}

float CdegToDeg(int16_t cdeg) {
  if (cdeg == kCdegNotANumber) return kNaN;
  return static_cast<float>(cdeg) * 0.01F;
}

uint16_t MmToCmm(float mm) {
  if (std::isnan(mm)) return kCmmNotANumber;
  const float c = std::round(mm * 100.0F);
  if (c <= 0.0F) return 0;
  if (c >= 65534.0F) return 65534;
  return static_cast<uint16_t>(c);
}

float CmmToMm(uint16_t cmm) {
  if (cmm == kCmmNotANumber) return kNaN;
  return static_cast<float>(cmm) * 0.01F;
}

float JoyToUnit(int8_t v) { return static_cast<float>(v) / 127.0F; }

int8_t UnitToJoy(float u) {
  if (std::isnan(u)) return 0;
  const float q = std::round(u * 127.0F);
  if (q <= -127.0F) return -127;
  if (q >= 127.0F) return 127;
  return static_cast<int8_t>(q);
}

HostCommand HostCommand::Voice(uint8_t seq, erm::VoiceWord w) {
  HostCommand c;
  c.type = HostCommandType::kVoice;
  c.seq = seq;
  c.voice_code = static_cast<uint8_t>(w);
  return c;
}

HostCommand HostCommand::Joystick(uint8_t seq, int8_t alpha, int8_t beta, int8_t rho, bool deadman_held) {
  HostCommand c;
  c.type = HostCommandType::kJoystick;
  c.seq = seq;
  c.joy_alpha = alpha;
  c.joy_beta = beta;
  c.joy_rho = rho;
  c.deadman = deadman_held ? 1 : 0;
  return c;
}

HostCommand HostCommand::JoystickUnit(uint8_t seq, float alpha, float beta, float rho, bool deadman_held) {
  return Joystick(seq, UnitToJoy(alpha), UnitToJoy(beta), UnitToJoy(rho), deadman_held);
}

HostCommand HostCommand::JoystickStop(uint8_t seq) { return Joystick(seq, 0, 0, 0, false); }

HostCommand HostCommand::Target(uint8_t seq, float alpha_deg, float beta_deg, float rho_mm) {
  HostCommand c;
  c.type = HostCommandType::kTarget;
  c.seq = seq;
  c.alpha_cdeg = DegToCdeg(alpha_deg);
  c.beta_cdeg = DegToCdeg(beta_deg);
  c.rho_cmm = MmToCmm(rho_mm);
  return c;
}

HostCommand HostCommand::PresetSave(uint8_t seq, uint8_t slot) {
  HostCommand c;
  c.type = HostCommandType::kPresetSave;
  c.seq = seq;
  c.slot = slot;
  return c;
}

HostCommand HostCommand::PresetRecall(uint8_t seq, uint8_t slot) {
  HostCommand c = PresetSave(seq, slot);
  c.type = HostCommandType::kPresetRecall;
  return c;
}

HostCommand HostCommand::Simple(uint8_t seq, HostCommandType type) {
  HostCommand c;
  c.type = type;
  c.seq = seq;
  return c;
}

HostDecode DecodeHostCommand(const hal::CanFrame& f, uint8_t master_id, HostCommand* out) {
  if (f.id != kHostCommandCobBase + master_id) return HostDecode::kNotHostCommand;
  if (f.rtr || f.dlc != kHostFrameLength) return HostDecode::kBadLength;
  const uint8_t* d = f.data;
  if (d[0] == 0 || d[0] > kHostCommandTypeMax) return HostDecode::kUnknownType;
  HostCommand c;
  c.type = static_cast<HostCommandType>(d[0]);
  c.seq = d[1];
  switch (c.type) {
    case HostCommandType::kVoice:
      c.voice_code = d[2];
      break;
    case HostCommandType::kJoystick:
      c.joy_alpha = static_cast<int8_t>(d[2]);
      c.joy_beta = static_cast<int8_t>(d[3]);
      c.joy_rho = static_cast<int8_t>(d[4]);
      c.deadman = d[5];
      break;
    case HostCommandType::kTarget:
      c.alpha_cdeg = GetI16(d + 2);
      c.beta_cdeg = GetI16(d + 4);
      c.rho_cmm = canopen::GetU16(d + 6);
      break;
    case HostCommandType::kPresetSave:
    case HostCommandType::kPresetRecall:
      c.slot = d[2];
      break;
    default:
      break;
  }
  *out = c;
  return HostDecode::kOk;
}

hal::CanFrame EncodeHostCommand(uint8_t master_id, const HostCommand& c) {
  hal::CanFrame f = canopen::MakeFrame(static_cast<uint16_t>(kHostCommandCobBase + master_id), kHostFrameLength);
  uint8_t* d = f.data;
  d[0] = static_cast<uint8_t>(c.type);
  d[1] = c.seq;
  switch (c.type) {
    case HostCommandType::kVoice:
      d[2] = c.voice_code;
      break;
    case HostCommandType::kJoystick:
      d[2] = static_cast<uint8_t>(c.joy_alpha);
      d[3] = static_cast<uint8_t>(c.joy_beta);
      d[4] = static_cast<uint8_t>(c.joy_rho);
      d[5] = c.deadman;
      break;
    case HostCommandType::kTarget:
      PutI16(d + 2, c.alpha_cdeg);
      PutI16(d + 4, c.beta_cdeg);
      PutU16(d + 6, c.rho_cmm);
      break;
    case HostCommandType::kPresetSave:
    case HostCommandType::kPresetRecall:
      d[2] = c.slot;
      break;
    default:
      break;
  }
  return f;
}

erm::Refusal ToErmCommand(const HostCommand& c, erm::ErmCommand* out) {
  constexpr float kDegToRad = erm::kDegToRad;
  switch (c.type) {
    case HostCommandType::kVoice: {
      if (c.voice_code == 0 || c.voice_code > static_cast<uint8_t>(erm::VoiceWord::kOut)) {
        return erm::Refusal::kUnknownWord;
      }
      // The controller takes text (its interpreter is the one place words are known).
      *out = erm::ErmCommand::Voice(erm::VoiceWordName(static_cast<erm::VoiceWord>(c.voice_code)));
      return erm::Refusal::kNone;
    }
    case HostCommandType::kJoystick:
      if (c.deadman > 1) return erm::Refusal::kMalformedCommand;
      *out = erm::ErmCommand::Joystick(JoyToUnit(c.joy_alpha), JoyToUnit(c.joy_beta), JoyToUnit(c.joy_rho),
                                       c.deadman == 1);
      return erm::Refusal::kNone;
    case HostCommandType::kTarget:
      // NaN stays NaN: the controller refuses it with Refusal::kNotFinite.
      *out = erm::ErmCommand::Absolute(CdegToDeg(c.alpha_cdeg) * kDegToRad, CdegToDeg(c.beta_cdeg) * kDegToRad,
                                       CmmToMm(c.rho_cmm));
      return erm::Refusal::kNone;
    case HostCommandType::kPresetSave:
      *out = erm::ErmCommand::PresetSave(c.slot);
      return erm::Refusal::kNone;
    case HostCommandType::kPresetRecall:
      *out = erm::ErmCommand::PresetRecall(c.slot);
      return erm::Refusal::kNone;
    case HostCommandType::kStop:
      *out = erm::ErmCommand::Stop();
      return erm::Refusal::kNone;
    case HostCommandType::kNone:
    case HostCommandType::kFaultReset:  // master-level: no controller command
    case HostCommandType::kEnable:
    case HostCommandType::kDisable:
      break;
  }
  return erm::Refusal::kMalformedCommand;
}

hal::CanFrame EncodeTelemetryPose(uint8_t master_id, const TelemetryPose& t) {
  hal::CanFrame f = canopen::MakeFrame(static_cast<uint16_t>(kTelemetryPoseCobBase + master_id), 8);
  PutI16(f.data + 0, t.alpha_cdeg);
  PutI16(f.data + 2, t.beta_cdeg);
  PutU16(f.data + 4, t.rho_estimate_cmm);
  f.data[6] = t.controller_mode;
  f.data[7] = t.master_state;
  return f;
}

TelemetryDecode DecodeTelemetryPose(const hal::CanFrame& f, uint8_t master_id, TelemetryPose* out) {
  if (f.id != kTelemetryPoseCobBase + master_id) return TelemetryDecode::kNotThisPdo;
  if (f.rtr || f.dlc != 8) return TelemetryDecode::kBadLength;
  out->alpha_cdeg = GetI16(f.data + 0);
  out->beta_cdeg = GetI16(f.data + 2);
  out->rho_estimate_cmm = canopen::GetU16(f.data + 4);
  out->controller_mode = f.data[6];
  out->master_state = f.data[7];
  return TelemetryDecode::kOk;
}

hal::CanFrame EncodeTelemetryStatus(uint8_t master_id, const TelemetryStatus& t) {
  hal::CanFrame f = canopen::MakeFrame(static_cast<uint16_t>(kTelemetryStatusCobBase + master_id), 8);
  f.data[0] = t.first_fault;
  f.data[1] = t.active_faults;
  PutU16(f.data + 2, t.rejections);
  f.data[4] = t.last_rejection;
  f.data[5] = t.last_seq;
  f.data[6] = t.last_result;
  f.data[7] = t.bad_frames;
  return f;
}

TelemetryDecode DecodeTelemetryStatus(const hal::CanFrame& f, uint8_t master_id, TelemetryStatus* out) {
  if (f.id != kTelemetryStatusCobBase + master_id) return TelemetryDecode::kNotThisPdo;
  if (f.rtr || f.dlc != 8) return TelemetryDecode::kBadLength;
  out->first_fault = f.data[0];
  out->active_faults = f.data[1];
  out->rejections = canopen::GetU16(f.data + 2);
  out->last_rejection = f.data[4];
  out->last_seq = f.data[5];
  out->last_result = f.data[6];
  out->bad_frames = f.data[7];
  return TelemetryDecode::kOk;
}

}  // namespace erm_master
