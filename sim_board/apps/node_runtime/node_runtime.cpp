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

bool ParseU32(const char* s, uint32_t* out) {
  char* end = nullptr;
  const unsigned long v = std::strtoul(s, &end, 0);
  if (end == s || *end != '\0' || v > 0xFFFFFFFFul) return false;
  *out = static_cast<uint32_t>(v);
  return true;
}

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

bool ParseNodeOptions(int argc, char** argv, const char* usage, NodeOptions* o, ExtraOption extra,
                      void* ctx) {
  auto fail = [&](const char* why, const char* what) {
    std::fprintf(stderr, "%s: %s%s%s\n%s", argv[0], why, what ? " " : "", what ? what : "", usage);
    return false;
  };
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const char* v = i + 1 < argc ? argv[i + 1] : nullptr;
    uint32_t u = 0;
    if (a == "--help" || a == "-h") {
      std::fputs(usage, stdout);
      std::exit(0);
    } else if (a == "--bus") {
      if (!v) return fail("missing value for", "--bus");
      o->bus = v;
      ++i;
    } else if (a == "--node") {
      if (!v || !ParseU32(v, &u) || u < 1 || u > 127) return fail("--node needs 1..127, got", v);
      o->node = static_cast<int>(u);
      ++i;
    } else if (a == "--tick-us") {
      if (!v || !ParseU32(v, &u) || u == 0) return fail("--tick-us needs a positive integer, got", v);
      o->tick_us = u;
      ++i;
    } else if (a == "--wake-us") {
      if (!v || !ParseU32(v, &u)) return fail("--wake-us needs an integer, got", v);
      o->wake_us = u;
      ++i;
    } else if (a == "--duration") {
      char* end = nullptr;
      if (!v) return fail("missing value for", "--duration");
      o->duration_s = std::strtod(v, &end);
      if (end == v || *end != '\0' || !(o->duration_s >= 0.0)) return fail("bad --duration", v);
      ++i;
    } else if (a == "--holdback-us") {
      if (!v || !ParseU32(v, &u) || u > 100000) return fail("--holdback-us needs 0..100000, got", v);
      o->holdback_us = u;
      ++i;
    } else if (a == "--rt-priority") {
      if (!v || !ParseU32(v, &u) || u > 99) return fail("--rt-priority needs 0..99, got", v);
      o->rt_priority = static_cast<int>(u);
      ++i;
    } else if (a == "--stall-us") {
      if (!v || !ParseU32(v, &u) || u < 1000 || u > 10000000) return fail("--stall-us needs 1000..10000000, got", v);
      o->stall_us = u;
      ++i;
    } else if (a == "--accept-all") {
      o->accept_all = true;
    } else if (a == "--free-run") {
      o->free_run = true;
    } else if (a == "--verbose" || a == "-v") {
      o->verbose = true;
    } else if (extra != nullptr && a.rfind("--", 0) == 0) {
      // Flags first, then options with a value.
      if (extra(a, nullptr, ctx)) continue;
      if (v != nullptr && extra(a, v, ctx)) {
        ++i;
        continue;
      }
      return fail("bad option or value:", argv[i]);
    } else {
      return fail("unknown argument", argv[i]);
    }
  }
  if (o->bus.empty()) return fail("--bus IFACE is required", nullptr);
  if (o->node < 0) return fail("--node N is required", nullptr);
  return true;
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
