#pragma once
#include <string>
#include <vector>

namespace qemu {

struct Run {
  int exit_status = -1;               // QEMU's exit status (the image's semihosting exit code)
  std::vector<std::string> lines;     // everything the image printed
};

// Runs an mps2-an386 image under qemu-system-arm with semihosting and -icount shift=0.
Run RunImage(const std::string& elf, int timeout_s = 120);

// Parses 8 hex digits as IEEE-754 float bits.
float FloatFromBits(const std::string& hex);

// Splits a line on spaces.
std::vector<std::string> Words(const std::string& line);

}  // namespace qemu
