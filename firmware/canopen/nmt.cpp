#include "firmware/canopen/nmt.hpp"

namespace canopen {

NmtDecode DecodeNmt(const hal::CanFrame& f, uint8_t self, NmtRequest* out) {
  if (f.id != kCobNmt) return NmtDecode::kNotNmt;
  if (f.rtr || f.dlc != 2) return NmtDecode::kBadDlc;
  const uint8_t cs = f.data[0];
  switch (cs) {
    case 0x01: case 0x02: case 0x80: case 0x81: case 0x82: break;
    default: return NmtDecode::kBadCommand;
  }
  out->command = static_cast<NmtCommand>(cs);
  out->node_id = f.data[1];
  if (out->node_id != 0 && out->node_id != self) return NmtDecode::kOtherNode;
  return NmtDecode::kOk;
}

hal::CanFrame EncodeNmt(NmtCommand c, uint8_t node_id) {
  hal::CanFrame f = MakeFrame(kCobNmt, 2);
  f.data[0] = static_cast<uint8_t>(c);
  f.data[1] = node_id;
  return f;
}

NmtState NmtNext(NmtState present, NmtCommand c) {
  switch (c) {
    case NmtCommand::kStart: return NmtState::kOperational;
    case NmtCommand::kStop: return NmtState::kStopped;
    case NmtCommand::kEnterPreOperational: return NmtState::kPreOperational;
    case NmtCommand::kResetNode:
    case NmtCommand::kResetCommunication: return NmtState::kInitialising;
  }
  return present;
}

hal::CanFrame EncodeBootup(uint8_t node_id) {
  return EncodeHeartbeat(node_id, NmtState::kInitialising);
}

hal::CanFrame EncodeHeartbeat(uint8_t node_id, NmtState s) {
  hal::CanFrame f = MakeFrame(static_cast<uint16_t>(kCobHeartbeatBase + node_id), 1);
  f.data[0] = static_cast<uint8_t>(s);
  return f;
}

HeartbeatDecode DecodeHeartbeat(const hal::CanFrame& f, Heartbeat* out) {
  if (f.id <= kCobHeartbeatBase || f.id > kCobHeartbeatBase + kMaxNodeId) {
    return HeartbeatDecode::kNotHeartbeat;
  }
  // An RTR on 0x700+id is node guarding, which we do not support.
  if (f.rtr || f.dlc != 1) return HeartbeatDecode::kBadDlc;
  const uint8_t s = f.data[0] & 0x7Fu;  // bit 7 is the node-guarding toggle, 0 in heartbeats
  if (s != 0x00 && s != 0x04 && s != 0x05 && s != 0x7F) return HeartbeatDecode::kBadState;
  out->node_id = static_cast<uint8_t>(f.id - kCobHeartbeatBase);
  out->state = static_cast<NmtState>(s);
  return HeartbeatDecode::kOk;
}

}  // namespace canopen
