#pragma once
#include <cstdint>

#include "firmware/core/ring_buffer.hpp"
#include "hal/can_port.hpp"
#include "sim_board/can/socket_can_port.hpp"

namespace node_runtime {

// The CAN port a node process gives its node: frames are read from the socket once per
// wake-up (Refill), with their kernel arrival times, and handed to the node only at the first
// tick whose node time has reached their arrival.  So a node that catches up a burst of
// ticks after a late wake-up still sees each SYNC and RPDO at (about) the tick it arrived
// in, not all at the first tick of the burst: its command watchdog judges the bus, not the
// host's scheduling.  A frame found after its tick already ran (read late) goes to the next
// tick.  In free-run mode (no relation to wall time) frames are released at once.
class PacedSocketPort final : public hal::CanPort {
 public:
  explicit PacedSocketPort(sim::SocketCanPort* socket) : socket_(socket) {}

  // origin_mono_us: CLOCK_MONOTONIC time of node time 0; release_all: free-run.
  void SetTimeBase(int64_t origin_mono_us, bool release_all) {
    origin_us_ = origin_mono_us;
    release_all_ = release_all;
  }
  void SetNodeTime(uint64_t node_us) { node_us_ = node_us; }
  // Moves what the socket has into the queue.
  void Refill() {
    Item it;
    int64_t stamp = 0;
    bool have_offset = false;
    int64_t offset = 0;
    while (!rx_.Full() && socket_->ReceiveRealtimeStamped(&it.frame, &stamp)) {
      // One clock read per refill, not per frame: system calls are what is slow under UML.
      if (!have_offset) {
        offset = sim::RealtimeToMonotonicOffsetMicros();
        have_offset = true;
      }
      const int64_t arrival = stamp != 0 ? stamp + offset : sim::MonotonicMicros();
      it.node_us = arrival > origin_us_ ? static_cast<uint64_t>(arrival - origin_us_) : 0;
      // Read after the tick of its arrival already ran: the host's receive path was late.
      if (!release_all_ && it.node_us < node_us_) {
        ++late_frames_;
        const uint64_t lag = node_us_ - it.node_us;
        if (lag > max_late_us_) max_late_us_ = lag;
        last_late_us_ = lag;
      }
      rx_.Push(it);
    }
  }
  // Frames read and not yet handed to the node.
  bool Pending() const { return !rx_.Empty(); }
  // Frames read only after the tick of their arrival had run (handed to the next tick), the
  // worst and the latest such lag: what the host's receive path, not the bus, added.
  uint64_t late_frames() const { return late_frames_; }
  uint64_t max_late_us() const { return max_late_us_; }
  uint64_t last_late_us() const { return last_late_us_; }

  // Sleeps until a frame can be read from the socket or timeout_us passed.
  bool WaitReadable(int64_t timeout_us) const { return socket_->WaitReadable(timeout_us); }
  bool Send(const hal::CanFrame& frame) override { return socket_->Send(frame); }
  bool Receive(hal::CanFrame* frame) override {
    const Item* next = rx_.Peek();
    if (next == nullptr || (!release_all_ && next->node_us > node_us_)) return false;
    Item it;
    rx_.Pop(&it);
    *frame = it.frame;
    return true;
  }
  hal::CanBusState BusState() const override { return socket_->BusState(); }
  hal::CanErrorCounters ErrorCounters() const override { return socket_->ErrorCounters(); }

 private:
  struct Item {
    hal::CanFrame frame;
    uint64_t node_us = 0;
  };
  sim::SocketCanPort* socket_;
  fw::RingBuffer<Item, 512> rx_;
  int64_t origin_us_ = 0;
  uint64_t node_us_ = 0;
  bool release_all_ = false;
  uint64_t late_frames_ = 0;
  uint64_t max_late_us_ = 0;
  uint64_t last_late_us_ = 0;
};

}  // namespace node_runtime
