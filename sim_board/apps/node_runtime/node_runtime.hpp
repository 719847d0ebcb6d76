#pragma once
// Host runtime shared by the CAN node executables: command line, signals, real-time pacing.
#include <csignal>
#include <cstdint>
#include <string>

#include "hal/clock.hpp"

namespace node_runtime {

// Options every node takes.
//   --bus IFACE       SocketCAN interface (required)
//   --node N          CANopen node id 1..127 (required unless the node has a default)
//   --tick-us T       the node's step period in microseconds (default: the node's)
//   --wake-us W       real-time mode: wake every W us and run the ticks that fell due, each
//                     with its own time stamp (default 1000; 0 = wake for every tick)
//   --holdback-us H   real-time mode: node time may trail wall time by up to H us while
//                     no newer frame has been read (default 10000; see RunLoop)
//   --accept-all      no receive filter on the socket (default: only the frames the node
//                     consumes, as a CAN controller's acceptance filter would; with
//                     --accept-all the node itself sees and counts every foreign frame)
//   --free-run        do not sleep: simulated time runs as fast as the CPU allows
//   --duration S      exit after S seconds of node time (default: until SIGTERM/SIGINT)
//   --verbose         print a status line every second of node time
struct NodeOptions {
  std::string bus;
  int node = -1;
  uint32_t tick_us = 0;
  uint32_t wake_us = 1000;
  uint32_t holdback_us = 10000;
  bool free_run = false;
  bool accept_all = false;
  double duration_s = 0.0;
  bool verbose = false;
};

// Parses the common options; node-specific ones are given to `extra(name, value)` which
// returns true if it used the value (options without a value get value nullptr: return
// false then to say "needs a value").  Prints usage and returns false on any error.
using ExtraOption = bool (*)(const std::string& name, const char* value, void* ctx);
bool ParseNodeOptions(int argc, char** argv, const char* usage, NodeOptions* out,
                      ExtraOption extra = nullptr, void* ctx = nullptr);

// Set by SIGTERM / SIGINT.
extern volatile std::sig_atomic_t g_stop;
void InstallStopHandlers();

// Node time for hal::Clock users: microseconds since the loop started, advanced tick by tick
// by RealTimeLoop (so all ticks of one wake-up get distinct, evenly spaced times).
class LoopClock final : public hal::Clock {
 public:
  uint64_t NowMicros() const override { return now_us_; }
  void Set(uint64_t us) { now_us_ = us; }
  // CLOCK_MONOTONIC microseconds at node time 0 (set by RunLoop before the first tick).
  int64_t origin_mono_us() const { return origin_mono_us_; }
  void SetOrigin(int64_t mono_us) { origin_mono_us_ = mono_us; }

 private:
  uint64_t now_us_ = 0;
  int64_t origin_mono_us_ = 0;
};

struct LoopStats {
  uint64_t ticks = 0;
  uint64_t wakeups = 0;
  uint64_t late_wakeups = 0;   // woke more than one wake period after the due time
  uint64_t skipped_ticks = 0;  // ticks dropped because the process fell > 100 ms behind
  uint64_t max_lateness_us = 0;  // worst wall-time lag of a wake-up behind its due tick
};

// The statistics of the running loop (for status lines printed from inside step).
const LoopStats& CurrentLoopStats();

// Calls step(now_us) once per tick_us of node time.  Real-time mode keeps node time locked
// to CLOCK_MONOTONIC with absolute clock_nanosleep wake-ups; free-run mode never sleeps.
// Returns when g_stop is set, step returns false, or the duration has elapsed.
// `wake(ctx)`, if given, runs once before each burst of ticks (real time) or once per wake_us
// of node time (free-run): the place to move received frames in with one system call.  It
// returns the node time of the newest frame received so far (0: none), which lets node time
// run up to it even within the hold-back.
LoopStats RunLoop(const NodeOptions& o, LoopClock* clock, bool (*step)(uint64_t now_us, void* ctx),
                  void* ctx, uint64_t (*wake)(void* ctx) = nullptr);

}  // namespace node_runtime
