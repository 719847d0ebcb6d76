#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include "sim_board/apps/kin/kin.hpp"

namespace kin {

bool ParseDouble(const char* text, double* out) {
  if (text == nullptr) return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (errno != 0 || end == text || *end != '\0' || !std::isfinite(v)) {
    std::fprintf(stderr, "kin: not a finite number: '%s'\n", text);
    return false;
  }
  *out = v;
  return true;
}

int Usage(const char* text) {
  std::fprintf(stderr, "usage: %s\n", text);
  return 2;
}

}  // namespace kin

namespace {
const char kUsage[] = "kin ROBOT VERB [ARGS...]   ROBOT: erm | pa10 | giru";
}

int main(int argc, char** argv) {
  if (argc < 3) return kin::Usage(kUsage);
  const char* robot = argv[1];
#ifdef KIN_HAS_ERM
  if (std::strcmp(robot, "erm") == 0) return KinErm(argc - 2, argv + 2);
#endif
#ifdef KIN_HAS_PA10
  if (std::strcmp(robot, "pa10") == 0) return KinPa10(argc - 2, argv + 2);
#endif
#ifdef KIN_HAS_GIRU
  if (std::strcmp(robot, "giru") == 0) return KinGiru(argc - 2, argv + 2);
#endif
  std::fprintf(stderr, "kin: unknown robot '%s'\n", robot);
  return kin::Usage(kUsage);
}
