#include "sim_board/can/in_process_bus.hpp"

namespace sim {

// ---- port ---------------------------------------------------------------------------------

InProcessCanPortBase::~InProcessCanPortBase() { Detach(); }

void InProcessCanPortBase::Detach() {
  if (bus_ != nullptr) bus_->Detach(this);
}

bool InProcessCanPortBase::Send(const hal::CanFrame& frame) {
  if (bus_ == nullptr || !CanFrameValid(frame) || state_ == hal::CanBusState::kBusOff) {
    ++stats_.send_rejected;
    if (bus_ != nullptr && !CanFrameValid(frame)) ++bus_->stats_.rejected;
    return false;
  }
  ++stats_.sent;
  bus_->Transmit(this, frame);
  return true;
}

hal::CanErrorCounters InProcessCanPortBase::ErrorCounters() const {
  hal::CanErrorCounters c;
  c.tec = tec_;
  c.rec = rec_;
  c.rx_overruns = QueueDropped();
  c.error_frames = error_frames_;
  return c;
}

bool InProcessCanPortBase::SetFilters(const CanFilter* filters, size_t count) {
  if (count > kMaxFilters || (count > 0 && filters == nullptr)) return false;
  for (size_t i = 0; i < count; ++i) filters_[i] = filters[i];
  filter_count_ = count;
  return true;
}

void InProcessCanPortBase::AcceptAll() {
  filters_[0] = CanFilter{0, 0};
  filter_count_ = 1;
}

bool InProcessCanPortBase::Accepts(uint16_t id) const {
  for (size_t i = 0; i < filter_count_; ++i) {
    if (filters_[i].Matches(id)) return true;
  }
  return false;
}

void InProcessCanPortBase::InjectErrorFrames(uint32_t n, uint8_t tec, uint8_t rec) {
  error_frames_ += n;
  tec_ = tec;
  rec_ = rec;
}

// ---- bus ----------------------------------------------------------------------------------

InProcessCanBus::~InProcessCanBus() {
  while (port_count_ > 0) Detach(ports_[port_count_ - 1]);
}

bool InProcessCanBus::Attach(InProcessCanPortBase* port) {
  if (port == nullptr || port->bus_ != nullptr || port_count_ == kMaxPorts) return false;
  ports_[port_count_++] = port;
  port->bus_ = this;
  return true;
}

void InProcessCanBus::Detach(InProcessCanPortBase* port) {
  for (size_t i = 0; i < port_count_; ++i) {
    if (ports_[i] == port) {
      // Keep attachment order (delivery order) for the ports that stay.
      for (size_t j = i + 1; j < port_count_; ++j) ports_[j - 1] = ports_[j];
      ports_[--port_count_] = nullptr;
      port->bus_ = nullptr;
      return;
    }
  }
}

void InProcessCanBus::InjectCorrupt(uint32_t n, uint8_t byte, uint8_t xor_mask, uint8_t new_dlc) {
  corrupt_next_ = n;
  corrupt_byte_ = byte < 8 ? byte : 7;
  corrupt_xor_ = xor_mask;
  corrupt_dlc_ = new_dlc;
}

void InProcessCanBus::Transmit(const InProcessCanPortBase* from, const hal::CanFrame& frame) {
  // The frame occupies the wire whatever happens to it afterwards.
  stats_.bits += CanFrameBitsWorstCase(frame);
  ++stats_.frames;

  bool drop = false;
  if (drop_next_ > 0) {
    --drop_next_;
    drop = true;
  }
  if (drop_period_ > 0 && ++drop_phase_ >= drop_period_) {
    drop_phase_ = 0;
    drop = true;
  }
  if (drop) {
    ++stats_.dropped;
    return;
  }

  hal::CanFrame delivered = frame;
  if (corrupt_next_ > 0) {
    --corrupt_next_;
    ++stats_.corrupted;
    delivered.data[corrupt_byte_] = static_cast<uint8_t>(delivered.data[corrupt_byte_] ^ corrupt_xor_);
    if (corrupt_dlc_ <= 8) delivered.dlc = corrupt_dlc_;
  }

  for (size_t i = 0; i < port_count_; ++i) {
    InProcessCanPortBase* p = ports_[i];
    // A bus-off controller takes no part in the bus, receiving included.
    if (p == from || p->state_ == hal::CanBusState::kBusOff) continue;
    if (!p->Accepts(delivered.id)) {
      ++stats_.filtered;
      ++p->stats_.filtered;
      continue;
    }
    if (p->Enqueue(delivered)) {
      ++stats_.deliveries;
    } else {
      ++stats_.overruns;
    }
  }
}

}  // namespace sim
