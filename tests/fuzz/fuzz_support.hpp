#pragma once
// Shared helpers for the libFuzzer targets: turn fuzz bytes into CAN frames.  A frame is
// taken as id (2 bytes, masked to 11 bits), flags (1 byte: bit 7 RTR, bits 3..0 DLC, so DLCs
// 9..15 — outside the hal contract — are produced too), then up to 8 data bytes.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "hal/can_port.hpp"

namespace fuzz {

struct Reader {
  const uint8_t* data;
  size_t size;
  size_t pos = 0;
  bool Empty() const { return pos >= size; }
  uint8_t U8() { return pos < size ? data[pos++] : 0; }
  uint16_t U16() {
    const uint16_t lo = U8();
    return static_cast<uint16_t>(lo | (U8() << 8));
  }
  uint32_t U32() {
    const uint32_t lo = U16();
    return lo | (static_cast<uint32_t>(U16()) << 16);
  }
};

inline hal::CanFrame ReadFrame(Reader* r, uint16_t fixed_id_or_ffff = 0xFFFF) {
  hal::CanFrame f;
  f.id = fixed_id_or_ffff != 0xFFFF ? fixed_id_or_ffff : static_cast<uint16_t>(r->U16() & 0x7FF);
  const uint8_t flags = r->U8();
  f.rtr = (flags & 0x80) != 0;
  f.dlc = flags & 0x0F;
  for (int i = 0; i < 8; ++i) f.data[i] = r->U8();
  return f;
}

// Invariant check that survives -DNDEBUG: a violated property is a crash libFuzzer reports,
// after saying which one (file, line and the condition), so a crash log names the invariant.
[[noreturn]] inline void RequireFailed(const char* file, int line, const char* what) {
  std::fprintf(stderr, "fuzz invariant violated at %s:%d: %s\n", file, line, what);
  std::abort();
}

}  // namespace fuzz

#define FUZZ_REQUIRE(cond) ((cond) ? static_cast<void>(0) : ::fuzz::RequireFailed(__FILE__, __LINE__, #cond))
