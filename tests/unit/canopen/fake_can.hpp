#pragma once
#include <deque>
#include <vector>

#include "hal/can_port.hpp"

// A CAN port for unit tests: frames pushed by the test are received by the node; frames the
// node sends are recorded.  The real in-process bus lives in sim_board/can.
class FakeCanPort final : public hal::CanPort {
 public:
  bool Send(const hal::CanFrame& f) override {
    if (refuse_tx) return false;
    sent.push_back(f);
    return true;
  }
  bool Receive(hal::CanFrame* f) override {
    if (rx.empty()) return false;
    *f = rx.front();
    rx.pop_front();
    return true;
  }
  hal::CanBusState BusState() const override { return state; }
  hal::CanErrorCounters ErrorCounters() const override { return {}; }

  void Push(const hal::CanFrame& f) { rx.push_back(f); }
  // Frames sent with this COB-ID since the last Clear().
  std::vector<hal::CanFrame> SentWithId(uint16_t id) const {
    std::vector<hal::CanFrame> out;
    for (const auto& f : sent) {
      if (f.id == id) out.push_back(f);
    }
    return out;
  }
  void Clear() { sent.clear(); }

  std::deque<hal::CanFrame> rx;
  std::vector<hal::CanFrame> sent;
  bool refuse_tx = false;
  hal::CanBusState state = hal::CanBusState::kErrorActive;
};

inline hal::CanFrame Frame(uint16_t id, std::initializer_list<uint8_t> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = static_cast<uint8_t>(bytes.size());
  int i = 0;
  for (uint8_t b : bytes) f.data[i++] = b;
  return f;
}
