#pragma once
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

namespace fw {

// A vector with its storage inside the object: capacity is a template parameter, nothing
// ever touches the heap.  push_back on a full vector fails (returns false) instead of growing.
template <typename T, size_t Capacity>
class StaticVector {
  static_assert(Capacity > 0, "capacity must be positive");

 public:
  StaticVector() = default;
  StaticVector(const StaticVector& other) { CopyFrom(other); }
  StaticVector& operator=(const StaticVector& other) {
    if (this != &other) {
      clear();
      CopyFrom(other);
    }
    return *this;
  }
  ~StaticVector() { clear(); }

  bool push_back(const T& value) { return emplace_back(value); }

  template <typename... Args>
  bool emplace_back(Args&&... args) {
    if (size_ == Capacity) return false;
    new (Slot(size_)) T(std::forward<Args>(args)...);
    ++size_;
    return true;
  }

  void pop_back() {
    if (size_ == 0) return;
    --size_;
    Slot(size_)->~T();
  }

  // Removes element i by moving the last one into its place (order not kept, O(1)).
  void swap_remove(size_t i) {
    if (i >= size_) return;
    if (i != size_ - 1) *Slot(i) = std::move(*Slot(size_ - 1));
    pop_back();
  }

  void clear() {
    while (size_ > 0) pop_back();
  }

  size_t size() const { return size_; }
  static constexpr size_t capacity() { return Capacity; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == Capacity; }

  T& operator[](size_t i) { return *Slot(i); }
  const T& operator[](size_t i) const { return *Slot(i); }
  T* begin() { return Slot(0); }
  T* end() { return Slot(size_); }
  const T* begin() const { return Slot(0); }
  const T* end() const { return Slot(size_); }

 private:
  void CopyFrom(const StaticVector& other) {
    for (const T& v : other) push_back(v);
  }
  // Pointer arithmetic from the start of storage (not &storage_[i]) so end() == Slot(size_)
  // stays a valid one-past-the-end pointer.
  T* Slot(size_t i) { return std::launder(reinterpret_cast<T*>(storage_)) + i; }
  const T* Slot(size_t i) const { return std::launder(reinterpret_cast<const T*>(storage_)) + i; }

  typename std::aligned_storage<sizeof(T), alignof(T)>::type storage_[Capacity];
  size_t size_ = 0;
};

}  // namespace fw
