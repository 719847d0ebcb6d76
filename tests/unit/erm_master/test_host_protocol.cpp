// Host protocol codecs: round trips, units, rejections.
#include <cmath>
#include <cstring>
#include <set>
#include <string>

#include "CppUTest/TestHarness.h"
#include "firmware/apps/erm_host_protocol.hpp"
#include "firmware/erm/erm_controller.hpp"
#include "firmware/erm/erm_refusal.hpp"
#include "firmware/canopen/wrist_encoder_node.hpp"
#include "firmware/core/units.hpp"

using namespace erm_master;

TEST_GROUP(HostProtocol){};

TEST(HostProtocol, EveryCommandRoundTrips) {
  const HostCommand cmds[] = {
      HostCommand::Voice(1, erm::VoiceWord::kOut),
      HostCommand::Joystick(2, -127, 5, 127, true),
      HostCommand::Target(3, -12.34F, -48.1F, 212.5F),
      HostCommand::PresetSave(4, 9),
      HostCommand::PresetRecall(5, 0),
      HostCommand::Simple(6, HostCommandType::kStop),
      HostCommand::Simple(7, HostCommandType::kFaultReset),
      HostCommand::Simple(8, HostCommandType::kEnable),
      HostCommand::Simple(9, HostCommandType::kDisable),
  };
  for (const HostCommand& c : cmds) {
    const hal::CanFrame f = EncodeHostCommand(1, c);
    LONGS_EQUAL(0x201, f.id);
    LONGS_EQUAL(8, f.dlc);
    HostCommand d;
    CHECK_TRUE(DecodeHostCommand(f, 1, &d) == HostDecode::kOk);
    CHECK_TRUE(d.type == c.type);
    LONGS_EQUAL(c.seq, d.seq);
    LONGS_EQUAL(c.voice_code, d.voice_code);
    LONGS_EQUAL(c.joy_alpha, d.joy_alpha);
    LONGS_EQUAL(c.joy_beta, d.joy_beta);
    LONGS_EQUAL(c.joy_rho, d.joy_rho);
    LONGS_EQUAL(c.deadman, d.deadman);
    LONGS_EQUAL(c.alpha_cdeg, d.alpha_cdeg);
    LONGS_EQUAL(c.beta_cdeg, d.beta_cdeg);
    LONGS_EQUAL(c.rho_cmm, d.rho_cmm);
    LONGS_EQUAL(c.slot, d.slot);
  }
}

// The byte layout documented in the header, written out by hand.
TEST(HostProtocol, WireLayoutIsTheDocumentedOne) {
  const hal::CanFrame f = EncodeHostCommand(1, HostCommand::Target(0x33, -48.1F, 1.0F, 200.0F));
  LONGS_EQUAL(3, f.data[0]);
  LONGS_EQUAL(0x33, f.data[1]);
  // -4810 = 0xED36 little-endian; 100 = 0x0064; 20000 = 0x4E20.
  LONGS_EQUAL(0x36, f.data[2]);
  LONGS_EQUAL(0xED, f.data[3]);
  LONGS_EQUAL(0x64, f.data[4]);
  LONGS_EQUAL(0x00, f.data[5]);
  LONGS_EQUAL(0x20, f.data[6]);
  LONGS_EQUAL(0x4E, f.data[7]);
  const hal::CanFrame j = EncodeHostCommand(1, HostCommand::Joystick(1, -1, 2, -3, true));
  LONGS_EQUAL(0xFF, j.data[2]);
  LONGS_EQUAL(2, j.data[3]);
  LONGS_EQUAL(0xFD, j.data[4]);
  LONGS_EQUAL(1, j.data[5]);
}

TEST(HostProtocol, BadFramesAreRefused) {
  HostCommand d;
  hal::CanFrame f = EncodeHostCommand(1, HostCommand::Voice(1, erm::VoiceWord::kUp));
  CHECK_TRUE(DecodeHostCommand(f, 2, &d) == HostDecode::kNotHostCommand);  // node 2's RPDO1
  for (uint8_t dlc = 0; dlc < 8; ++dlc) {
    hal::CanFrame g = f;
    g.dlc = dlc;
    CHECK_TRUE(DecodeHostCommand(g, 1, &d) == HostDecode::kBadLength);
  }
  hal::CanFrame r = f;
  r.rtr = true;
  CHECK_TRUE(DecodeHostCommand(r, 1, &d) == HostDecode::kBadLength);
  for (int t : {0, 10, 0x80, 0xFF}) {
    hal::CanFrame g = f;
    g.data[0] = static_cast<uint8_t>(t);
    CHECK_TRUE(DecodeHostCommand(g, 1, &d) == HostDecode::kUnknownType);
  }
}

TEST(HostProtocol, UnitsRoundAndSaturate) {
  LONGS_EQUAL(-4810, DegToCdeg(-48.1F));
  LONGS_EQUAL(32767, DegToCdeg(1000.0F));
  LONGS_EQUAL(-32767, DegToCdeg(-1000.0F));  // 0x8000 is kept for NaN
  LONGS_EQUAL(kCdegNotANumber, DegToCdeg(NAN));
  CHECK_TRUE(std::isnan(CdegToDeg(kCdegNotANumber)));
  DOUBLES_EQUAL(-48.1, CdegToDeg(-4810), 1e-5);
  LONGS_EQUAL(0, MmToCmm(-5.0F));
  LONGS_EQUAL(65534, MmToCmm(1e6F));
  LONGS_EQUAL(kCmmNotANumber, MmToCmm(NAN));
  CHECK_TRUE(std::isnan(CmmToMm(kCmmNotANumber)));
  DOUBLES_EQUAL(212.5, CmmToMm(21250), 1e-4);
  DOUBLES_EQUAL(1.0, JoyToUnit(127), 1e-7);
  CHECK_TRUE(JoyToUnit(-128) < -1.0F);
}

// The joystick encoding (UnitToJoy) against the decoder (JoyToUnit): every wire value comes back
// through the encoder, and each fraction lands on the nearest wire value.
TEST(HostProtocol, JoystickEncoderInvertsTheDecoder) {
  for (int v = -127; v <= 127; ++v) LONGS_EQUAL(v, UnitToJoy(JoyToUnit(static_cast<int8_t>(v))));
  for (int k = -1000; k <= 1000; ++k) {
    const float u = static_cast<float>(k) / 1000.0F;
    CHECK_TRUE(std::fabs(JoyToUnit(UnitToJoy(u)) - u) <= 0.5F / 127.0F + 1e-6F);
  }
  LONGS_EQUAL(127, UnitToJoy(1.5F));
  LONGS_EQUAL(-127, UnitToJoy(-1.0F));  // never -128: the controller refuses that
  LONGS_EQUAL(-127, UnitToJoy(-1e30F));
  LONGS_EQUAL(0, UnitToJoy(NAN));        // no motion
  LONGS_EQUAL(127, UnitToJoy(INFINITY));
}

// One joystick frame by hand: seq 7, alpha 0.5 -> round(63.5) = 64 = 0x40, beta -1 -> -127 =
// 0x81, rho 0.25 -> round(31.75) = 32 = 0x20, dead-man held; and the stop.
TEST(HostProtocol, JoystickFrameByHand) {
  const uint8_t want[8] = {0x02, 0x07, 0x40, 0x81, 0x20, 0x01, 0x00, 0x00};
  const hal::CanFrame f = EncodeHostCommand(1, HostCommand::JoystickUnit(7, 0.5F, -1.0F, 0.25F, true));
  LONGS_EQUAL(0x201, f.id);
  LONGS_EQUAL(8, f.dlc);
  MEMCMP_EQUAL(want, f.data, 8);
  HostCommand d;
  CHECK_TRUE(DecodeHostCommand(f, 1, &d) == HostDecode::kOk);
  erm::ErmCommand e;
  CHECK_TRUE(ToErmCommand(d, &e) == erm::Refusal::kNone);
  DOUBLES_EQUAL(64.0 / 127.0, e.joy_alpha, 1e-6);
  DOUBLES_EQUAL(-1.0, e.joy_beta, 1e-6);
  DOUBLES_EQUAL(32.0 / 127.0, e.joy_rho, 1e-6);
  CHECK_TRUE(e.deadman);
  const uint8_t stop[8] = {0x02, 0x08, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00};
  MEMCMP_EQUAL(stop, EncodeHostCommand(1, HostCommand::JoystickStop(8)).data, 8);
}

// The repeat is a third of the controller's dead-man timeout (the header's claim): one lost frame,
// a 100 ms gap, does not stop the motion.
TEST(HostProtocol, JoystickRepeatIsAThirdOfTheTimeout) {
  DOUBLES_EQUAL(erm::ErmControllerConfig{}.joystick_timeout_s / 3.0, static_cast<double>(kJoystickRepeatUs) * 1e-6, 1e-6);
}

TEST(HostProtocol, ToErmCommand) {
  erm::ErmCommand e;
  CHECK_TRUE(ToErmCommand(HostCommand::Voice(1, erm::VoiceWord::kLeft), &e) == erm::Refusal::kNone);
  CHECK_TRUE(e.type == erm::CommandType::kVoice);
  CHECK_TRUE(erm::ParseVoiceWord(e.word) == erm::VoiceWord::kLeft);
  HostCommand v = HostCommand::Voice(1, erm::VoiceWord::kUp);
  v.voice_code = 7;
  CHECK_TRUE(ToErmCommand(v, &e) == erm::Refusal::kUnknownWord);
  v.voice_code = 0;
  CHECK_TRUE(ToErmCommand(v, &e) == erm::Refusal::kUnknownWord);
  CHECK_TRUE(ToErmCommand(HostCommand::Target(1, 10.0F, -45.0F, 180.0F), &e) == erm::Refusal::kNone);
  CHECK_TRUE(e.type == erm::CommandType::kAbsolute);
  DOUBLES_EQUAL(10.0 * fw::kPi / 180.0, e.alpha_rad, 1e-6);
  DOUBLES_EQUAL(-45.0 * fw::kPi / 180.0, e.beta_rad, 1e-6);
  DOUBLES_EQUAL(180.0, e.rho_mm, 1e-4);
  CHECK_TRUE(ToErmCommand(HostCommand::Joystick(1, 127, -127, 0, true), &e) == erm::Refusal::kNone);
  DOUBLES_EQUAL(1.0, e.joy_alpha, 1e-7);
  DOUBLES_EQUAL(-1.0, e.joy_beta, 1e-7);
  CHECK_TRUE(e.deadman);
  CHECK_TRUE(ToErmCommand(HostCommand::Simple(1, HostCommandType::kFaultReset), &e) ==
             erm::Refusal::kMalformedCommand);
  CHECK_TRUE(ToErmCommand(HostCommand::Simple(1, HostCommandType::kStop), &e) == erm::Refusal::kNone);
  CHECK_TRUE(e.type == erm::CommandType::kStop);
  // IsMotionCommand is exactly the set ToErmCommand converts.
  for (const HostCommandType t : {HostCommandType::kFaultReset, HostCommandType::kEnable, HostCommandType::kDisable}) {
    CHECK_FALSE(erm_master::IsMotionCommand(t));
    CHECK_TRUE(ToErmCommand(HostCommand::Simple(1, t), &e) == erm::Refusal::kMalformedCommand);
  }
  for (const HostCommand& c : {HostCommand::Voice(1, erm::VoiceWord::kUp), HostCommand::Joystick(1, 0, 0, 0, true),
                               HostCommand::Target(1, 0.0F, -45.0F, 200.0F), HostCommand::PresetSave(1, 0),
                               HostCommand::PresetRecall(1, 0), HostCommand::Simple(1, HostCommandType::kStop)}) {
    CHECK_TRUE(erm_master::IsMotionCommand(c.type));
    CHECK_TRUE(ToErmCommand(c, &e) == erm::Refusal::kNone);
  }
  // StartsMove: the motion commands that set a new goal (not stop, not preset save).
  for (uint8_t t = 0; t <= erm_master::kHostCommandTypeMax; ++t) {
    const auto type = static_cast<HostCommandType>(t);
    const bool moves = type == HostCommandType::kVoice || type == HostCommandType::kJoystick ||
                       type == HostCommandType::kTarget || type == HostCommandType::kPresetRecall;
    CHECK_EQUAL(moves, erm_master::StartsMove(type));
    if (moves) CHECK_TRUE(erm_master::IsMotionCommand(type));
  }
}

TEST(HostProtocol, TelemetryRoundTripsAndRefusesBadLength) {
  TelemetryPose p;
  p.alpha_cdeg = -1234;
  p.beta_cdeg = -4810;
  p.rho_estimate_cmm = 20000;
  p.controller_mode = 2;
  p.master_state = 5;
  hal::CanFrame f = EncodeTelemetryPose(1, p);
  LONGS_EQUAL(0x181, f.id);
  TelemetryPose q;
  CHECK_TRUE(DecodeTelemetryPose(f, 1, &q) == TelemetryDecode::kOk);
  LONGS_EQUAL(p.alpha_cdeg, q.alpha_cdeg);
  LONGS_EQUAL(p.beta_cdeg, q.beta_cdeg);
  LONGS_EQUAL(p.rho_estimate_cmm, q.rho_estimate_cmm);
  LONGS_EQUAL(2, q.controller_mode);
  LONGS_EQUAL(5, q.master_state);
  f.dlc = 6;
  CHECK_TRUE(DecodeTelemetryPose(f, 1, &q) == TelemetryDecode::kBadLength);
  CHECK_TRUE(DecodeTelemetryPose(f, 2, &q) == TelemetryDecode::kNotThisPdo);

  TelemetryStatus s;
  s.first_fault = 4;
  s.active_faults = 2;
  s.rejections = 0x1234;
  s.last_rejection = static_cast<uint8_t>(erm::Refusal::kUnknownWord);
  s.last_seq = 200;
  s.last_result = static_cast<uint8_t>(erm::Refusal::kOutOfRange);
  s.bad_frames = 9;
  hal::CanFrame g = EncodeTelemetryStatus(1, s);
  LONGS_EQUAL(0x281, g.id);
  TelemetryStatus t;
  CHECK_TRUE(DecodeTelemetryStatus(g, 1, &t) == TelemetryDecode::kOk);
  LONGS_EQUAL(4, t.first_fault);
  LONGS_EQUAL(2, t.active_faults);
  LONGS_EQUAL(0x1234, t.rejections);
  LONGS_EQUAL(5, t.last_rejection);
  LONGS_EQUAL(200, t.last_seq);
  LONGS_EQUAL(2, t.last_result);
  LONGS_EQUAL(9, t.bad_frames);
  g.rtr = true;
  CHECK_TRUE(DecodeTelemetryStatus(g, 1, &t) == TelemetryDecode::kBadLength);
}

// Every refusal reason: its number and name are the wire contract (TPDO2 b4 / b6, ermctl's
// result_name), so both are listed here by hand; each name is distinct, and each number comes
// back through the telemetry frame as itself, in both bytes.
TEST(HostProtocol, EveryRefusalHasItsNumberAndNameAndRoundTripsTheTelemetry) {
  struct Wire {
    erm::Refusal r;
    int number;
    const char* name;
  };
  const Wire wire[] = {
      {erm::Refusal::kNone, 0, "none"},
      {erm::Refusal::kNotFinite, 1, "not_finite"},
      {erm::Refusal::kOutOfRange, 2, "out_of_range"},
      {erm::Refusal::kInsertionLimit, 3, "insertion_limit"},
      {erm::Refusal::kIkUnreachable, 4, "ik_unreachable"},
      {erm::Refusal::kUnknownWord, 5, "unknown_word"},
      {erm::Refusal::kPresetInvalid, 6, "preset_invalid"},
      {erm::Refusal::kDeadmanTimeout, 7, "deadman_timeout"},
      {erm::Refusal::kNotRunning, 8, "not_running"},
      {erm::Refusal::kMalformedCommand, 9, "malformed_command"},
      {erm::Refusal::kQueueFull, 10, "queue_full"},
      {erm::Refusal::kEstopOpen, 11, "estop_open"},
      {erm::Refusal::kFaultLatched, 12, "fault_latched"},
      {erm::Refusal::kNotConfigured, 13, "not_configured"},
  };
  LONGS_EQUAL(erm::kRefusalCount, sizeof wire / sizeof wire[0]);
  std::set<std::string> names;
  for (const Wire& w : wire) {
    LONGS_EQUAL(w.number, static_cast<int>(w.r));
    STRCMP_EQUAL(w.name, erm::RefusalName(w.r));
    CHECK_TRUE(names.insert(w.name).second);  // distinct
    CHECK_TRUE(std::strlen(w.name) > 0);
    TelemetryStatus s;
    s.last_rejection = static_cast<uint8_t>(w.r);
    s.last_result = static_cast<uint8_t>(w.r);
    TelemetryStatus t;
    CHECK_TRUE(DecodeTelemetryStatus(EncodeTelemetryStatus(1, s), 1, &t) == TelemetryDecode::kOk);
    CHECK_TRUE(static_cast<erm::Refusal>(t.last_rejection) == w.r);
    CHECK_TRUE(static_cast<erm::Refusal>(t.last_result) == w.r);
    STRCMP_EQUAL(w.name, erm::RefusalName(t.last_rejection));
    STRCMP_EQUAL(w.number == 0 ? "accepted" : w.name, erm::ResultName(t.last_result));
  }
  // A number no reason has (the first free one, and the top of the byte) is named so.
  STRCMP_EQUAL("unknown", erm::RefusalName(erm::kRefusalCount));
  STRCMP_EQUAL("unknown", erm::RefusalName(uint8_t{255}));
}
