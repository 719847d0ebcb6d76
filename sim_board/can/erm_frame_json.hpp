#pragma once
// Host only: any frame of the ERM's bus as one JSON object (NMT, SYNC, EMCY, heartbeat and
// boot-up, drive RPDO1/TPDO1, wrist TPDO1, host command, master telemetry, SDO), for
// `ermctl monitor`, the tests and any other monitor.  Malformed frames of a known COB-ID carry
// "malformed": true; unknown ones are "type": "other".  Positions are SI (rad or m).
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

#include "firmware/apps/erm_host_protocol.hpp"
#include "hal/can_port.hpp"

namespace sim {

// ERM node ids: master 1, drives 2..4 (d1, theta2, theta3), wrist 5.
constexpr uint8_t kErmFrameMasterNode = 1;
constexpr uint8_t kErmFrameFirstDrive = 2;
constexpr uint8_t kErmFrameLastDrive = 4;
constexpr uint8_t kErmFrameWristNode = 5;

nlohmann::json DecodeErmFrame(const hal::CanFrame& f);

// The master's telemetry PDOs (0x181 pose, 0x281 status) as JSON.
nlohmann::json PoseJson(const erm_master::TelemetryPose& p);
nlohmann::json StatusJson(const erm_master::TelemetryStatus& s);

// "0x" and `digits` upper-case hex digits.
std::string Hex(uint32_t v, int digits);

}  // namespace sim
