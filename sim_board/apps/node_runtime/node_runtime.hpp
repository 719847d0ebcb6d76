#pragma once
// Host runtime shared by the CAN node executables: command line, signals, real-time pacing.
#include <csignal>
#include <cstdint>
#include <functional>
#include <string>

#include "sim_board/apps/cli/cli.hpp"

#include "hal/clock.hpp"

namespace node_runtime {

// Options every node takes.
//   --bus IFACE       SocketCAN interface (required)
//   --node N          CANopen node id 1..127 (required unless the node has a default)
//   --tick-us T       the node's step period in microseconds (default: the node's)
//   --wake-us W       real-time mode: wake at least every W us (and whenever a frame can be
//                     read) and run the ticks that fell due, each with its own time stamp
//                     (default 1000; 0 = wake for every tick)
//   --holdback-us H   real-time mode: node time trails wall time by H us (default 0), for a
//                     host whose receive path makes frames readable long after their time
//                     stamp; every purely time-driven event (watchdog, heartbeat) is late by H
//   --stall-us M      real-time mode: a wake-up more than M us behind the next due tick is a
//                     stalled loop (default 50000: the drive board's IWDG time): the app's
//                     OnStall() runs, the missed ticks are skipped, not replayed
//   --rt-priority P   real-time mode: SCHED_FIFO priority P where the host permits it
//                     (default 0 = normal scheduling; SCHED_FIFO was measured to starve the
//                     rest of a User-Mode Linux guest into RT throttling)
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
  uint32_t holdback_us = 0;
  uint32_t stall_us = 50000;
  int rt_priority = 0;
  bool free_run = false;
  bool accept_all = false;
  double duration_s = 0.0;
  bool verbose = false;
};

// Parses the common options (CLI11, sim_board/apps/cli) and the node's own, which `extra` adds
// to the command line.  --help prints the usage and exits 0; false (message on stderr) on any
// bad command line: the caller exits 2.
using ExtraOptions = std::function<void(CLI::App& app)>;
bool ParseNodeOptions(int argc, char** argv, const char* usage, NodeOptions* out, const ExtraOptions& extra = {});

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
  uint64_t skipped_ticks = 0;  // ticks dropped because the loop stalled (> --stall-us behind)
  uint64_t stalls = 0;         // wake-ups that found the loop stalled
  uint64_t max_lateness_us = 0;  // worst wall-time lag of a wake-up behind its due tick
  uint64_t lateness_us = 0;      // that lag at the latest wake-up
};

// The statistics of the running loop (for status lines printed from inside step).
const LoopStats& CurrentLoopStats();

// Calls step(now_us) once per tick_us of node time.  Real-time mode keeps node time locked
// to CLOCK_MONOTONIC (node time = wall time since the start, minus --holdback-us): it runs
// whether frames arrive or not, so a silent bus trips a watchdog on time.  Free-run mode never
// sleeps.  Returns when g_stop is set, step returns false, or the duration has elapsed.
//   hooks.wake(ctx)               before each burst of ticks (real time) or once per wake_us of
//                                 node time (free-run): move the received frames in.
//   hooks.pending(ctx)            after a burst: frames read wait for a tick not yet run (the
//                                 loop then wakes at that tick, not at the wake grid).
//   hooks.deadline(ctx)           after a burst: node time of the app's next time-driven event
//                                 (UINT64_MAX: none); the loop wakes for its tick.
//   hooks.wait(ctx, until_mono_ns) real time: sleep until that CLOCK_MONOTONIC time or until a
//                                 frame can be read, whichever is first (null: sleep).  A frame
//                                 is then handed to the node at the first tick at or after its
//                                 arrival, within one tick and without waiting for the wake grid.
//   hooks.stall(ctx, now, behind) a wake-up found the loop `behind` us (> --stall-us) behind
//                                 (the process was stopped or starved): called at node time
//                                 `now` (the missed ticks skipped) before any tick runs.
struct LoopHooks {
  void (*wake)(void* ctx) = nullptr;
  bool (*pending)(void* ctx) = nullptr;
  uint64_t (*deadline)(void* ctx) = nullptr;  // node time of the app's next time-driven event
  void (*wait)(void* ctx, int64_t until_mono_ns) = nullptr;
  void (*stall)(void* ctx, uint64_t now_us, uint64_t behind_us) = nullptr;
};
LoopStats RunLoop(const NodeOptions& o, LoopClock* clock, bool (*step)(uint64_t now_us, void* ctx),
                  void* ctx, const LoopHooks& hooks = LoopHooks{});

}  // namespace node_runtime
