// joint_demo [--csv FILE]: the joint loop servoing the DC motor plant through a 1 rad step,
// in lockstep simulated time.  Prints a summary; with --csv writes the 10 ms trace.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "sim_board/hal_sim/host_cycle_counter.hpp"
#include "sim_board/joint_demo/joint_step_demo.hpp"

int main(int argc, char** argv) {
  const char* csv = nullptr;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--csv") == 0 && i + 1 < argc) {
      csv = argv[++i];
    } else {
      std::fprintf(stderr, "usage: joint_demo [--csv FILE]\n");
      return 2;
    }
  }
  sim::HostCycleCounter cycles;
  sim::JointStepExperiment e(&cycles, 1.0F);
  e.Run(20000);
  const double count = e.EncoderResolution();
  const double err = static_cast<double>(e.FinalPosition() - e.Target());
  const double overshoot = 100.0 * static_cast<double>(e.PeakPosition() - e.Target());
  std::printf("joint loop, 1 rad step of the output shaft (10 kHz PID, 111:1 gear, 2000 cpr)\n");
  std::printf("  %-28s %12.6f rad\n", "final position (encoder)", static_cast<double>(e.FinalPosition()));
  std::printf("  %-28s %12.6f rad\n", "final position (true)", static_cast<double>(e.TruePosition()));
  std::printf("  %-28s %12.2f counts\n", "steady-state error", err / count);
  std::printf("  %-28s %12.2f %%\n", "overshoot", overshoot);
  std::printf("  %-28s %12s\n", "faults", e.faults().Any() ? "YES" : "none");
  if (csv != nullptr) {
    FILE* f = std::fopen(csv, "w");
    if (f == nullptr) {
      std::perror(csv);
      return 1;
    }
    std::fprintf(f, "t_s,position_rad\n");
    for (uint32_t i = 0; i < e.TraceSize(); ++i) {
      std::fprintf(f, "%.3f,%.7f\n", i * 0.01, static_cast<double>(e.Trace(i)));
    }
    std::fclose(f);
    std::printf("  trace written to %s\n", csv);
  }
  const bool ok = std::fabs(err) <= count * 1.0001 && overshoot < 5.0 && !e.faults().Any();
  return ok ? 0 : 1;
}
