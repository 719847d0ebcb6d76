#include "sim_board/can/erm_frame_json.hpp"

#include <cstdio>

#include "firmware/apps/erm_host_protocol.hpp"
#include "firmware/apps/erm_master.hpp"
#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/cia402.hpp"
#include "firmware/canopen/emcy.hpp"
#include "firmware/canopen/nmt.hpp"
#include "firmware/canopen/pdo.hpp"
#include "firmware/canopen/sync.hpp"
#include "firmware/core/fault.hpp"
#include "firmware/erm/erm_refusal.hpp"

namespace sim {

using nlohmann::json;

namespace {
std::string FaultName(uint8_t f) { return fw::FaultName(static_cast<fw::Fault>(f)); }
}  // namespace

std::string Hex(uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", digits, v);
  return b;
}

json PoseJson(const erm_master::TelemetryPose& p) {
  return {{"alpha_deg", static_cast<double>(erm_master::CdegToDeg(p.alpha_cdeg))},
          {"beta_deg", static_cast<double>(erm_master::CdegToDeg(p.beta_cdeg))},
          {"rho_estimate_mm", static_cast<double>(erm_master::CmmToMm(p.rho_estimate_cmm))},
          {"mode", p.controller_mode & ~erm_master::kTelemetryAcquiringBit & 0xFF},
          {"acquiring", (p.controller_mode & erm_master::kTelemetryAcquiringBit) != 0},
          {"state", p.master_state},
          {"state_name", erm_master::MasterStateName(static_cast<erm_master::MasterState>(p.master_state))}};
}

json StatusJson(const erm_master::TelemetryStatus& s) {
  return {{"first_fault", s.first_fault},       {"first_fault_name", FaultName(s.first_fault)},
          {"active_faults", s.active_faults},   {"rejections", s.rejections},
          {"last_rejection", s.last_rejection}, {"last_rejection_name", erm::RefusalName(s.last_rejection)},
          {"last_seq", s.last_seq},             {"last_result", s.last_result},
          {"last_result_name", erm::ResultName(s.last_result)}, {"bad_frames", s.bad_frames}};
}

json DecodeErmFrame(const hal::CanFrame& f) {
  json j;
  j["id"] = Hex(f.id, 3);
  j["dlc"] = f.dlc;
  const uint16_t fn = f.id & canopen::kCobFunctionMask;
  const uint8_t node = static_cast<uint8_t>(f.id & canopen::kCobNodeIdMask);
  if (f.id == canopen::kCobNmt) {
    canopen::NmtRequest r;
    j["type"] = "nmt";
    if (canopen::DecodeNmt(f, 0, &r) == canopen::NmtDecode::kOk || f.dlc == 2) {
      j["command"] = Hex(f.data[0], 2);
      j["node"] = f.data[1];
    } else {
      j["malformed"] = true;
    }
  } else if (f.id == canopen::kCobSync) {
    j["type"] = "sync";
    if (f.dlc == 1) j["counter"] = f.data[0];
  } else if (fn == canopen::kCobEmcyBase && node != 0) {
    canopen::Emcy e;
    j["type"] = "emcy";
    j["node"] = node;
    if (canopen::DecodeEmcy(f, &e) == canopen::EmcyDecode::kOk) {
      j["code"] = Hex(e.code, 4);
      j["error_register"] = Hex(e.error_register, 2);
      j["fault"] = e.fault_number;
      j["fault_name"] = fw::FaultName(static_cast<fw::Fault>(e.fault_number));
    } else {
      j["malformed"] = true;
    }
  } else if (fn == canopen::kCobHeartbeatBase) {
    j["type"] = f.dlc == 1 && f.data[0] == 0 ? "bootup" : "heartbeat";
    j["node"] = node;
    if (f.dlc == 1) j["state"] = Hex(f.data[0], 2);
  } else if (fn == canopen::kCobTpdo1Base && node >= kErmFrameFirstDrive && node <= kErmFrameLastDrive) {
    canopen::Tpdo1 t;
    j["type"] = "drive_tpdo1";
    j["node"] = node;
    if (canopen::DecodeTpdo1(f, node, &t) == canopen::PdoDecode::kOk) {
      j["statusword"] = Hex(t.statusword, 4);
      j["state"] = canopen::Cia402StateName(canopen::Cia402FromStatusword(t.statusword));
      j["position"] = static_cast<double>(t.position_actual) * 1e-6;  // rad or m
    } else {
      j["malformed"] = true;
    }
  } else if (fn == canopen::kCobTpdo1Base && node == kErmFrameWristNode && f.dlc == 8) {
    j["type"] = "wrist_tpdo1";
    j["node"] = node;
    j["theta4_rad"] = static_cast<double>(canopen::GetI32(&f.data[0])) * 1e-6;
    j["theta5_rad"] = static_cast<double>(canopen::GetI32(&f.data[4])) * 1e-6;
  } else if (f.id == erm_master::kHostCommandCobBase + kErmFrameMasterNode) {
    erm_master::HostCommand hc;
    j["type"] = "host_command";
    if (erm_master::DecodeHostCommand(f, kErmFrameMasterNode, &hc) == erm_master::HostDecode::kOk) {
      j["command"] = static_cast<int>(hc.type);
      j["seq"] = hc.seq;
    } else {
      j["malformed"] = true;
    }
  } else if (f.id == erm_master::kTelemetryPoseCobBase + kErmFrameMasterNode) {
    erm_master::TelemetryPose p;
    j["type"] = "master_pose";
    if (erm_master::DecodeTelemetryPose(f, kErmFrameMasterNode, &p) == erm_master::TelemetryDecode::kOk) {
      j.update(PoseJson(p));
    } else {
      j["malformed"] = true;
    }
  } else if (f.id == erm_master::kTelemetryStatusCobBase + kErmFrameMasterNode) {
    erm_master::TelemetryStatus st;
    j["type"] = "master_status";
    if (erm_master::DecodeTelemetryStatus(f, kErmFrameMasterNode, &st) == erm_master::TelemetryDecode::kOk) {
      j.update(StatusJson(st));
    } else {
      j["malformed"] = true;
    }
  } else if (fn == canopen::kCobRpdo1Base) {
    canopen::Rpdo1 r;
    j["type"] = "rpdo1";
    j["node"] = node;
    if (canopen::DecodeRpdo1(f, node, &r) == canopen::PdoDecode::kOk) {
      j["controlword"] = Hex(r.controlword, 4);
      j["target"] = static_cast<double>(r.target_position) * 1e-6;
    } else {
      j["malformed"] = true;
    }
  } else if (fn == canopen::kCobSdoTxBase || fn == canopen::kCobSdoRxBase) {
    j["type"] = fn == canopen::kCobSdoTxBase ? "sdo_reply" : "sdo_request";
    j["node"] = node;
    if (f.dlc == 8) {
      j["cs"] = Hex(f.data[0], 2);
      j["index"] = Hex(static_cast<uint32_t>(f.data[1] | (f.data[2] << 8)), 4);
      j["sub"] = f.data[3];
      j["value"] = Hex(canopen::GetLe(&f.data[4], 4), 8);
    }
  } else {
    j["type"] = "other";
  }
  if (f.rtr) j["rtr"] = true;
  return j;
}

}  // namespace sim
