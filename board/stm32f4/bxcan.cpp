#include "board/stm32f4/bxcan.hpp"

namespace board {

using namespace rm0090;

bool ComputeCanBitTiming(uint32_t pclk1_hz, uint32_t bitrate, CanBitTiming* out,
                         uint32_t target_permille) {
  if (bitrate == 0u || out == nullptr || target_permille > 1000u) return false;
  bool found = false;
  uint32_t best_err = 0, best_tq = 1;
  CanBitTiming best;
  // More quanta first: on equal sample-point error the finer resynchronisation wins.
  for (uint32_t tq = 25; tq >= 8; --tq) {
    const uint64_t clocks_per_bit = static_cast<uint64_t>(bitrate) * tq;
    if (pclk1_hz % clocks_per_bit != 0u) continue;
    const uint64_t prescaler = pclk1_hz / clocks_per_bit;
    if (prescaler < 1u || prescaler > 1024u) continue;
    for (uint32_t bs1 = 1; bs1 <= 16u; ++bs1) {
      if (tq < bs1 + 2u) break;
      const uint32_t bs2 = tq - 1u - bs1;
      if (bs2 > 8u) continue;
      // Error in permille x tq; compared across tq counts by cross-multiplying.
      const uint32_t sp = 1000u * (1u + bs1);
      const uint32_t want = target_permille * tq;
      const uint32_t err = sp > want ? sp - want : want - sp;
      if (!found || static_cast<uint64_t>(err) * best_tq < static_cast<uint64_t>(best_err) * tq) {
        found = true;
        best_err = err;
        best_tq = tq;
        best.prescaler = static_cast<uint16_t>(prescaler);
        best.bs1 = static_cast<uint8_t>(bs1);
        best.bs2 = static_cast<uint8_t>(bs2);
        best.sjw = 1;  // crystal clocks on every node: one quantum of resynchronisation suffices
      }
    }
  }
  if (found) *out = best;
  return found;
}

uint32_t CanBtrValue(const CanBitTiming& t) {
  return (static_cast<uint32_t>(t.prescaler - 1u) << CAN_BTR_BRP_Pos) |
         (static_cast<uint32_t>(t.bs1 - 1u) << CAN_BTR_TS1_Pos) |
         (static_cast<uint32_t>(t.bs2 - 1u) << CAN_BTR_TS2_Pos) |
         (static_cast<uint32_t>(t.sjw - 1u) << CAN_BTR_SJW_Pos);
}

uint32_t CanSamplePointPermille(const CanBitTiming& t) {
  return 1000u * (1u + t.bs1) / (1u + t.bs1 + t.bs2);
}

uint16_t CanFilterId16(uint16_t id) { return static_cast<uint16_t>((id & 0x7FFu) << 5); }
// IDE (bit 3) must match 0; RTR (bit 4) and EXID[17:15] are don't-care.
uint16_t CanFilterMask16(uint16_t mask) {
  return static_cast<uint16_t>(((mask & 0x7FFu) << 5) | 0x8u);
}

CanStatus BxCan::Init(const BxCanConfig& config) {
  CanBitTiming t;
  if (!ComputeCanBitTiming(config.pclk1_hz, config.bitrate, &t)) return CanStatus::kBadBitTiming;
  max_polls_ = config.max_polls;
  volatile uint32_t& mcr = Reg(can_, CAN_MCR);
  volatile uint32_t& msr = Reg(can_, CAN_MSR);
  // Out of sleep (the reset state) into initialisation: INAK=1 and SLAK=0 confirm it.
  mcr = (mcr & ~CAN_MCR_SLEEP) | CAN_MCR_INRQ;
  if (!WaitUntil([&] { return (msr & (CAN_MSR_INAK | CAN_MSR_SLAK)) == CAN_MSR_INAK; }, max_polls_, hook_)) {
    return CanStatus::kInitAckTimeout;
  }
  mcr = (mcr & CAN_MCR_DBF) | CAN_MCR_INRQ | CAN_MCR_ABOM | CAN_MCR_TXFP | CAN_MCR_RFLM;
  uint32_t btr = CanBtrValue(t);
  if (config.loopback) btr |= CAN_BTR_LBKM;
  if (config.silent) btr |= CAN_BTR_SILM;
  Reg(can_, CAN_BTR) = btr;
  // Normal mode begins once the controller has seen 11 recessive bits.
  mcr = mcr & ~CAN_MCR_INRQ;
  if (!WaitUntil([&] { return (msr & CAN_MSR_INAK) == 0u; }, max_polls_, hook_)) {
    return CanStatus::kNormalAckTimeout;
  }
  return CanStatus::kOk;
}

CanStatus BxCan::SetFilters(const CanFilterRule* rules, size_t count) {
  if (count > 2u * bank_count_) return CanStatus::kTooManyFilters;
  for (size_t i = 0; i < count; ++i) {
    if (rules[i].id > 0x7FFu || rules[i].mask > 0x7FFu) return CanStatus::kFilterInvalid;
  }
  volatile uint32_t& fmr = Reg(filter_, CAN_FMR);
  // CAN1 owns banks 0 .. CAN2SB-1, CAN2 the rest.
  const uint32_t can2sb = first_bank_ == 0u ? bank_count_ : first_bank_;
  fmr = (fmr & ~CAN_FMR_CAN2SB_Msk) | (can2sb << CAN_FMR_CAN2SB_Pos) | CAN_FMR_FINIT;
  uint32_t ours = 0;
  for (uint32_t b = 0; b < bank_count_; ++b) ours |= 1u << (first_bank_ + b);
  volatile uint32_t& fa1r = Reg(filter_, CAN_FA1R);
  fa1r = fa1r & ~ours;  // a bank may only be changed while inactive

  const CanFilterRule accept_all{0, 0};
  const size_t banks = count == 0u ? 1u : (count + 1u) / 2u;
  for (size_t b = 0; b < banks; ++b) {
    const uint32_t bank = first_bank_ + static_cast<uint32_t>(b);
    const uint32_t bit = 1u << bank;
    Reg(filter_, CAN_FM1R) = Reg(filter_, CAN_FM1R) & ~bit;    // mask mode
    Reg(filter_, CAN_FS1R) = Reg(filter_, CAN_FS1R) & ~bit;    // two 16-bit filters
    Reg(filter_, CAN_FFA1R) = Reg(filter_, CAN_FFA1R) & ~bit;  // to FIFO0
    const CanFilterRule& a = count == 0u ? accept_all : rules[2u * b];
    const CanFilterRule& c = (2u * b + 1u < count) ? rules[2u * b + 1u] : a;
    Reg(filter_, CAN_F0R1 + 8u * bank) =
        (static_cast<uint32_t>(CanFilterMask16(a.mask)) << 16) | CanFilterId16(a.id);
    Reg(filter_, CAN_F0R1 + 8u * bank + 4u) =
        (static_cast<uint32_t>(CanFilterMask16(c.mask)) << 16) | CanFilterId16(c.id);
    fa1r = fa1r | bit;
  }
  fmr = fmr & ~CAN_FMR_FINIT;
  return CanStatus::kOk;
}

CanStatus BxCan::Sleep() {
  volatile uint32_t& mcr = Reg(can_, CAN_MCR);
  volatile uint32_t& msr = Reg(can_, CAN_MSR);
  mcr = (mcr & ~CAN_MCR_INRQ) | CAN_MCR_SLEEP;
  if (!WaitUntil([&] { return (msr & (CAN_MSR_INAK | CAN_MSR_SLAK)) == CAN_MSR_SLAK; }, max_polls_, hook_)) {
    return CanStatus::kSleepAckTimeout;
  }
  return CanStatus::kOk;
}

CanStatus BxCan::Wake() {
  volatile uint32_t& mcr = Reg(can_, CAN_MCR);
  volatile uint32_t& msr = Reg(can_, CAN_MSR);
  mcr = mcr & ~CAN_MCR_SLEEP;
  if (!WaitUntil([&] { return (msr & CAN_MSR_SLAK) == 0u; }, max_polls_, hook_)) {
    return CanStatus::kSleepAckTimeout;
  }
  return CanStatus::kOk;
}

void BxCan::EnableRxInterrupt() {
  rx_interrupt_ = true;
  Reg(can_, CAN_IER) = Reg(can_, CAN_IER) | CAN_IER_FMPIE0;
}

void BxCan::OnRx0Interrupt() { DrainFifo0(); }

void BxCan::Poll() {
  if (!rx_interrupt_) DrainFifo0();
  SampleErrors();
}

bool BxCan::Send(const hal::CanFrame& frame) {
  if (frame.id > 0x7FFu || frame.dlc > 8u) {
    ++invalid_frames_;
    return false;
  }
  const uint32_t tsr = Reg(can_, CAN_TSR);
  uint32_t box = kMailboxes;
  for (uint32_t i = 0; i < kMailboxes; ++i) {
    if ((tsr & (CAN_TSR_TME0 << i)) != 0u) {
      box = i;
      break;
    }
  }
  if (box == kMailboxes) {
    ++tx_full_;
    return false;
  }
  const uint32_t off = CAN_TX_MAILBOX_STRIDE * box;
  const uint8_t* d = frame.data;
  Reg(can_, CAN_TDT0R + off) = frame.dlc;
  Reg(can_, CAN_TDL0R + off) = static_cast<uint32_t>(d[0]) | (static_cast<uint32_t>(d[1]) << 8) |
                               (static_cast<uint32_t>(d[2]) << 16) | (static_cast<uint32_t>(d[3]) << 24);
  Reg(can_, CAN_TDH0R + off) = static_cast<uint32_t>(d[4]) | (static_cast<uint32_t>(d[5]) << 8) |
                               (static_cast<uint32_t>(d[6]) << 16) | (static_cast<uint32_t>(d[7]) << 24);
  // TXRQ last: the identifier word starts the transmission.
  Reg(can_, CAN_TI0R + off) = (static_cast<uint32_t>(frame.id) << CAN_TIxR_STID_Pos) |
                              (frame.rtr ? CAN_TIxR_RTR : 0u) | CAN_TIxR_TXRQ;
  last_mailbox_ = box;
  return true;
}

bool BxCan::Receive(hal::CanFrame* frame) {
  if (!rx_interrupt_) DrainFifo0();
  return rx_.Pop(frame);
}

void BxCan::DrainFifo0() {
  volatile uint32_t& rf0r = Reg(can_, CAN_RF0R);
  for (uint32_t k = 0; k < 3u; ++k) {  // the FIFO holds at most three frames
    const uint32_t r = rf0r;
    if ((r & CAN_RF0R_FOVR0) != 0u) {
      ++fifo_overruns_;
      rf0r = CAN_RF0R_FOVR0;  // rc_w1: writing the other bits as 0 leaves them alone
    }
    // RFOM0 still set: the previous release is in progress and the output registers are stale.
    if ((r & CAN_RF0R_RFOM0) != 0u || (r & CAN_RF0R_FMP0_Msk) == 0u) break;
    const uint32_t rir = Reg(can_, CAN_RI0R);
    const uint32_t rdtr = Reg(can_, CAN_RDT0R);
    const uint32_t rdl = Reg(can_, CAN_RDL0R);
    const uint32_t rdh = Reg(can_, CAN_RDH0R);
    rf0r = CAN_RF0R_RFOM0;
    if ((rir & CAN_TIxR_IDE) != 0u) {  // the filters pass none; count one that slips through
      ++invalid_frames_;
      continue;
    }
    hal::CanFrame f;
    f.id = static_cast<uint16_t>(rir >> CAN_TIxR_STID_Pos);
    f.rtr = (rir & CAN_TIxR_RTR) != 0u;
    const uint32_t dlc = rdtr & 0xFu;
    f.dlc = static_cast<uint8_t>(dlc > 8u ? 8u : dlc);  // classic CAN: DLC 9..15 carry 8 bytes
    for (uint32_t i = 0; i < 4u; ++i) {
      f.data[i] = static_cast<uint8_t>(rdl >> (8u * i));
      f.data[4u + i] = static_cast<uint8_t>(rdh >> (8u * i));
    }
    rx_.Push(f);  // a full ring refuses and counts the drop
  }
}

void BxCan::SampleErrors() {
  volatile uint32_t& esr = Reg(can_, CAN_ESR);
  const uint32_t e = esr;
  const bool boff = (e & CAN_ESR_BOFF) != 0u;
  if (boff && !was_bus_off_) ++bus_off_events_;
  was_bus_off_ = boff;
  const uint32_t lec = (e & CAN_ESR_LEC_Msk) >> CAN_ESR_LEC_Pos;
  if (lec != 0u && lec != 7u) {
    // One count per poll at most: a lower bound on the error frames.  LEC = 7 is never set
    // by hardware, so writing it shows whether a new error arrives before the next poll.
    ++error_frames_;
    last_lec_ = static_cast<uint8_t>(lec);
    esr = (e & ~CAN_ESR_LEC_Msk) | (7u << CAN_ESR_LEC_Pos);
  }
}

hal::CanBusState BxCan::BusState() const {
  const uint32_t e = Reg(can_, CAN_ESR);
  if ((e & CAN_ESR_BOFF) != 0u) return hal::CanBusState::kBusOff;
  if ((e & CAN_ESR_EPVF) != 0u) return hal::CanBusState::kErrorPassive;
  return hal::CanBusState::kErrorActive;
}

hal::CanErrorCounters BxCan::ErrorCounters() const {
  const uint32_t e = Reg(can_, CAN_ESR);
  hal::CanErrorCounters c;
  c.tec = static_cast<uint8_t>(e >> CAN_ESR_TEC_Pos);
  c.rec = static_cast<uint8_t>(e >> CAN_ESR_REC_Pos);
  c.rx_overruns = fifo_overruns_ + rx_.Dropped();
  c.error_frames = error_frames_;
  return c;
}

}  // namespace board
