#pragma once
#include <cstddef>
#include <cstdint>

#include "firmware/core/ring_buffer.hpp"
#include "hal/can_port.hpp"
#include "sim_board/can/can_bits.hpp"

namespace sim {

// A node's CAN controller seen as what it is on the chip: Send() only puts the frame in a
// transmit queue (on bxCAN, a write to a TX mailbox) and the wire carries it later.  The
// simulator calls Flush() after the node's step to put the queued frames on the inner port
// (the in-process bus), in order.  Because nothing reaches another node before that node
// steps anyway, the system behaves exactly as with direct sends; what changes is that the
// bus's delivery work (filters, bit counting, the receivers' queues) is no longer counted in
// the sending node's instructions, which then measure what the firmware would spend.
//
// Send refuses what the inner port would refuse at once (an invalid frame, a bus-off
// controller, a full queue); a frame the inner port refuses at Flush() is counted in
// flush_failed().  Receive and the bus state pass straight through.
template <size_t Capacity = 32>
class TransmitQueuePort final : public hal::CanPort {
 public:
  explicit TransmitQueuePort(hal::CanPort* inner) : inner_(inner) {}

  bool Send(const hal::CanFrame& frame) override {
    if (!CanFrameValid(frame) || inner_->BusState() == hal::CanBusState::kBusOff) return inner_->Send(frame);
    if (!tx_.Push(frame)) {
      ++queue_full_;
      return false;
    }
    return true;
  }
  bool Receive(hal::CanFrame* frame) override { return inner_->Receive(frame); }
  hal::CanBusState BusState() const override { return inner_->BusState(); }
  hal::CanErrorCounters ErrorCounters() const override { return inner_->ErrorCounters(); }

  // Puts everything queued on the inner port; returns the number of frames moved.
  size_t Flush() {
    size_t n = 0;
    hal::CanFrame f;
    while (tx_.Pop(&f)) {
      if (!inner_->Send(f)) ++flush_failed_;
      ++n;
    }
    return n;
  }
  size_t Pending() const { return tx_.Size(); }
  uint32_t queue_full() const { return queue_full_; }
  uint32_t flush_failed() const { return flush_failed_; }

 private:
  hal::CanPort* inner_;
  fw::RingBuffer<hal::CanFrame, Capacity> tx_;
  uint32_t queue_full_ = 0;
  uint32_t flush_failed_ = 0;
};

}  // namespace sim
