#include "sim_board/apps/erm_sim/erm_bus_mode.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>

#include "firmware/apps/erm_master.hpp"
#include "firmware/core/ring_buffer.hpp"
#include "sim_board/apps/node_runtime/node_process.hpp"
#include "sim_board/can/can_bits.hpp"
#include "sim_board/can/socket_can_port.hpp"
#include "sim_board/hal_sim/sim_hal.hpp"

namespace erm_sim {

namespace {

using nlohmann::json;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

// The master's port: frames from the socket (and the host's commands) wait in a local queue
// that is filled only at the lockstep points, so what the master sees each tick does not
// depend on the host's scheduling.  What the master sends goes to the socket and is decoded
// as telemetry for the host.
class MasterPort final : public hal::CanPort {
 public:
  explicit MasterPort(sim::SocketCanPort* s) : sock_(s) {}
  bool Send(const hal::CanFrame& f) override {
    Tap(f);
    Count(f);
    return sock_->Send(f);
  }
  bool Receive(hal::CanFrame* f) override {
    if (rx_.Pop(f)) return true;
    if (paced_ == nullptr || !paced_->Receive(f)) return false;
    Count(*f);
    return true;
  }
  // Real-time mode: frames come through a PacedSocketPort (released at their arrival tick).
  void SetPaced(node_runtime::PacedSocketPort* p) { paced_ = p; }
  hal::CanBusState BusState() const override { return sock_->BusState(); }
  hal::CanErrorCounters ErrorCounters() const override { return sock_->ErrorCounters(); }
  void Inject(const hal::CanFrame& f) { rx_.Push(f); }
  // Reads the socket until the robot's marker of a batch; false on timeout.
  bool WaitMarker(int64_t timeout_us) {
    const int64_t end = sim::MonotonicMicros() + timeout_us;
    hal::CanFrame f;
    while (true) {
      const int64_t left = end - sim::MonotonicMicros();
      if (left <= 0 || !sock_->ReceiveWait(&f, left)) return false;
      if (f.id == kLockstepMarkerId) return true;  // not ERM traffic: not counted
      Count(f);
      rx_.Push(f);
    }
  }
  bool sync_sent = false;
  sim::ErmHostView host;
  // Every frame on the interface but the markers (this socket sees all but its own, which it
  // counts as it sends them), at their worst-case stuffed length, while counting is on.
  bool counting = false;
  uint64_t bits = 0;
  uint32_t frames = 0;

 private:
  void Count(const hal::CanFrame& f) {
    if (!counting) return;
    bits += sim::CanFrameBitsWorstCase(f);
    ++frames;
  }
  void Tap(const hal::CanFrame& f) {
    if (f.id == 0x080) sync_sent = true;
    if (erm_master::DecodeTelemetryPose(f, sim::kErmMasterId, &host.pose) == erm_master::TelemetryDecode::kOk) {
      host.have_pose = true;
      ++host.pose_frames;
    } else if (erm_master::DecodeTelemetryStatus(f, sim::kErmMasterId, &host.status) ==
               erm_master::TelemetryDecode::kOk) {
      host.have_status = true;
      ++host.status_frames;
    }
  }
  sim::SocketCanPort* sock_;
  node_runtime::PacedSocketPort* paced_ = nullptr;
  fw::RingBuffer<hal::CanFrame, 1024> rx_;
};

struct MasterSample {
  double t_s;
  double target_alpha, target_beta, desired_rho;
  uint32_t replans;
  bool holding;
  bool acquiring;
};

// The same frame the in-process host sends for a command (see ToHost in erm_scenario.cpp).
erm_master::HostCommand HostFor(const ScenarioCommand& c, uint8_t seq, const erm_master::ErmMasterNode& master,
                                const sim::ErmHostView& host) {
  erm_master::HostCommand h;
  const erm::ErmControllerState& st = master.controller().state();
  switch (c.kind) {
    case CmdKind::kVoice: h = erm_master::HostCommand::Voice(seq, c.voice); break;
    case CmdKind::kTarget: {
      double a = st.axis[erm::kAlpha].target / kDeg, b = st.axis[erm::kBeta].target / kDeg;
      double rr = host.have_pose ? erm_master::CmmToMm(host.pose.rho_estimate_cmm) : static_cast<double>(st.fulcrum.rho_mm);
      if (c.relative) {
        a += c.alpha_deg;
        b += c.beta_deg;
        rr += c.rho_mm;
      } else {
        if (c.has_alpha) a = c.alpha_deg;
        if (c.has_beta) b = c.beta_deg;
        if (c.has_rho) rr = c.rho_mm;
      }
      h = erm_master::HostCommand::Target(seq, static_cast<float>(a), static_cast<float>(b), static_cast<float>(rr));
      break;
    }
    case CmdKind::kPresetSave: h = erm_master::HostCommand::PresetSave(seq, static_cast<uint8_t>(c.slot)); break;
    case CmdKind::kPresetRecall: h = erm_master::HostCommand::PresetRecall(seq, static_cast<uint8_t>(c.slot)); break;
    case CmdKind::kReset: h = erm_master::HostCommand::Simple(seq, erm_master::HostCommandType::kFaultReset); break;
    case CmdKind::kEnable: h = erm_master::HostCommand::Simple(seq, erm_master::HostCommandType::kEnable); break;
    case CmdKind::kDisable: h = erm_master::HostCommand::Simple(seq, erm_master::HostCommandType::kDisable); break;
    default: h = erm_master::HostCommand::Simple(seq, erm_master::HostCommandType::kStop); break;
  }
  return h;
}

std::string RobotPath(const char* argv0) {
  std::string p = argv0;
  const size_t slash = p.rfind('/');
  return (slash == std::string::npos ? std::string("./") : p.substr(0, slash + 1)) + "erm_robot";
}

}  // namespace

bool RunScenarioOnBus(const Scenario& s, const std::string& bus, const char* argv0, const RunOptions& o,
                      RunResult* r, std::string* error) {
  sim::SocketCanPort sock;
  if (!sock.Open(bus.c_str(), error)) return false;
  const std::string truth = "/tmp/erm_robot_truth_" + std::to_string(getpid()) + ".json";
  const std::string robot = RobotPath(argv0);
  if (access(robot.c_str(), X_OK) != 0) {
    *error = "cannot run " + robot;
    return false;
  }
  const pid_t child = fork();
  if (child == 0) {
    std::vector<std::string> args = {robot, "--bus", bus, "--scenario", s.file, "--truth", truth,
                                     "--seed", std::to_string(s.seed)};
    if (o.realtime) args.push_back("--realtime");
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(robot.c_str(), argv.data());
    _exit(127);
  }
  if (child < 0) {
    *error = "fork failed";
    return false;
  }
  auto kill_child = [&] {
    kill(child, SIGTERM);
    int st = 0;
    waitpid(child, &st, 0);
  };

  const auto wall0 = std::chrono::steady_clock::now();
  MasterPort port(&sock);
  sim::SimDigitalInput estop;
  auto master = std::make_unique<erm_master::ErmMasterNode>(sim::ErmSystem::MasterConfigFor(s.system), &port, &estop);
  // Lockstep: the robot's first batch (boot-ups, [0, P)) comes before the master's first tick.
  // Real time: the robot's boot-ups wait in this socket's queue until the loop starts.
  if (!o.realtime && !port.WaitMarker(10000000)) {
    kill_child();
    *error = "the robot process did not start (no batch marker within 10 s)";
    return false;
  }
  master->Boot(0);
  const uint64_t end_us = static_cast<uint64_t>(std::llround(s.duration_s * 1e6));
  std::vector<MasterSample> samples;
  size_t next = 0;
  uint8_t seq = 0;
  bool running = false;
  uint64_t count_from_us = 0;
  bool joy_active = false;
  ScenarioCommand joy;
  uint64_t joy_end_us = 0, joy_next_us = 0;
  // One 100 us tick of the master and its host; false (and *error) if the run must stop.
  auto tick = [&](uint64_t now) {
    while (next < s.commands.size() && static_cast<uint64_t>(std::llround(s.commands[next].time_s * 1e6)) <= now) {
      const ScenarioCommand& c = s.commands[next++];
      if (c.kind == CmdKind::kEstop) {
        estop.Drive(c.pressed);
        continue;
      }
      if (c.kind == CmdKind::kJoystick) {
        joy = c;
        joy_active = true;
        joy_end_us = now + static_cast<uint64_t>(std::llround(c.duration_s * 1e6));
        joy_next_us = now;
        continue;
      }
      if (c.kind == CmdKind::kStop) joy_active = false;
      seq = static_cast<uint8_t>(seq == 255 ? 1 : seq + 1);
      port.Inject(erm_master::EncodeHostCommand(sim::kErmMasterId, HostFor(c, seq, *master, port.host)));
    }
    // A joystick segment: dead-man events every joystick_repeat_s, then the release (as in-process).
    if (joy_active && now >= joy_next_us) {
      const bool held = now < joy_end_us;
      seq = static_cast<uint8_t>(seq == 255 ? 1 : seq + 1);
      port.Inject(erm_master::EncodeHostCommand(
          sim::kErmMasterId,
          held ? erm_master::HostCommand::JoystickUnit(seq, static_cast<float>(joy.joy_alpha),
                                                       static_cast<float>(joy.joy_beta),
                                                       static_cast<float>(joy.joy_rho), true)
               : erm_master::HostCommand::JoystickStop(seq)));
      joy_next_us = now + static_cast<uint64_t>(std::llround(s.joystick_repeat_s * 1e6));
      if (!held) joy_active = false;
    }
    port.sync_sent = false;
    master->Step(now);
    if (!o.realtime && port.sync_sent && !port.WaitMarker(10000000)) {
      *error = "the robot process stopped answering at t = " + std::to_string(static_cast<double>(now) * 1e-6) + " s";
      return false;
    }
    running = running || master->state() == erm_master::MasterState::kRun;
    if (running && r->run_start_s < 0.0) {
      r->run_start_s = static_cast<double>(now + sim::kErmSystemTickUs) * 1e-6;
      port.counting = true;
      count_from_us = now + sim::kErmSystemTickUs;
    }
    const uint64_t t_after = now + sim::kErmSystemTickUs;
    if (running && t_after % s.log_period_us == 0) {
      const erm::ErmControllerState& st = master->controller().state();
      samples.push_back({static_cast<double>(t_after) * 1e-6, st.axis[erm::kAlpha].target, st.axis[erm::kBeta].target,
                         st.axis[erm::kRho].desired, st.replans, st.mode == erm::ErmMode::kHold,
                         st.mode == erm::ErmMode::kAcquire});
    }
    return true;
  };
  int64_t master_origin_us = 0;
  if (o.realtime) {
    // Real time: 100 us ticks locked to CLOCK_MONOTONIC (node_runtime::RunPaced), frames handed
    // to the master at their arrival tick.  Deterministic no longer: the host's scheduling shows.
    node_runtime::PacedSocketPort paced(&sock);
    port.SetPaced(&paced);
    node_runtime::LoopClock clock;
    node_runtime::NodeOptions opt;
    opt.bus = bus;
    opt.node = sim::kErmMasterId;
    opt.tick_us = sim::kErmSystemTickUs;
    opt.duration_s = s.duration_s;
    // The master is the time source (SYNC): it runs at wall time, never held back.
    opt.holdback_us = 0;
    struct MasterTicks final : node_runtime::NodeApp {
      explicit MasterTicks(decltype(tick)* t) : tick_fn(t) {}
      bool Step(uint64_t now) override {
        failed = !(*tick_fn)(now);
        return !failed;
      }
      decltype(tick)* tick_fn;
      bool failed = false;
    } app(&tick);
    node_runtime::RunPaced(opt, &clock, &paced, &app);
    master_origin_us = clock.origin_mono_us();
    port.SetPaced(nullptr);
    kill(child, SIGTERM);  // the robot runs until told
    if (app.failed) {
      kill_child();
      return false;
    }
  } else {
    for (uint64_t now = 0; now < end_us; now += sim::kErmSystemTickUs) {
      if (!tick(now)) {
        kill_child();
        return false;
      }
    }
  }
  int status = 0;
  waitpid(child, &status, 0);
  r->wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r->sim_time_s = s.duration_s;
  std::ifstream in(truth);
  if (!in) {
    *error = "the robot process left no ground truth (exit status " + std::to_string(status) + ")";
    return false;
  }
  const json t = json::parse(in);
  std::remove(truth.c_str());

  // Metrics from the master's samples and the robot's truth at the same times.
  r->metrics = sim::ErmMetrics(s.settle_band_deg, s.hold_after_s);
  std::vector<double> cmd_times;
  for (const ScenarioCommand& c : s.commands) {
    if (c.kind == CmdKind::kVoice || c.kind == CmdKind::kTarget || c.kind == CmdKind::kPresetRecall ||
        c.kind == CmdKind::kJoystick) {
      cmd_times.push_back(static_cast<double>(std::llround(c.time_s * 1e4)) * 1e-4);
    }
  }
  size_t ci = 0, ti = 0;
  const json& ts = t["samples"];
  // Robot node time -> master node time (0 in lockstep, where both start together).
  const double shift_s =
      o.realtime ? static_cast<double>(t["origin_mono_us"].get<int64_t>() - master_origin_us) * 1e-6 : 0.0;
  for (const MasterSample& m : samples) {
    while (ti < ts.size() && ts[ti][0].get<double>() + shift_s < m.t_s - 1e-7) ++ti;
    if (ti >= ts.size()) break;
    while (ci < cmd_times.size() && cmd_times[ci] < m.t_s - 1e-7) r->metrics.OnMotionCommand(cmd_times[ci++]);
    sim::ErmMetricsSample x;
    x.t_s = m.t_s;
    x.alpha_rad = ts[ti][1].get<double>();
    x.beta_rad = ts[ti][2].get<double>();
    x.rho_mm = ts[ti][3].get<double>();
    x.target_alpha_rad = m.target_alpha;
    x.target_beta_rad = m.target_beta;
    x.desired_rho_mm = m.desired_rho;
    x.replans = m.replans;
    x.holding = m.holding;
    x.acquiring = m.acquiring;
    r->metrics.Add(x);
  }
  r->metrics.Finish();

  const erm::ErmControllerState& st = master->controller().state();
  const sim::ErmMoveResult last = r->metrics.LastMove();
  json& j = r->summary;
  j["scenario"] = s.name;
  j["mode"] = o.realtime ? "bus_realtime" : "bus";
  j["bus"] = bus;
  j["final"] = {{"alpha_deg", t["final"][0].get<double>() / kDeg},
                {"beta_deg", t["final"][1].get<double>() / kDeg},
                {"rho_mm", t["final"][2].get<double>()}};
  j["target"] = {{"alpha_deg", st.axis[erm::kAlpha].target / kDeg},
                 {"beta_deg", st.axis[erm::kBeta].target / kDeg},
                 {"rho_mm", st.axis[erm::kRho].target}};
  j["settle_time_s"] = last.reached ? json(last.settle_time_s) : json(nullptr);
  j["max_alpha_dev_deg"] = r->metrics.max_alpha_dev_deg();
  j["max_beta_dev_deg"] = r->metrics.max_beta_dev_deg();
  j["rms_alpha_dev_deg"] = r->metrics.rms_alpha_dev_deg();
  j["rms_beta_dev_deg"] = r->metrics.rms_beta_dev_deg();
  j["max_insertion_error_mm"] = r->metrics.max_insertion_error_mm();
  j["peak_speed_fraction"] = t["peak_speed_fraction"];
  j["saturated"] = t["saturated"];
  j["rho_estimate_mm"] = st.fulcrum.rho_mm;
  j["rho_true_mm"] = t["final"][2];
  json faults = json::array();
  for (int n = 1; n <= fw::kMaxFaultNumber; ++n) {
    if (master->faults().Active(static_cast<fw::Fault>(n))) faults.push_back(fw::FaultName(static_cast<fw::Fault>(n)));
  }
  j["faults"] = faults;
  // The drives' own faults are in their processes; their last EMCY (code, fw::Fault) is here.
  json emcy = json::object();
  for (int i = 0; i < erm_master::kDriveCount; ++i) {
    const erm_master::NodeView& v = master->drive(i);
    if (v.last_emcy_code != 0) {
      emcy["drive" + std::to_string(v.node_id)] = {{"code", v.last_emcy_code},
                                                   {"fault", fw::FaultName(static_cast<fw::Fault>(v.last_emcy_fault))}};
    }
  }
  j["drive_emcy"] = emcy;
  j["all_moves_reached"] = r->metrics.AllMovesReached();
  j["overruns"] = 0;
  j["tasks"] = json::object();
  j["master_state"] = erm_master::MasterStateName(master->state());
  j["run_start_s"] = r->run_start_s;
  j["robot_batches"] = t["batches"];
  const double sync_hz = 1e6 / s.system.master.sync_period_us;
  r->bus_load = sim::CanBusLoad(port.bits, end_us > count_from_us ? end_us - count_from_us : 0, 1000000u);
  j["can_bus_load"] = {{"measured", r->bus_load},
                       {"frames", port.frames},
                       {"computed_worst_case", ComputedWorstCaseLoad(sync_hz, s.system.master.telemetry_divider,
                                                                     1000.0 / s.system.master.node_heartbeat_ms)},
                       {"sync_hz", sync_hz}};
  j["sim_time_s"] = r->sim_time_s;
  j["wall_time_s"] = r->wall_time_s;
  if (status != 0) {
    *error = "the robot process exited with status " + std::to_string(status);
    return false;
  }
  return true;
}

}  // namespace erm_sim
