#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"

namespace canopen {

// NMT module control (CiA 301 §7.2.8.3.1): COB-ID 0x000, DLC 2, byte 0 command specifier,
// byte 1 target node id (0 = all nodes).
enum class NmtCommand : uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

enum class NmtDecode : uint8_t {
  kOk = 0,
  kNotNmt,          // COB-ID is not 0x000
  kBadDlc,          // DLC != 2 (or RTR)
  kBadCommand,      // unknown command specifier
  kOtherNode,       // well-formed, addressed to another node
};

struct NmtRequest {
  NmtCommand command = NmtCommand::kStart;
  uint8_t node_id = 0;  // 0 = broadcast
};

// Decodes an NMT frame as seen by node `self`.  kOk only if it addresses `self` (or all).
NmtDecode DecodeNmt(const hal::CanFrame& f, uint8_t self, NmtRequest* out);

hal::CanFrame EncodeNmt(NmtCommand c, uint8_t node_id);

// The NMT slave state machine (CiA 301 Fig. 48) without the reset states, which the node
// application performs itself (they re-initialise its objects) before re-entering
// pre-operational through the boot-up.
NmtState NmtNext(NmtState present, NmtCommand c);

// Boot-up: 0x700+id, one byte 0x00.  Heartbeat: 0x700+id, one byte, the NMT state.
hal::CanFrame EncodeBootup(uint8_t node_id);
hal::CanFrame EncodeHeartbeat(uint8_t node_id, NmtState s);

enum class HeartbeatDecode : uint8_t { kOk = 0, kNotHeartbeat, kBadDlc, kBadState };

struct Heartbeat {
  uint8_t node_id = 0;
  NmtState state = NmtState::kInitialising;  // kInitialising = boot-up
};

HeartbeatDecode DecodeHeartbeat(const hal::CanFrame& f, Heartbeat* out);

// Heartbeat producer: one heartbeat every period_ms (0 = off), times in microseconds from the
// caller's clock.  The first heartbeat goes out one period after Restart().
class HeartbeatProducer {
 public:
  void Restart(uint64_t now_us, uint16_t period_ms) {
    period_us_ = uint64_t{period_ms} * 1000u;
    next_us_ = now_us + period_us_;
  }
  // True when a heartbeat is due now; schedules the next one.  Keeps the phase (no drift)
  // unless the caller fell more than a period behind.
  bool Due(uint64_t now_us) {
    if (period_us_ == 0 || now_us < next_us_) return false;
    next_us_ += period_us_;
    if (next_us_ <= now_us) next_us_ = now_us + period_us_;
    return true;
  }

 private:
  uint64_t period_us_ = 0;
  uint64_t next_us_ = 0;
};

// Heartbeat consumer for one producer (CiA 301 0x1016 entry: bits 23..16 node id, 15..0 time
// in ms).  Monitoring starts at the first heartbeat received (a node that was never heard is
// not "lost"); a timeout is reported once, then monitoring waits for the next heartbeat.
class HeartbeatConsumer {
 public:
  void Configure(uint32_t entry_1016) {
    node_id_ = static_cast<uint8_t>((entry_1016 >> 16) & 0xFFu);
    timeout_us_ = uint64_t{entry_1016 & 0xFFFFu} * 1000u;
    active_ = false;
  }
  bool Enabled() const { return ValidNodeId(node_id_) && timeout_us_ != 0; }
  uint8_t node_id() const { return node_id_; }
  bool Active() const { return active_; }
  NmtState last_state() const { return last_state_; }

  // Offers a decoded heartbeat; true if it was from the monitored node.
  bool OnHeartbeat(const Heartbeat& hb, uint64_t now_us) {
    if (!Enabled() || hb.node_id != node_id_) return false;
    active_ = true;
    last_us_ = now_us;
    last_state_ = hb.state;
    return true;
  }
  // True exactly once when the monitored node has been silent for longer than its time.
  bool TimedOut(uint64_t now_us) {
    if (!active_ || now_us - last_us_ <= timeout_us_) return false;
    active_ = false;
    return true;
  }

 private:
  uint8_t node_id_ = 0;
  uint64_t timeout_us_ = 0;
  bool active_ = false;
  uint64_t last_us_ = 0;
  NmtState last_state_ = NmtState::kInitialising;
};

}  // namespace canopen
