#include "sim_board/apps/node_runtime/node_runtime.hpp"

#include <sched.h>
#include <time.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace node_runtime {

volatile std::sig_atomic_t g_stop = 0;

namespace {
void OnStop(int) { g_stop = 1; }

int64_t MonoNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<int64_t>(ts.tv_sec) * 1000000000 + ts.tv_nsec;
}

void SleepUntilNs(int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1000000000);
  ts.tv_nsec = static_cast<long>(t_ns % 1000000000);
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) != 0 && !g_stop) {
  }
}
// A node executable stands for a board whose loop runs from a timer interrupt: where the host
// permits (root, CAP_SYS_NICE, RLIMIT_RTPRIO; always inside User-Mode Linux), SCHED_FIFO so
// other processes cannot delay its ticks; otherwise plain scheduling, silently.  The loop
// sleeps between ticks, so it never starves the machine.
void RequestRealTimePriority(const NodeOptions& o) {
  if (o.rt_priority == 0) return;
  sched_param sp{};
  sp.sched_priority = o.rt_priority;
  (void)sched_setscheduler(0, SCHED_FIFO, &sp);
}
}  // namespace

void InstallStopHandlers() {
  struct sigaction sa {};
  sa.sa_handler = OnStop;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGTERM, &sa, nullptr);
  sigaction(SIGINT, &sa, nullptr);
}

bool ParseNodeOptions(int argc, char** argv, const char* usage, NodeOptions* o, const ExtraOptions& extra) {
  const char* slash = std::strrchr(argv[0], '/');
  CLI::App app{usage, slash != nullptr ? slash + 1 : argv[0]};
  app.add_option("--bus", o->bus, "SocketCAN interface")->required();
  CLI::Option* node = app.add_option("--node", o->node, "CANopen node id")->check(cli::Integer(1, 127));
  if (o->node < 0) node->required();
  app.add_option("--tick-us", o->tick_us, "step period (us)")->check(cli::Integer(1, 1000000));
  app.add_option("--wake-us", o->wake_us, "real time: wake every W us (0: every tick)")->check(cli::Integer(0, 1000000));
  app.add_option("--holdback-us", o->holdback_us, "real time: node time may trail wall time by H us")
      ->check(cli::Integer(0, 100000));
  app.add_option("--rt-priority", o->rt_priority, "SCHED_FIFO priority (0: none)")->check(cli::Integer(0, 99));
  app.add_option("--stall-us", o->stall_us, "a loop stalled this long resets the node (as its IWDG)")
      ->check(cli::Integer(1000, 10000000));
  app.add_flag("--accept-all", o->accept_all, "no receive filter on the socket");
  app.add_flag("--free-run", o->free_run, "never sleep: simulated time as fast as the CPU allows");
  app.add_option("--duration", o->duration_s, "exit after S s of node time (0: until SIGTERM)")
      ->check(cli::Number(0.0, 1e7));
  app.add_flag("-v,--verbose", o->verbose, "a status line every second of node time");
  if (extra) extra(app);
  const int rc = cli::Parse(app, argc, argv);
  if (rc == 0) std::exit(0);  // --help
  return rc < 0;
}

namespace {
LoopStats g_stats;
}
const LoopStats& CurrentLoopStats() { return g_stats; }

LoopStats RunLoop(const NodeOptions& o, LoopClock* clock, bool (*step)(uint64_t, void*), void* ctx,
                  const LoopHooks& hooks) {
  LoopStats& st = g_stats;
  st = LoopStats{};
  const uint64_t tick = o.tick_us;
  const uint64_t end_us =
      o.duration_s > 0.0 ? static_cast<uint64_t>(o.duration_s * 1e6) : UINT64_MAX;
  if (!o.free_run) RequestRealTimePriority(o);
  const int64_t t0 = MonoNs();
  clock->SetOrigin(t0 / 1000);
  if (hooks.wake != nullptr) hooks.wake(ctx);  // lets the caller pick up the time base
  uint64_t node_us = 0;  // time of the next tick
  const uint64_t wake = o.wake_us == 0 ? tick : (o.wake_us < tick ? tick : o.wake_us);
  uint64_t next_free_wake = 0;
  while (!g_stop && node_us < end_us) {
    if (o.free_run) {
      if (node_us >= next_free_wake) {
        if (hooks.wake != nullptr) hooks.wake(ctx);
        next_free_wake += wake;
      }
      clock->Set(node_us);
      if (!step(node_us, ctx)) break;
      ++st.ticks;
      node_us += tick;
      continue;
    }
    // Wall time first, then the frames: everything the kernel stamped up to now and made
    // readable is in before the ticks up to now run.
    const int64_t now_ns = MonoNs() - t0;
    const uint64_t wall_us = static_cast<uint64_t>(now_ns / 1000);
    const uint64_t horizon = wall_us > o.holdback_us ? wall_us - o.holdback_us : 0;
    st.lateness_us = horizon > node_us ? horizon - node_us : 0;
    if (st.lateness_us > st.max_lateness_us) st.max_lateness_us = st.lateness_us;
    if (horizon > node_us + o.stall_us) {
      // Stalled (stopped, starved, in a debugger) for longer than the board's IWDG allows:
      // the app reacts as the board's reset would, and the missed ticks are skipped rather
      // than replayed as a burst that would look like a flood of frames.
      ++st.stalls;
      const uint64_t behind = horizon - node_us;
      const uint64_t skip = behind / tick;
      st.skipped_ticks += skip;
      node_us += skip * tick;
      clock->Set(node_us);
      if (hooks.stall != nullptr) hooks.stall(ctx, node_us, behind);
    }
    if (hooks.wake != nullptr) hooks.wake(ctx);
    if (horizon > node_us + wake + tick) ++st.late_wakeups;
    while (node_us <= horizon && node_us < end_us) {
      clock->Set(node_us);
      if (!step(node_us, ctx)) return st;
      ++st.ticks;
      node_us += tick;
    }
    ++st.wakeups;
    const bool pending = hooks.pending != nullptr && hooks.pending(ctx);
    // Next wake-up: the next wall-time wake grid point (absolute: no drift), or the next tick
    // while a frame read waits for its tick, or the app's next deadline's tick if sooner (a
    // watchdog trips at its tick, not at the next grid point), or earlier when a frame can be
    // read.
    uint64_t next_wake = pending ? node_us : ((wall_us / wake) + 1) * wake;
    if (hooks.deadline != nullptr) {
      const uint64_t d = hooks.deadline(ctx);
      if (d < next_wake) next_wake = d <= node_us ? node_us : node_us + (d - node_us + tick - 1) / tick * tick;
    }
    const int64_t until_ns = t0 + static_cast<int64_t>(next_wake + o.holdback_us) * 1000;
    if (hooks.wait != nullptr) {
      hooks.wait(ctx, until_ns);
    } else {
      SleepUntilNs(until_ns);
    }
  }
  return st;
}

}  // namespace node_runtime
