#pragma once
#include <atomic>
#include <cstddef>
#include <cstdint>

namespace fw {

// Fixed-capacity FIFO queue, safe between one producer and one consumer running concurrently
// (the bxCAN receive interrupt and the main loop, or two host threads): only the producer calls
// Push, only the consumer calls Pop, Peek and Clear.  Each index is written by one side only;
// the producer publishes a slot with a release store of head_ after writing it, the consumer
// acquires head_ before reading the slot, and symmetrically for tail_ when a slot is freed.
// volatile indices alone would let the compiler (or a core) move the slot store past the
// index store, so the consumer could read a slot that is not yet written.
template <typename T, size_t Capacity>
class RingBuffer {
  static_assert(Capacity > 0, "capacity must be positive");
  // No lock may be hidden in an interrupt handler's path: on the Cortex-M4 a word-sized atomic
  // is a plain load/store with a barrier (LDREX/STREX for the read-modify-write).
  static_assert(std::atomic<size_t>::is_always_lock_free, "queue indices must be lock-free");
  static_assert(std::atomic<uint32_t>::is_always_lock_free, "drop counter must be lock-free");

 public:
  RingBuffer() = default;
  RingBuffer(const RingBuffer&) = delete;
  RingBuffer& operator=(const RingBuffer&) = delete;

  // Producer.  Returns false (and counts the drop) when full: the oldest data is never
  // overwritten, so a consumer that falls behind sees a counted overrun rather than silently
  // lost order.
  bool Push(const T& value) {
    const size_t head = head_.load(std::memory_order_relaxed);  // only this side writes it
    const size_t next = Next(head);
    if (next == tail_.load(std::memory_order_acquire)) {  // the consumer is done with slot next
      // Only the producer writes the counter, so load + store is not a lost update; relaxed,
      // because it orders nothing (readers want a count, not a slot).
      dropped_.store(dropped_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
      return false;
    }
    slots_[head] = value;
    head_.store(next, std::memory_order_release);  // publishes the slot written above
    return true;
  }

  // Consumer.
  bool Pop(T* value) {
    const size_t tail = tail_.load(std::memory_order_relaxed);  // only this side writes it
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *value = slots_[tail];
    tail_.store(Next(tail), std::memory_order_release);  // hands the slot back after the read
    return true;
  }

  // Consumer: the oldest element, valid until the next Pop or Clear.
  const T* Peek() const {
    const size_t tail = tail_.load(std::memory_order_relaxed);
    return tail == head_.load(std::memory_order_acquire) ? nullptr : &slots_[tail];
  }

  // Producer or consumer (its own index is then stable, so the pair is consistent): a
  // snapshot that the other side may change at once.
  size_t Size() const {
    const size_t head = head_.load(std::memory_order_acquire);
    const size_t tail = tail_.load(std::memory_order_acquire);
    return head >= tail ? head - tail : head + kSlots - tail;
  }
  bool Empty() const { return head_.load(std::memory_order_acquire) == tail_.load(std::memory_order_acquire); }
  bool Full() const { return Next(head_.load(std::memory_order_acquire)) == tail_.load(std::memory_order_acquire); }
  static constexpr size_t Capacity_() { return Capacity; }
  uint32_t Dropped() const { return dropped_.load(std::memory_order_relaxed); }
  // Consumer: drops everything queued so far (as many Pops).
  void Clear() { tail_.store(head_.load(std::memory_order_acquire), std::memory_order_release); }

 private:
  // One slot is kept empty to tell full from empty without a shared counter.
  static constexpr size_t kSlots = Capacity + 1;
  static size_t Next(size_t i) { return i + 1 == kSlots ? 0 : i + 1; }

  T slots_[kSlots] = {};
  std::atomic<size_t> head_{0};  // next slot the producer writes
  std::atomic<size_t> tail_{0};  // next slot the consumer reads
  std::atomic<uint32_t> dropped_{0};
};

}  // namespace fw
