#pragma once
// The command-line conventions of every executable of the virtual board, on CLI11: `--help`
// prints the usage on stdout and exits 0; any bad command line prints CLI11's message and a
// "Run with --help" line on stderr and exits 2.  Numbers are checked for what they stand
// for: finite and in range (1e400, inf, nan, 1e308 where seconds are meant are refused),
// integers whole and in range (1e23, 2.5 refused).
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace cli {

// Parses argv; returns -1 when main should go on, else the status main must return.
inline int Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;  // help: 0 (on stdout); every error: 2 (on stderr)
  }
  return -1;
}

// A finite number in [lo, hi].
inline CLI::Validator Number(double lo, double hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const double v = std::strtod(s.c_str(), &end);
        if (end == s.c_str() || *end != '\0' || errno == ERANGE || !std::isfinite(v)) return "not a finite number: " + s;
        if (v < lo || v > hi) return s + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return "";
      },
      "NUMBER in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// A whole number in [lo, hi], decimal or 0x hex, nothing after it.
inline CLI::Validator Integer(long long lo, long long hi) {
  return CLI::Validator(
      [lo, hi](std::string& s) -> std::string {
        char* end = nullptr;
        errno = 0;
        const long long v = std::strtoll(s.c_str(), &end, 0);
        if (end == s.c_str() || *end != '\0' || errno == ERANGE) return "not an integer: " + s;
        if (v < lo || v > hi) return s + " out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
        return "";
      },
      "INTEGER in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
}

// The options every scenario runner (erm_sim, pa10_sim, giru_sim) has, under the same names.
struct ScenarioOptions {
  std::string scenario;  // --scenario FILE (required)
  std::string log;       // --log CSV
  bool summary = false;  // --summary
};
inline void AddScenarioOptions(CLI::App& app, ScenarioOptions* o, const char* log_what) {
  app.add_option("--scenario", o->scenario, "scenario file (JSON)")->required();
  app.add_option("--log", o->log, log_what);
  app.add_flag("--summary", o->summary, "print the summary (one JSON object)");
}

// Subcommands whose arguments their own handler checks (ermctl's commands, kin's robots): each
// name is a subcommand with `--help`, the rest of the line is passed through as it is.
inline void AddPassThrough(CLI::App& app, const char* name, const char* what) {
  CLI::App* sub = app.add_subcommand(name, what);
  sub->allow_extras();
  sub->positionals_at_end(false);
}
// True if `name` was the subcommand given; *args its arguments.
inline bool PassedThrough(CLI::App& app, const char* name, std::vector<std::string>* args) {
  CLI::App* sub = app.get_subcommand(name);
  if (!sub->parsed()) return false;
  *args = sub->remaining();
  return true;
}

}  // namespace cli
