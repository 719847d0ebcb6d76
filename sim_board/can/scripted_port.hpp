#pragma once
#include <cstdint>

#include "hal/can_port.hpp"

namespace sim {

// The bus seen from one node when the harness plays every other node itself, untimed, between
// the node's calls (the benchmark image, the fuzzers): what the node sends is recorded for the
// harness to read and answer, what the harness Push()es is what the node receives, in order.
// No delivery, no filters, no timing: a node's instruction counts hold only its own work.
//
// Send always succeeds; only the first TxCapacity frames since ClearSent() are kept
// (SentFull() tells that some may be missing).  The receive queue starts over once the node
// has read everything; a Push into a full queue is dropped and counted.  Plain arrays, no heap:
// it builds for the target too.
template <int TxCapacity, int RxCapacity>
class ScriptedCanPort final : public hal::CanPort {
 public:
  static_assert(TxCapacity > 0 && RxCapacity > 0, "capacities must be positive");

  bool Send(const hal::CanFrame& f) override {
    if (sent_n_ < TxCapacity) sent_[sent_n_++] = f;
    return true;
  }
  bool Receive(hal::CanFrame* f) override {
    if (rx_head_ == rx_n_) return false;
    *f = rx_[rx_head_++];
    return true;
  }
  hal::CanBusState BusState() const override { return hal::CanBusState::kErrorActive; }
  hal::CanErrorCounters ErrorCounters() const override { return {}; }

  // A frame for the node to receive.
  void Push(const hal::CanFrame& f) {
    if (rx_head_ == rx_n_) rx_head_ = rx_n_ = 0;
    if (rx_n_ < RxCapacity) {
      rx_[rx_n_++] = f;
    } else {
      ++rx_dropped_;
    }
  }

  int sent_count() const { return sent_n_; }
  const hal::CanFrame& sent(int i) const { return sent_[i]; }
  // True when the record is full: frames sent after it were not kept.
  bool SentFull() const { return sent_n_ == TxCapacity; }
  void ClearSent() { sent_n_ = 0; }
  int rx_pending() const { return rx_n_ - rx_head_; }
  uint32_t rx_dropped() const { return rx_dropped_; }

 private:
  hal::CanFrame sent_[TxCapacity];
  int sent_n_ = 0;
  hal::CanFrame rx_[RxCapacity];
  int rx_head_ = 0;
  int rx_n_ = 0;
  uint32_t rx_dropped_ = 0;
};

}  // namespace sim
