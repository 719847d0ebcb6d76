// wrist_node --bus IFACE [--node 5] [--theta4 RAD] [--theta5 RAD] [--sway-hz F]
// The passive-wrist encoder node on SocketCAN.  The "plant" is the wrist's two angles: fixed
// values, or a slow sway of 0.1 rad around them (a hand moving the camera).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "sim_board/apps/can_nodes/node_runtime.hpp"
#include "firmware/canopen/wrist_encoder_node.hpp"
#include "sim_board/apps/can_nodes/paced_port.hpp"
#include "sim_board/can/socket_can_port.hpp"

namespace {

const char* kUsage =
    "usage: wrist_node --bus IFACE [--node N (5)] [--theta4 RAD] [--theta5 RAD] [--sway-hz F] [--accept-all]\n"
    "       [--tick-us T (1000)] [--wake-us W] [--holdback-us H] [--free-run] [--duration S] [--verbose]\n"
    "Publishes theta4, theta5 (INTEGER32 micro-radians) in TPDO1 0x180+N at every SYNC.\n";

struct Extra {
  double theta4 = 0.0;
  double theta5 = -0.5;
  double sway_hz = 0.0;
};

bool ParseExtra(const std::string& name, const char* v, void* ctx) {
  auto* e = static_cast<Extra*>(ctx);
  double* target = name == "--theta4" ? &e->theta4 : name == "--theta5" ? &e->theta5
                 : name == "--sway-hz" ? &e->sway_hz : nullptr;
  if (target == nullptr || v == nullptr) return false;
  char* end = nullptr;
  *target = std::strtod(v, &end);
  return end != v && *end == '\0' && std::isfinite(*target);
}

struct App {
  can_nodes::PacedSocketPort* port;
  const can_nodes::LoopClock* clock;
  bool free_run;
  canopen::WristEncoderNode* node;
  Extra extra;
  bool verbose;
  uint64_t next_report_us = 1000000;
};

uint64_t Wake(void* ctx) {
  auto* a = static_cast<App*>(ctx);
  a->port->SetTimeBase(a->clock->origin_mono_us(), a->free_run);
  return a->port->Refill();
}

bool Step(uint64_t now_us, void* ctx) {
  auto* a = static_cast<App*>(ctx);
  a->port->SetNodeTime(now_us);
  const double t = static_cast<double>(now_us) * 1e-6;
  const double sway = a->extra.sway_hz > 0.0 ? 0.1 * std::sin(2.0 * M_PI * a->extra.sway_hz * t) : 0.0;
  a->node->SetAngles(static_cast<float>(a->extra.theta4 + sway),
                     static_cast<float>(a->extra.theta5 - 0.5 * sway));
  a->node->Step(now_us);
  if (a->verbose && now_us >= a->next_report_us) {
    a->next_report_us += 1000000;
    const auto& c = a->node->counters();
    std::printf("t=%.1f nmt=0x%02x syncs=%u tpdos=%u bad=%u\n", t,
                static_cast<unsigned>(a->node->nmt_state()), c.syncs, c.tpdos,
                c.bad_dlc + c.nmt_bad + c.unknown_cob_id);
    std::fflush(stdout);
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  can_nodes::NodeOptions o;
  o.node = canopen::WristEncoderNode::kDefaultNodeId;
  o.tick_us = 1000;
  Extra extra;
  if (!can_nodes::ParseNodeOptions(argc, argv, kUsage, &o, ParseExtra, &extra)) return 2;
  can_nodes::InstallStopHandlers();
  sim::SocketCanPort port;
  std::string err;
  if (!port.Open(o.bus.c_str(), &err)) {
    std::fprintf(stderr, "wrist_node: %s\n", err.c_str());
    return 1;
  }
  if (!o.accept_all) {
    const uint16_t id = static_cast<uint16_t>(o.node);
    const sim::CanFilter filters[] = {{0x000, 0x7FF}, {0x080, 0x7FF},
                                      {static_cast<uint16_t>(0x600 + id), 0x7FF}};
    port.SetFilters(filters, sizeof filters / sizeof filters[0]);
  }
  can_nodes::LoopClock clock;
  can_nodes::PacedSocketPort buffered(&port);
  canopen::WristEncoderNode node(static_cast<uint8_t>(o.node), &buffered);
  App app{&buffered, &clock, o.free_run, &node, extra, o.verbose};
  node.SetAngles(static_cast<float>(extra.theta4), static_cast<float>(extra.theta5));
  node.Boot(0);
  const can_nodes::LoopStats st = can_nodes::RunLoop(o, &clock, Step, &app, Wake);
  if (o.verbose) {
    std::printf("wrist_node %d: %llu ticks, %llu late wake-ups\n", o.node,
                static_cast<unsigned long long>(st.ticks),
                static_cast<unsigned long long>(st.late_wakeups));
  }
  return 0;
}
