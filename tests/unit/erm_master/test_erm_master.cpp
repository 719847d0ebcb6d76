// ErmMasterNode against real drive nodes, the ERM plant and the wrist node on one in-process
// bus, in lockstep (100 us steps, simulated time only).
#include <cmath>

#include "CppUTest/TestHarness.h"
#include "tests/unit/erm_master/erm_rig.hpp"
#include "firmware/core/units.hpp"

using erm_master::HostCommand;
using erm_master::HostCommandType;
using erm_master::MasterState;
using erm_test::Rig;
using S = canopen::Cia402State;
using J = sim::ErmJoint;

namespace {
using fw::kRadToDeg;

bool AllEnabled(const Rig& r) {
  return r.d1.drive_state() == S::kOperationEnabled && r.t2.drive_state() == S::kOperationEnabled &&
         r.t3.drive_state() == S::kOperationEnabled;
}

double TrueAlphaDeg(const Rig& r) { return r.plant.TrueSpherical().alpha_rad * kRadToDeg; }
double TrueBetaDeg(const Rig& r) { return r.plant.TrueSpherical().beta_rad * kRadToDeg; }
}  // namespace

TEST_GROUP(ErmMaster){};

// Boot-ups -> SDO configuration -> NMT start -> controlword sequence -> run, with nothing moving.
TEST(ErmMaster, BootConfigureStartEnableCompletes) {
  Rig r;
  const double d1_0 = r.Joint(J::kD1), t2_0 = r.Joint(J::kTheta2), t3_0 = r.Joint(J::kTheta3);
  CHECK_TRUE(r.master.state() == MasterState::kWaitBoot);
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  CHECK_FALSE(r.master.faults().Any());
  CHECK_TRUE(AllEnabled(r));
  CHECK_TRUE(r.wrist.nmt_state() == canopen::NmtState::kOperational);
  // 7 standard writes + 4 gains per drive, 1 for the wrist; no aborts, no timeouts.
  LONGS_EQUAL(3 * 11 + 1, r.master.counters().sdo_transfers);
  LONGS_EQUAL(0, r.master.counters().sdo_aborts);
  // What the drives now hold.
  const canopen::DriveObjects& o = r.d1.objects();
  LONGS_EQUAL(50, o.hb_producer_ms);
  LONGS_EQUAL(0x000100C8, o.hb_consumer);  // master 1, 200 ms
  LONGS_EQUAL(2000, o.cycle_period_us);
  LONGS_EQUAL(0, o.limit_min);
  LONGS_EQUAL(500000, o.limit_max);       // 500 mm stroke in um
  LONGS_EQUAL(5000, o.following_error_window);
  DOUBLES_EQUAL(3000.0, o.kp, 1e-3);
  LONGS_EQUAL(-1570796, r.t2.objects().limit_min);
  LONGS_EQUAL(2967060, r.t3.objects().limit_max);  // 170 deg
  DOUBLES_EQUAL(60.0, r.t3.objects().kp, 1e-6);
  // Enabled at their own positions: nothing moved.
  r.Seconds(0.5);
  CHECK_FALSE(r.master.faults().Any());
  DOUBLES_EQUAL(d1_0, r.Joint(J::kD1), 0.05);
  DOUBLES_EQUAL(t2_0, r.Joint(J::kTheta2), 2e-4);
  DOUBLES_EQUAL(t3_0, r.Joint(J::kTheta3), 2e-4);
  // The master heard every node's heartbeat and saw a TPDO from each.
  for (int i = 0; i < 3; ++i) CHECK_TRUE(r.master.drive(i).tpdo_count > 100);
  CHECK_TRUE(r.master.wrist().tpdo_count > 100);
  // SYNC at 500 Hz, telemetry every 10th SYNC.
  const uint32_t syncs = r.master.counters().syncs_sent;
  r.Seconds(1.0);
  LONGS_EQUAL(500, r.master.counters().syncs_sent - syncs);
  erm_master::TelemetryPose pose;
  CHECK_TRUE(r.LastPose(&pose));
  LONGS_EQUAL(static_cast<int>(MasterState::kRun), pose.master_state);
  DOUBLES_EQUAL(TrueBetaDeg(r), erm_master::CdegToDeg(pose.beta_cdeg), 0.05);
  DOUBLES_EQUAL(200.0, erm_master::CmmToMm(pose.rho_estimate_cmm), 0.01);
}

// "left" moves alpha by the voice step through theta2/theta3 only (d1 keeps the height);
// "in" changes the depth; each acknowledged in telemetry.
TEST(ErmMaster, VoiceWordMovesTheRightJoints) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const double a0 = TrueAlphaDeg(r), b0 = TrueBetaDeg(r);
  const double d1_0 = r.Joint(J::kD1), t2_0 = r.Joint(J::kTheta2);
  r.Host(HostCommand::Voice(17, erm::VoiceWord::kLeft));
  r.Seconds(4.0);
  CHECK_FALSE(r.master.faults().Any());
  // Voice step 10 mm of the tip at lever 200 mm and |sin beta| = sin 48.1 deg.
  const double expected = 10.0 / (200.0 * std::sin(48.1 / kRadToDeg)) * kRadToDeg;
  DOUBLES_EQUAL(a0 + expected, TrueAlphaDeg(r), 0.3);
  DOUBLES_EQUAL(b0, TrueBetaDeg(r), 0.3);
  DOUBLES_EQUAL(d1_0, r.Joint(J::kD1), 0.5);
  CHECK_TRUE(std::fabs(r.Joint(J::kTheta2) - t2_0) > 0.01);
  erm_master::TelemetryStatus st;
  CHECK_TRUE(r.LastStatus(&st));
  LONGS_EQUAL(17, st.last_seq);
  LONGS_EQUAL(0, st.last_result);
  LONGS_EQUAL(0, st.first_fault);
  erm_master::TelemetryPose pose;
  CHECK_TRUE(r.LastPose(&pose));
  DOUBLES_EQUAL(TrueAlphaDeg(r), erm_master::CdegToDeg(pose.alpha_cdeg), 0.1);

  // "in": the depth changes, so d1 moves (the optic axis is inclined).
  const double d1_1 = r.Joint(J::kD1);
  const double rho_1 = r.plant.TrueSpherical().rho_mm;
  r.Host(HostCommand::Voice(18, erm::VoiceWord::kIn));
  r.Seconds(4.0);
  CHECK_FALSE(r.master.faults().Any());
  DOUBLES_EQUAL(rho_1 - 10.0, r.plant.TrueSpherical().rho_mm, 1.0);
  CHECK_TRUE(std::fabs(r.Joint(J::kD1) - d1_1) > 2.0);
  LONGS_EQUAL(2, r.master.counters().host_accepted);
}

// A drive that goes silent: its TPDOs stop (stale data: kCommandTimeout at once), then its
// heartbeat times out (kDriveHeartbeatLost).  The others hold where they were.
TEST(ErmMaster, SilentDriveLatchesHeartbeatLossAndHolds) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const double d1_0 = r.Joint(J::kD1), t2_0 = r.Joint(J::kTheta2);
  r.run_t3 = false;
  r.Seconds(0.4);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kDriveHeartbeatLost));
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kCommandTimeout));
  CHECK_TRUE(r.d1.drive_state() == S::kOperationEnabled);
  CHECK_TRUE(r.t2.drive_state() == S::kOperationEnabled);
  r.Seconds(0.5);
  DOUBLES_EQUAL(d1_0, r.Joint(J::kD1), 0.05);
  DOUBLES_EQUAL(t2_0, r.Joint(J::kTheta2), 2e-4);
  // Motion commands are refused while faulted: for the latch (the fault itself is the first
  // fault in the telemetry, checked below).
  r.Host(HostCommand::Voice(3, erm::VoiceWord::kUp));
  r.Seconds(0.1);
  LONGS_EQUAL(static_cast<int>(erm::Refusal::kFaultLatched), static_cast<int>(r.master.last_host_result()));
  erm_master::TelemetryStatus st;
  CHECK_TRUE(r.LastStatus(&st));
  LONGS_EQUAL(static_cast<int>(fw::Fault::kCommandTimeout), st.first_fault);
  CHECK_TRUE(st.active_faults >= 2);
}

// E-stop on the master's input: latched, every drive powered off at the next SYNC (stop
// category 0: bridge off, brake on), reset refused while pressed, accepted after release;
// motion works again.
TEST(ErmMaster, EmergencyStopCutsEveryBridgeAndResetsOnlyWhenReleased) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Host(HostCommand::Voice(1, erm::VoiceWord::kLeft));
  r.Seconds(0.5);  // mid-move
  r.estop.Drive(true);
  r.Ticks(1);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kEmergencyStop));
  r.Ticks(21);  // one SYNC period (2 ms) and a tick: the disable-voltage word has been applied
  for (sim::ErmJoint j : {J::kD1, J::kTheta2, J::kTheta3}) {
    CHECK_FALSE(r.plant.Joint(j).pwm.Enabled());
    CHECK_TRUE(r.plant.Joint(j).brake.Get());
  }
  CHECK_TRUE(r.d1.drive_state() == S::kSwitchOnDisabled);
  CHECK_TRUE(r.t2.drive_state() == S::kSwitchOnDisabled);
  CHECK_TRUE(r.t3.drive_state() == S::kSwitchOnDisabled);
  const double t2_0 = r.Joint(J::kTheta2), t3_0 = r.Joint(J::kTheta3), d1_0 = r.Joint(J::kD1);
  r.Seconds(1.0);  // on the brakes
  DOUBLES_EQUAL(t2_0, r.Joint(J::kTheta2), 2e-4);
  DOUBLES_EQUAL(t3_0, r.Joint(J::kTheta3), 2e-4);
  DOUBLES_EQUAL(d1_0, r.Joint(J::kD1), 0.05);

  r.Host(HostCommand::Simple(2, HostCommandType::kFaultReset));
  r.Seconds(0.1);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  LONGS_EQUAL(1, r.master.counters().fault_resets_refused);
  LONGS_EQUAL(static_cast<int>(erm::Refusal::kEstopOpen), static_cast<int>(r.master.last_host_result()));

  r.estop.Drive(false);
  r.Host(HostCommand::Simple(3, HostCommandType::kFaultReset));
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  CHECK_FALSE(r.master.faults().Any());
  LONGS_EQUAL(1, r.master.counters().fault_resets);
  const double a0 = TrueAlphaDeg(r);
  r.Host(HostCommand::Voice(4, erm::VoiceWord::kRight));
  r.Seconds(4.0);
  CHECK_FALSE(r.master.faults().Any());
  CHECK_TRUE(TrueAlphaDeg(r) < a0 - 3.0);
}

// A drive fault (gate driver): EMCY and statusword -> kDriveFault; after the cause is gone a
// host reset clears the drive (bit-7 edge) and re-enables it.
TEST(ErmMaster, DriveFaultThenFaultReset) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.plant.Joint(J::kTheta2).pwm.InjectDriverFault(true);
  r.Seconds(0.05);
  CHECK_TRUE(r.t2.drive_state() == S::kFault);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kDriveFault));
  CHECK_TRUE(r.master.counters().emcy_received >= 1);
  CHECK_TRUE(r.d1.drive_state() == S::kOperationEnabled);
  r.plant.Joint(J::kTheta2).pwm.InjectDriverFault(false);
  r.Host(HostCommand::Simple(9, HostCommandType::kFaultReset));
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  CHECK_TRUE(AllEnabled(r));
  CHECK_FALSE(r.t2.faults().Any());
  r.Seconds(0.5);
  CHECK_FALSE(r.master.faults().Any());
}

// Bad host frames and refused commands: each counted with its reason; nothing moves.
TEST(ErmMaster, BadHostFramesAreCountedAndIgnored) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const double d1_0 = r.Joint(J::kD1), t2_0 = r.Joint(J::kTheta2), t3_0 = r.Joint(J::kTheta3);

  hal::CanFrame f = erm_master::EncodeHostCommand(1, HostCommand::Voice(1, erm::VoiceWord::kUp));
  f.dlc = 7;  // wrong DLC
  r.HostRaw(f);
  f = erm_master::EncodeHostCommand(1, HostCommand::Voice(2, erm::VoiceWord::kUp));
  f.data[0] = 0x42;  // unknown type
  r.HostRaw(f);
  f.data[0] = 1;
  f.rtr = true;
  r.HostRaw(f);
  r.Seconds(0.05);
  LONGS_EQUAL(3, r.master.counters().host_bad_frames);

  struct Case {
    HostCommand c;
    erm::Refusal reason;
  };
  HostCommand unknown_word = HostCommand::Voice(10, erm::VoiceWord::kUnknown);
  HostCommand word99 = HostCommand::Voice(11, erm::VoiceWord::kUp);
  word99.voice_code = 99;
  HostCommand nan_target = HostCommand::Target(12, 0.0F, -40.0F, 200.0F);
  nan_target.alpha_cdeg = erm_master::kCdegNotANumber;
  HostCommand bad_deadman = HostCommand::Joystick(15, 10, 0, 0, true);
  bad_deadman.deadman = 7;
  const Case cases[] = {
      {unknown_word, erm::Refusal::kUnknownWord},
      {word99, erm::Refusal::kUnknownWord},
      {nan_target, erm::Refusal::kNotFinite},
      {HostCommand::Target(13, 0.0F, 10.0F, 200.0F), erm::Refusal::kOutOfRange},  // beta > -5 deg
      {HostCommand::Target(14, 0.0F, -40.0F, 100.0F), erm::Refusal::kInsertionLimit},     // 300 mm deep
      {bad_deadman, erm::Refusal::kMalformedCommand},
      {HostCommand::Joystick(16, -128, 0, 0, true), erm::Refusal::kOutOfRange},
      {HostCommand::PresetRecall(17, 3), erm::Refusal::kPresetInvalid},  // empty slot
      {HostCommand::PresetSave(18, 200), erm::Refusal::kPresetInvalid},
  };
  uint32_t rejected = r.master.counters().host_rejected;
  for (const Case& k : cases) {
    r.Host(k.c);
    r.Seconds(0.02);
    LONGS_EQUAL(k.c.seq, r.master.last_host_seq());
    LONGS_EQUAL(static_cast<int>(k.reason), static_cast<int>(r.master.last_host_result()));
    LONGS_EQUAL(rejected + 1, r.master.counters().host_rejected);
    rejected = r.master.counters().host_rejected;
  }
  r.Seconds(0.5);
  CHECK_FALSE(r.master.faults().Any());
  CHECK_TRUE(r.master.state() == MasterState::kRun);
  DOUBLES_EQUAL(d1_0, r.Joint(J::kD1), 0.05);
  DOUBLES_EQUAL(t2_0, r.Joint(J::kTheta2), 2e-4);
  DOUBLES_EQUAL(t3_0, r.Joint(J::kTheta3), 2e-4);
  erm_master::TelemetryStatus st;
  CHECK_TRUE(r.LastStatus(&st));
  LONGS_EQUAL(3 + 9, st.rejections);
  LONGS_EQUAL(3, st.bad_frames);
  LONGS_EQUAL(static_cast<int>(erm::Refusal::kPresetInvalid), st.last_rejection);
}

// Presets: save here, move away, recall comes back.
TEST(ErmMaster, PresetSaveAndRecall) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const double a0 = TrueAlphaDeg(r), b0 = TrueBetaDeg(r);
  r.Host(HostCommand::PresetSave(1, 2));
  r.Seconds(0.01);
  r.Host(HostCommand::Target(2, static_cast<float>(a0 + 5.0), static_cast<float>(b0 + 3.0), 200.0F));
  r.Seconds(5.0);
  DOUBLES_EQUAL(a0 + 5.0, TrueAlphaDeg(r), 0.3);
  DOUBLES_EQUAL(b0 + 3.0, TrueBetaDeg(r), 0.3);
  r.Host(HostCommand::PresetRecall(3, 2));
  r.Seconds(5.0);
  CHECK_FALSE(r.master.faults().Any());
  DOUBLES_EQUAL(a0, TrueAlphaDeg(r), 0.3);
  DOUBLES_EQUAL(b0, TrueBetaDeg(r), 0.3);
}

// A burst that fills the host queue is taken one motion command per SYNC period at most, in
// order, with the PI update (first sample of each new move) in a period between any two
// re-plans; the command beyond the queue is refused as an overrun.  This is what bounds the
// master's worst period: one command's work, never a command's and the PI update's together.
TEST(ErmMaster, HostBurstIsTakenOneCommandAtATimeWithThePiLoopBetween) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const double b0 = TrueBetaDeg(r);
  const erm_master::MasterCounters c0 = r.master.counters();
  const erm::ErmControllerState& st = r.master.controller().state();
  const uint32_t replans0 = st.replans;
  for (uint8_t j = 0; j < erm_master::kHostQueueDepth; ++j) {  // up, down, up, ...: no net move
    r.Host(HostCommand::Voice(static_cast<uint8_t>(10 + j), j % 2 == 0 ? erm::VoiceWord::kUp : erm::VoiceWord::kDown));
  }
  r.Host(HostCommand::Voice(99, erm::VoiceWord::kUp));  // one too many
  uint32_t periods = 0, replans = st.replans, samples = st.pi_samples;
  uint32_t samples_at_last_replan = st.pi_samples;
  for (int tick = 0; tick < 1000; ++tick) {
    r.Ticks(1);
    if (r.master.counters().syncs_sent - c0.syncs_sent == periods) continue;
    ++periods;  // one SYNC period ran in this tick
    CHECK_TRUE(st.replans - replans <= 1);
    CHECK_FALSE(st.replans != replans && st.pi_samples != samples);  // never both in one period
    if (st.replans != replans) {
      CHECK_TRUE(replans == replans0 || st.pi_samples > samples_at_last_replan);  // PI ran in between
      samples_at_last_replan = st.pi_samples;
      LONGS_EQUAL(10 + (st.replans - replans0) - 1, r.master.last_host_seq());
    }
    replans = st.replans;
    samples = st.pi_samples;
  }
  LONGS_EQUAL(erm_master::kHostQueueDepth, st.replans - replans0);
  LONGS_EQUAL(erm_master::kHostQueueDepth, r.master.counters().host_accepted - c0.host_accepted);
  LONGS_EQUAL(1, r.master.counters().host_overflow - c0.host_overflow);
  CHECK_TRUE(r.master.counters().host_deferred - c0.host_deferred >= erm_master::kHostQueueDepth - 1);
  LONGS_EQUAL(static_cast<int>(erm::Refusal::kQueueFull), static_cast<int>(r.master.last_rejection()));
  r.Seconds(5.0);
  CHECK_FALSE(r.master.faults().Any());
  DOUBLES_EQUAL(b0, TrueBetaDeg(r), 0.3);
}

// The step on which a SYNC falls due does not read the bus: a frame that arrived just before
// it is read in the next tick, so the control period never carries the reception work.
TEST(ErmMaster, SyncStepLeavesReceivedFramesForTheNextTick) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  hal::CanFrame bad = erm_master::EncodeHostCommand(1, HostCommand::Voice(1, erm::VoiceWord::kUp));
  bad.dlc = 7;  // refused and counted on reception, nothing else
  int sync_ticks = 0;
  const uint32_t start = r.master.counters().host_bad_frames;
  for (int tick = 0; tick < 100; ++tick) {
    const uint32_t bad0 = r.master.counters().host_bad_frames;
    const uint32_t syncs0 = r.master.counters().syncs_sent;
    r.HostRaw(bad);
    r.Ticks(1);
    const bool sync_tick = r.master.counters().syncs_sent != syncs0;
    const uint32_t read = r.master.counters().host_bad_frames - bad0;
    if (sync_tick) {
      ++sync_ticks;
      LONGS_EQUAL(0, read);
    } else {
      CHECK_TRUE(read >= 1);  // this tick's frame (and the one left by a SYNC tick)
    }
  }
  LONGS_EQUAL(5, sync_ticks);
  r.Ticks(2);
  LONGS_EQUAL(100, r.master.counters().host_bad_frames - start);  // none lost
}

// Master-level commands behind a word keep their place in the order: a disable sent after two
// words takes effect only after the controller has run both (none of them is lost).
TEST(ErmMaster, CommandsBehindAWaitingWordKeepTheirOrder) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const erm_master::MasterCounters c0 = r.master.counters();
  r.Host(HostCommand::Voice(1, erm::VoiceWord::kUp));
  r.Host(HostCommand::Voice(2, erm::VoiceWord::kDown));
  r.Host(HostCommand::Simple(3, HostCommandType::kDisable));
  bool saw_second_word_in_run = false;
  for (int tick = 0; tick < 200; ++tick) {
    r.Ticks(1);
    const uint32_t accepted = r.master.counters().host_accepted - c0.host_accepted;
    if (accepted == 2) saw_second_word_in_run = saw_second_word_in_run || r.master.state() == MasterState::kRun;
    if (accepted < 3) CHECK_TRUE(r.master.state() == MasterState::kRun);
  }
  CHECK_TRUE(saw_second_word_in_run);
  LONGS_EQUAL(3, r.master.counters().host_accepted - c0.host_accepted);
  LONGS_EQUAL(3, r.master.last_host_seq());
  CHECK_TRUE(r.master.state() == MasterState::kDisabled);
}

// Disable takes the drives to Ready to switch on; enable brings them back.
TEST(ErmMaster, DisableAndEnable) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Host(HostCommand::Simple(1, HostCommandType::kDisable));
  r.Seconds(0.05);
  CHECK_TRUE(r.master.state() == MasterState::kDisabled);
  CHECK_TRUE(r.t2.drive_state() == S::kReadyToSwitchOn);
  CHECK_TRUE(r.plant.Joint(J::kTheta2).brake.Get());
  r.Host(HostCommand::Voice(2, erm::VoiceWord::kUp));
  r.Seconds(0.02);
  LONGS_EQUAL(static_cast<int>(erm::Refusal::kNotRunning), static_cast<int>(r.master.last_host_result()));
  r.Host(HostCommand::Simple(3, HostCommandType::kEnable));
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.5);
  CHECK_TRUE(AllEnabled(r));
  CHECK_FALSE(r.master.faults().Any());
}

// No wrist node: boot timeout.
TEST(ErmMaster, MissingNodeIsABootTimeout) {
  erm_master::ErmMasterConfig c = erm_test::MasterConfig();
  c.boot_timeout_us = 300000;
  Rig r(c, false);
  r.Seconds(0.29);
  CHECK_TRUE(r.master.state() == MasterState::kWaitBoot);
  r.Seconds(0.02);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kBootTimeout));
  CHECK_FALSE(r.master.drive(0).configured);
}

// A configuration write the drive aborts (object missing): kSdoConfigFailed, nothing started.
TEST(ErmMaster, SdoAbortIsAConfigurationFault) {
  erm_master::ErmMasterConfig c = erm_test::MasterConfig();
  erm_master::SdoWrite& w = c.drives[1].extra[c.drives[1].extra_count++];
  w.index = 0x2FFF;
  w.sub = 0;
  w.size = 4;
  w.value = 1;
  Rig r(c);
  r.Seconds(0.5);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kSdoConfigFailed));
  LONGS_EQUAL(1, r.master.counters().sdo_aborts);
  LONGS_EQUAL(0x06020000, r.master.counters().last_sdo_abort);  // object does not exist
  LONGS_EQUAL(0x2FFF, r.master.counters().last_sdo_index);
  LONGS_EQUAL(3, r.master.counters().last_sdo_node);
  CHECK_TRUE(r.t2.nmt_state() == canopen::NmtState::kPreOperational);
}

// A node that boots but never answers SDO: timeout.
TEST(ErmMaster, SdoTimeoutIsAConfigurationFault) {
  erm_master::ErmMasterConfig c = erm_test::MasterConfig();
  c.node_heartbeat_timeout_ms = 1000;  // its heartbeat loss would end the configuration first
  Rig r(c, false);
  r.HostRaw(canopen::EncodeBootup(5));  // the "wrist" boots and then stays mute
  r.Seconds(0.25);
  CHECK_FALSE(r.master.faults().Active(fw::Fault::kSdoConfigFailed));  // still retrying
  r.Seconds(0.1);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kSdoConfigFailed));
  // Sent three times (two retries), then failed.
  LONGS_EQUAL(3, r.master.counters().sdo_timeouts);
  LONGS_EQUAL(5, r.master.counters().last_sdo_node);
  LONGS_EQUAL(canopen::od::kProducerHeartbeatTime, r.master.counters().last_sdo_index);
}

// 1 kHz SYNC works the same.
TEST(ErmMaster, OneKilohertzSync) {
  erm_master::ErmMasterConfig c = erm_test::MasterConfig();
  c.sync_period_us = 1000;
  Rig r(c);
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  const uint32_t syncs = r.master.counters().syncs_sent;
  const double a0 = TrueAlphaDeg(r);
  r.Host(HostCommand::Voice(1, erm::VoiceWord::kLeft));
  r.Seconds(4.0);
  LONGS_EQUAL(4000, r.master.counters().syncs_sent - syncs);
  CHECK_FALSE(r.master.faults().Any());
  CHECK_TRUE(TrueAlphaDeg(r) > a0 + 3.0);
}

// The master's SDO server: its objects (eds/master.eds) read back what it does.
TEST(ErmMaster, MasterObjectDictionaryOverSdo) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Host(HostCommand::Voice(77, erm::VoiceWord::kUp));
  r.Seconds(0.05);
  auto read = [&](uint16_t index, uint8_t sub) {
    r.host_rx.clear();
    r.HostRaw(canopen::SdoUploadRequest(1, index, sub));
    r.Ticks(2);
    for (const hal::CanFrame& f : r.host_rx) {
      const canopen::SdoReply rep = canopen::ParseSdoReply(f, 1);
      if (rep.kind != canopen::SdoReply::kInvalid && rep.index == index && rep.sub == sub) return rep;
    }
    return canopen::SdoReply{};
  };
  canopen::SdoReply rep = read(canopen::od::kTelemetryStatus, 5);  // last sequence
  CHECK_TRUE(rep.kind == canopen::SdoReply::kUploadOk);
  LONGS_EQUAL(77, rep.value);
  rep = read(canopen::od::kTelemetryPose, 5);  // master state
  LONGS_EQUAL(static_cast<int>(MasterState::kRun), rep.value);
  rep = read(canopen::od::kHostCommand, 1);  // last host command type
  LONGS_EQUAL(1, rep.value);
  rep = read(canopen::od::kTelemetryPose, 2);  // beta, 0.01 deg
  DOUBLES_EQUAL(TrueBetaDeg(r), static_cast<int16_t>(rep.value) * 0.01, 0.05);
  rep = read(canopen::od::kCommunicationCyclePeriod, 0);
  LONGS_EQUAL(2000, rep.value);
  rep = read(canopen::od::kTpdo1Communication, 2);
  LONGS_EQUAL(10, rep.value);
  // Writes as master.eds says: 0x1017 in any state, 0x1016 not while running (0x08000022),
  // 0x1006 read-only (0x06010002).
  auto write = [&](uint16_t index, uint8_t sub, uint32_t v, int size) {
    r.host_rx.clear();
    r.HostRaw(canopen::SdoDownloadRequest(1, index, sub, v, size));
    r.Ticks(2);
    for (const hal::CanFrame& f : r.host_rx) {
      const canopen::SdoReply a = canopen::ParseSdoReply(f, 1);
      if (a.kind == canopen::SdoReply::kAbort) return a.value;
      if (a.kind == canopen::SdoReply::kDownloadOk) return 0u;
    }
    return 0xFFFFFFFFu;
  };
  LONGS_EQUAL(0, write(canopen::od::kProducerHeartbeatTime, 0, 40, 2));
  LONGS_EQUAL(40, read(canopen::od::kProducerHeartbeatTime, 0).value);
  LONGS_EQUAL(0x08000022, write(canopen::od::kConsumerHeartbeatTime, 1, 0x000200FA, 4));
  LONGS_EQUAL(0x06010002, write(canopen::od::kCommunicationCyclePeriod, 0, 2000, 4));
  CHECK_TRUE(r.master.state() == MasterState::kRun);
}

// Joystick with the dead-man held moves alpha at the commanded rate; releasing stops it; a
// stream that stops is the controller's dead-man timeout (counted, motion stops).
TEST(ErmMaster, JoystickMovesWhileDeadmanHeld) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Seconds(0.1);
  const double a0 = TrueAlphaDeg(r), b0 = TrueBetaDeg(r);
  for (int i = 0; i < 20; ++i) {  // 1 s at 50 ms
    r.Host(HostCommand::Joystick(static_cast<uint8_t>(i), 127, 0, 0, true));
    r.Seconds(0.05);
  }
  r.Host(HostCommand::Joystick(20, 0, 0, 0, false));
  r.Seconds(1.0);
  CHECK_FALSE(r.master.faults().Any());
  const double a1 = TrueAlphaDeg(r);
  CHECK_TRUE(a1 > a0 + 1.0);
  DOUBLES_EQUAL(b0, TrueBetaDeg(r), 0.3);
  r.Seconds(1.0);
  DOUBLES_EQUAL(a1, TrueAlphaDeg(r), 0.05);  // stopped
  // A stream that just stops (no release): the dead-man timeout stops it.
  const uint32_t deadman = r.master.controller().state().rejections.Of(erm::Refusal::kDeadmanTimeout);
  for (int i = 0; i < 5; ++i) {
    r.Host(HostCommand::Joystick(static_cast<uint8_t>(30 + i), -127, 0, 0, true));
    r.Seconds(0.05);
  }
  r.Seconds(1.0);
  LONGS_EQUAL(deadman + 1, r.master.controller().state().rejections.Of(erm::Refusal::kDeadmanTimeout));
  const double a2 = TrueAlphaDeg(r);
  r.Seconds(1.0);
  DOUBLES_EQUAL(a2, TrueAlphaDeg(r), 0.05);
  CHECK_FALSE(r.master.faults().Any());
}

// Master-side insertion check on the measured depth: with a robot description whose limit is
// shallower than the present depth (200 mm), an uncertain first estimate latches nothing (it
// is a guess; the controller refuses every deeper move meanwhile); once the estimate is
// confident (the acquisition wiggle teaches it in ~8 s) kInsertionLimit latches and the arm
// holds.
TEST(ErmMaster, MeasuredInsertionBeyondTheLimitLatches) {
  erm_master::ErmMasterConfig c = erm_test::MasterConfig();
  c.controller.robot.max_insertion_mm = 180.0F;  // + 5 mm margin < 200 mm
  Rig r(c);
  CHECK_FALSE(r.RunUntil(MasterState::kFault, 1.0));
  CHECK_TRUE(r.RunUntil(MasterState::kFault, 12.0));
  CHECK_TRUE(r.master.controller().state().fulcrum.sigma_along_mm < c.controller.confident_sigma_mm);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kInsertionLimit));
  LONGS_EQUAL(static_cast<int>(fw::Fault::kInsertionLimit), static_cast<int>(r.master.faults().First()));
  const double t2 = r.Joint(J::kTheta2);
  r.Seconds(0.5);
  DOUBLES_EQUAL(t2, r.Joint(J::kTheta2), 2e-4);
  CHECK_TRUE(AllEnabled(r));
}

// A joint that cannot move (its drive's PWM limited to zero, the drive's own following-error
// window opened wide): the controller's tracking check latches, the master surfaces it as the
// first fault in telemetry and holds.
TEST(ErmMaster, TrackingErrorIsSurfacedAndHolds) {
  erm_master::ErmMasterConfig c = erm_test::MasterConfig();
  c.following_window_theta_urad = 250000;  // 0.25 rad, the widest the drive accepts: it does not trip first
  erm_master::SdoWrite& w = c.drives[1].extra[c.drives[1].extra_count++];
  w.index = canopen::od::kDriveOutputLimit;  // PWM output limit
  w.sub = 0;
  w.size = 4;
  w.value = erm_test::FloatBits(0.0F);
  Rig r(c);
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.Host(HostCommand::Target(1, static_cast<float>(TrueAlphaDeg(r) + 20.0), static_cast<float>(TrueBetaDeg(r)), 200.0F));
  CHECK_TRUE(r.RunUntil(MasterState::kFault, 6.0));
  const fw::Fault first = r.master.faults().First();
  CHECK_TRUE(first == fw::Fault::kTrackingErrorAlpha || first == fw::Fault::kTrackingErrorBeta ||
             first == fw::Fault::kTrackingErrorRho);
  r.Seconds(0.1);
  erm_master::TelemetryStatus st;
  CHECK_TRUE(r.LastStatus(&st));
  LONGS_EQUAL(static_cast<int>(first), st.first_fault);
  const double t3 = r.Joint(J::kTheta3), d1 = r.Joint(J::kD1);
  r.Seconds(0.5);
  DOUBLES_EQUAL(t3, r.Joint(J::kTheta3), 2e-4);
  DOUBLES_EQUAL(d1, r.Joint(J::kD1), 0.05);
}

// A drive that reboots while running (lost its configuration and its enable): latched as a
// heartbeat event; the host reset reconfigures that drive alone, restarts and re-enables.
TEST(ErmMaster, RebootedDriveIsReconfiguredAfterReset) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  const uint32_t transfers = r.master.counters().sdo_transfers;
  r.t2.Boot(r.now);  // power glitch on drive 3
  r.Ticks(1);
  CHECK_TRUE(r.master.state() == MasterState::kFault);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kDriveHeartbeatLost));
  LONGS_EQUAL(1, r.master.counters().unexpected_bootups);
  CHECK_FALSE(r.master.drive(1).configured);
  r.Seconds(0.1);
  r.Host(HostCommand::Simple(5, HostCommandType::kFaultReset));
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  LONGS_EQUAL(transfers + 11, r.master.counters().sdo_transfers);
  LONGS_EQUAL(50, r.t2.objects().hb_producer_ms);
  CHECK_TRUE(AllEnabled(r));
  const double a0 = TrueAlphaDeg(r);
  r.Host(HostCommand::Voice(6, erm::VoiceWord::kLeft));
  r.Seconds(4.0);
  CHECK_FALSE(r.master.faults().Any());
  CHECK_TRUE(TrueAlphaDeg(r) > a0 + 3.0);
}

// The wrist stops publishing (NMT stop: its heartbeat goes on): its angles are stale, the loop
// can't be closed on them -> kCommandTimeout within stale_tpdo_periods SYNCs.
TEST(ErmMaster, StaleWristDataLatches) {
  Rig r;
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.HostRaw(canopen::EncodeNmt(canopen::NmtCommand::kStop, 5));
  r.Seconds(0.014);  // 5 periods + 2 ms
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kCommandTimeout));
  CHECK_FALSE(r.master.faults().Active(fw::Fault::kDriveHeartbeatLost));
  CHECK_TRUE(r.master.state() == MasterState::kFault);
}

// The retained block: a watchdog reset restores the latch (and counts the boot), a power-on
// or a block that fails its checksum starts afresh.
TEST(ErmMaster, RetainedLatchSurvivesAWatchdogResetOnly) {
  Rig r;
  erm_master::MasterRetained kept{};
  r.master.AttachRetained(&kept);
  r.master.Boot(r.now, fw::ResetReason::kPowerOn);
  LONGS_EQUAL(1, kept.boots);
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.estop.Drive(true);
  r.Ticks(1);
  r.estop.Drive(false);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kEmergencyStop));
  UNSIGNED_LONGS_EQUAL(1u << static_cast<int>(fw::Fault::kEmergencyStop), kept.active[0]);
  UNSIGNED_LONGS_EQUAL(erm_master::MasterRetainedChecksum(kept), kept.checksum);

  r.master.Boot(r.now, fw::ResetReason::kWatchdog);
  LONGS_EQUAL(2, kept.boots);
  CHECK_TRUE(r.master.faults().Active(fw::Fault::kEmergencyStop));
  LONGS_EQUAL(static_cast<int>(fw::Fault::kEmergencyStop), static_cast<int>(r.master.faults().First()));
  r.Ticks(1);
  CHECK_TRUE(r.master.state() == MasterState::kFault);

  kept.emcy[3] ^= 1u;  // a bit flipped by the reset
  r.master.Boot(r.now, fw::ResetReason::kWatchdog);
  LONGS_EQUAL(1, kept.boots);
  CHECK_FALSE(r.master.faults().Any());

  r.master.Boot(r.now, fw::ResetReason::kPowerOn);
  LONGS_EQUAL(1, kept.boots);
}

// The master's 0x2020 / 0x2021 over SDO, and 0x2230 filled by the EMCYs it receives.
TEST(ErmMaster, ResetReasonAndEmcyHistoryReadBySdo) {
  Rig r;
  r.master.Boot(r.now, fw::ResetReason::kSoftware);
  CHECK_TRUE(r.RunUntil(MasterState::kRun, 1.0));
  r.plant.Joint(J::kTheta2).encoder.InjectSignalFault(true);
  r.Ticks(20);
  r.plant.Joint(J::kTheta2).encoder.InjectSignalFault(false);
  auto read = [&](uint16_t index, uint8_t sub) {
    r.host_rx.clear();
    r.HostRaw(canopen::SdoUploadRequest(1, index, sub));
    r.Ticks(3);
    for (const hal::CanFrame& f : r.host_rx) {
      const canopen::SdoReply rep = canopen::ParseSdoReply(f, 1);
      if (rep.kind == canopen::SdoReply::kUploadOk) return rep.value;
    }
    FAIL("no SDO reply");
    return 0u;
  };
  LONGS_EQUAL(static_cast<int>(fw::ResetReason::kSoftware), static_cast<int>(read(canopen::od::kResetReason, 0)));
  CHECK_TRUE(read(canopen::od::kEmcyHistory, 0) >= 1);
  const uint32_t e = read(canopen::od::kEmcyHistory, 1);
  LONGS_EQUAL(3, static_cast<int>(e >> 24));  // node 3: theta2
  LONGS_EQUAL(static_cast<int>(fw::Fault::kEncoderSignal), static_cast<int>((e >> 16) & 0xFFu));
  LONGS_EQUAL(0x7305, static_cast<int>(e & 0xFFFFu));
}
