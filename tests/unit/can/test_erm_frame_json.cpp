// The ERM frame decoder (sim_board/can/erm_frame_json): frames built byte by byte here (not
// with the firmware's encoders, so the decoder is checked against the PDO map itself) decode
// to their fields; wrong lengths are marked malformed; unknown ids are "other".
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/can/erm_frame_json.hpp"
#include "tests/unit/canopen/fake_can.hpp"


TEST_GROUP(ErmFrameJson){};

TEST(ErmFrameJson, DriveTpdo1StatuswordAndPosition) {
  // Drive 3: statusword 0x0637 (Operation enabled), position 0x000F4240 = 1,000,000 urad.
  const nlohmann::json j = sim::DecodeErmFrame(Frame(0x183, {0x37, 0x06, 0x40, 0x42, 0x0F, 0x00}));
  STRCMP_EQUAL("drive_tpdo1", j["type"].get<std::string>().c_str());
  LONGS_EQUAL(3, j["node"].get<int>());
  STRCMP_EQUAL("0x0637", j["statusword"].get<std::string>().c_str());
  DOUBLES_EQUAL(1.0, j["position"].get<double>(), 1e-12);
  CHECK_TRUE(sim::DecodeErmFrame(Frame(0x183, {0x37, 0x06, 0x40}))["malformed"].get<bool>());
}

TEST(ErmFrameJson, WristEmcyHeartbeatSyncAndOthers) {
  // Wrist: theta4 = -500,000 urad (0xFFF85EE0), theta5 = 250,000 urad (0x0003D090).
  nlohmann::json j = sim::DecodeErmFrame(Frame(0x185, {0xE0, 0x5E, 0xF8, 0xFF, 0x90, 0xD0, 0x03, 0x00}));
  STRCMP_EQUAL("wrist_tpdo1", j["type"].get<std::string>().c_str());
  DOUBLES_EQUAL(-0.5, j["theta4_rad"].get<double>(), 1e-12);
  DOUBLES_EQUAL(0.25, j["theta5_rad"].get<double>(), 1e-12);
  // EMCY of drive 2: code 0x8250, error register 0x11, then the fw::Fault number.
  j = sim::DecodeErmFrame(Frame(0x082, {0x50, 0x82, 0x11, 0x05, 0, 0, 0, 0}));
  STRCMP_EQUAL("emcy", j["type"].get<std::string>().c_str());
  STRCMP_EQUAL("0x8250", j["code"].get<std::string>().c_str());
  LONGS_EQUAL(2, j["node"].get<int>());
  j = sim::DecodeErmFrame(Frame(0x704, {0x00}));
  STRCMP_EQUAL("bootup", j["type"].get<std::string>().c_str());
  j = sim::DecodeErmFrame(Frame(0x704, {0x05}));
  STRCMP_EQUAL("heartbeat", j["type"].get<std::string>().c_str());
  STRCMP_EQUAL("0x05", j["state"].get<std::string>().c_str());
  j = sim::DecodeErmFrame(Frame(0x080, {7}));
  STRCMP_EQUAL("sync", j["type"].get<std::string>().c_str());
  LONGS_EQUAL(7, j["counter"].get<int>());
  j = sim::DecodeErmFrame(Frame(0x000, {0x01, 0x03}));
  STRCMP_EQUAL("nmt", j["type"].get<std::string>().c_str());
  LONGS_EQUAL(3, j["node"].get<int>());
  STRCMP_EQUAL("other", sim::DecodeErmFrame(Frame(0x7F0, {}))["type"].get<std::string>().c_str());
}

TEST(ErmFrameJson, MasterTelemetryPose) {
  // alpha 12.34 deg = 1234 cdeg, beta -45.00 deg = -4500 cdeg (0xEE6C), rho 200.00 mm = 20000 cmm.
  const nlohmann::json j = sim::DecodeErmFrame(Frame(0x181, {0xD2, 0x04, 0x6C, 0xEE, 0x20, 0x4E, 1, 4}));
  STRCMP_EQUAL("master_pose", j["type"].get<std::string>().c_str());
  DOUBLES_EQUAL(12.34, j["alpha_deg"].get<double>(), 1e-5);
  DOUBLES_EQUAL(-45.0, j["beta_deg"].get<double>(), 1e-5);
  DOUBLES_EQUAL(200.0, j["rho_estimate_mm"].get<double>(), 1e-4);
}

TEST(ErmFrameJson, MasterTelemetryStatusNamesFaultsAndRefusalsApart) {
  // b0 first fault 4 (emergency_stop), b1 one active, b2..3 refused 0x0102, b4 last refusal
  // 12 (fault_latched), b5 sequence 7, b6 result 12, b7 bad frames 3.
  nlohmann::json j = sim::DecodeErmFrame(Frame(0x281, {4, 1, 0x02, 0x01, 12, 7, 12, 3}));
  STRCMP_EQUAL("master_status", j["type"].get<std::string>().c_str());
  STRCMP_EQUAL("emergency_stop", j["first_fault_name"].get<std::string>().c_str());
  LONGS_EQUAL(0x0102, j["rejections"].get<int>());
  STRCMP_EQUAL("fault_latched", j["last_rejection_name"].get<std::string>().c_str());
  STRCMP_EQUAL("fault_latched", j["last_result_name"].get<std::string>().c_str());
  // No fault; the last refusal 6 (preset_invalid), and the last command (9) accepted.
  j = sim::DecodeErmFrame(Frame(0x281, {0, 0, 1, 0, 6, 9, 0, 0}));
  STRCMP_EQUAL("none", j["first_fault_name"].get<std::string>().c_str());
  STRCMP_EQUAL("preset_invalid", j["last_rejection_name"].get<std::string>().c_str());
  STRCMP_EQUAL("accepted", j["last_result_name"].get<std::string>().c_str());
  // A number no refusal has is named, not guessed.
  j = sim::DecodeErmFrame(Frame(0x281, {0, 0, 1, 0, 200, 9, 200, 0}));
  STRCMP_EQUAL("unknown", j["last_rejection_name"].get<std::string>().c_str());
  STRCMP_EQUAL("unknown", j["last_result_name"].get<std::string>().c_str());
}
