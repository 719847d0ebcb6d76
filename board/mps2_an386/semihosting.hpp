#pragma once
#include <cstdint>

// ARM semihosting (bkpt 0xAB) for the QEMU image: text out to the host's stdout and an exit
// status for the test that runs QEMU.  No newlib stdio: nothing here touches the heap.
namespace semihost {

void Write(const char* text);
void WriteInt(int64_t v);
void WriteUint(uint64_t v);
// Fixed-point decimal with `decimals` places (for humans; machines read WriteFloatBits).
void WriteFloat(float v, int decimals = 6);
// The IEEE-754 bits as 8 hex digits: exact, so the host can compare bit for bit.
void WriteFloatBits(float v);
[[noreturn]] void Exit(int status);

}  // namespace semihost
