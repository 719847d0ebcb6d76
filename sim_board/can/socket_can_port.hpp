#pragma once
// Host only: a hal::CanPort over a Linux SocketCAN raw socket.
#include <cstddef>
#include <cstdint>
#include <string>

#include "hal/can_port.hpp"
#include "sim_board/can/can_bits.hpp"

struct can_frame;

namespace sim {

// Counters of one socket beyond hal::CanErrorCounters.
struct SocketCanStats {
  uint32_t sent = 0;
  uint32_t send_invalid = 0;     // refused: id > 0x7FF or dlc > 8
  uint32_t send_busy = 0;        // refused: the kernel queue was full (EAGAIN/ENOBUFS)
  uint32_t send_errors = 0;      // other write errors (interface down, ...)
  uint32_t received = 0;         // classic frames handed to the caller
  uint32_t rx_eff_dropped = 0;   // 29-bit frames: not representable in hal::CanFrame, dropped
  uint32_t rx_fd_dropped = 0;    // CAN FD frames (not expected on a classic socket)
  uint32_t rx_errors = 0;        // read errors other than "nothing waiting"
  uint32_t kernel_drops = 0;     // frames the kernel dropped from our queue (SO_RXQ_OVFL)
  uint32_t error_frames = 0;     // error frames received
};

// What the error frames received so far say about the controller.
struct CanErrorState {
  hal::CanBusState state = hal::CanBusState::kErrorActive;
  uint8_t tec = 0;
  uint8_t rec = 0;
  uint32_t error_frames = 0;
  uint32_t last_error_class = 0;  // can_id & CAN_ERR_MASK of the last error frame
};

// Folds one SocketCAN error frame (can_id has CAN_ERR_FLAG) into `s`; see
// linux/can/error.h.  Exposed for unit tests: vcan never produces error frames itself.
void ApplyCanErrorFrame(const struct can_frame& f, CanErrorState* s);

// A non-blocking PF_CAN/SOCK_RAW/CAN_RAW socket bound to one interface.  Frames this socket
// sends are not received back by it (the SocketCAN default), but other sockets on the same
// interface and host see them.  Error frames are enabled and folded into BusState() and
// ErrorCounters().  29-bit and FD frames are dropped and counted.
class SocketCanPort final : public hal::CanPort {
 public:
  static constexpr size_t kMaxFilters = 32;

  SocketCanPort() = default;
  ~SocketCanPort();
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;

  // Opens and binds to `ifname` (e.g. "vcan0").  On failure returns false and says why in
  // *error (if given).
  bool Open(const char* ifname, std::string* error = nullptr);
  void Close();
  bool IsOpen() const { return fd_ >= 0; }
  int fd() const { return fd_; }
  const std::string& interface_name() const { return ifname_; }

  // Receive filters with CAN_RAW_FILTER semantics on the 11-bit id; an empty list receives
  // no data frames (error frames still arrive).  AcceptAll() restores the default.
  bool SetFilters(const CanFilter* filters, size_t count);
  bool AcceptAll();
  // Kernel receive queue size in bytes (SO_RCVBUFFORCE where permitted, else SO_RCVBUF): a
  // reader that may be descheduled for a while keeps its frames instead of counting drops.
  bool SetReceiveBuffer(int bytes);
  // Also receive the frames this socket sends (CAN_RAW_RECV_OWN_MSGS); off by default.
  bool SetReceiveOwn(bool on);

  bool Send(const hal::CanFrame& frame) override;
  bool Receive(hal::CanFrame* frame) override;
  // Receive() that also gives the kernel's arrival time of the frame on CLOCK_MONOTONIC's
  // scale, microseconds (taken from SO_TIMESTAMPNS, converted from CLOCK_REALTIME).
  bool ReceiveTimed(hal::CanFrame* frame, int64_t* arrival_mono_us);
  // Receive() with the kernel's raw CLOCK_REALTIME arrival stamp in microseconds (0 if none):
  // no clock reads per frame, for callers that convert many stamps with one offset.
  bool ReceiveRealtimeStamped(hal::CanFrame* frame, int64_t* stamp_realtime_us);
  hal::CanBusState BusState() const override { return err_.state; }
  hal::CanErrorCounters ErrorCounters() const override;

  // Waits up to timeout_us (< 0: forever) for a frame to be readable; true if one is.
  // For executables and tests; firmware loops never block.
  bool WaitReadable(int64_t timeout_us) const;
  // Receive(), waiting up to timeout_us for a frame that passes `accept` (if given); frames
  // that do not pass are discarded.  False on timeout.
  bool ReceiveWait(hal::CanFrame* frame, int64_t timeout_us,
                   bool (*accept)(const hal::CanFrame&, void*) = nullptr, void* ctx = nullptr);

  // Sends a raw SocketCAN frame as given (any flags): for tests of the receive path with
  // 29-bit, RTR or error frames.
  bool SendRaw(const struct can_frame& f);

  const SocketCanStats& stats() const { return stats_; }
  const CanErrorState& error_state() const { return err_; }

 private:
  bool ReceiveImpl(hal::CanFrame* frame, int64_t* stamp_realtime_us);

  int fd_ = -1;
  std::string ifname_;
  SocketCanStats stats_;
  CanErrorState err_;
};

// Monotonic time in microseconds (CLOCK_MONOTONIC), the time base of the host executables.
int64_t MonotonicMicros();
// CLOCK_MONOTONIC minus CLOCK_REALTIME, microseconds: adds to a kernel stamp to make it monotonic.
int64_t RealtimeToMonotonicOffsetMicros();

}  // namespace sim
