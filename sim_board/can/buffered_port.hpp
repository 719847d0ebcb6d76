#pragma once
#include <cstddef>

#include "firmware/core/ring_buffer.hpp"
#include "hal/can_port.hpp"

namespace sim {

// Puts a fixed-capacity receive queue in front of another port: Refill() moves everything the
// inner port has into the queue in one go, and Receive() then costs no call into the inner
// port.  A node process stepping a 10 kHz loop in bursts calls Refill() once per wake-up
// instead of asking the socket at every tick (a system call per tick is what makes a loop
// too slow under User-Mode Linux).  Frames overflowing the queue stay in the inner port for
// the next Refill(), so nothing is lost here.  Sends go straight through.
template <size_t Capacity = 256>
class BufferedCanPort final : public hal::CanPort {
 public:
  explicit BufferedCanPort(hal::CanPort* inner) : inner_(inner) {}

  // Returns the number of frames moved.
  size_t Refill() {
    size_t n = 0;
    hal::CanFrame f;
    while (!rx_.Full() && inner_->Receive(&f)) {
      rx_.Push(f);
      ++n;
    }
    return n;
  }

  bool Send(const hal::CanFrame& frame) override { return inner_->Send(frame); }
  bool Receive(hal::CanFrame* frame) override { return rx_.Pop(frame); }
  hal::CanBusState BusState() const override { return inner_->BusState(); }
  hal::CanErrorCounters ErrorCounters() const override { return inner_->ErrorCounters(); }
  size_t Pending() const { return rx_.Size(); }

 private:
  hal::CanPort* inner_;
  fw::RingBuffer<hal::CanFrame, Capacity> rx_;
};

}  // namespace sim
