#include "firmware/apps/erm_master.hpp"

#include "firmware/canopen/sdo_abort.hpp"
#include "firmware/canopen/wrist_encoder_node.hpp"
#include "firmware/erm/erm_kinematics.hpp"

namespace erm_master {

namespace {

using canopen::Cia402State;
namespace cw = canopen::controlword;

ErmMasterConfig Adjusted(const ErmMasterConfig& c) {
  ErmMasterConfig a = c;
  // The controller's nominal period is the SYNC period: one Step per SYNC.
  a.controller.control_period_s = static_cast<float>(c.sync_period_us) * 1.0e-6F;
  return a;
}

canopen::BringupConfig BringupConfigOf(const ErmMasterConfig& c) {
  canopen::BringupConfig b;
  b.boot_timeout_us = c.boot_timeout_us;
  b.sdo_timeout_us = c.sdo_timeout_us;
  b.sdo_retries = c.sdo_retries;
  b.start_timeout_us = c.start_timeout_us;
  b.enable_timeout_us = c.enable_timeout_us;
  return b;
}

}  // namespace

uint32_t MasterRetainedChecksum(const MasterRetained& r) {
  // Fletcher-style over the words before the checksum: a block of random RAM after power-up,
  // or one half-written when the reset hit, fails it.
  const uint32_t words[] = {r.magic, r.boots, r.active[0], r.active[1], r.active[2], r.active[3], r.first_fault,
                            r.emcy_count, r.emcy[0], r.emcy[1], r.emcy[2], r.emcy[3], r.emcy[4], r.emcy[5],
                            r.emcy[6], r.emcy[7]};
  static_assert(MasterRetained::kEmcyHistory == 8, "checksum covers 8 EMCY entries");
  uint32_t a = 0x12345678u;
  uint32_t b = 0x9ABCDEF0u;
  for (uint32_t w : words) {
    a += w;
    b += a ^ (b << 5);
  }
  return a ^ (b * 2654435761u);
}

const char* MasterStateName(MasterState s) {
  switch (s) {
    case MasterState::kOff: return "off";
    case MasterState::kWaitBoot: return "wait_boot";
    case MasterState::kConfigure: return "configure";
    case MasterState::kStart: return "start";
    case MasterState::kEnable: return "enable";
    case MasterState::kRun: return "run";
    case MasterState::kFault: return "fault";
    case MasterState::kDisabled: return "disabled";
  }
  return "?";
}

ErmMasterNode::ErmMasterNode(const ErmMasterConfig& config, hal::CanPort* can, const hal::DigitalInput* estop)
    : config_(Adjusted(config)),
      can_(can),
      estop_(estop),
      controller_(config_.controller, &faults_),
      sync_(config_.sync_period_us, 0),
      sdo_(&canopen::kMasterOd, &od_, this),
      bringup_(BringupConfigOf(config_), nodes_, kNodes, kDriveCount, hb_consumers_, this, &faults_, &counters_) {}

// SDO writes (what eds/master.eds promises, per state):
//   0x1017       producer heartbeat time: any state, the producer restarts with it
//   0x1016/1..4  consumer heartbeat entries: not while the drives are being started, enabled
//                or run (the supervision of a moving robot is not changed under it:
//                0x08000022); otherwise the consumer is re-armed with the entry
//   0x2200/1..8  the host command by SDO: subs 2..8 are staged, writing sub 1 (the type)
//                submits the 8 bytes as if the RPDO had brought them (the same checks)
//   0x1006 is read-only here: the SYNC period is the controller's period (Boot).
uint32_t ErmMasterNode::BeforeWrite(const canopen::OdEntry& e, uint32_t raw) {
  (void)raw;
  const bool driving = state_ == MasterState::kStart || state_ == MasterState::kEnable || state_ == MasterState::kRun;
  switch (e.index) {
    case canopen::od::kProducerHeartbeatTime:
    case canopen::od::kHostCommand:
      return 0;
    case canopen::od::kConsumerHeartbeatTime:
      return driving ? canopen::sdo_abort::kDeviceState : 0;
    default:
      return canopen::sdo_abort::kDeviceState;
  }
}

void ErmMasterNode::AfterWrite(const canopen::OdEntry& e) {
  if (e.index == canopen::od::kProducerHeartbeatTime) {
    hb_producer_.Restart(now_us_, od_.hb_producer_ms);
  } else if (e.index == canopen::od::kConsumerHeartbeatTime && e.sub >= 1 && e.sub <= kNodes) {
    hb_consumers_[e.sub - 1].Configure(od_.hb_consumer[e.sub - 1]);
  } else if (e.index == canopen::od::kHostCommand && e.sub == 1) {
    hal::CanFrame f = canopen::MakeFrame(static_cast<uint16_t>(kHostCommandCobBase + config_.node_id), 8);
    f.data[0] = od_.host_type;
    f.data[1] = od_.host_sequence;
    for (int i = 0; i < 6; ++i) f.data[2 + i] = od_.host_payload[i];
    OnHostFrame(f);
  }
}

void ErmMasterNode::BeforeRead(const canopen::OdEntry& e) {
  (void)e;
  MirrorTelemetry();
}

void ErmMasterNode::MirrorTelemetry() { MirrorTelemetry(PoseTelemetry(), StatusTelemetry()); }

void ErmMasterNode::MirrorTelemetry(const TelemetryPose& p, const TelemetryStatus& t) {
  od_.pose_alpha_cdeg = p.alpha_cdeg;
  od_.pose_beta_cdeg = p.beta_cdeg;
  od_.pose_rho_cmm = p.rho_estimate_cmm;
  od_.pose_mode = p.controller_mode;
  od_.pose_master_state = p.master_state;
  od_.status_first_fault = t.first_fault;
  od_.status_active_faults = t.active_faults;
  od_.status_refused = t.rejections;
  od_.status_last_reason = t.last_rejection;
  od_.status_last_sequence = t.last_seq;
  od_.status_last_result = t.last_result;
  od_.status_bad_frames = t.bad_frames;
  od_.error_register = faults_.Any() ? canopen::error_register::kGeneric : 0;
}

void ErmMasterNode::RestoreRetained(fw::ResetReason reason) {
  MasterRetained& r = *retained_;
  const bool valid = reason != fw::ResetReason::kPowerOn && r.magic == MasterRetained::kMagic &&
                     r.checksum == MasterRetainedChecksum(r);
  if (!valid) {
    r = MasterRetained{};
    r.magic = MasterRetained::kMagic;
  }
  ++r.boots;
  // Faults latched before the reset stay latched: only a host fault reset clears them.
  const auto first = static_cast<fw::Fault>(r.first_fault);
  if (first != fw::Fault::kNone) faults_.Raise(first);
  for (int w = 0; w < 4; ++w) {
    for (uint32_t bits = r.active[w]; bits != 0; bits &= bits - 1) {
      const auto f = static_cast<fw::Fault>(w * 32 + __builtin_ctz(bits));
      if (!faults_.Active(f)) faults_.Raise(f);
    }
  }
  od_.boot_count = r.boots;
  od_.emcy_history_count = static_cast<uint8_t>(r.emcy_count);
  for (int i = 0; i < MasterRetained::kEmcyHistory; ++i) od_.emcy_history[i] = r.emcy[i];
  SaveRetained();
}

bool ErmMasterNode::Boot(uint64_t now_us, fw::ResetReason reason) {
  now_us_ = now_us;
  faults_ = fw::FaultLatch{};
  counters_ = MasterCounters{};
  canopen::OdApplyDefaults(canopen::kMasterOd, &od_, config_.node_id, false);
  od_.reset_reason = static_cast<uint8_t>(reason);
  for (bool& h : hold_valid_) h = false;
  bringup_.Reset();
  if (retained_ != nullptr) RestoreRetained(reason);
  od_.cycle_period_us = config_.sync_period_us;
  od_.hb_producer_ms = config_.heartbeat_ms;
  od_.tpdo1_type = od_.tpdo2_type = config_.telemetry_divider;  // every n-th SYNC
  for (int k = 0; k < kNodes; ++k) {
    NodeView& n = nodes_[k];
    n = NodeView{};
    n.node_id = k < kDriveCount ? config_.drives[k].node_id : config_.wrist_id;
    const uint32_t entry = (uint32_t{n.node_id} << 16) | config_.node_heartbeat_timeout_ms;
    od_.hb_consumer[k] = entry;
    hb_consumers_[k].Configure(entry);
  }
  pending_.Clear();
  last_seq_ = 0;
  last_result_ = last_rejection_ = erm::Refusal::kNone;
  rejections_wire_ = 0;
  period_count_ = 0;
  outputs_ = erm::ErmOutputs{};

  bool ok = canopen::ValidNodeId(config_.node_id) && config_.sync_period_us >= 250 &&
            config_.sync_period_us <= 10000 && config_.telemetry_divider >= 1 &&
            config_.telemetry_divider <= 240 && config_.stale_tpdo_periods >= 1;
  for (int k = 0; k < kNodes; ++k) {
    ok = ok && canopen::ValidNodeId(nodes_[k].node_id) && nodes_[k].node_id != config_.node_id;
    for (int j = 0; j < k; ++j) ok = ok && nodes_[j].node_id != nodes_[k].node_id;
    if (k < kDriveCount) ok = ok && config_.drives[k].extra_count <= kMaxExtraSdo;
  }
  ok = controller_.Init() && ok;  // Init always runs (workspace sweep once)

  Send(canopen::EncodeBootup(config_.node_id));
  hb_producer_.Restart(now_us, config_.heartbeat_ms);
  sync_.Restart(now_us);
  if (!ok) {
    faults_.Raise(fw::Fault::kConfigInvalid);
    EnterState(MasterState::kFault, now_us);
    return false;
  }
  EnterState(MasterState::kWaitBoot, now_us);
  return true;
}

int ErmMasterNode::NodeIndex(uint8_t node_id) const {
  for (int k = 0; k < kNodes; ++k) {
    if (nodes_[k].node_id == node_id) return k;
  }
  return -1;
}

void ErmMasterNode::Send(const hal::CanFrame& f) {
  if (!can_->Send(f)) ++counters_.tx_failed;
}

void ErmMasterNode::Latch(fw::Fault f) { faults_.Raise(f); }

void ErmMasterNode::SaveRetained() {
  retained_dirty_ = false;
  saved_mask_[0] = faults_.ActiveMask(0);
  saved_mask_[1] = faults_.ActiveMask(1);
  if (retained_ == nullptr) return;
  MasterRetained& r = *retained_;
  for (int w = 0; w < 2; ++w) {
    r.active[2 * w] = static_cast<uint32_t>(saved_mask_[w]);
    r.active[2 * w + 1] = static_cast<uint32_t>(saved_mask_[w] >> 32);
  }
  r.first_fault = static_cast<uint32_t>(faults_.First());
  r.emcy_count = od_.emcy_history_count;
  for (int i = 0; i < MasterRetained::kEmcyHistory; ++i) r.emcy[i] = od_.emcy_history[i];
  r.checksum = MasterRetainedChecksum(r);
}

void ErmMasterNode::RecordEmcy(uint8_t node, const canopen::Emcy& e) {
  for (int i = MasterRetained::kEmcyHistory - 1; i > 0; --i) od_.emcy_history[i] = od_.emcy_history[i - 1];
  od_.emcy_history[0] = (uint32_t{node} << 24) | (uint32_t{e.fault_number} << 16) | e.code;
  if (od_.emcy_history_count < MasterRetained::kEmcyHistory) ++od_.emcy_history_count;
  retained_dirty_ = true;  // saved once at the end of this step's Tick, however many arrived
}

bool ErmMasterNode::EstopOpen() const {
  if (estop_ != nullptr && estop_->Read()) return true;
  for (int i = 0; i < kDriveCount; ++i) {
    if (nodes_[i].tpdo_count != 0 && (nodes_[i].statusword & canopen::statusword::kEstopOpen) != 0) return true;
  }
  return false;
}

void ErmMasterNode::CheckDriveStates() {
  for (int i = 0; i < kDriveCount; ++i) {
    const NodeView& n = nodes_[i];
    if (n.tpdo_count == 0) continue;
    // A drive's own chain input: the whole robot stops, not only that joint.
    if ((n.statusword & canopen::statusword::kEstopOpen) != 0 && !faults_.Active(fw::Fault::kEmergencyStop)) {
      Latch(fw::Fault::kEmergencyStop);
    }
    if (state_ != MasterState::kRun) continue;
    if (n.drive_state == Cia402State::kFault) {
      Latch(fw::Fault::kDriveFault);
    } else if (n.drive_state != Cia402State::kOperationEnabled) {
      Latch(fw::Fault::kDriveStateUnexpected);  // the master commanded 0x0F and nothing else
    }
  }
}

void ErmMasterNode::EnterState(MasterState s, uint64_t now_us) {
  state_ = s;
  state_since_us_ = now_us;
  switch (s) {
    case MasterState::kConfigure:
      bringup_.BeginConfigure();
      break;
    case MasterState::kStart:
      bringup_.BeginStart();
      break;
    case MasterState::kFault:
      bringup_.ForbidFaultReset();
      break;
    case MasterState::kRun:
      bringup_.ForbidFaultReset();
      // A fresh start of the controller from the present measurement (after a disable or a
      // reset it may hold an old plan).
      if (controller_.state().mode != erm::ErmMode::kUninitialised) controller_.ResetFaults();
      break;
    case MasterState::kOff:
    case MasterState::kWaitBoot:
    case MasterState::kEnable:
    case MasterState::kDisabled:
      break;
  }
}

// ---------------------------------------------------------------- receive

void ErmMasterNode::PollCan(uint64_t now_us) {
  now_us_ = now_us;
  hal::CanFrame f;
  for (int i = 0; i < kMaxFramesPerPoll && can_->Receive(&f); ++i) HandleFrame(f, now_us);
}

void ErmMasterNode::HandleFrame(const hal::CanFrame& f, uint64_t now_us) {
  now_us_ = now_us;
  ++counters_.frames_received;
  if (f.dlc > 8) {  // outside the hal contract: never index past data[7]
    ++counters_.bad_dlc;
    return;
  }
  const uint8_t self = config_.node_id;
  if (f.id == kHostCommandCobBase + self) {
    OnHostFrame(f);
    return;
  }
  if (f.id > canopen::kCobHeartbeatBase && f.id <= canopen::kCobHeartbeatBase + canopen::kMaxNodeId) {
    OnHeartbeat(f, now_us);
    return;
  }
  if (f.id == canopen::kCobSdoRxBase + self) {
    hal::CanFrame resp;
    if (sdo_.Handle(f, self, &resp) == canopen::SdoResult::kReplied) {
      Send(resp);
    } else {
      ++counters_.bad_dlc;
    }
    return;
  }
  const int low = f.id & canopen::kCobNodeIdMask;
  const int k = NodeIndex(static_cast<uint8_t>(low));
  if (k < 0 || state_ == MasterState::kOff) {
    ++counters_.unknown_cob_id;
    return;
  }
  NodeView& n = nodes_[k];
  const uint16_t fn = static_cast<uint16_t>(f.id & canopen::kCobFunctionMask);
  if (fn == canopen::kCobSdoTxBase) {
    if (!bringup_.OnSdoReply(f, k)) ++counters_.unknown_cob_id;  // a reply nobody asked for (another client's, or late)
  } else if (fn == canopen::kCobEmcyBase) {
    canopen::Emcy e;
    if (canopen::DecodeEmcy(f, &e) != canopen::EmcyDecode::kOk) {
      ++counters_.bad_dlc;
      return;
    }
    ++counters_.emcy_received;
    RecordEmcy(n.node_id, e);
    n.last_emcy_code = e.code;
    n.last_emcy_fault = e.fault_number;
    if (e.code != canopen::emcy::kNoError) Latch(fw::Fault::kDriveFault);
  } else if (fn == canopen::kCobTpdo1Base) {
    if (k < kDriveCount) {
      canopen::Tpdo1 t;
      if (canopen::DecodeTpdo1(f, n.node_id, &t) != canopen::PdoDecode::kOk) {
        ++counters_.pdo_bad_length;
        return;
      }
      n.statusword = t.statusword;
      n.drive_state = canopen::Cia402FromStatusword(t.statusword);
      n.position_wire = t.position_actual;
    } else {
      // Wrist TPDO1 (firmware/canopen/wrist_encoder_node.hpp): theta4 and theta5 in micro-radians.
      int32_t t4 = 0, t5 = 0;
      if (!canopen::DecodeWristTpdo(f, n.node_id, &t4, &t5)) {
        ++counters_.pdo_bad_length;
        return;
      }
      theta4_rad_ = static_cast<float>(t4) * 1.0e-6F;
      theta5_rad_ = static_cast<float>(t5) * 1.0e-6F;
    }
    n.pdo_seen = true;
    ++n.tpdo_count;
    n.syncs_since_tpdo = 0;
  } else {
    ++counters_.unknown_cob_id;
  }
}

void ErmMasterNode::OnHeartbeat(const hal::CanFrame& f, uint64_t now_us) {
  canopen::Heartbeat hb;
  if (canopen::DecodeHeartbeat(f, &hb) != canopen::HeartbeatDecode::kOk) {
    ++counters_.bad_dlc;
    return;
  }
  const int k = NodeIndex(hb.node_id);
  if (k < 0 || state_ == MasterState::kOff) {
    ++counters_.unknown_cob_id;
    return;
  }
  NodeView& n = nodes_[k];
  if (hb.state == canopen::NmtState::kInitialising && n.booted && state_ != MasterState::kWaitBoot) {
    // A node that booted again lost its configuration (and its drive state): it must be
    // configured again, and that is the operator's decision (fault reset).
    ++counters_.unexpected_bootups;
    n.configured = false;
    n.pdo_seen = false;
    n.drive_state = canopen::Cia402State::kSwitchOnDisabled;  // where a booted drive is
    Latch(fw::Fault::kDriveHeartbeatLost);
  }
  n.booted = true;
  n.nmt = hb.state == canopen::NmtState::kInitialising ? canopen::NmtState::kPreOperational : hb.state;
  hb_consumers_[k].OnHeartbeat(hb, now_us);
}

void ErmMasterNode::OnHostFrame(const hal::CanFrame& f) {
  ++counters_.host_frames;
  HostCommand c;
  const HostDecode r = DecodeHostCommand(f, config_.node_id, &c);
  if (r != HostDecode::kOk) {
    ++counters_.host_bad_frames;
    ++counters_.host_rejected;
    ++rejections_wire_;
    last_rejection_ = erm::Refusal::kMalformedCommand;
    return;
  }
  // 0x2200 mirrors the last well-formed command as received.
  od_.host_type = f.data[0];
  od_.host_sequence = f.data[1];
  for (int i = 0; i < 6; ++i) od_.host_payload[i] = f.data[2 + i];
  QueueHost(c);
}

void ErmMasterNode::SubmitHostCommand(const HostCommand& c) { QueueHost(c); }

void ErmMasterNode::QueueHost(const HostCommand& c) {
  if (!pending_.Push(c)) {
    ++counters_.host_overflow;
    RejectHost(c.seq, erm::Refusal::kQueueFull);
  }
}

void ErmMasterNode::AcceptHost(uint8_t seq) {
  ++counters_.host_accepted;
  last_seq_ = seq;
  last_result_ = erm::Refusal::kNone;
}

erm::Refusal ErmMasterNode::NotRunningReason() const {
  // A latched fault is what keeps the drives from running (a host fault reset first); the
  // fault itself is in the telemetry's first fault, not in the refusal.
  return faults_.Any() ? erm::Refusal::kFaultLatched : erm::Refusal::kNotRunning;
}

void ErmMasterNode::RejectHost(uint8_t seq, erm::Refusal reason) {
  ++counters_.host_rejected;
  ++rejections_wire_;
  last_rejection_ = reason;
  last_seq_ = seq;
  last_result_ = reason;
}

// ---------------------------------------------------------------- configuration

int ErmMasterNode::ConfigWrites(int node, SdoWrite* out) const {
  int n = 0;
  auto add = [&](uint16_t index, uint8_t sub, uint8_t size, uint32_t value) {
    out[n].index = index;
    out[n].sub = sub;
    out[n].size = size;
    out[n].value = value;
    ++n;
  };
  add(canopen::od::kProducerHeartbeatTime, 0, 2, config_.node_heartbeat_ms);
  if (node >= kDriveCount) return n;  // the wrist: heartbeat only
  float lo_unit = 0.0F, hi_unit = 0.0F;
  DriveJointRange(config_.controller.robot, node, &lo_unit, &hi_unit);
  const int32_t lo = canopen::ToWirePosition(lo_unit);  // wire um for d1, urad
  const int32_t hi = canopen::ToWirePosition(hi_unit);
  const uint32_t window = node == kDriveD1 ? config_.following_window_d1_um : config_.following_window_theta_urad;
  add(canopen::od::kConsumerHeartbeatTime, 1, 4, (uint32_t{config_.node_id} << 16) | config_.drive_master_timeout_ms);
  add(canopen::od::kCommunicationCyclePeriod, 0, 4, config_.sync_period_us);
  add(canopen::od::kModesOfOperation, 0, 1, static_cast<uint32_t>(canopen::kModeCyclicSyncPosition));
  add(canopen::od::kFollowingErrorWindow, 0, 4, window);
  // Minimum first: the drive checks min < max against the other, present, value.
  add(canopen::od::kSoftwarePositionLimit, 1, 4, static_cast<uint32_t>(lo));
  add(canopen::od::kSoftwarePositionLimit, 2, 4, static_cast<uint32_t>(hi));
  const DriveSetup& d = config_.drives[node];
  for (int i = 0; i < d.extra_count && i < kMaxExtraSdo; ++i) out[n++] = d.extra[i];
  return n;
}

// ---------------------------------------------------------------- periodic

void ErmMasterNode::Tick(uint64_t now_us) {
  now_us_ = now_us;
  if (state_ == MasterState::kOff) return;
  if (estop_ != nullptr && estop_->Read() && !faults_.Active(fw::Fault::kEmergencyStop)) {
    Latch(fw::Fault::kEmergencyStop);
  }
  if (can_->BusState() == hal::CanBusState::kBusOff && !faults_.Active(fw::Fault::kCanBusOff)) {
    Latch(fw::Fault::kCanBusOff);
  }
  if (hb_producer_.Due(now_us)) {
    Send(canopen::EncodeHeartbeat(config_.node_id, canopen::NmtState::kOperational));
  }
  for (canopen::HeartbeatConsumer& c : hb_consumers_) {
    if (c.TimedOut(now_us)) Latch(fw::Fault::kDriveHeartbeatLost);
  }
  EnterFaultIfLatched(now_us);  // e.g. an SDO abort just received
  const uint64_t in_state = now_us - state_since_us_;
  using Progress = canopen::NetworkBringup::Progress;
  switch (state_) {
    case MasterState::kWaitBoot:
      if (bringup_.WaitBoot(in_state) == Progress::kComplete) EnterState(MasterState::kConfigure, now_us);
      break;
    case MasterState::kConfigure:
      if (bringup_.Configure(now_us) == Progress::kComplete) EnterState(MasterState::kStart, now_us);
      break;
    case MasterState::kStart:
      if (bringup_.Start(in_state) == Progress::kComplete) EnterState(MasterState::kEnable, now_us);
      break;
    case MasterState::kOff:      // returned above
    case MasterState::kEnable:   // stepped at each SYNC (Period)
    case MasterState::kRun:
    case MasterState::kFault:
    case MasterState::kDisabled:
      break;
  }
  EnterFaultIfLatched(now_us);
  hal::CanFrame sync;
  if (sync_.Poll(now_us, &sync)) {
    Period(now_us);
    Send(sync);
    ++counters_.syncs_sent;
  }
  if (retained_dirty_ || faults_.ActiveMask(0) != saved_mask_[0] || faults_.ActiveMask(1) != saved_mask_[1]) {
    SaveRetained();
  }
}

void ErmMasterNode::EnterFaultIfLatched(uint64_t now_us) {
  if (!faults_.Any() || state_ == MasterState::kFault) return;
  FreezeHold();
  EnterState(MasterState::kFault, now_us);
}

void ErmMasterNode::FreezeHold() {
  for (int i = 0; i < kDriveCount; ++i) {
    hold_wire_[i] = nodes_[i].position_wire;
    hold_valid_[i] = nodes_[i].tpdo_count != 0;
  }
}

int32_t ErmMasterNode::HoldTarget(int i) {
  // A fault latched before this drive reported (restored at boot): hold where it is now.
  if (!hold_valid_[i] && nodes_[i].tpdo_count != 0) {
    hold_wire_[i] = nodes_[i].position_wire;
    hold_valid_[i] = true;
  }
  return hold_valid_[i] ? hold_wire_[i] : nodes_[i].position_wire;
}

void ErmMasterNode::UpdateMeasurements() {
  measured_.d1_mm = static_cast<float>(nodes_[kDriveD1].position_wire) * 1.0e-3F;  // um -> mm
  measured_.theta2_rad = canopen::FromWirePosition(nodes_[kDriveTheta2].position_wire);
  measured_.theta3_rad = canopen::FromWirePosition(nodes_[kDriveTheta3].position_wire);
}

void ErmMasterNode::HandleMasterCommands(uint64_t now_us) {
  // Master-level commands act here; motion commands go to the controller (kRun) or are
  // refused.  Order is kept: a reset followed by a word in the same period refuses the word
  // (the drives are not enabled yet).  Once kMotionCommandsPerPeriod motion commands have
  // been handed to the controller, the rest of the queue waits for the next period: the next
  // word would re-plan a second time, and a disable or reset behind the word must not act
  // before the controller has run it.  A motion command also waits while the controller is
  // not ReadyForCommand() (the PI update is due this period), so a re-plan and the PI update
  // never share a period and no command stream, refused commands included, delays the PI loop
  // and its supervision.
  uint8_t n = 0;
  uint8_t i = 0;
  for (; i < pending_.size() && n < kMotionCommandsPerPeriod; ++i) {
    const HostCommand& c = pending_[i];
    if (IsMotionCommand(c.type) && state_ == MasterState::kRun && !controller_.ReadyForCommand()) break;
    switch (c.type) {
      case HostCommandType::kFaultReset:
        if (EstopOpen()) {
          ++counters_.fault_resets_refused;
          RejectHost(c.seq, erm::Refusal::kEstopOpen);
          break;
        }
        AcceptHost(c.seq);
        if (state_ == MasterState::kFault) {
          ++counters_.fault_resets;
          controller_.ResetFaults();  // clears the shared latch; re-initialises the controller
          bringup_.AllowFaultReset();  // the operator's reset: one edge per drive
          EnterState(bringup_.AllBooted() ? MasterState::kConfigure : MasterState::kWaitBoot, now_us);
        }
        break;
      case HostCommandType::kEnable:
        if (state_ == MasterState::kDisabled) {
          EnterState(MasterState::kEnable, now_us);
        } else if (state_ != MasterState::kRun && state_ != MasterState::kEnable) {
          RejectHost(c.seq, NotRunningReason());
          break;
        }
        AcceptHost(c.seq);
        break;
      case HostCommandType::kDisable:
        if (state_ != MasterState::kRun && state_ != MasterState::kEnable && state_ != MasterState::kDisabled) {
          RejectHost(c.seq, NotRunningReason());
          break;
        }
        EnterState(MasterState::kDisabled, now_us);
        AcceptHost(c.seq);
        break;
      case HostCommandType::kNone:  // never decoded; ToErmCommand refuses it
      case HostCommandType::kVoice:
      case HostCommandType::kJoystick:
      case HostCommandType::kTarget:
      case HostCommandType::kPresetSave:
      case HostCommandType::kPresetRecall:
      case HostCommandType::kStop: {
        if (state_ != MasterState::kRun) {
          RejectHost(c.seq, NotRunningReason());
          break;
        }
        const erm::Refusal why = ToErmCommand(c, &commands_[n]);
        if (why != erm::Refusal::kNone) {
          RejectHost(c.seq, why);
          break;
        }
        command_seq_[n] = c.seq;
        ++n;
        break;
      }
    }
  }
  // Keep what waits, in order.
  pending_.Consume(i);
  if (pending_.size() != 0) ++counters_.host_deferred;
  // The controller commands are handed over in RunController (same period).
  for (uint8_t k = n; k < kMotionCommandsPerPeriod; ++k) commands_[k] = erm::ErmCommand{};
  command_count_ = n;
}

void ErmMasterNode::RunController() {
  const erm::ErmControllerState& st = controller_.state();
  const uint32_t rejected_before = st.rejections.total;
  erm::ErmInputs in;
  in.joints = measured_;
  in.theta4_rad = theta4_rad_;
  in.theta5_rad = theta5_rad_;
  in.commands = commands_;
  in.command_count = command_count_;
  outputs_ = controller_.Step(in, controller_.config().control_period_s);
  ++counters_.periods_run;
  const uint32_t rejected = st.rejections.total - rejected_before;
  if (rejected != 0) {
    counters_.host_rejected += rejected;
    rejections_wire_ = static_cast<uint16_t>(rejections_wire_ + rejected);
    last_rejection_ = st.rejections.last;
  }
  if (command_count_ != 0) {
    const uint32_t accepted = rejected < command_count_ ? command_count_ - rejected : 0;
    counters_.host_accepted += accepted;
    last_seq_ = command_seq_[command_count_ - 1];
    last_result_ = st.last_command_result;
  }
  command_count_ = 0;
  // Master-side insertion check on the measured depth (targets are checked by the controller
  // against the estimate's margin).  Only a confident estimate can latch it: an uncertain one
  // past the limit is a first guess, not a measurement, and the controller already refuses
  // every deeper move while it is uncertain.
  if (st.mode != erm::ErmMode::kUninitialised &&
      st.fulcrum.sigma_along_mm < config_.controller.confident_sigma_mm) {
    const float depth = config_.controller.robot.optic_length_mm - st.fulcrum.rho_mm;
    if (depth > config_.controller.robot.max_insertion_mm + config_.insertion_margin_mm) {
      Latch(fw::Fault::kInsertionLimit);
    }
  }
}

void ErmMasterNode::Period(uint64_t now_us) {
  ++period_count_;
  for (int i = 0; i < kNodes; ++i) {  // the drives and the wrist: stale data can't close the loop
    NodeView& n = nodes_[i];
    if (n.syncs_since_tpdo < 0xFFFFFFFFu) ++n.syncs_since_tpdo;
    if (state_ == MasterState::kRun && n.syncs_since_tpdo > config_.stale_tpdo_periods) {
      Latch(fw::Fault::kCommandTimeout);
    }
  }
  UpdateMeasurements();
  HandleMasterCommands(now_us);

  if (state_ == MasterState::kEnable &&
      bringup_.Enable(now_us - state_since_us_) == canopen::NetworkBringup::Progress::kComplete) {
    EnterState(MasterState::kRun, now_us);
  }
  CheckDriveStates();
  if (state_ == MasterState::kRun && !faults_.Any()) RunController();
  // A command handed over in a period whose controller did not run (a fault latched in this
  // period) is refused, as fault_latched, rather than lost.
  for (uint8_t k = 0; k < command_count_; ++k) {
    RejectHost(command_seq_[k], NotRunningReason());
  }
  command_count_ = 0;
  EnterFaultIfLatched(now_us);
  SendDriveRpdos();
  if (period_count_ % config_.telemetry_divider == 0) SendTelemetry();
}

void ErmMasterNode::SendDriveRpdos() {
  if (state_ == MasterState::kOff || state_ == MasterState::kWaitBoot) return;
  // The controller's setpoints (the held one when it holds).
  const erm::ArmJoints<float>& q = outputs_.position;
  const int32_t run_target[kDriveCount] = {canopen::ToWirePosition(q.d1_mm * 1.0e-3F),  // mm -> m -> um
                                           canopen::ToWirePosition(q.theta2_rad),
                                           canopen::ToWirePosition(q.theta3_rad)};
  for (int i = 0; i < kDriveCount; ++i) {
    NodeView& n = nodes_[i];
    const bool powered = n.drive_state == Cia402State::kOperationEnabled || n.drive_state == Cia402State::kQuickStopActive;
    canopen::Rpdo1 p;
    p.target_position = n.position_wire;  // default: where the drive is, so nothing moves
    switch (state_) {
      case MasterState::kEnable:
        p.controlword = bringup_.EnableWord(i);
        break;
      case MasterState::kRun:
        p.controlword = cw::kEnableOperation;
        p.target_position = run_target[i];
        break;
      case MasterState::kDisabled: p.controlword = cw::kShutdown; break;
      case MasterState::kConfigure:
      case MasterState::kStart:
        // After a fault reset the healthy drives are still enabled: keep feeding their
        // command watchdog with the hold while the others are reconfigured.  Drives that are
        // not powered (first boot, rebooted) get nothing until kEnable.
        if (!powered) continue;
        p.controlword = canopen::HoldWord(n.drive_state);
        p.target_position = HoldTarget(i);
        break;
      case MasterState::kOff:
      case MasterState::kWaitBoot:  // returned above
      case MasterState::kFault:
        // E-stop: every bridge off (category 0), whatever the drive's state.
        p.controlword = faults_.Active(fw::Fault::kEmergencyStop) ? cw::kDisableVoltage : canopen::HoldWord(n.drive_state);
        p.target_position = HoldTarget(i);
        break;
    }
    n.last_controlword = p.controlword;
    n.last_target_wire = p.target_position;
    Send(canopen::EncodeRpdo1(n.node_id, p));
  }
}

TelemetryPose ErmMasterNode::PoseTelemetry() const {
  TelemetryPose t;
  const erm::ErmControllerState& st = controller_.state();
  float alpha = erm::AlphaFromEncoders(measured_.theta2_rad, measured_.theta3_rad, theta4_rad_);  // ERM eq. 14
  float beta = erm::BetaFromEncoders(theta5_rad_);                                               // ERM eq. 14
  float rho = config_.controller.rho_initial_mm;
  if (st.mode != erm::ErmMode::kUninitialised) {
    alpha = st.alpha_measured;
    beta = st.beta_measured;
    rho = st.fulcrum.rho_mm;
  }
  t.alpha_cdeg = DegToCdeg(alpha / erm::kDegToRad);
  t.beta_cdeg = DegToCdeg(beta / erm::kDegToRad);
  t.rho_estimate_cmm = MmToCmm(rho);
  t.controller_mode = static_cast<uint8_t>(static_cast<uint8_t>(st.mode) | (st.lockin.active ? kTelemetryAcquiringBit : 0U));
  t.master_state = static_cast<uint8_t>(state_);
  return t;
}

TelemetryStatus ErmMasterNode::StatusTelemetry() const {
  TelemetryStatus t;
  t.first_fault = static_cast<uint8_t>(faults_.First());
  int active = 0;
  for (int w = 0; w < 2; ++w) active += __builtin_popcountll(faults_.ActiveMask(w));
  t.active_faults = static_cast<uint8_t>(active);
  t.rejections = rejections_wire_;
  t.last_rejection = static_cast<uint8_t>(last_rejection_);
  t.last_seq = last_seq_;
  t.last_result = static_cast<uint8_t>(last_result_);
  t.bad_frames = static_cast<uint8_t>(counters_.host_bad_frames & 0xFFu);
  return t;
}

void ErmMasterNode::SendTelemetry() {
  const TelemetryStatus status = StatusTelemetry();
  const TelemetryPose pose = PoseTelemetry();
  Send(EncodeTelemetryStatus(config_.node_id, status));
  Send(EncodeTelemetryPose(config_.node_id, pose));
  MirrorTelemetry(pose, status);  // the OD (0x2210/0x2211) holds what was last sent
  counters_.telemetry_sent += 2;
}

}  // namespace erm_master
