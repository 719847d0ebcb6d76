#pragma once
#include <cstdint>

#include "hal/can_port.hpp"

namespace sim {

// Bits one classic CAN 2.0A (11-bit id) frame occupies on the wire, including the 3-bit
// interframe space.  Fixed part (SOF, id, RTR, IDE, r0, DLC, CRC, delimiters, ACK, EOF, IFS)
// is 47 bits; of it the 34 bits SOF..DLC plus the 15 CRC bits are subject to stuffing, with
// the 8*n data bits.
constexpr uint32_t kCanFixedBits = 47;
constexpr uint32_t kCanStuffedFixedBits = 34;

// Payload bytes that actually go on the wire: an RTR frame carries no data whatever its DLC.
constexpr uint32_t CanWireDataBytes(uint8_t dlc, bool rtr) {
  return rtr ? 0u : (dlc > 8 ? 8u : dlc);
}

// Bit length without any stuff bit (the best case).
constexpr uint32_t CanFrameBitsUnstuffed(uint8_t dlc, bool rtr = false) {
  return kCanFixedBits + 8u * CanWireDataBytes(dlc, rtr);
}

// Worst-case stuff bits: one per 4 stuffable bits after the first 5 (a stuff bit itself
// starts the next run).  Davis, Burns, Bril, Lukkien 2007, "CAN schedulability analysis:
// refuted, revisited and revised", eq. for C_m with g = 34: floor((g + 8 s - 1) / 4).
constexpr uint32_t CanWorstCaseStuffBits(uint8_t dlc, bool rtr = false) {
  return (kCanStuffedFixedBits + 8u * CanWireDataBytes(dlc, rtr) - 1u) / 4u;
}

// Worst-case (maximally stuffed) frame length: 47 + 8 dlc + floor((34 + 8 dlc - 1) / 4).
// 8 data bytes -> 135 bits, 0 bytes -> 55 bits.
constexpr uint32_t CanFrameBitsWorstCase(uint8_t dlc, bool rtr = false) {
  return CanFrameBitsUnstuffed(dlc, rtr) + CanWorstCaseStuffBits(dlc, rtr);
}

inline uint32_t CanFrameBitsWorstCase(const hal::CanFrame& f) {
  return CanFrameBitsWorstCase(f.dlc, f.rtr);
}

// Fraction of a bus's capacity used by `bits` sent in `elapsed_us` at `bitrate` bit/s.
// Float (not double): this also runs inside the processor-in-the-loop image.
inline float CanBusLoad(uint64_t bits, uint64_t elapsed_us, uint32_t bitrate) {
  if (elapsed_us == 0 || bitrate == 0) return 0.0F;
  const float capacity = static_cast<float>(bitrate) * (static_cast<float>(elapsed_us) * 1e-6F);
  return static_cast<float>(bits) / capacity;
}

// Worst-case load of a periodic frame set: sum over frames of bits * rate, over the bitrate.
// frame_dlcs[i] is the DLC of the i-th frame sent `rate_hz` times per second.
inline float CanPeriodicLoad(const uint8_t* frame_dlcs, uint32_t count, float rate_hz,
                             uint32_t bitrate) {
  uint64_t bits = 0;
  for (uint32_t i = 0; i < count; ++i) bits += CanFrameBitsWorstCase(frame_dlcs[i]);
  return static_cast<float>(bits) * rate_hz / static_cast<float>(bitrate);
}

// A frame that fits the classic 11-bit format (what every port accepts for sending).
constexpr bool CanFrameValid(const hal::CanFrame& f) { return f.id <= 0x7FF && f.dlc <= 8; }

// Acceptance filter with SocketCAN CAN_RAW_FILTER semantics: a frame passes when
// (frame.id & mask) == (id & mask).
struct CanFilter {
  uint16_t id = 0;
  uint16_t mask = 0;
  constexpr bool Matches(uint16_t frame_id) const {
    return (frame_id & mask) == (id & mask);
  }
};

}  // namespace sim
