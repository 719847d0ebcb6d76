#pragma once
#include <cstddef>
#include <cstdint>

#include "board/stm32f4/poll.hpp"
#include "board/stm32f4/rm0090.hpp"
#include "firmware/core/ring_buffer.hpp"
#include "hal/can_port.hpp"

namespace board {

// One CAN bit in time quanta: 1 (sync) + bs1 + bs2; tq = prescaler / pclk1.
struct CanBitTiming {
  uint16_t prescaler = 1;  // 1..1024
  uint8_t bs1 = 1;         // 1..16
  uint8_t bs2 = 1;         // 1..8
  uint8_t sjw = 1;         // 1..4, <= bs2
};

// Chooses the timing that hits bitrate exactly from pclk1 with the sample point nearest to
// target_permille (CiA 301 recommends 875), 8..25 tq per bit, preferring more tq on a tie.
// 42 MHz at 1 Mbit/s: prescaler 3, 1 + 11 + 2 = 14 tq, sample point 857.  False if no
// exact timing exists.
bool ComputeCanBitTiming(uint32_t pclk1_hz, uint32_t bitrate, CanBitTiming* out,
                         uint32_t target_permille = 875);
// The CAN_BTR value (BRP, TS1, TS2, SJW fields; normal mode).
uint32_t CanBtrValue(const CanBitTiming& t);
// Sample point in 1/1000 of a bit: (1 + bs1) / (1 + bs1 + bs2).
uint32_t CanSamplePointPermille(const CanBitTiming& t);

// One acceptance rule for an 11-bit identifier: a frame passes if (id ^ rule.id) & rule.mask
// == 0 (mask bit 1 = must match).  Two rules per 16-bit filter bank, in mask mode.
struct CanFilterRule {
  uint16_t id = 0;
  uint16_t mask = 0;
};

// A filter bank's 16-bit half for a standard identifier (STID in bits 15:5); IDE is always in
// the mask, so extended frames never pass.
uint16_t CanFilterId16(uint16_t id);
uint16_t CanFilterMask16(uint16_t mask);

struct BxCanConfig {
  uint32_t pclk1_hz = 42000000u;
  uint32_t bitrate = 1000000u;
  bool loopback = false;  // LBKM: self-test without a bus
  bool silent = false;    // SILM: listen only
  uint32_t max_polls = 100000;  // per MSR handshake (leaving init needs 11 recessive bits)
};

enum class CanStatus : uint8_t {
  kOk = 0,
  kBadBitTiming,    // no exact timing for that clock and rate: nothing written
  kInitAckTimeout,  // INAK never rose (or SLAK never fell)
  kNormalAckTimeout,  // INAK never fell: no 11 recessive bits seen (bus stuck dominant, no transceiver)
  kTooManyFilters,  // more rules than this controller's banks hold: filters unchanged
  kFilterInvalid,   // an id or mask beyond 11 bits: filters unchanged
  kSleepAckTimeout,
};

// bxCAN controller as a hal::CanPort.  Classic 11-bit frames only.
// - Init: leaves sleep, init-mode handshake, bit timing, ABOM (automatic bus-off recovery
//   after 128 x 11 recessive bits), TXFP (mailboxes leave in request order, so a node's
//   frames are never reordered), RFLM (a full FIFO drops the newest frame: same policy as
//   fw::RingBuffer), NART off (automatic retransmission).
// - Receive side: FIFO0 drained into a ring either from the CAN1_RX0 interrupt
//   (OnRx0Interrupt, after EnableRxInterrupt) or by Poll() from the main loop; never both.
// - Poll() also samples ESR to count bus-off entries and error frames.
class BxCan final : public hal::CanPort {
 public:
  static constexpr size_t kRxQueueFrames = 16;
  static constexpr uint32_t kMailboxes = 3;

  // can: this controller's registers; filter_can: CAN1's block (which holds the filters of
  // both controllers); banks first_bank .. first_bank + bank_count - 1 are this controller's.
  explicit BxCan(volatile uint32_t* can = rm0090::Periph(rm0090::CAN1_BASE),
                 volatile uint32_t* filter_can = rm0090::Periph(rm0090::CAN1_BASE),
                 uint8_t first_bank = 0, uint8_t bank_count = 14)
      : can_(can), filter_(filter_can), first_bank_(first_bank), bank_count_(bank_count) {}
  void SetPollHook(const PollHook& hook) { hook_ = hook; }

  CanStatus Init(const BxCanConfig& config = BxCanConfig{});
  // Mask-mode filters to FIFO0, two rules per bank; an empty list accepts every standard
  // frame.  An odd rule count repeats the last rule in the spare half (an all-zero half
  // would accept everything).
  CanStatus SetFilters(const CanFilterRule* rules, size_t count);
  CanStatus Sleep();
  CanStatus Wake();

  void EnableRxInterrupt();  // IER.FMPIE0; the board enables CAN1_RX0 in the NVIC
  void OnRx0Interrupt();     // from the CAN1_RX0 handler
  void Poll();               // from the main loop

  // hal::CanPort
  bool Send(const hal::CanFrame& frame) override;
  bool Receive(hal::CanFrame* frame) override;
  hal::CanBusState BusState() const override;
  hal::CanErrorCounters ErrorCounters() const override;

  uint32_t BusOffEvents() const { return bus_off_events_; }
  uint32_t TxFullRejections() const { return tx_full_; }
  uint32_t InvalidFrameRejections() const { return invalid_frames_; }
  uint8_t LastErrorCode() const { return last_lec_; }  // ESR.LEC of the last error seen
  // The mailbox the last successful Send used (0..2).
  uint32_t LastMailbox() const { return last_mailbox_; }

 private:
  void DrainFifo0();
  void SampleErrors();
  volatile uint32_t* can_;
  volatile uint32_t* filter_;
  uint8_t first_bank_;
  uint8_t bank_count_;
  PollHook hook_;
  uint32_t max_polls_ = 100000;
  bool rx_interrupt_ = false;
  fw::RingBuffer<hal::CanFrame, kRxQueueFrames> rx_;
  uint32_t fifo_overruns_ = 0;
  uint32_t bus_off_events_ = 0;
  bool was_bus_off_ = false;
  uint32_t error_frames_ = 0;
  uint8_t last_lec_ = 0;
  uint32_t tx_full_ = 0;
  uint32_t invalid_frames_ = 0;
  uint32_t last_mailbox_ = 0;
};

}  // namespace board
