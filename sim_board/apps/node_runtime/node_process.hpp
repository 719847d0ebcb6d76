#pragma once
// What every node executable's main() shares (drive_node, wrist_node, erm_master, erm_robot):
// the command line, the stop signals (and SIGUSR1/SIGUSR2 as one simulated input), the
// SocketCAN socket with the node's acceptance filters, and the paced loop with its --verbose
// lines.  A main describes its node (usage, defaults, its own options, its filters), builds
// the node on port() and hands it to Run() as a NodeApp:
//
//   node_runtime::NodeProcess p("wrist_node", kUsage);
//   p.options().node = 5;  p.options().tick_us = 1000;
//   if (!p.Parse(argc, argv, [&](CLI::App& app) { app.add_option("--x", x); })) return 2;
//   if (!p.OpenBus(filters, n)) return 1;
//   canopen::WristEncoderNode node(id, p.port());  ...  WristApp app{...};
//   node.Boot(0);
//   p.Run(&app);
#include <cstddef>
#include <cstdint>
#include <string>

#include "hal/digital_io.hpp"
#include "sim_board/apps/node_runtime/node_runtime.hpp"
#include "sim_board/apps/node_runtime/paced_port.hpp"
#include "sim_board/can/socket_can_port.hpp"

namespace node_runtime {

// One node application as the loop runs it.
class NodeApp {
 public:
  // One tick at node time now_us (the port's node time is already set).  False stops the loop.
  virtual bool Step(uint64_t now_us) = 0;
  // --verbose: the node's status line, printed once every second of node time and whenever
  // StatusNow() (asked after every Step) says so.
  virtual void PrintStatus(uint64_t /*now_us*/) {}
  virtual bool StatusNow() { return false; }
  // --verbose: what the summary line after the loop adds about the node ("" for nothing).
  virtual std::string Final() const { return {}; }
  // Node time of the app's next time-driven event (a watchdog's deadline), so the loop wakes
  // for that tick and not only at the wake grid.  UINT64_MAX: none.
  virtual uint64_t NextDeadlineUs() const { return UINT64_MAX; }
  // The loop woke more than --stall-us behind its next due tick (see RunLoop), at node time
  // now_us: what the board's watchdog reset would do.  Default: nothing (the missed ticks
  // are skipped).
  virtual void OnStall(uint64_t /*now_us*/, uint64_t /*behind_us*/) {}

 protected:
  ~NodeApp() = default;
};

// RunLoop with a PacedSocketPort: each wake-up moves the socket's frames in, each tick sets the
// port's node time and steps the app; with o.verbose the app's status lines (flushed).
LoopStats RunPaced(const NodeOptions& o, LoopClock* clock, PacedSocketPort* port, NodeApp* app);

// A hal::DigitalInput that SIGUSR1 sets and SIGUSR2 clears once InstallSignalInput() ran: the
// drive's gate-driver fault input, the master's e-stop (so a HIL test can flip them).
class SignalInput final : public hal::DigitalInput {
 public:
  bool Read() const override;
};
void InstallSignalInput();

class NodeProcess {
 public:
  // name: the executable, for messages ("drive_node: ...") and the verbose lines.
  NodeProcess(const char* name, const char* usage) : name_(name), usage_(usage) {}

  // Defaults (node id, tick) go here before Parse; the parsed values after.
  NodeOptions& options() { return o_; }
  const NodeOptions& options() const { return o_; }

  // The common options (NodeOptions) and the node's own (`extra`, see ParseNodeOptions), then
  // SIGTERM/SIGINT handlers.  False: bad arguments, message and usage printed (exit status 2).
  bool Parse(int argc, char** argv, const ExtraOptions& extra = {});

  // Opens --bus.  Unless --accept-all, `filters` (what the node consumes, as a CAN
  // controller's acceptance filter; nullptr: none set, every frame).  receive_buffer_bytes > 0:
  // a larger kernel receive queue.  False: message printed (exit status 1).
  bool OpenBus(const sim::CanFilter* filters = nullptr, size_t count = 0, int receive_buffer_bytes = 0);

  // The node's port: frames released at the tick of their arrival.
  PacedSocketPort* port() { return &paced_; }
  // The socket itself, for a caller that paces itself (erm_robot's lockstep).
  sim::SocketCanPort* socket() { return &socket_; }
  const LoopClock& clock() const { return clock_; }

  // The paced loop until SIGTERM/SIGINT, --duration or a false Step.  With --verbose, first
  // "NAME N on BUS: [DETAIL, ]tick T us, real time|free-running", at the end
  // "NAME N: T ticks, W wake-ups, L late, S skipped[; FINAL]".
  LoopStats Run(NodeApp* app, const std::string& detail = {});

 private:
  const char* name_;
  const char* usage_;
  NodeOptions o_;
  sim::SocketCanPort socket_;
  PacedSocketPort paced_{&socket_};
  LoopClock clock_;
};

}  // namespace node_runtime
