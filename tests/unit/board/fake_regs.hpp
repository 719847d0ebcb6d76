#pragma once
#include <cstdint>
#include <cstring>

// A zero-initialised stand-in for one peripheral's register block.  Drivers see it through
// the same `volatile uint32_t*` they get for the real address.
template <uint32_t Words>
struct FakeRegs {
  uint32_t w[Words] = {};
  volatile uint32_t* base() { return w; }
  uint32_t& at(uint32_t byte_offset) { return w[byte_offset / 4u]; }
  bool AllZero() const {
    for (uint32_t i = 0; i < Words; ++i)
      if (w[i] != 0u) return false;
    return true;
  }
};
