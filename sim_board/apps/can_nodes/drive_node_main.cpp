// drive_node --bus IFACE --node N [--joint rotary|linear] [--free-run] ...
// One CiA 402 joint drive (canopen::DriveNode) on SocketCAN, driving a simulated DC motor
// (sim::SimJointHardware).  Each tick: DriveNode::Step(now), then the plant advances one tick.
// Signals: SIGTERM/SIGINT stop; SIGUSR1 sets the gate-driver fault input, SIGUSR2 clears it
// (to exercise the PWM-driver-fault reaction from a HIL test).
#include <csignal>
#include <cstdio>
#include <string>

#include "firmware/canopen/drive_node.hpp"
#include "sim_board/apps/can_nodes/node_runtime.hpp"
#include "sim_board/apps/can_nodes/paced_port.hpp"
#include "sim_board/can/socket_can_port.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"

namespace {

const char* kUsage =
    "usage: drive_node --bus IFACE --node N [--joint rotary|linear] [--serial S] [--accept-all]\n"
    "       [--tick-us T (100)] [--wake-us W (1000)] [--holdback-us H (10000)] [--free-run] [--duration S] [--verbose]\n"
    "A CiA 402 CSP drive on a simulated motor.  ERM: node 2 = d1 (linear), 3, 4 = theta2, theta3.\n"
    "SIGUSR1 / SIGUSR2 set / clear the simulated gate-driver fault input.\n";

volatile std::sig_atomic_t g_driver_fault = 0;
void OnUsr1(int) { g_driver_fault = 1; }
void OnUsr2(int) { g_driver_fault = 0; }

struct Extra {
  std::string joint;  // empty: by node id
  uint32_t serial = 0;
};

bool ParseExtra(const std::string& name, const char* v, void* ctx) {
  auto* e = static_cast<Extra*>(ctx);
  if (v == nullptr) return false;
  if (name == "--joint") {
    e->joint = v;
    return e->joint == "rotary" || e->joint == "linear";
  }
  if (name == "--serial") {
    char* end = nullptr;
    e->serial = static_cast<uint32_t>(std::strtoul(v, &end, 0));
    return end != v && *end == '\0';
  }
  return false;
}

// ERM joints (DESIGN.md §5): 111:1 gearboxes, d1 on a 20 mm lead screw.
sim::DcMotorParams MotorFor(bool linear) {
  sim::DcMotorParams p;
  if (linear) {
    p.lead_m_per_rev = 0.020;
    p.load_inertia = 0.5;   // kg carried by the slide
    p.load_viscous = 50.0;  // N s/m
  } else {
    p.load_viscous = 0.5;   // Nm s/rad at the joint (gearbox, bearings)
  }
  return p;
}

struct App {
  can_nodes::PacedSocketPort* port;
  const can_nodes::LoopClock* clock;
  bool free_run;
  canopen::DriveNode* node;
  sim::SimJointHardware* hw;
  double tick_s;
  bool verbose;
  uint64_t next_report_us = 1000000;
  bool reported_fault = false;
};

uint64_t Wake(void* ctx) {
  auto* a = static_cast<App*>(ctx);
  a->port->SetTimeBase(a->clock->origin_mono_us(), a->free_run);
  return a->port->Refill();
}

bool Step(uint64_t now_us, void* ctx) {
  auto* a = static_cast<App*>(ctx);
  a->port->SetNodeTime(now_us);
  a->hw->pwm.InjectDriverFault(g_driver_fault != 0);
  a->node->Step(now_us);
  a->hw->StepPlant(a->tick_s);
  // A status line every second, and at once when a fault appears (for HIL diagnostics).
  const bool fault_now = a->node->faults().Any();
  const bool fault_edge = fault_now && !a->reported_fault;
  a->reported_fault = fault_now;
  if (a->verbose && (now_us >= a->next_report_us || fault_edge)) {
    if (now_us >= a->next_report_us) a->next_report_us += 1000000;
    const can_nodes::LoopStats& ls = can_nodes::CurrentLoopStats();
    std::printf("t=%.1f nmt=0x%02x state=%s sw=0x%04x pos=%.6f duty=%.3f fault=%u "
                "sync_us=%u watchdog_us=%u late=%llu worst_lag_us=%llu skipped=%llu\n",
                static_cast<double>(now_us) * 1e-6, static_cast<unsigned>(a->node->nmt_state()),
                canopen::Cia402StateName(a->node->drive_state()), a->node->Statusword(),
                a->hw->motor.JointPosition(), static_cast<double>(a->hw->pwm.duty()),
                static_cast<unsigned>(a->node->faults().First()), a->node->SyncPeriodUs(),
                a->node->WatchdogTimeoutUs(),
                static_cast<unsigned long long>(ls.late_wakeups),
                static_cast<unsigned long long>(ls.max_lateness_us),
                static_cast<unsigned long long>(ls.skipped_ticks));
    std::fflush(stdout);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  can_nodes::NodeOptions o;
  o.tick_us = 100;  // the joint loop at 10 kHz
  Extra extra;
  if (!can_nodes::ParseNodeOptions(argc, argv, kUsage, &o, ParseExtra, &extra)) return 2;
  const bool linear = extra.joint.empty() ? o.node == 2 : extra.joint == "linear";

  can_nodes::InstallStopHandlers();
  std::signal(SIGUSR1, OnUsr1);
  std::signal(SIGUSR2, OnUsr2);

  sim::SocketCanPort port;
  std::string err;
  if (!port.Open(o.bus.c_str(), &err)) {
    std::fprintf(stderr, "drive_node: %s\n", err.c_str());
    return 1;
  }
  if (!o.accept_all) {
    // NMT, SYNC, our RPDO1 and SDO requests, every heartbeat (0x1016 may name any producer).
    const uint16_t id = static_cast<uint16_t>(o.node);
    const sim::CanFilter filters[] = {{0x000, 0x7FF}, {0x080, 0x7FF},
                                      {static_cast<uint16_t>(0x200 + id), 0x7FF},
                                      {static_cast<uint16_t>(0x600 + id), 0x7FF}, {0x700, 0x780}};
    port.SetFilters(filters, sizeof filters / sizeof filters[0]);
  }
  sim::SimJointHardware hw(MotorFor(linear));

  canopen::DriveNodeConfig cfg;
  cfg.node_id = static_cast<uint8_t>(o.node);
  cfg.serial = extra.serial != 0 ? extra.serial : static_cast<uint32_t>(o.node);
  cfg.hw.loop_hz = 1e6F / static_cast<float>(o.tick_us);
  cfg.hw.encoder.counts_per_motor_rev = hw.motor.params().encoder_counts_per_rev;
  cfg.hw.encoder.gear_ratio = static_cast<float>(hw.motor.params().gear_ratio);
  cfg.hw.encoder.units_per_output_rev = linear ? static_cast<float>(hw.motor.params().lead_m_per_rev)
                                               : 6.2831853F;
  // Frames are taken from the socket once per wake-up and released at their arrival tick.
  can_nodes::LoopClock clock;
  can_nodes::PacedSocketPort buffered(&port);
  canopen::DriveNode node(cfg, &buffered, &hw.encoder, &hw.pwm, &hw.brake);

  App app{&buffered, &clock, o.free_run, &node, &hw, static_cast<double>(o.tick_us) * 1e-6, o.verbose};
  node.Boot(0);
  if (o.verbose) {
    std::printf("drive_node %d on %s: %s joint, tick %u us, %s\n", o.node, o.bus.c_str(),
                linear ? "linear" : "rotary", o.tick_us, o.free_run ? "free-running" : "real time");
    std::fflush(stdout);
  }
  const can_nodes::LoopStats st = can_nodes::RunLoop(o, &clock, Step, &app, Wake);
  if (o.verbose) {
    std::printf("drive_node %d: %llu ticks, %llu wake-ups, %llu late, %llu skipped\n", o.node,
                static_cast<unsigned long long>(st.ticks), static_cast<unsigned long long>(st.wakeups),
                static_cast<unsigned long long>(st.late_wakeups),
                static_cast<unsigned long long>(st.skipped_ticks));
  }
  return 0;
}
