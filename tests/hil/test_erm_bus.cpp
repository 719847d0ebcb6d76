// The ERM's bus over vcan: drives 2..4 and the wrist node 5 as processes, this test as the
// master sending three RPDO1 and a SYNC each period.  Counts every frame on the wire
// (worst-case stuffed bits), checks that each SYNC got its four TPDOs, and gives the load the
// measured bits per SYNC period make at the default 500 Hz on 1 Mbit/s.
#include <cstdio>
#include <memory>
#include <string>

#include "CppUTest/TestHarness.h"
#include "sim_board/can/can_bits.hpp"
#include "tests/hil/canopen_client.hpp"

TEST_GROUP(ErmBus){};

TEST(ErmBus, PeriodicTrafficMeasuredOnVcanGivesUnderHalfLoadAt500Hz) {
  sim::SocketCanPort port;
  std::string err;
  CHECK_TEXT(port.Open(hil::Interface(), &err), err.c_str());
  CHECK(port.SetReceiveBuffer(8 << 20));  // this thread may be descheduled: keep every frame
  hil::CanopenClient c(&port);
  std::unique_ptr<hil::NodeProcess> nodes[4];
  for (int n = 2; n <= 5; ++n) {
    nodes[n - 2].reset(new hil::NodeProcess);
    // Wake every 10 ms: four node processes and the master share the guest's one CPU, and
    // under UML each system call costs host context switches.  --stall-us 10 s: this test
    // counts frames, and a busy CI host can deschedule the whole guest for more than the
    // drive's 50 ms IWDG time; a node reset by that (boot-up, pre-operational, no TPDO) would
    // be the host's scheduling, not the bus (hil_cia402_master tests the stall reset itself).
    const bool ok = n <= 4 ? nodes[n - 2]->Start(hil::BinPath("drive_node"),
                                                 {"--bus", hil::Interface(), "--node", std::to_string(n),
                                                  "--wake-us", "10000", "--stall-us", "10000000"})
                           : nodes[n - 2]->Start(hil::BinPath("wrist_node"),
                                                 {"--bus", hil::Interface(), "--wake-us", "10000"});
    CHECK(ok);
  }
  for (int n = 2; n <= 5; ++n) {
    CHECK_TEXT(c.HeartbeatBecomes(static_cast<uint8_t>(n), 0x7F, 10000000), nodes[n - 2]->Log().c_str());
  }
  CHECK(c.Nmt(0x01, 0));
  for (int n = 2; n <= 5; ++n) CHECK(c.HeartbeatBecomes(static_cast<uint8_t>(n), 0x05));

  // 100 Hz, not the default 500 Hz: a one-CPU UML guest on a busy host cannot carry five
  // processes at 500 Hz without dropping frames in its sockets (measured: the master sent
  // ~500 SYNC/s, receivers got ~40).  The load at 500 Hz follows from the bits per period.
  constexpr uint32_t kPeriodUs = 10000;
  hil::CyclicMaster master({2, 3, 4}, kPeriodUs);
  hil::Drain(&port);
  CHECK(master.Start());
  // Count what the master sends too: this socket sees every frame on vcan0 but its own.
  hal::CanFrame f;
  uint64_t bits = 0;
  uint64_t periodic_bits = 0;
  uint32_t frames = 0, syncs = 0, tpdos = 0, rpdos = 0, other = 0;
  const int64_t t0 = sim::MonotonicMicros();
  const int64_t t_end = t0 + 2000000;
  while (sim::MonotonicMicros() < t_end) {
    if (!port.ReceiveWait(&f, t_end - sim::MonotonicMicros())) break;
    bits += sim::CanFrameBitsWorstCase(f);
    ++frames;
    if (f.id == 0x080 || (f.id >= 0x182 && f.id <= 0x185) || (f.id >= 0x202 && f.id <= 0x204)) {
      periodic_bits += sim::CanFrameBitsWorstCase(f);
    }
    if (f.id == 0x080) {
      ++syncs;
    } else if (f.id >= 0x182 && f.id <= 0x185) {
      ++tpdos;
    } else if (f.id >= 0x202 && f.id <= 0x204) {
      ++rpdos;
    } else {
      ++other;  // heartbeats
    }
  }
  const int64_t elapsed = sim::MonotonicMicros() - t0;
  master.Stop();
  const uint32_t master_sent = master.syncs();
  // The answers to the last SYNCs are still in flight: collect them (for the per-period
  // count, not the time-based load).
  const int64_t t_tail = sim::MonotonicMicros() + 300000;
  while (port.ReceiveWait(&f, t_tail - sim::MonotonicMicros())) {
    if (f.id == 0x080) ++syncs, periodic_bits += sim::CanFrameBitsWorstCase(f);
    if (f.id >= 0x202 && f.id <= 0x204) ++rpdos, periodic_bits += sim::CanFrameBitsWorstCase(f);
    if (f.id >= 0x182 && f.id <= 0x185) ++tpdos, periodic_bits += sim::CanFrameBitsWorstCase(f);
  }
  const double sync_hz = 1e6 * syncs / static_cast<double>(elapsed);
  const double load = static_cast<double>(sim::CanBusLoad(bits, static_cast<uint64_t>(elapsed), 1000000));
  // The periodic frames per SYNC period, measured: bits of SYNC, RPDO and TPDO frames over
  // the SYNCs.  At 500 Hz that is the load the ERM map puts on the bus, whatever rate a
  // loaded UML guest achieved here.  Computed: 55 + 6 x 115 + 135 = 880 bits.
  const double bits_per_period = static_cast<double>(periodic_bits) / syncs;
  const double load_at_500 = bits_per_period * 500.0 / 1e6 + 40.0 * 65 / 1e6;  // + heartbeats
  std::printf("\nvcan: %u frames in %.3f s, SYNC %.1f Hz (master sent %u at 100 Hz, %u refused),"
              " TPDO %u, RPDO %u, other %u; load at that rate %.4f; %.1f bits per SYNC period"
              " (computed 880) -> %.4f of 1 Mbit/s at 500 Hz (computed 0.4426)\n",
              frames, static_cast<double>(elapsed) * 1e-6, sync_hz, master_sent, master.send_failures(),
              tpdos, rpdos, other, load, bits_per_period, load_at_500);
  CHECK(syncs >= 20);
  UNSIGNED_LONGS_EQUAL(0, port.ErrorCounters().rx_overruns);  // the count is complete
  // Every SYNC is answered by the three drives and the wrist.
  UNSIGNED_LONGS_EQUAL(3 * syncs, rpdos);
  for (auto& n : nodes) n->Stop();
  std::string logs;
  for (int n = 2; n <= 5; ++n) logs += "node " + std::to_string(n) + ":\n" + nodes[n - 2]->Log();
  CHECK_TEXT(tpdos <= 4 * syncs, logs.c_str());
  CHECK_TEXT(tpdos + 4 >= 4 * syncs, logs.c_str());  // the first SYNC may precede a node's operational state
  DOUBLES_EQUAL(880.0, bits_per_period, 880.0 * 0.01);
  CHECK(load_at_500 <= 0.5);
  CHECK(load <= 0.5);
}
