#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/ring_buffer.hpp"
#include "hal/can_port.hpp"
#include "sim_board/can/can_bits.hpp"

namespace sim {

class InProcessCanBus;

// Statistics of one bus since construction or the last ResetStats().
struct CanBusStats {
  uint64_t bits = 0;          // worst-case-stuffed bits of every frame that went on the wire
  uint32_t frames = 0;        // frames that went on the wire
  uint32_t dropped = 0;       // frames lost by fault injection (on the wire, never received)
  uint32_t corrupted = 0;     // frames whose receivers got altered content
  uint32_t rejected = 0;      // invalid frames refused before the wire (id > 0x7FF, dlc > 8)
  uint32_t deliveries = 0;    // frame copies put in receive queues
  uint32_t filtered = 0;      // frame copies a receiver's filters refused
  uint32_t overruns = 0;      // frame copies lost because a receive queue was full
};

// Per-port counters beyond hal::CanErrorCounters.
struct CanPortStats {
  uint32_t sent = 0;
  uint32_t send_rejected = 0;  // invalid frame, bus-off, or not attached
  uint32_t received = 0;       // taken by Receive()
  uint32_t filtered = 0;
};

// Common part of every in-process port: the bus talks to ports through this, whatever their
// queue capacity.  Not for use across threads: the bus and its ports belong to one thread
// (a unit test or a lockstep simulation).
class InProcessCanPortBase : public hal::CanPort {
 public:
  static constexpr size_t kMaxFilters = 8;

  bool Send(const hal::CanFrame& frame) override;
  hal::CanBusState BusState() const override { return state_; }
  hal::CanErrorCounters ErrorCounters() const override;

  // Receive filters, as SocketCAN's CAN_RAW_FILTER: a frame is queued if any filter matches.
  // An empty list receives nothing; AcceptAll() restores the default (one filter, mask 0).
  // False (filters unchanged) if more than kMaxFilters are given.
  bool SetFilters(const CanFilter* filters, size_t count);
  void AcceptAll();
  bool Accepts(uint16_t id) const;

  // Test hooks: force the controller state (bus-off refuses Send), add error counts.
  void InjectBusState(hal::CanBusState s) { state_ = s; }
  void InjectErrorFrames(uint32_t n, uint8_t tec, uint8_t rec);

  const CanPortStats& stats() const { return stats_; }
  bool attached() const { return bus_ != nullptr; }
  void Detach();

 protected:
  InProcessCanPortBase() = default;
  ~InProcessCanPortBase();
  InProcessCanPortBase(const InProcessCanPortBase&) = delete;
  InProcessCanPortBase& operator=(const InProcessCanPortBase&) = delete;

  // Puts one frame in the receive queue; false if it is full.
  virtual bool Enqueue(const hal::CanFrame& frame) = 0;
  virtual uint32_t QueueDropped() const = 0;
  CanPortStats stats_;

 private:
  friend class InProcessCanBus;
  InProcessCanBus* bus_ = nullptr;
  hal::CanBusState state_ = hal::CanBusState::kErrorActive;
  CanFilter filters_[kMaxFilters] = {{0, 0}};
  size_t filter_count_ = 1;
  uint32_t error_frames_ = 0;
  uint8_t tec_ = 0;
  uint8_t rec_ = 0;
};

// A port with its own fixed-capacity receive queue.  When the queue is full new frames are
// dropped and counted (ErrorCounters().rx_overruns), as a controller's overrun.
template <size_t RxCapacity = 64>
class InProcessCanPort final : public InProcessCanPortBase {
 public:
  InProcessCanPort() = default;
  bool Receive(hal::CanFrame* frame) override {
    if (!rx_.Pop(frame)) return false;
    ++stats_.received;
    return true;
  }
  size_t Pending() const { return rx_.Size(); }
  void Flush() { rx_.Clear(); }

 private:
  bool Enqueue(const hal::CanFrame& frame) override { return rx_.Push(frame); }
  uint32_t QueueDropped() const override { return rx_.Dropped(); }
  fw::RingBuffer<hal::CanFrame, RxCapacity> rx_;
};

// A CAN bus inside one process: every frame one attached port sends is delivered to every
// other attached port whose filters accept it (never back to the sender, as a SocketCAN
// socket without CAN_RAW_RECV_OWN_MSGS).  Delivery is immediate: arbitration and timing are
// not modelled, only what arrives and how many bits it took.
class InProcessCanBus {
 public:
  static constexpr size_t kMaxPorts = 16;

  InProcessCanBus() = default;
  ~InProcessCanBus();
  InProcessCanBus(const InProcessCanBus&) = delete;
  InProcessCanBus& operator=(const InProcessCanBus&) = delete;

  // False if the bus already has kMaxPorts ports or the port is on a bus.
  bool Attach(InProcessCanPortBase* port);
  void Detach(InProcessCanPortBase* port);
  size_t PortCount() const { return port_count_; }

  // Fault injection, applied to the next frames that reach the wire, in this order:
  // the next `n` frames are lost (nobody receives them).
  void InjectDrop(uint32_t n) { drop_next_ = n; }
  // Every `period`-th frame is lost from now on (0 switches it off).
  void InjectDropEvery(uint32_t period) { drop_period_ = period; drop_phase_ = 0; }
  // The next `n` frames reach receivers with data[byte] ^= xor_mask; if new_dlc <= 8 their
  // DLC is also replaced (a frame of the wrong length).
  void InjectCorrupt(uint32_t n, uint8_t byte, uint8_t xor_mask, uint8_t new_dlc = 0xFF);

  const CanBusStats& stats() const { return stats_; }
  void ResetStats() { stats_ = CanBusStats{}; }
  // Load over `elapsed_us` of the bits counted since the last ResetStats().
  float Load(uint64_t elapsed_us, uint32_t bitrate = 1000000u) const {
    return CanBusLoad(stats_.bits, elapsed_us, bitrate);
  }

 private:
  friend class InProcessCanPortBase;
  // Called by a port's Send(); the frame is already validated.
  void Transmit(const InProcessCanPortBase* from, const hal::CanFrame& frame);

  InProcessCanPortBase* ports_[kMaxPorts] = {};
  size_t port_count_ = 0;
  CanBusStats stats_;
  uint32_t drop_next_ = 0;
  uint32_t drop_period_ = 0;
  uint32_t drop_phase_ = 0;
  uint32_t corrupt_next_ = 0;
  uint8_t corrupt_byte_ = 0;
  uint8_t corrupt_xor_ = 0;
  uint8_t corrupt_dlc_ = 0xFF;
};

}  // namespace sim
