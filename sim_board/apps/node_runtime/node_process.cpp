#include "sim_board/apps/node_runtime/node_process.hpp"

#include <csignal>
#include <cstdio>

namespace node_runtime {

namespace {

volatile std::sig_atomic_t g_signal_input = 0;
void OnUsr1(int) { g_signal_input = 1; }
void OnUsr2(int) { g_signal_input = 0; }

struct Paced {
  const NodeOptions* o;
  LoopClock* clock;
  PacedSocketPort* port;
  NodeApp* app;
  uint64_t next_status_us = 1000000;
};

void PacedWake(void* ctx) {
  auto* p = static_cast<Paced*>(ctx);
  p->port->SetTimeBase(p->clock->origin_mono_us(), p->o->free_run);
  p->port->Refill();
}

bool PacedPending(void* ctx) { return static_cast<Paced*>(ctx)->port->Pending(); }

uint64_t PacedDeadline(void* ctx) { return static_cast<Paced*>(ctx)->app->NextDeadlineUs(); }

void PacedWait(void* ctx, int64_t until_mono_ns) {
  auto* p = static_cast<Paced*>(ctx);
  const int64_t left_us = until_mono_ns / 1000 - sim::MonotonicMicros();
  if (left_us > 0) (void)p->port->WaitReadable(left_us);
}

void PacedStall(void* ctx, uint64_t now_us, uint64_t behind_us) {
  auto* p = static_cast<Paced*>(ctx);
  p->port->SetNodeTime(now_us);
  p->app->OnStall(now_us, behind_us);
}

bool PacedStep(uint64_t now_us, void* ctx) {
  auto* p = static_cast<Paced*>(ctx);
  p->port->SetNodeTime(now_us);
  if (!p->app->Step(now_us)) return false;
  if (p->o->verbose) {
    const bool second = now_us >= p->next_status_us;
    if (second) p->next_status_us += 1000000;
    const bool asked = p->app->StatusNow();  // every tick: the app tracks its own edges
    if (second || asked) {
      p->app->PrintStatus(now_us);
      std::fflush(stdout);
    }
  }
  return true;
}

}  // namespace

LoopStats RunPaced(const NodeOptions& o, LoopClock* clock, PacedSocketPort* port, NodeApp* app) {
  Paced p{&o, clock, port, app};
  LoopHooks hooks;
  hooks.wake = PacedWake;
  hooks.pending = PacedPending;
  hooks.deadline = PacedDeadline;
  hooks.wait = PacedWait;
  hooks.stall = PacedStall;
  return RunLoop(o, clock, PacedStep, &p, hooks);
}

bool SignalInput::Read() const { return g_signal_input != 0; }

void InstallSignalInput() {
  struct sigaction sa {};
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sa.sa_handler = OnUsr1;
  sigaction(SIGUSR1, &sa, nullptr);
  sa.sa_handler = OnUsr2;
  sigaction(SIGUSR2, &sa, nullptr);
}

bool NodeProcess::Parse(int argc, char** argv, const ExtraOptions& extra) {
  if (!ParseNodeOptions(argc, argv, usage_, &o_, extra)) return false;
  InstallStopHandlers();
  return true;
}

bool NodeProcess::OpenBus(const sim::CanFilter* filters, size_t count, int receive_buffer_bytes) {
  std::string err;
  if (!socket_.Open(o_.bus.c_str(), &err)) {
    std::fprintf(stderr, "%s: %s\n", name_, err.c_str());
    return false;
  }
  if (!o_.accept_all && filters != nullptr) socket_.SetFilters(filters, count);
  if (receive_buffer_bytes > 0) socket_.SetReceiveBuffer(receive_buffer_bytes);
  return true;
}

LoopStats NodeProcess::Run(NodeApp* app, const std::string& detail) {
  if (o_.verbose) {
    std::printf("%s %d on %s: %s%stick %u us, %s\n", name_, o_.node, o_.bus.c_str(), detail.c_str(),
                detail.empty() ? "" : ", ", o_.tick_us, o_.free_run ? "free-running" : "real time");
    std::fflush(stdout);
  }
  const LoopStats st = RunPaced(o_, &clock_, &paced_, app);
  if (o_.verbose) {
    const std::string fin = app->Final();
    std::printf("%s %d: %llu ticks, %llu wake-ups, %llu late, %llu skipped, %llu stalls%s%s\n", name_, o_.node,
                static_cast<unsigned long long>(st.ticks), static_cast<unsigned long long>(st.wakeups),
                static_cast<unsigned long long>(st.late_wakeups),
                static_cast<unsigned long long>(st.skipped_ticks), static_cast<unsigned long long>(st.stalls),
                fin.empty() ? "" : "; ", fin.c_str());
    std::fflush(stdout);
  }
  return st;
}

}  // namespace node_runtime
