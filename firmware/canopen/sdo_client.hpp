#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"
#include "firmware/canopen/sdo_server.hpp"

namespace canopen {

// Expedited SDO client for a master: one request outstanding per server node, answered or
// timed out.  Allocation-free; time is the caller's.
//
//   client.StartDownload(2, 0x1017, 0, 100, 2, now) -> frame to send (false if busy)
//   client.OnFrame(f)       for each received frame: true if it completed the request
//   client.Poll(now)        true once when the request timed out (result kTimeout)
//   client.result(), value(), abort_code()
class SdoClient {
 public:
  enum class Result : uint8_t { kIdle = 0, kPending, kDone, kAborted, kTimeout, kProtocol };

  explicit SdoClient(uint32_t timeout_us = 50000) : timeout_us_(timeout_us) {}

  bool StartUpload(uint8_t node, uint16_t index, uint8_t sub, uint64_t now_us, hal::CanFrame* out);
  // size: bytes of the object (1, 2 or 4).
  bool StartDownload(uint8_t node, uint16_t index, uint8_t sub, uint32_t value, int size,
                     uint64_t now_us, hal::CanFrame* out);

  bool OnFrame(const hal::CanFrame& f);
  bool Poll(uint64_t now_us);

  bool Busy() const { return result_ == Result::kPending; }
  Result result() const { return result_; }
  uint32_t value() const { return value_; }        // uploaded value
  uint32_t abort_code() const { return abort_; }   // server's abort, or 0x05040000 on timeout

 private:
  void Begin(bool upload, uint8_t node, uint16_t index, uint8_t sub, uint64_t now_us);

  uint32_t timeout_us_;
  Result result_ = Result::kIdle;
  bool upload_ = false;
  uint8_t node_ = 0;
  uint16_t index_ = 0;
  uint8_t sub_ = 0;
  uint64_t started_us_ = 0;
  uint32_t value_ = 0;
  uint32_t abort_ = 0;
};

}  // namespace canopen
