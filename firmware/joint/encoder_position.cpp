#include "firmware/joint/encoder_position.hpp"

namespace fw {

int32_t WrappedDelta(uint32_t raw, uint32_t last, uint8_t counter_bits) {
  if (counter_bits >= 32) return static_cast<int32_t>(raw - last);
  const uint32_t mask = (uint32_t{1} << counter_bits) - 1u;
  uint32_t d = (raw - last) & mask;
  // Sign-extend from bit (counter_bits-1): a move of more than half the range backwards.
  if (d & (uint32_t{1} << (counter_bits - 1))) d |= ~mask;
  return static_cast<int32_t>(d);
}

float EncoderResolution(const EncoderPositionConfig& c) {
  return c.units_per_output_rev /
         (static_cast<float>(c.counts_per_motor_rev) * c.gear_ratio);
}

EncoderUpdate UpdateEncoderPosition(const EncoderPositionConfig& c, EncoderPositionState* s,
                                    uint32_t raw, uint8_t counter_bits) {
  if (!s->initialised) {
    s->initialised = true;
    s->last_raw = raw;
    s->counts = static_cast<int64_t>(raw) - c.offset_counts;
    s->last_delta = 0;
    return EncoderUpdate::kOk;
  }
  const int32_t d = WrappedDelta(raw, s->last_raw, counter_bits);
  const uint32_t mag = d < 0 ? static_cast<uint32_t>(-static_cast<int64_t>(d)) : static_cast<uint32_t>(d);
  if (mag > c.max_delta_counts) {
    // Keep the last good position; the reference is not moved, so the jump is not absorbed.
    return EncoderUpdate::kJump;
  }
  s->last_raw = raw;
  s->counts += d;
  s->last_delta = d;
  return EncoderUpdate::kOk;
}

float EncoderPositionUnits(const EncoderPositionConfig& c, const EncoderPositionState& s) {
  // Exact while |counts| < 2^24 (float mantissa): 75 output revolutions at 2000 cpr x 111,
  // far beyond any joint's travel.
  return static_cast<float>(s.counts) * EncoderResolution(c);
}

}  // namespace fw
