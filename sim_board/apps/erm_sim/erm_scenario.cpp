#include "sim_board/apps/erm_sim/erm_scenario.hpp"

#include <chrono>
#include <ctime>
#include <cmath>
#include <fstream>
#include <sstream>

#include "firmware/core/fault.hpp"
#include "sim_board/can/can_bits.hpp"
#include "sim_board/erm/erm_geometry.hpp"
#include "sim_board/hal_sim/host_cycle_counter.hpp"
#include "sim_board/scenario/scenario_reader.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <x86intrin.h>
#endif

namespace erm_sim {

using nlohmann::json;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

using scenario::Value;

sim::ErmVec3 Vec3(const Value& v, double lim) {
  double c[3];
  v.Numbers(3, -lim, lim, c);
  return {c[0], c[1], c[2]};
}

sim::ErmVec3 Vec3Or(const Value& o, const char* key, double lim, const sim::ErmVec3& def) {
  return o.Has(key) ? Vec3(o[key], lim) : def;
}

// [min, max] within [lo, hi]; the defaults when the key is absent.
void Range(const Value& o, const char* key, double lo, double hi, double def_lo, double def_hi, double* out_lo,
           double* out_hi) {
  *out_lo = def_lo;
  *out_hi = def_hi;
  if (!o.Has(key)) return;
  const Value v = o[key];
  double r[2];
  v.Numbers(2, lo, hi, r);
  if (r[0] > r[1]) v.Fail("must be [min, max] with min <= max");
  *out_lo = r[0];
  *out_hi = r[1];
}

// Deterministic across platforms (std distributions are not): splitmix64.
struct Rng {
  uint64_t s;
  uint64_t Next() {
    uint64_t z = (s += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  double Uniform(double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(Next() >> 11) * (1.0 / 9007199254740992.0);
  }
};

// The arm pose for the optic through f at (alpha, beta, rho), with margins inside the joint
// ranges so the moves of a scenario stay inside them.
bool PlacementOk(const sim::ErmPlantConfig& c, std::string* why) {
  const sim::ErmVec3 w = c.fulcrum_mm + sim::ErmOpticDirection(c.alpha0_rad, c.beta0_rad) * c.rho0_mm;
  sim::ErmArmPose q;
  if (sim::ErmArmIk(c.l2_mm, c.l3_mm, w, c.elbow_sign, &q) != sim::ErmIkStatus::kOk) {
    *why = "initial wrist centre out of the arm's reach";
    return false;
  }
  const double m = 10.0 * kDeg;
  if (q.d1_mm < c.d1_min_mm + 20.0 || q.d1_mm > c.d1_max_mm - 20.0) {
    *why = "initial d1 = " + std::to_string(q.d1_mm) + " mm too close to the stroke ends";
    return false;
  }
  if (std::fabs(q.theta2_rad) > c.theta2_abs_max_rad - m) {
    *why = "initial theta2 = " + std::to_string(q.theta2_rad / kDeg) + " deg too close to its range";
    return false;
  }
  const double a3 = std::fabs(q.theta3_rad);
  if (a3 < c.theta3_abs_min_rad + m || a3 > c.theta3_abs_max_rad - m) {
    *why = "initial theta3 = " + std::to_string(q.theta3_rad / kDeg) + " deg too close to its range";
    return false;
  }
  return true;
}

ScenarioCommand ParseCommand(const Value& c) {
  static const char* const kTypes[] = {"voice", "target", "joystick", "preset_save", "preset_recall",
                                       "stop", "reset", "enable", "disable", "estop"};
  const Value type = c["type"];
  const std::string t = type.String();
  bool known = false;
  for (const char* k : kTypes) known = known || t == k;
  if (!known) {
    type.Fail("unknown command type \"" + t +
              "\" (voice, target, joystick, preset_save, preset_recall, stop, reset, enable, disable, estop)");
  }
  ScenarioCommand cmd;
  cmd.time_s = c["time_s"].Number(0.0, 3600.0);
  if (t == "voice") {
    c.Keys({"time_s", "type", "word"});
    cmd.kind = CmdKind::kVoice;
    cmd.word = c["word"].String();
    cmd.voice = erm::ParseVoiceWord(cmd.word.c_str());
    if (cmd.voice == erm::VoiceWord::kUnknown) c["word"].Fail("unknown voice word \"" + cmd.word + "\"");
  } else if (t == "target") {
    c.Keys({"time_s", "type", "alpha_deg", "beta_deg", "rho_mm", "relative"});
    cmd.kind = CmdKind::kTarget;
    cmd.relative = c.Bool("relative", false);
    const double alim = cmd.relative ? 90.0 : 180.0;
    if (c.Has("alpha_deg")) { cmd.has_alpha = true; cmd.alpha_deg = c["alpha_deg"].Number(-alim, alim); }
    if (c.Has("beta_deg")) {
      cmd.has_beta = true;
      cmd.beta_deg = cmd.relative ? c["beta_deg"].Number(-90.0, 90.0) : c["beta_deg"].Number(-90.0, 0.0);
    }
    if (c.Has("rho_mm")) {
      cmd.has_rho = true;
      cmd.rho_mm = cmd.relative ? c["rho_mm"].Number(-300.0, 300.0) : c["rho_mm"].Number(0.0, 600.0);
    }
    if (!cmd.has_alpha && !cmd.has_beta && !cmd.has_rho) c.Fail("a target needs alpha_deg, beta_deg or rho_mm");
  } else if (t == "joystick") {
    c.Keys({"time_s", "type", "alpha", "beta", "rho", "duration_s"});
    cmd.kind = CmdKind::kJoystick;
    cmd.joy_alpha = c.Number("alpha", -1.0, 1.0, 0.0);
    cmd.joy_beta = c.Number("beta", -1.0, 1.0, 0.0);
    cmd.joy_rho = c.Number("rho", -1.0, 1.0, 0.0);
    cmd.duration_s = c["duration_s"].Number(0.0, 600.0);
  } else if (t == "preset_save" || t == "preset_recall") {
    c.Keys({"time_s", "type", "slot"});
    cmd.kind = t == "preset_save" ? CmdKind::kPresetSave : CmdKind::kPresetRecall;
    cmd.slot = static_cast<int>(c["slot"].Integer(0, erm::kPresetSlots - 1));
  } else if (t == "stop" || t == "reset" || t == "enable" || t == "disable") {
    c.Keys({"time_s", "type"});
    cmd.kind = t == "stop" ? CmdKind::kStop : t == "reset" ? CmdKind::kReset : t == "enable" ? CmdKind::kEnable : CmdKind::kDisable;
  } else {
    c.Keys({"time_s", "type", "pressed"});
    cmd.kind = CmdKind::kEstop;
    cmd.pressed = c["pressed"].Bool();
  }
  return cmd;
}

// The CPU's time-stamp counter where there is one: a read costs a few ns where
// clock_gettime costs ~25 (timing every node step with it took a fifth of the run).  Its rate is
// calibrated once against the steady clock, so CyclesPerSecond() converts to time.
class TscCycleCounter final : public hal::CycleCounter {
 public:
  TscCycleCounter() {
#if defined(__x86_64__) || defined(__i386__)
    const auto t0 = std::chrono::steady_clock::now();
    const uint64_t c0 = __rdtsc();
    while (std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(10)) {
    }
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    hz_ = static_cast<uint32_t>(std::fmin(4.0e9, static_cast<double>(__rdtsc() - c0) / s));
#endif
  }
  bool available() const { return hz_ != 0; }
  uint32_t Cycles() const override {
#if defined(__x86_64__) || defined(__i386__)
    return static_cast<uint32_t>(__rdtsc());
#else
    return 0;
#endif
  }
  uint32_t CyclesPerSecond() const override { return hz_; }

 private:
  uint32_t hz_ = 0;
};

}  // namespace

Scenario ParseScenario(const json& doc, const std::string& file) {
  const Value j(doc);
  j.Keys({"name", "description", "duration_s", "seed", "fulcrum_mm", "initial", "elbow", "rho_estimate_error_mm",
          "breathing", "bumps", "commands", "placement", "sync_hz", "telemetry_divider", "metrics", "log_period_ms", "acquisition"});
  Scenario s;
  s.file = file;
  if (j.Has("name")) s.name = j["name"].String();
  if (j.Has("description")) j["description"].String();
  s.duration_s = j["duration_s"].Number(0.01, 3600.0);
  s.seed = static_cast<uint64_t>(j.Integer("seed", 0, INT64_MAX, 1));
  sim::ErmPlantConfig& pc = s.system.plant;
  erm_master::ErmMasterConfig& mc = s.system.master;

  s.random_placement = j.Has("placement");
  if (!s.random_placement) {
    pc.fulcrum_mm = Vec3(j["fulcrum_mm"], 2000.0);
    const Value in = j["initial"];
    in.Keys({"alpha_deg", "beta_deg", "rho_mm"});
    pc.alpha0_rad = in["alpha_deg"].Number(-120.0, 120.0) * kDeg;
    pc.beta0_rad = in["beta_deg"].Number(-80.0, -1.0) * kDeg;
    pc.rho0_mm = in["rho_mm"].Number(50.0, 390.0);
  } else {
    const Value placement = j["placement"];
    if (j.Has("fulcrum_mm") || j.Has("initial")) placement.Fail("give either placement or fulcrum_mm/initial, not both");
    placement.Keys({"fulcrum_min_mm", "fulcrum_max_mm", "alpha_deg", "beta_deg", "rho_mm"});
    const sim::ErmVec3 fmin = Vec3Or(placement, "fulcrum_min_mm", 2000.0, {450.0, -250.0, 100.0});
    const sim::ErmVec3 fmax = Vec3Or(placement, "fulcrum_max_mm", 2000.0, {750.0, 250.0, 250.0});
    if (!(fmin.x <= fmax.x && fmin.y <= fmax.y && fmin.z <= fmax.z)) {
      throw scenario::Error("placement.fulcrum_max_mm", "below fulcrum_min_mm");
    }
    double alo, ahi, blo, bhi, rlo, rhi;
    Range(placement, "alpha_deg", -120.0, 120.0, -30.0, 30.0, &alo, &ahi);
    Range(placement, "beta_deg", -80.0, -1.0, -60.0, -35.0, &blo, &bhi);
    Range(placement, "rho_mm", 50.0, 390.0, 170.0, 230.0, &rlo, &rhi);
    Rng rng{s.seed};
    std::string why;
    bool ok = false;
    for (int k = 0; k < 1000 && !ok; ++k) {
      pc.fulcrum_mm = {rng.Uniform(fmin.x, fmax.x), rng.Uniform(fmin.y, fmax.y), rng.Uniform(fmin.z, fmax.z)};
      pc.alpha0_rad = rng.Uniform(alo, ahi) * kDeg;
      pc.beta0_rad = rng.Uniform(blo, bhi) * kDeg;
      pc.rho0_mm = rng.Uniform(rlo, rhi);
      ok = PlacementOk(pc, &why);
    }
    if (!ok) placement.Fail("no reachable placement in 1000 draws (" + why + ")");
  }
  if (j.Has("elbow")) {
    const Value e = j["elbow"];
    pc.elbow_sign = static_cast<int>(e.Integer(-1, 1));
    if (pc.elbow_sign == 0) e.Fail("must be 1 or -1");
  }
  if (!s.random_placement) {
    std::string why;
    if (!PlacementOk(pc, &why)) throw scenario::Error("fulcrum_mm", why);
  }
  s.rho_estimate_error_mm = j.Number("rho_estimate_error_mm", -100.0, 100.0, 0.0);
  mc.controller.rho_initial_mm = static_cast<float>(pc.rho0_mm + s.rho_estimate_error_mm);
  mc.controller.acquire_at_start = j.Bool("acquisition", true);

  if (j.Has("breathing")) {
    const Value b = j["breathing"];
    b.Keys({"amplitude_mm", "period_s", "direction", "phase_deg"});
    pc.breathing.amplitude_mm = b["amplitude_mm"].Number(0.0, 30.0);
    pc.breathing.period_s = b["period_s"].Number(0.5, 60.0);
    pc.breathing.direction = Vec3Or(b, "direction", 1e6, {0.0, 0.0, 1.0});
    if (sim::ErmNorm(pc.breathing.direction) < 1e-9) b["direction"].Fail("must not be zero");
    pc.breathing.phase_rad = b.Number("phase_deg", -360.0, 360.0, 0.0) * kDeg;
  }
  if (j.Has("bumps")) {
    const Value bs = j["bumps"];
    const size_t n = bs.Size(0, sim::kErmMaxBumps);
    for (size_t i = 0; i < n; ++i) {
      const Value b = bs[i];
      b.Keys({"time_s", "displacement_mm", "rise_time_s"});
      sim::ErmBump& bump = pc.bumps[i];
      bump.time_s = b["time_s"].Number(0.0, 3600.0);
      bump.displacement_mm = Vec3(b["displacement_mm"], 50.0);
      bump.rise_time_s = b.Number("rise_time_s", 0.0, 10.0, 0.0);
    }
    pc.bump_count = n;
  }
  const double sync_hz = j.Number("sync_hz", 100.0, 2000.0, 500.0);
  mc.sync_period_us = static_cast<uint32_t>(std::lround(1e6 / sync_hz));
  if (mc.sync_period_us % sim::kErmSystemTickUs != 0) {
    throw scenario::Error("sync_hz", "the SYNC period must be a multiple of 100 us");
  }
  mc.telemetry_divider = static_cast<uint8_t>(j.Integer("telemetry_divider", 1, 240, 10));
  if (j.Has("metrics")) {
    const Value m = j["metrics"];
    m.Keys({"hold_after_s", "settle_band_deg"});
    s.hold_after_s = m.Number("hold_after_s", 0.0, 3600.0, -1.0);
    s.settle_band_deg = m.Number("settle_band_deg", 0.001, 10.0, 0.1);
  }
  s.log_period_us = static_cast<uint32_t>(std::lround(j.Number("log_period_ms", 0.1, 1000.0, 1.0) * 1000.0));
  s.log_period_us = (s.log_period_us / sim::kErmSystemTickUs) * sim::kErmSystemTickUs;
  if (s.log_period_us == 0) s.log_period_us = sim::kErmSystemTickUs;

  const Value cmds = j["commands"];
  const size_t n = cmds.Size(0, 100000);
  double last_t = 0.0;
  for (size_t i = 0; i < n; ++i) {
    const Value ci = cmds[i];
    ScenarioCommand c = ParseCommand(ci);
    if (c.time_s < last_t) ci["time_s"].Fail("commands must be in time order");
    if (c.time_s > s.duration_s) ci["time_s"].Fail("after the end of the scenario (duration_s)");
    last_t = c.time_s;
    s.commands.push_back(c);
  }
  return s;
}

Scenario LoadScenarioFile(const std::string& path, int64_t seed_override) {
  json j = scenario::ReadFile(path);
  if (seed_override >= 0 && j.is_object()) j["seed"] = seed_override;
  return ParseScenario(j, path);
}

float ComputedWorstCaseLoad(double sync_hz, int telemetry_divider, double heartbeat_hz) {
  // Per SYNC period: SYNC (0 bytes), 3 drive RPDO1 (6 bytes: controlword + target), 3 drive
  // TPDO1 (6 bytes: statusword + position), the wrist TPDO1 (8 bytes).
  const uint8_t cyclic[] = {0, 6, 6, 6, 6, 6, 6, 8};
  double bits = 0.0;
  for (uint8_t d : cyclic) bits += sim::CanFrameBitsWorstCase(d) * sync_hz;
  // Telemetry: two 8-byte PDOs every telemetry_divider-th period.
  bits += 2.0 * sim::CanFrameBitsWorstCase(8) * sync_hz / telemetry_divider;
  // Heartbeats (1 byte) of the five nodes.
  bits += 5.0 * sim::CanFrameBitsWorstCase(1) * heartbeat_hz;
  return static_cast<float>(bits / 1e6);
}

namespace {

erm_master::HostCommand ToHost(const ScenarioCommand& c, uint8_t seq, const sim::ErmSystem& sys) {
  using erm_master::HostCommand;
  using erm_master::HostCommandType;
  switch (c.kind) {
    case CmdKind::kVoice: return HostCommand::Voice(seq, c.voice);
    case CmdKind::kTarget: {
      // Absent coordinates keep the present ones: the angles' present targets (what the HMI
      // shows; read from the controller, a harness shortcut) and the depth the telemetry
      // reports.  rho numbers are about the planning fulcrum, which the command re-plans to
      // the latest estimate: the controller's old rho target may be about an older one.
      const erm::ErmControllerState& st = sys.master().controller().state();
      double a = st.axis[erm::kAlpha].target / kDeg, b = st.axis[erm::kBeta].target / kDeg;
      double r = sys.host().have_pose ? erm_master::CmmToMm(sys.host().pose.rho_estimate_cmm)
                                      : static_cast<double>(st.fulcrum.rho_mm);
      if (c.relative) {
        a += c.alpha_deg;
        b += c.beta_deg;
        r += c.rho_mm;
      } else {
        if (c.has_alpha) a = c.alpha_deg;
        if (c.has_beta) b = c.beta_deg;
        if (c.has_rho) r = c.rho_mm;
      }
      return HostCommand::Target(seq, static_cast<float>(a), static_cast<float>(b), static_cast<float>(r));
    }
    case CmdKind::kPresetSave: return HostCommand::PresetSave(seq, static_cast<uint8_t>(c.slot));
    case CmdKind::kPresetRecall: return HostCommand::PresetRecall(seq, static_cast<uint8_t>(c.slot));
    case CmdKind::kStop: return HostCommand::Simple(seq, HostCommandType::kStop);
    case CmdKind::kReset: return HostCommand::Simple(seq, HostCommandType::kFaultReset);
    case CmdKind::kEnable: return HostCommand::Simple(seq, HostCommandType::kEnable);
    case CmdKind::kDisable: return HostCommand::Simple(seq, HostCommandType::kDisable);
    default: return HostCommand::Simple(seq, HostCommandType::kStop);
  }
}

bool IsMotion(CmdKind k) {
  return k == CmdKind::kVoice || k == CmdKind::kTarget || k == CmdKind::kJoystick || k == CmdKind::kPresetRecall;
}

json Spherical(double a_rad, double b_rad, double rho) {
  return json{{"alpha_deg", a_rad / kDeg}, {"beta_deg", b_rad / kDeg}, {"rho_mm", rho}};
}

void FaultList(const fw::FaultLatch& l, const std::string& prefix, json* out) {
  for (int n = 1; n <= fw::kMaxFaultNumber; ++n) {
    const fw::Fault f = static_cast<fw::Fault>(n);
    if (l.Active(f)) out->push_back(prefix + fw::FaultName(f));
  }
}

const char* kCsvHeader =
    "t_s,alpha_desired_deg,alpha_required_deg,alpha_measured_deg,alpha_true_deg,"
    "beta_desired_deg,beta_required_deg,beta_measured_deg,beta_true_deg,"
    "rho_desired_mm,rho_required_mm,rho_measured_mm,rho_true_mm,rho_estimate_mm,"
    "d1_setpoint_mm,theta2_setpoint_deg,theta3_setpoint_deg,d1_mm,theta2_deg,theta3_deg,"
    "duty_d1,duty_theta2,duty_theta3,controller_mode,master_state,target_alpha_deg,target_beta_deg,target_rho_mm\n";

}  // namespace

RunResult RunScenario(const Scenario& s, const RunOptions& o) {
  RunResult r;
  r.metrics = sim::ErmMetrics(s.settle_band_deg, s.hold_after_s);
  sim::HostCycleCounter host_clock;
  TscCycleCounter tsc;
  const hal::CycleCounter* cycles = nullptr;
  if (o.time_tasks) cycles = tsc.available() ? static_cast<const hal::CycleCounter*>(&tsc) : &host_clock;
  auto sys = std::make_unique<sim::ErmSystem>(s.system, cycles);
  const auto wall0 = std::chrono::steady_clock::now();
  const std::clock_t cpu0 = std::clock();
  const uint64_t end_us = static_cast<uint64_t>(std::llround(s.duration_s * 1e6));
  const uint64_t joy_repeat_us = static_cast<uint64_t>(std::llround(s.joystick_repeat_s * 1e6));
  size_t next = 0;
  bool joy_active = false;
  ScenarioCommand joy;
  uint64_t joy_end_us = 0, joy_next_us = 0;
  bool running = false;
  uint64_t bus_bits0 = 0, bus_t0 = 0;
  if (o.csv != nullptr) *o.csv << kCsvHeader;
  char line[640];

  while (sys->now_us() < end_us) {
    const uint64_t now = sys->now_us();
    const double t = static_cast<double>(now) * 1e-6;
    while (next < s.commands.size() && static_cast<uint64_t>(std::llround(s.commands[next].time_s * 1e6)) <= now) {
      const ScenarioCommand& c = s.commands[next++];
      if (IsMotion(c.kind)) r.metrics.OnMotionCommand(t);
      if (c.kind == CmdKind::kEstop) {
        sys->estop().Drive(c.pressed);
      } else if (c.kind == CmdKind::kJoystick) {
        joy = c;
        joy_active = true;
        joy_end_us = now + static_cast<uint64_t>(std::llround(c.duration_s * 1e6));
        joy_next_us = now;
      } else {
        if (c.kind == CmdKind::kStop) joy_active = false;
        sys->SendHost(ToHost(c, sys->NextSeq(), *sys));
      }
    }
    if (joy_active && now >= joy_next_us) {
      const bool held = now < joy_end_us;
      const uint8_t seq = sys->NextSeq();
      sys->SendHost(held ? erm_master::HostCommand::JoystickUnit(seq, static_cast<float>(joy.joy_alpha),
                                                                 static_cast<float>(joy.joy_beta),
                                                                 static_cast<float>(joy.joy_rho), true)
                         : erm_master::HostCommand::JoystickStop(seq));
      joy_next_us = now + joy_repeat_us;
      if (!held) joy_active = false;
    }
    sys->Step();

    const bool run_now = sys->master().state() == erm_master::MasterState::kRun;
    if (run_now && !running && r.run_start_s < 0.0) {
      r.run_start_s = sys->time_s();
      bus_bits0 = sys->bus().stats().bits;
      bus_t0 = sys->now_us();
    }
    running = running || run_now;
    if (running && sys->now_us() % s.log_period_us == 0) {
      r.metrics.Add(sys->MetricsSample());
      if (o.csv != nullptr) {
        const erm::ErmControllerState& st = sys->master().controller().state();
        const sim::ErmSpherical tr = sys->plant().TrueSpherical();
        const erm::ErmOutputs& out = sys->master().last_outputs();
        const double R = 1.0 / kDeg;
        std::snprintf(line, sizeof line,
                      "%.4f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.5f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.5f,%.5f,%.4f,%.5f,"
                      "%.5f,%.4f,%.4f,%.4f,%d,%d,%.5f,%.5f,%.4f\n",
                      sys->time_s(), st.axis[erm::kAlpha].desired * R, st.axis[erm::kAlpha].planned * R,
                      st.alpha_measured * R, tr.alpha_rad * R, st.axis[erm::kBeta].desired * R,
                      st.axis[erm::kBeta].planned * R, st.beta_measured * R, tr.beta_rad * R,
                      static_cast<double>(st.axis[erm::kRho].desired), static_cast<double>(st.axis[erm::kRho].planned),
                      static_cast<double>(st.axis[erm::kRho].measured), tr.rho_mm, static_cast<double>(st.fulcrum.rho_mm),
                      static_cast<double>(out.position.d1_mm), out.position.theta2_rad * R,
                      out.position.theta3_rad * R, sys->plant().JointPosition(sim::ErmJoint::kD1),
                      sys->plant().JointPosition(sim::ErmJoint::kTheta2) * R,
                      sys->plant().JointPosition(sim::ErmJoint::kTheta3) * R,
                      static_cast<double>(sys->Duty(sim::ErmJoint::kD1)),
                      static_cast<double>(sys->Duty(sim::ErmJoint::kTheta2)),
                      static_cast<double>(sys->Duty(sim::ErmJoint::kTheta3)), static_cast<int>(st.mode),
                      static_cast<int>(sys->master().state()), st.axis[erm::kAlpha].target * R,
                      st.axis[erm::kBeta].target * R, static_cast<double>(st.axis[erm::kRho].target));
        *o.csv << line;
      }
    }
  }
  r.metrics.Finish();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  r.sim_time_s = sys->time_s();
  r.cpu_time_s = static_cast<double>(std::clock() - cpu0) / CLOCKS_PER_SEC;
  if (r.run_start_s >= 0.0) {
    r.bus_load = sim::CanBusLoad(sys->bus().stats().bits - bus_bits0, sys->now_us() - bus_t0, 1000000u);
  }

  const erm::ErmControllerState& st = sys->master().controller().state();
  const sim::ErmSpherical tr = sys->plant().TrueSpherical();
  const sim::ErmMoveResult last = r.metrics.LastMove();
  json& j = r.summary;
  j["scenario"] = s.name;
  j["final"] = Spherical(tr.alpha_rad, tr.beta_rad, tr.rho_mm);
  j["target"] = Spherical(st.axis[erm::kAlpha].target, st.axis[erm::kBeta].target, st.axis[erm::kRho].target);
  j["settle_time_s"] = last.reached ? json(last.settle_time_s) : json(nullptr);
  j["max_alpha_dev_deg"] = r.metrics.max_alpha_dev_deg();
  j["max_beta_dev_deg"] = r.metrics.max_beta_dev_deg();
  j["rms_alpha_dev_deg"] = r.metrics.rms_alpha_dev_deg();
  j["rms_beta_dev_deg"] = r.metrics.rms_beta_dev_deg();
  j["hold_samples"] = r.metrics.hold_samples();
  j["max_insertion_error_mm"] = r.metrics.max_insertion_error_mm();
  j["max_unasked_insertion_mm"] = r.metrics.max_unasked_insertion_mm();
  j["deepest_tip_mm"] = r.metrics.deepest_tip_mm();
  j["deepest_tip_margin_mm"] = r.metrics.deepest_tip_margin_mm();
  j["worst_rho_error_after_move_mm"] = r.metrics.worst_rho_error_after_move_mm();
  j["rms_rho_error_breathing_mm"] = r.metrics.rms_rho_error_breathing_mm();
  j["breathing_hold_samples"] = r.metrics.breathing_hold_samples();
  j["fulcrum_estimate"] = {{"rho_mm", st.fulcrum.rho_mm},
                           {"sigma_along_mm", st.fulcrum.sigma_along_mm},
                           {"depth_margin_mm", erm::FulcrumDepthMargin(sys->master().controller().config().fulcrum, st.fulcrum)},
                           {"excursion_mm", st.fulcrum.excursion_mm},
                           {"updates", st.fulcrum.updates},
                           {"jumps", st.fulcrum.jumps},
                           {"clamps", st.fulcrum.clamps}};
  j["corrections_rate_limited"] = st.rate_limited;
  j["peak_speed_fraction"] = sys->plant().PeakSpeedFraction();
  j["saturated"] = sys->plant().Saturated();
  j["rho_estimate_mm"] = st.fulcrum.rho_mm;
  j["rho_true_mm"] = tr.rho_mm;
  json faults = json::array();
  FaultList(sys->master().faults(), "", &faults);
  for (int i = 0; i < 3; ++i) FaultList(sys->drive(i).faults(), "drive" + std::to_string(sim::kErmDriveIds[i]) + ":", &faults);
  j["faults"] = faults;
  uint32_t overruns = 0;
  json tasks = json::object();
  for (int k = 0; k < sim::kErmTaskCount; ++k) {
    const sim::ErmTaskStats& ts = sys->task(static_cast<sim::ErmTask>(k));
    overruns += ts.overruns;
    tasks[sim::ErmTaskName(static_cast<sim::ErmTask>(k))] = {
        {"max_cycles", ts.max_cycles},
        {"mean_cycles", ts.runs == 0 ? 0.0 : static_cast<double>(ts.total_cycles) / ts.runs},
        {"overruns", ts.overruns}};
  }
  j["overruns"] = overruns;
  j["tasks"] = tasks;
  j["task_cycle_unit"] = cycles == &tsc ? "host_tsc" : "host_ns";
  j["task_cycles_per_s"] = cycles != nullptr ? cycles->CyclesPerSecond() : 0u;
  json moves = json::array();
  for (int i = 0; i < r.metrics.move_count(); ++i) {
    const sim::ErmMoveResult& m = r.metrics.move(i);
    moves.push_back({{"command_s", m.command_s},
                     {"reached", m.reached},
                     {"settle_time_s", m.reached ? json(m.settle_time_s) : json(nullptr)},
                     {"kind", m.beta_move ? "beta" : m.alpha_move ? "alpha" : "other"},
                     {"max_alpha_dev_deg", m.max_alpha_dev_deg},
                     {"max_beta_dev_deg", m.max_beta_dev_deg},
                     {"tau_s", m.tau_s},
                     {"refused", m.refused},
                     {"rho_error_end_mm", m.rho_error_end_mm < 0.0 ? json(nullptr) : json(m.rho_error_end_mm)}});
  }
  j["moves"] = moves;
  j["all_moves_reached"] = r.metrics.AllMovesReached();
  const erm_master::MasterCounters& mcn = sys->master().counters();
  j["host"] = {{"commands_sent", sys->host().commands_sent},
               {"accepted", mcn.host_accepted},
               {"rejected", mcn.host_rejected},
               {"last_rejection", fw::FaultName(sys->master().last_rejection())},
               {"telemetry_frames", sys->host().pose_frames + sys->host().status_frames}};
  j["master_state"] = erm_master::MasterStateName(sys->master().state());
  j["run_start_s"] = r.run_start_s;
  j["placement"] = {{"fulcrum_mm", {s.system.plant.fulcrum_mm.x, s.system.plant.fulcrum_mm.y, s.system.plant.fulcrum_mm.z}},
                    {"initial", Spherical(s.system.plant.alpha0_rad, s.system.plant.beta0_rad, s.system.plant.rho0_mm)},
                    {"seed", s.seed}};
  const double sync_hz = 1e6 / s.system.master.sync_period_us;
  j["can_bus_load"] = {{"measured", r.bus_load},
                       {"computed_worst_case",
                        ComputedWorstCaseLoad(sync_hz, s.system.master.telemetry_divider,
                                              1000.0 / s.system.master.node_heartbeat_ms)},
                       {"sync_hz", sync_hz}};
  j["sim_time_s"] = r.sim_time_s;
  j["wall_time_s"] = r.wall_time_s;
  j["cpu_time_s"] = r.cpu_time_s;  // this process's CPU time: the speed on a machine shared with others
  r.commands_refused = mcn.host_rejected;
  return r;
}

}  // namespace erm_sim
