// The whole joint-drive node: any interleaving of frames, ticks, hardware fault inputs and
// encoder motion.  Safety invariants checked after every step:
//   * the bridge is enabled only in Operation enabled / Quick stop active;
//   * in Fault the duty is zero, the bridge disabled and the brake engaged;
//   * after a Tick, a latched fault always means CiA 402 Fault.
// Input records (op byte, then its operands):
//   op&3 == 0  a frame (id chosen by (op>>2)&7 from kIds, 7 = id from the input), see ReadFrame
//   op&3 == 1  1 + ((op>>2)&15) joint ticks of 100 us
//   op&3 == 2  hardware inputs: bit 2 encoder fault, 3 driver fault, 4 CAN tx full, 5 bus-off
//   op&3 == 3  bit 2 set: time jump of U16 microseconds then one Step; else encoder += I8
#include <cstdio>
#include <cstdlib>

#include "firmware/canopen/drive_node.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace {
class Enc final : public hal::Encoder {
 public:
  uint32_t RawCount() const override { return raw & 0xFFFF; }
  uint8_t CounterBits() const override { return 16; }
  bool SignalFault() const override { return fault; }
  uint32_t raw = 1000;
  bool fault = false;
};
class Pwm final : public hal::PwmChannel {
 public:
  void SetDuty(float d) override { duty = d; }
  void Enable(bool on) override { enabled = on; }
  bool Enabled() const override { return enabled; }
  bool DriverFault() const override { return fault; }
  float duty = 0.0F;
  bool enabled = false;
  bool fault = false;
};
class Out final : public hal::DigitalOutput {
 public:
  void Set(bool a) override { v = a; }
  bool Get() const override { return v; }
  bool v = true;
};
class Port final : public hal::CanPort {
 public:
  bool Send(const hal::CanFrame& f) override {
    FUZZ_REQUIRE(f.dlc <= 8 && f.id <= 0x7FF);
    return !full;
  }
  bool Receive(hal::CanFrame*) override { return false; }
  hal::CanBusState BusState() const override { return state; }
  hal::CanErrorCounters ErrorCounters() const override { return {}; }
  bool full = false;
  hal::CanBusState state = hal::CanBusState::kErrorActive;
};

using S = canopen::Cia402State;
// How often each CiA 402 state was seen: printed at exit with FUZZ_STATS=1, to confirm the
// fuzzer reaches the enabled states and not only Switch on disabled.
unsigned long g_seen[8] = {};
void PrintStats() {
  std::fprintf(stderr, "drive states seen:");
  for (unsigned long n : g_seen) std::fprintf(stderr, " %lu", n);
  std::fprintf(stderr, "\n");
}
void CheckOutputs(const canopen::DriveNode& n, const Pwm& pwm, const Out& brake) {
  const S s = n.drive_state();
  ++g_seen[static_cast<int>(s) & 7];
  if (pwm.enabled) FUZZ_REQUIRE(s == S::kOperationEnabled || s == S::kQuickStopActive);
  if (s == S::kFault) FUZZ_REQUIRE(!pwm.enabled && pwm.duty == 0.0F && brake.v);
  FUZZ_REQUIRE(pwm.duty >= -1.0F && pwm.duty <= 1.0F);
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  constexpr uint8_t kId = 2;
  static bool registered = false;
  if (!registered) {
    registered = true;
    if (std::getenv("FUZZ_STATS") != nullptr) std::atexit(PrintStats);
  }
  Enc enc;
  Pwm pwm;
  Out brake;
  Port port;
  canopen::DriveNodeConfig cfg;
  cfg.node_id = kId;
  canopen::DriveNode node(cfg, &port, &enc, &pwm, &brake);
  uint64_t now = 0;
  node.Boot(now);
  node.Tick(now += 100);
  fuzz::Reader r{data, size};
  static const uint16_t kIds[] = {0x000, 0x080, 0x202, 0x602, 0x701, 0x702, 0x203};
  while (!r.Empty()) {
    const uint8_t op = r.U8();
    switch (op & 3) {
      case 0: {
        const uint8_t which = (op >> 2) & 7;
        const hal::CanFrame f = fuzz::ReadFrame(&r, which < 7 ? kIds[which] : 0xFFFF);
        node.HandleFrame(f, now);
        CheckOutputs(node, pwm, brake);
        break;
      }
      case 1: {
        // A few 100 us joint ticks (bounded, so inputs stay fast to execute; long silences
        // come from the time jump below).
        const int ticks = 1 + ((op >> 2) & 0x0F);
        for (int i = 0; i < ticks; ++i) {
          node.Step(now += 100);
          CheckOutputs(node, pwm, brake);
          if (node.faults().Any()) FUZZ_REQUIRE(node.drive_state() == S::kFault);
        }
        break;
      }
      case 2:
        enc.fault = (op & 0x04) != 0;
        pwm.fault = (op & 0x08) != 0;
        port.full = (op & 0x10) != 0;
        port.state = (op & 0x20) != 0 ? hal::CanBusState::kBusOff : hal::CanBusState::kErrorActive;
        break;
      default:
        if ((op & 0x04) != 0) {
          // Time jump: up to 65 ms pass before the next Step (watchdog, heartbeat timeouts).
          node.Step(now += r.U16());
          CheckOutputs(node, pwm, brake);
          if (node.faults().Any()) FUZZ_REQUIRE(node.drive_state() == S::kFault);
        } else {
          enc.raw += static_cast<uint32_t>(static_cast<int8_t>(r.U8()));
        }
        break;
    }
  }
  return 0;
}
