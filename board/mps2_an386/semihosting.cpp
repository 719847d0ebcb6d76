#include "board/mps2_an386/semihosting.hpp"

namespace semihost {

namespace {
constexpr uint32_t kSysWrite0 = 0x04;
constexpr uint32_t kSysExitExtended = 0x20;
constexpr uint32_t kAdpStoppedApplicationExit = 0x20026;

uint32_t Call(uint32_t op, const void* arg) {
  register uint32_t r0 __asm("r0") = op;
  register const void* r1 __asm("r1") = arg;
  __asm volatile("bkpt 0xAB" : "+r"(r0) : "r"(r1) : "memory");
  return r0;
}
}  // namespace

void Write(const char* text) { Call(kSysWrite0, text); }

void WriteUint(uint64_t v) {
  char buf[24];
  int i = 23;
  buf[i] = '\0';
  do {
    buf[--i] = static_cast<char>('0' + v % 10u);
    v /= 10u;
  } while (v != 0u && i > 0);
  Write(&buf[i]);
}

void WriteInt(int64_t v) {
  if (v < 0) {
    Write("-");
    WriteUint(static_cast<uint64_t>(-(v + 1)) + 1u);
  } else {
    WriteUint(static_cast<uint64_t>(v));
  }
}

void WriteFloat(float v, int decimals) {
  if (v != v) {
    Write("nan");
    return;
  }
  if (v < 0.0F) {
    Write("-");
    v = -v;
  }
  uint64_t scale = 1;
  for (int i = 0; i < decimals; ++i) scale *= 10u;
  const auto whole = static_cast<uint64_t>(v);
  const auto frac = static_cast<uint64_t>((v - static_cast<float>(whole)) * static_cast<float>(scale) + 0.5F);
  WriteUint(whole + (frac >= scale ? 1u : 0u));
  Write(".");
  uint64_t f = frac >= scale ? frac - scale : frac;
  char buf[24];
  for (int i = decimals - 1; i >= 0; --i) {
    buf[i] = static_cast<char>('0' + f % 10u);
    f /= 10u;
  }
  buf[decimals] = '\0';
  Write(buf);
}

void WriteFloatBits(float v) {
  uint32_t bits;
  __builtin_memcpy(&bits, &v, sizeof bits);
  char buf[9];
  for (int i = 7; i >= 0; --i) {
    const uint32_t nib = bits & 0xFu;
    buf[i] = static_cast<char>(nib < 10u ? '0' + nib : 'a' + nib - 10u);
    bits >>= 4;
  }
  buf[8] = '\0';
  Write(buf);
}

void Exit(int status) {
  // SYS_EXIT_EXTENDED: {reason, subcode}; QEMU exits with the subcode as its status.
  const uint32_t block[2] = {kAdpStoppedApplicationExit, static_cast<uint32_t>(status)};
  Call(kSysExitExtended, block);
  for (;;) {
  }
}

}  // namespace semihost
