#pragma once
#include <cstddef>
#include <cstdint>

namespace fw {

// Fixed-capacity FIFO queue.  Single producer / single consumer safe when the producer only
// calls Push and the consumer only calls Pop (indices are written by one side each), which is
// the pattern between a CAN receive interrupt and the control loop.
template <typename T, size_t Capacity>
class RingBuffer {
  static_assert(Capacity > 0, "capacity must be positive");

 public:
  // Returns false (and counts the drop) when full: the oldest data is never overwritten,
  // so a consumer that falls behind sees a counted overrun rather than silently lost order.
  bool Push(const T& value) {
    const size_t next = Next(head_);
    if (next == tail_) {
      ++dropped_;
      return false;
    }
    slots_[head_] = value;
    head_ = next;
    return true;
  }

  bool Pop(T* value) {
    if (tail_ == head_) return false;
    *value = slots_[tail_];
    tail_ = Next(tail_);
    return true;
  }

  const T* Peek() const { return tail_ == head_ ? nullptr : &slots_[tail_]; }

  size_t Size() const { return head_ >= tail_ ? head_ - tail_ : head_ + kSlots - tail_; }
  bool Empty() const { return head_ == tail_; }
  bool Full() const { return Next(head_) == tail_; }
  static constexpr size_t Capacity_() { return Capacity; }
  uint32_t Dropped() const { return dropped_; }
  void Clear() { tail_ = head_; }

 private:
  // One slot is kept empty to tell full from empty without a shared counter.
  static constexpr size_t kSlots = Capacity + 1;
  static size_t Next(size_t i) { return i + 1 == kSlots ? 0 : i + 1; }

  T slots_[kSlots] = {};
  volatile size_t head_ = 0;
  volatile size_t tail_ = 0;
  uint32_t dropped_ = 0;
};

}  // namespace fw
