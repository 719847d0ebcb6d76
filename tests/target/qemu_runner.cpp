#include "tests/target/qemu_runner.hpp"

#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <sstream>

namespace qemu {

Run RunImage(const std::string& elf, int timeout_s) {
  Run r;
  const std::string cmd = "timeout " + std::to_string(timeout_s) +
                          " qemu-system-arm -machine mps2-an386 -cpu cortex-m4 -nographic"
                          " -monitor none -serial none"
                          " -semihosting-config enable=on,target=native -icount shift=0 -kernel '" +
                          elf + "' 2>&1";
  FILE* p = popen(cmd.c_str(), "r");
  if (p == nullptr) return r;
  char buf[512];
  std::string pending;
  while (std::fgets(buf, sizeof buf, p) != nullptr) {
    pending += buf;
    if (!pending.empty() && pending.back() == '\n') {
      pending.pop_back();
      r.lines.push_back(pending);
      pending.clear();
    }
  }
  if (!pending.empty()) r.lines.push_back(pending);
  const int st = pclose(p);
  r.exit_status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

float FloatFromBits(const std::string& hex) {
  const auto bits = static_cast<uint32_t>(std::stoul(hex, nullptr, 16));
  float f;
  std::memcpy(&f, &bits, sizeof f);
  return f;
}

std::vector<std::string> Words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

}  // namespace qemu
