#include "firmware/canopen/sync.hpp"

namespace canopen {

SyncDecode DecodeSync(const hal::CanFrame& f, Sync* out) {
  if (f.id != kCobSync) return SyncDecode::kNotSync;
  if (f.rtr || f.dlc > 1) return SyncDecode::kBadLength;
  out->has_counter = f.dlc == 1;
  out->counter = out->has_counter ? f.data[0] : 0;
  if (out->has_counter && (out->counter < 1 || out->counter > 240)) return SyncDecode::kBadCounter;
  return SyncDecode::kOk;
}

bool SyncProducer::Poll(uint64_t now_us, hal::CanFrame* f) {
  if (period_us_ == 0 || now_us < next_us_) return false;
  next_us_ += period_us_;
  if (next_us_ <= now_us) next_us_ = now_us + period_us_;
  *f = MakeFrame(kCobSync, overflow_ != 0 ? 1 : 0);
  if (overflow_ != 0) {
    counter_ = counter_ >= overflow_ ? 1 : static_cast<uint8_t>(counter_ + 1);
    f->data[0] = counter_;
  }
  return true;
}

}  // namespace canopen
