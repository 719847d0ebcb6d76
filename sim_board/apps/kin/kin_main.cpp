#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <string>
#include <vector>

#include "sim_board/apps/cli/cli.hpp"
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

int main(int argc, char** argv) {
  CLI::App app{"The firmware's kinematics and analysis functions as JSON on stdout.\n"
               "Exit status: 0 done, 2 bad arguments, 3 (ik) unreachable.",
               "kin"};
  app.require_subcommand(1);
  struct Robot {
    const char* name;
    const char* what;
    int (*fn)(int, char**);
  };
  const Robot robots[] = {
#ifdef KIN_HAS_ERM
      {"erm", "errors | gamma | workspace | tau | fk | ik | gains | error-grid | psi-grid | fig14", KinErm},
#endif
#ifdef KIN_HAS_PA10
      {"pa10", "fk Q1..Q7", KinPa10},
#endif
#ifdef KIN_HAS_GIRU
      {"giru", "fk Q1..Q4 | ik X Y Z", KinGiru},
#endif
  };
  // Each robot's verbs and their arguments are checked by its handler (kin_<robot>.cpp).
  for (const Robot& r : robots) cli::AddPassThrough(app, r.name, r.what);
  if (const int rc = cli::Parse(app, argc, argv); rc >= 0) return rc;
  for (const Robot& r : robots) {
    std::vector<std::string> args;
    if (!cli::PassedThrough(app, r.name, &args)) continue;
    std::vector<char*> av;
    for (std::string& a : args) av.push_back(&a[0]);
    av.push_back(nullptr);
    return r.fn(static_cast<int>(args.size()), av.data());
  }
  return 2;
}
