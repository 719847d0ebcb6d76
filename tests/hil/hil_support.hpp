#pragma once
// Helpers of the HIL tests: node processes and waiting for frames on a SocketCAN port.
#include <sys/types.h>

#include <cstdint>
#include <string>
#include <vector>

#include "hal/can_port.hpp"
#include "sim_board/can/socket_can_port.hpp"

namespace hil {

// The CAN interface the tests use: $HIL_CAN_IFACE or vcan0.
const char* Interface();

// Path of a node executable next to the test binary (build/<preset>/bin/NAME).
std::string BinPath(const char* name);

// A child process (fork/exec) whose stdout/stderr go to a log file; killed and reaped when
// this object goes away, so a failing test never leaves a node running.
class NodeProcess {
 public:
  NodeProcess() = default;
  ~NodeProcess();
  NodeProcess(const NodeProcess&) = delete;
  NodeProcess& operator=(const NodeProcess&) = delete;

  bool Start(const std::string& path, const std::vector<std::string>& args);
  // SIGTERM, then SIGKILL after a grace period; returns the exit status (or -signal).
  int Stop();
  bool Running();
  pid_t pid() const { return pid_; }
  // What the process printed so far.
  std::string Log() const;

 private:
  pid_t pid_ = -1;
  std::string log_path_;
};

// (Re)starts `proc` as `path args` and waits up to 10 s for the node's boot-up frame
// (0x700+node, one byte 0x00) on `port`; false with *why (and the log) if none came.
bool StartAndWaitBootup(NodeProcess* proc, sim::SocketCanPort* port, const std::string& path,
                        const std::vector<std::string>& args, uint8_t node, std::string* why);

// Waits up to timeout_us for a frame with this id (others are discarded).
bool WaitFor(sim::SocketCanPort* port, uint16_t id, hal::CanFrame* out, int64_t timeout_us);
// Discards everything waiting.
void Drain(sim::SocketCanPort* port);

hal::CanFrame Frame(uint16_t id, std::initializer_list<uint8_t> bytes);

// Runs a shell command, returns its stdout; *status = its exit status (-1 if it did not exit).
std::string RunCommand(const std::string& cmd, int* status);

}  // namespace hil
