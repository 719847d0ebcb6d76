#pragma once
#include <cstdint>

namespace fw {

// Encoder counts -> joint position.  The counter wraps (16 or 32 bits); the difference between
// two reads is taken modulo 2^bits and sign-extended, so wrap-around is invisible as long as
// the shaft moves less than half a counter range per read (checked: max_delta_counts).
struct EncoderPositionConfig {
  uint32_t counts_per_motor_rev = 2000;  // after quadrature decoding
  float gear_ratio = 111.0F;             // motor revs per gearbox output rev
  // Joint units per gearbox output revolution: 2*pi for a rotary joint (rad), the screw lead
  // for a lead-screw joint (m/rev, e.g. 0.020).
  float units_per_output_rev = 6.2831853F;
  // Largest plausible |delta| between two reads; a larger jump is an encoder fault (noise,
  // lost counts, a loose connector), never a motion.  Set from max speed and tick rate.
  uint32_t max_delta_counts = 200;
  int32_t offset_counts = 0;  // counts at the joint's zero (homing result)
};

struct EncoderPositionState {
  bool initialised = false;
  uint32_t last_raw = 0;
  int64_t counts = 0;       // unwrapped, relative to offset
  int32_t last_delta = 0;
};

enum class EncoderUpdate : uint8_t { kOk = 0, kJump = 1 };

// Joint units per encoder count.
float EncoderResolution(const EncoderPositionConfig& c);

// First read sets the reference: position = (raw - offset) * resolution.
EncoderUpdate UpdateEncoderPosition(const EncoderPositionConfig& c, EncoderPositionState* s,
                                    uint32_t raw, uint8_t counter_bits);

float EncoderPositionUnits(const EncoderPositionConfig& c, const EncoderPositionState& s);

// The wrap-aware signed difference raw - last on a counter of the given width.
int32_t WrappedDelta(uint32_t raw, uint32_t last, uint8_t counter_bits);

}  // namespace fw
