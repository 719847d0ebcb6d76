#pragma once
#include <cstdint>

namespace hal {

// A classic CAN 2.0A frame: 11-bit identifier, 0..8 data bytes.
struct CanFrame {
  uint16_t id = 0;  // 0 .. 0x7FF
  uint8_t dlc = 0;  // 0 .. 8
  bool rtr = false;
  uint8_t data[8] = {0, 0, 0, 0, 0, 0, 0, 0};
};

enum class CanBusState : uint8_t { kErrorActive = 0, kErrorPassive = 1, kBusOff = 2 };

struct CanErrorCounters {
  uint8_t tec = 0;               // transmit error counter
  uint8_t rec = 0;               // receive error counter
  uint32_t rx_overruns = 0;      // frames lost because the receive queue was full
  uint32_t error_frames = 0;     // error frames seen on the bus
};

// Non-blocking access to one CAN controller.
class CanPort {
 public:
  // Queues a frame for transmission; false if no mailbox/queue slot is free or the frame is
  // not a valid classic frame.  Never blocks.
  virtual bool Send(const CanFrame& frame) = 0;
  // Takes the oldest received frame; false if none is waiting.  Never blocks.
  virtual bool Receive(CanFrame* frame) = 0;
  virtual CanBusState BusState() const = 0;
  virtual CanErrorCounters ErrorCounters() const = 0;

 protected:
  ~CanPort() = default;
};

}  // namespace hal
