#pragma once
#include <cstdint>

#include "firmware/canopen/canopen.hpp"

namespace canopen {

// SYNC (CiA 301 §7.2.5): COB-ID 0x080, DLC 0, or DLC 1 with a counter 1..240 when the
// producer's synchronous counter overflow value (0x1019) is set.
enum class SyncDecode : uint8_t { kOk = 0, kNotSync, kBadLength, kBadCounter };

struct Sync {
  bool has_counter = false;
  uint8_t counter = 0;  // 1..240 when has_counter
};

SyncDecode DecodeSync(const hal::CanFrame& f, Sync* out);

// SYNC producer at a fixed period; with counter_overflow 2..240 the frame carries a counter
// that runs 1..overflow (CiA 301 0x1019), 0 means no counter byte.
class SyncProducer {
 public:
  SyncProducer(uint32_t period_us, uint8_t counter_overflow)
      : period_us_(period_us), overflow_(counter_overflow >= 2 && counter_overflow <= 240 ? counter_overflow : 0) {}
  void Restart(uint64_t now_us) {
    next_us_ = now_us + period_us_;
    counter_ = 0;
  }
  uint32_t period_us() const { return period_us_; }
  // If a SYNC is due at now_us, fills *f and returns true.  Keeps the phase; a caller that fell
  // more than a period behind skips the lost SYNCs instead of bursting them.
  bool Poll(uint64_t now_us, hal::CanFrame* f);
  // Whether Poll(now_us) would produce a SYNC (no side effect).
  bool Due(uint64_t now_us) const { return period_us_ != 0 && now_us >= next_us_; }

 private:
  uint32_t period_us_;
  uint8_t overflow_;
  uint8_t counter_ = 0;
  uint64_t next_us_ = 0;
};

}  // namespace canopen
