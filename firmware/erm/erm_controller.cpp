#include "firmware/erm/erm_controller.hpp"

#include <cmath>

namespace erm {

namespace {

bool Finite(float v) { return std::isfinite(v); }

float Clamp(float v, float lo, float hi) { return v < lo ? lo : (v > hi ? hi : v); }

// Normalised trapezoidal velocity profile: s(0) = 0, s(duration) = 1, accelerating for
// `accel` s, braking for `accel` s.
float Trapezoid(float t, float duration, float accel) {
  if (t <= 0.0F) return 0.0F;
  if (t >= duration) return 1.0F;
  const float v = 1.0F / (duration - accel);  // peak normalised rate
  if (t < accel) return 0.5F * v * t * t / accel;
  if (t <= duration - accel) return v * (t - 0.5F * accel);
  const float r = duration - t;
  return 1.0F - 0.5F * v * r * r / accel;
}

}  // namespace

bool ErmController::Init() {
  const ErmControllerConfig& c = config_;
  const ErmRobot& r = c.robot;
  bool ok = r.l2_mm > 0.0F && r.l3_mm > 0.0F && r.gear_ratio > 0.0F && r.lead_mm_per_rev > 0.0F &&
            r.motor_max_speed_rad_s > 0.0F && r.d1_max_mm > r.d1_min_mm &&
            r.theta2_max_rad > r.theta2_min_rad && r.theta3_abs_min_rad > 0.0F &&
            r.theta3_abs_max_rad > r.theta3_abs_min_rad && r.theta3_abs_max_rad < kPi &&
            r.optic_length_mm > 0.0F && r.max_insertion_mm > 0.0F;
  const ErmTaskLimits& l = c.limits;
  ok = ok && l.alpha_max_rad > l.alpha_min_rad && l.beta_max_rad > l.beta_min_rad &&
       l.beta_max_rad < 0.0F && l.beta_min_rad > -0.5F * kPi && l.rho_max_mm > l.rho_min_mm &&
       l.rho_min_mm > 0.0F;
  // T <= tau / 10 (section 3) for every tau the controller can choose (>= the floor), with at
  // least one Step per PI period.
  ok = ok && c.tau_floor_s > 0.0F && c.pi_period_fraction > 0.0F && c.pi_period_fraction <= 0.1F &&
       c.control_period_s > 0.0F && c.control_period_s <= c.pi_period_fraction * c.tau_floor_s;
  ok = ok && c.profile_duration_tau >= 1.0F && c.profile_accel_fraction > 0.0F &&
       c.profile_accel_fraction <= 0.5F && c.voice_step_mm > 0.0F && c.min_tip_lever_mm > 0.0F &&
       c.joystick_tip_speed_mm_s > 0.0F && c.joystick_timeout_s > 0.0F &&
       c.joystick_wrist_speed_fraction > 0.0F && c.joystick_wrist_speed_fraction <= 1.0F &&
       c.psi_grid_theta2 >= 2 && c.psi_grid_theta3 >= 2;
  const FulcrumConfig& f = c.fulcrum;
  ok = ok && c.rho_initial_mm >= f.rho_min_mm && c.rho_initial_mm <= f.rho_max_mm && f.rho_min_mm > 0.0F &&
       f.sigma0_along_mm > 0.0F && f.drift_mm2_per_s >= 0.0F && f.window_turn_rad > 0.0F && f.window_max_s > 0.0F &&
       f.angle_noise_rad >= 0.0F && f.position_noise_mm > 0.0F && f.motion_time_constant_s > 0.0F &&
       f.jump_floor_mm >= 0.0F && f.gate_sigma > 0.0F && f.sigma_along_max_mm >= f.sigma0_along_mm &&
       f.excursion_time_constant_s > 0.0F && f.margin_sigmas >= 0.0F && f.lockin_window_taper >= 0.0F &&
       f.lockin_window_taper <= 0.5F && f.jump_holdoff_s >= 0.0F && f.motion_observed_min_s >= 0.0F &&
       f.unobserved_excursion_mm >= 0.0F && c.correction_reversal_step_fraction > 0.0F &&
       c.correction_speed_fraction > 0.0F &&
       c.correction_speed_fraction <= 1.0F && c.correction_speed_step_fraction > 0.0F && c.reach_edge_rad >= 0.0F && c.reach_edge_mm >= 0.0F &&
       c.reach_edge_rad < 0.25F * (r.theta2_max_rad - r.theta2_min_rad) && c.max_tracking_error_rad > 0.0F && c.max_following_error_mm > 0.0F &&
       c.acquire_turn_rad > 0.0F && c.acquire_period_s > 0.0F && c.acquire_cycles >= 1 && c.acquire_taper_fraction > 0.0F && c.acquire_taper_fraction <= 0.5F &&
       c.acquire_speed_fraction > 0.0F && c.acquire_sigma_floor_mm > 0.0F && c.acquire_after_knock_s >= 0.0F &&
       c.acquire_knock_sigma_mm > c.acquire_sigma_floor_mm && c.acquire_knock_sigma_mm <= c.acquire_sigma_mm &&
       // a move's trapezoid (peak v_max / (duration_tau (1 - accel))) and the wiggle within v_max
       c.profile_duration_tau * (1.0F - c.profile_accel_fraction) > 1.0F &&
       c.acquire_speed_fraction <= 1.0F - 1.0F / (c.profile_duration_tau * (1.0F - c.profile_accel_fraction));
  config_ok_ = ok;
  state_ = ErmControllerState{};
  if (!ok) {
    Latch(fw::Fault::kConfigInvalid);
    return false;
  }
  workspace_ = ComputeWorkspacePsi<float>(r, c.psi_grid_theta2, c.psi_grid_theta3);
  moving_robot_ = r;
  moving_robot_.d1_min_mm += c.reach_edge_mm;
  moving_robot_.d1_max_mm -= c.reach_edge_mm;
  moving_robot_.theta2_min_rad += c.reach_edge_rad;
  moving_robot_.theta2_max_rad -= c.reach_edge_rad;
  moving_robot_.theta3_abs_min_rad += c.reach_edge_rad;
  moving_robot_.theta3_abs_max_rad -= c.reach_edge_rad;
  return true;
}

void ErmController::Latch(fw::Fault f) {
  if (faults_ != nullptr) faults_->Raise(f);
  if (state_.mode != ErmMode::kUninitialised) state_.mode = ErmMode::kFaulted;
}

void ErmController::Reject(Refusal reason) {
  ErmRejections& r = state_.rejections;
  const auto n = static_cast<uint8_t>(reason);
  if (n < kRefusalCount) ++r.by_reason[n];
  ++r.total;
  r.last = reason;
  state_.last_command_result = reason;
}

void ErmController::ResetFaults() {
  if (faults_ != nullptr) faults_->Reset();
  RestartFromMeasurement();
}

void ErmController::RestartFromMeasurement() {
  // Keep counters, presets and the estimate; restart the loops from the next measurement.
  const ErmRejections rej = state_.rejections;
  ErmPreset presets[kPresetSlots];
  for (int i = 0; i < kPresetSlots; ++i) presets[i] = state_.presets[i];
  const FulcrumState fulcrum = state_.fulcrum;
  const uint32_t steps = state_.steps;
  const bool had_plan = state_.mode != ErmMode::kUninitialised;
  const Vec3<float> old_fulcrum = state_.fulcrum_plan;
  state_ = ErmControllerState{};
  state_.relabel_presets = had_plan;
  state_.fulcrum_plan = old_fulcrum;  // InitialiseFrom relabels the presets' rho against it
  state_.rejections = rej;
  for (int i = 0; i < kPresetSlots; ++i) state_.presets[i] = presets[i];
  state_.steps = steps;
  // The fulcrum estimate is knowledge of the patient, not of the fault: carried into
  // InitialiseFrom when it is sound.
  if (fulcrum.have_prev && Finite(fulcrum.rho_mm) && Finite(fulcrum.f.x) && Finite(fulcrum.f.y) &&
      Finite(fulcrum.f.z) && Finite(fulcrum.sigma_along_mm)) {
    state_.fulcrum = fulcrum;
  }
}

void ErmController::SetTau(float tau, float dt, bool new_move) {
  ErmControllerState& s = state_;
  s.tau_s = tau;
  s.dt_s = dt;
  float n = std::floor(config_.pi_period_fraction * tau / dt + 1e-4F);
  if (n < 1.0F) n = 1.0F;
  if (n > 60000.0F) n = 60000.0F;
  s.pi_ticks = static_cast<uint16_t>(n);
  s.pi_period_s = n * dt;  // T <= tau / 10 by construction
  s.a_pi = std::exp(-s.pi_period_s / tau);
  s.a_tick = std::exp(-dt / tau);
  // A new move takes its first PI sample on the next Step, not this one (see Replan); the
  // move itself starts in the command's Step.
  if (new_move) {
    s.move_tau_s = tau;
    s.ticks_to_pi = 1;
  } else if (s.ticks_to_pi > s.pi_ticks) {
    s.ticks_to_pi = 0;
  }
}

float ErmController::RhoMeasured(const Vec3<float>& w) const { return Norm(Sub(w, state_.fulcrum_plan)); }

float ErmController::TipLeverMm() const {
  // Distance of the optic tip beyond the fulcrum, from the estimate.
  const float d = config_.robot.optic_length_mm - state_.axis[kRho].measured;
  return d > config_.min_tip_lever_mm ? d : config_.min_tip_lever_mm;
}

void ErmController::InitialiseFrom(const ErmInputs& in) {
  ErmControllerState& s = state_;
  s.elbow_sign = in.joints.theta3_rad < 0.0F ? -1.0F : 1.0F;
  const Vec3<float> w = WristCentre(config_.robot, in.joints);
  const float alpha = AlphaFromEncoders(in.joints.theta2_rad, in.joints.theta3_rad, in.theta4_rad);
  const float beta = BetaFromEncoders(in.theta5_rad);
  const Vec3<float> n = OpticDirection(alpha, beta);
  if (!s.fulcrum.have_prev) {
    FulcrumReset(config_.fulcrum, &s.fulcrum, w, n, config_.rho_initial_mm);
  } else {  // carried over a fault reset: onto the present line
    const FulcrumConfig& fc = config_.fulcrum;
    s.fulcrum.rho_mm = Clamp(Dot(Sub(w, s.fulcrum.f), n), fc.rho_min_mm, fc.rho_max_mm);
    s.fulcrum.f = s.fulcrum.f_hold_mean = FulcrumNow(s.fulcrum, w, n);
    s.fulcrum.w_prev = w;
    s.fulcrum.n_prev = n;
    s.fulcrum.have_ref = false;  // a fresh window
  }
  const float rho0 = s.fulcrum.rho_mm;
  if (s.relabel_presets) {  // after a fault reset: keep the presets' physical depth
    const float relabel = rho0 - RhoMeasured(w);
    for (ErmPreset& pr : s.presets) {
      if (pr.valid) pr.rho_mm += relabel;
    }
    s.relabel_presets = false;
  }
  s.fulcrum_plan = FulcrumFromRho(w, n, rho0);
  s.rho_plan_mm = rho0;
  const float value[kAxes] = {alpha, beta, rho0};
  const float k_arc[kAxes] = {rho0 * std::fabs(std::sin(beta)), rho0, 1.0F};
  for (int i = 0; i < kAxes; ++i) {
    AxisState& a = s.axis[i];
    a = AxisState{};
    a.target = a.desired = a.profile_start = a.measured = a.feedback = value[i];
    a.origin = a.planned = value[i];
    a.k_arc = k_arc[i] > 1e-3F ? k_arc[i] : 1e-3F;
    a.pi.integral = a.pi.output = value[i];  // bumpless: u = planned, nothing requested
  }
  s.wrist_planned = w;
  s.setpoint = in.joints;
  s.setpoint_rate = ArmJoints<float>{};
  s.mode = ErmMode::kHold;
  SetTau(config_.tau_floor_s, config_.control_period_s, true);
  s.hold_time_s = 0.0F;
}

// The wiggle's alpha amplitude: acquire_turn_rad of optic turn (alpha turns the optic by
// |sin beta| of itself), at most 2 deg of alpha, and a peak wrist speed A |sin b| rho_hi 2 pi / P
// within acquire_speed_fraction v_max, rho_hi the deepest plausible depth.  0: no wiggle (the
// optic is near vertical, where alpha turns nothing).
float ErmController::AcquireAmplitudeRad() const {
  const ErmControllerState& s = state_;
  const ErmControllerConfig& c = config_;
  const float sb = std::fabs(std::sin(s.axis[kBeta].desired));
  if (sb < 0.05F) return 0.0F;
  float amp = c.acquire_turn_rad / sb;
  if (amp > 2.0F * kDegToRad) amp = 2.0F * kDegToRad;
  const float rho_hi = s.fulcrum.rho_mm + 2.0F * s.fulcrum.sigma_along_mm;
  const float speed = amp * sb * rho_hi * 2.0F * kPi / c.acquire_period_s;
  const float cap = c.acquire_speed_fraction * workspace_.v_max_mm_s;
  if (speed > cap) amp *= cap / speed;
  return amp;
}

// The acquisition wiggle: alpha offset A sin(2 pi t / P) sin^2(pi t / D), D = cycles P.
void ErmController::StartAcquisition(const Vec3<float>& w, const Vec3<float>& n) {
  ErmControllerState& s = state_;
  const float amp = AcquireAmplitudeRad();
  if (!(amp > 0.0F)) return;
  s.acquire_amp_rad = amp;
  s.acquire_offset_rad = 0.0F;
  s.acquire_time_s = 0.0F;
  if (s.mode == ErmMode::kHold) s.mode = ErmMode::kAcquire;
  ++s.acquisitions;
  s.knock_pending = false;
  FulcrumLockInBegin(config_.fulcrum, &s.lockin, w, n);
}

void ErmController::EndAcquisition(bool completed) {
  ErmControllerState& s = state_;
  s.acquired = completed && FulcrumLockInEnd(config_.fulcrum, &s.lockin, &s.fulcrum, config_.acquire_sigma_floor_mm);
  s.lockin.active = false;
  s.acquire_offset_rad = 0.0F;
  s.acquire_envelope_rad = 0.0F;
  if (s.mode == ErmMode::kAcquire) s.mode = ErmMode::kHold;
}

// Re-plan about the latest fulcrum estimate without moving the setpoints (see header).
void ErmController::Replan(const ErmInputs& in) {
  ErmControllerState& s = state_;
  // A re-planning command's Step (re-plan, target and reachability checks) is the costliest,
  // so it never also runs the PI update (RLS, three PIs): a sample due in this Step moves to
  // the next.  This bounds the worst period (<= 6,000 instructions on the M4F, tools/bench); a
  // caller that hands commands only when ReadyForCommand() keeps the PI loop on its schedule.
  if (s.ticks_to_pi == 0) s.ticks_to_pi = 1;
  ReplanAbout(WristCentre(config_.robot, in.joints), OpticDirection(s.alpha_measured, s.beta_measured));
  ++s.replans;
}

// Re-expresses the plan about F' = W - rho_hat n (the latest estimate on the present line).
void ErmController::ReplanAbout(const Vec3<float>& w, const Vec3<float>& n) {
  ErmControllerState& s = state_;
  const float rho_hat = s.fulcrum.rho_mm;
  const float rho_meas_old = RhoMeasured(w);
  const Vec3<float> f = FulcrumFromRho(w, n, rho_hat);
  const Spherical<float> p = SphericalFromVector(Sub(s.wrist_planned, f));
  const float planned_new[kAxes] = {p.alpha_rad, p.beta_rad, p.rho_mm};
  const float k_arc[kAxes] = {p.rho_mm * std::fabs(std::sin(p.beta_rad)), p.rho_mm, 1.0F};
  for (int i = 0; i < kAxes; ++i) {
    AxisState& a = s.axis[i];
    const float shift = planned_new[i] - a.planned;
    a.pi.integral += shift;
    a.pi.output += shift;
    // The planner's lead (L_r - L, its speed times tau) carries over as an angle: the same
    // as the PI's output minus the plan when nothing limited the request, and what the
    // limits left of it when they did, so a re-plan never steps the drives' speed.
    const float lead = (a.arc_requested_mm - a.arc_mm) / a.k_arc;
    a.origin = a.planned = planned_new[i];
    a.k_arc = k_arc[i] > 1e-3F ? k_arc[i] : 1e-3F;
    a.arc_mm = 0.0F;
    a.arc_requested_mm = a.k_arc * lead;
  }
  // rho numbers are relative to the planning fulcrum: relabel so the physical depth holds.
  const float relabel = rho_hat - rho_meas_old;
  AxisState& r = s.axis[kRho];
  r.measured += relabel;
  r.desired += relabel;
  r.target += relabel;
  r.profile_start += relabel;
  for (ErmPreset& pr : s.presets) {
    if (pr.valid) pr.rho_mm += relabel;
  }
  s.rho_relabel_total_mm += relabel;
  s.fulcrum_plan = f;
  s.rho_plan_mm = p.rho_mm;
}

Refusal ErmController::CheckTarget(float alpha, float beta, float rho) const {
  if (!(Finite(alpha) && Finite(beta) && Finite(rho))) return Refusal::kNotFinite;
  const ErmRobot& r = moving_robot_;  // a target inside the moves' edge
  const ErmControllerState& s = state_;
  // Depth on the truth: the tip may be as deep as the estimate's depth plus its margin.  A
  // target no deeper than the present one (within the wire's rounding and the telemetry's
  // age) is never refused for depth, nor one no further outside the rho range, so the robot
  // can still move, and learn, with a first estimate far off.
  constexpr float kSameDepthMm = 2.0F;
  const float present = s.axis[kRho].desired;
  const bool deeper = rho < present - kSameDepthMm;
  const bool shallower = rho > present + kSameDepthMm;
  const float margin = FulcrumDepthMargin(config_.fulcrum, s.fulcrum);
  if (deeper && r.optic_length_mm - (rho - margin) > r.max_insertion_mm) return Refusal::kInsertionLimit;
  const ErmTaskLimits& l = config_.limits;
  if (alpha < l.alpha_min_rad || alpha > l.alpha_max_rad || beta < l.beta_min_rad ||
      beta > l.beta_max_rad || (rho < l.rho_min_mm && deeper) || (rho > l.rho_max_mm && shallower)) {
    return Refusal::kOutOfRange;
  }
  // Reachability of the end point and the midpoint on the planning sphere; the planning
  // coordinates differ from the measured ones by the present offset (rho' != rho).
  const float target[kAxes] = {alpha, beta, rho};
  for (int pass = 0; pass < 2; ++pass) {
    Spherical<float> sp;
    float v[kAxes];
    for (int i = 0; i < kAxes; ++i) {
      const AxisState& a = s.axis[i];
      const float end = pass == 0 ? target[i] : 0.5F * (target[i] + a.desired);
      v[i] = end + (a.planned - a.measured);
    }
    sp.alpha_rad = v[kAlpha];
    sp.beta_rad = v[kBeta];
    sp.rho_mm = v[kRho];
    ArmJoints<float> q;
    if (ArmIk(r, WristOnSphere(s.fulcrum_plan, sp), s.elbow_sign, &q) != IkStatus::kOk) {
      return Refusal::kIkUnreachable;
    }
  }
  return Refusal::kNone;
}

bool ErmController::TryMove(float alpha, float beta, float rho, float dt) {
  const Refusal why = CheckTarget(alpha, beta, rho);
  if (why != Refusal::kNone) {
    Reject(why);
    return false;
  }
  ErmControllerState& s = state_;
  const float target[kAxes] = {alpha, beta, rho};
  // Arc of the wrist centre for eq. 13.
  float arc2 = 0.0F;
  for (int i = 0; i < kAxes; ++i) {
    AxisState& a = s.axis[i];
    a.target = target[i];
    a.profile_start = a.desired;
    a.joystick_rate = 0.0F;
    const float d = a.k_arc * (a.target - a.desired);
    arc2 += d * d;
  }
  // ERM eq. 13 with the whole of v_max even while an acquisition runs: the trapezoid's peak
  // speed is v_max / (profile_duration_tau (1 - profile_accel_fraction)) = v_max / 4, which
  // leaves the wiggle its acquire_speed_fraction (Init checks the two fit in v_max).
  const float tau = TauForArc(std::sqrt(arc2), workspace_.v_max_mm_s, config_.tau_floor_s);
  // While an acquisition runs the planner and the PI keep the floor's tau (T = tau_floor / 10,
  // eight PI samples per cycle of the 2 Hz wiggle, which a slower planner would not pass) and
  // the move's pace is its trapezoid, which lasts as long as tau asks: its peak speed is
  // then below what the planner at tau would reach.
  SetTau(s.lockin.active ? config_.tau_floor_s : tau, dt, true);
  s.move_tau_s = tau;
  s.profile_time_s = 0.0F;
  s.profile_duration_s = config_.profile_duration_tau * tau;
  s.mode = ErmMode::kProfile;
  s.last_command_result = Refusal::kNone;
  return true;
}

void ErmController::StopMotion() {
  ErmControllerState& s = state_;
  for (AxisState& a : s.axis) {
    a.target = a.desired;
    a.profile_start = a.desired;
    a.joystick_rate = 0.0F;
    a.clamped = false;
  }
  s.mode = s.lockin.active ? ErmMode::kAcquire : ErmMode::kHold;
}

void ErmController::HandleCommand(const ErmCommand& c, const ErmInputs& in, float dt) {
  ErmControllerState& s = state_;
  // The surgeon comes first: a command is served at once, the wiggle goes on added to it (the
  // lock-in is not biased by commanded motion); a stop ends it too.
  if (s.lockin.active && c.type == CommandType::kStop) EndAcquisition(false);
  switch (c.type) {
    case CommandType::kNone:
      return;
    case CommandType::kStop:
      StopMotion();
      s.last_command_result = Refusal::kNone;
      return;
    case CommandType::kVoice: {
      const VoiceWord w = ParseVoiceWord(c.word);
      if (w == VoiceWord::kUnknown) {
        Reject(Refusal::kUnknownWord);
        return;
      }
      Replan(in);
      // A fixed displacement of the optic tip, turned into a spherical step with the
      // estimated distances: the tip is TipLever mm past the fulcrum, on a circle of that
      // radius in beta and of radius TipLever |sin beta| in alpha.
      const float lever = TipLeverMm();
      const float step = config_.voice_step_mm;
      float sb = std::fabs(std::sin(s.axis[kBeta].target));
      if (sb * lever < config_.min_tip_lever_mm) sb = config_.min_tip_lever_mm / lever;
      float t[kAxes] = {s.axis[kAlpha].target, s.axis[kBeta].target, s.axis[kRho].target};
      switch (w) {
        case VoiceWord::kUp: t[kBeta] -= step / lever; break;    // |beta| grows: tip rises
        case VoiceWord::kDown: t[kBeta] += step / lever; break;
        case VoiceWord::kLeft: t[kAlpha] += step / (lever * sb); break;
        case VoiceWord::kRight: t[kAlpha] -= step / (lever * sb); break;
        case VoiceWord::kIn: t[kRho] -= step; break;
        case VoiceWord::kOut: t[kRho] += step; break;
        case VoiceWord::kUnknown: break;
      }
      TryMove(t[kAlpha], t[kBeta], t[kRho], dt);
      return;
    }
    case CommandType::kAbsolute:
      if (!(Finite(c.alpha_rad) && Finite(c.beta_rad) && Finite(c.rho_mm))) {
        Reject(Refusal::kNotFinite);
        return;
      }
      Replan(in);
      TryMove(c.alpha_rad, c.beta_rad, c.rho_mm, dt);
      return;
    case CommandType::kPresetSave: {
      if (c.slot >= kPresetSlots) {
        Reject(Refusal::kPresetInvalid);
        return;
      }
      ErmPreset& p = s.presets[c.slot];
      p.valid = true;
      p.alpha_rad = s.alpha_measured;
      p.beta_rad = s.beta_measured;
      p.rho_mm = RhoMeasured(WristCentre(config_.robot, in.joints));
      s.last_command_result = Refusal::kNone;
      return;
    }
    case CommandType::kPresetRecall: {
      if (c.slot >= kPresetSlots || !s.presets[c.slot].valid) {
        Reject(Refusal::kPresetInvalid);
        return;
      }
      Replan(in);
      const ErmPreset& p = s.presets[c.slot];  // after Replan: rho relabelled
      TryMove(p.alpha_rad, p.beta_rad, p.rho_mm, dt);
      return;
    }
    case CommandType::kJoystick: {
      if (!(Finite(c.joy_alpha) && Finite(c.joy_beta) && Finite(c.joy_rho))) {
        Reject(Refusal::kNotFinite);
        return;
      }
      if (std::fabs(c.joy_alpha) > 1.0F || std::fabs(c.joy_beta) > 1.0F || std::fabs(c.joy_rho) > 1.0F) {
        Reject(Refusal::kOutOfRange);
        return;
      }
      s.last_command_result = Refusal::kNone;
      if (!c.deadman) {  // switch released: an ordinary stop
        if (s.mode == ErmMode::kJoystick) StopMotion();
        return;
      }
      if (s.mode != ErmMode::kJoystick) {
        Replan(in);
        StopMotion();  // targets := desired; any profile in progress ends here
        SetTau(config_.tau_floor_s, dt, true);
        s.mode = ErmMode::kJoystick;
      }
      s.joystick_idle_s = 0.0F;
      // Tip speed -> spherical rates with the estimated distances, then capped so the wrist
      // centre (which moves rho / lever times faster than the tip in angle) stays under v_max.
      const float lever = TipLeverMm();
      const float v = config_.joystick_tip_speed_mm_s;
      float sb = std::fabs(std::sin(s.axis[kBeta].desired));
      if (sb * lever < config_.min_tip_lever_mm) sb = config_.min_tip_lever_mm / lever;
      float ra = v * c.joy_alpha / (lever * sb);
      float rb = -v * c.joy_beta / lever;
      float rr = -v * c.joy_rho;
      const float rho = s.axis[kRho].measured;
      const float wa = ra * rho * sb, wb = rb * rho;
      const float wspeed = std::sqrt(wa * wa + wb * wb + rr * rr);
      const float cap = config_.joystick_wrist_speed_fraction * JoystickSpeedMmS();
      if (wspeed > cap) {
        const float k = cap / wspeed;
        ra *= k;
        rb *= k;
        rr *= k;
      }
      s.axis[kAlpha].joystick_rate = ra;
      s.axis[kBeta].joystick_rate = rb;
      s.axis[kRho].joystick_rate = rr;
      return;
    }
  }
}

void ErmController::AdvanceDesired(float dt) {
  ErmControllerState& s = state_;
  if (s.lockin.active) {
    // The wiggle, apart from the commanded trajectory: the PI follows desired + offset.
    s.acquire_time_s += dt;
    const float duration = config_.acquire_period_s * static_cast<float>(config_.acquire_cycles);
    if (s.acquire_time_s >= duration) {
      EndAcquisition(true);
    } else {
      const float u = s.acquire_time_s / duration;
      s.acquire_envelope_rad = s.acquire_amp_rad * TukeyWindow(u, config_.acquire_taper_fraction);
      s.acquire_offset_rad = s.acquire_envelope_rad * std::sin(2.0F * kPi * s.acquire_time_s / config_.acquire_period_s);
    }
  }
  if (s.mode == ErmMode::kProfile) {
    s.profile_time_s += dt;
    const float u = Trapezoid(s.profile_time_s, s.profile_duration_s,
                              config_.profile_accel_fraction * s.profile_duration_s);
    for (AxisState& a : s.axis) a.desired = a.profile_start + (a.target - a.profile_start) * u;
    if (s.profile_time_s >= s.profile_duration_s) s.mode = s.lockin.active ? ErmMode::kAcquire : ErmMode::kHold;
  } else if (s.mode == ErmMode::kJoystick) {
    s.joystick_idle_s += dt;
    if (s.joystick_idle_s > config_.joystick_timeout_s) {
      // The stream stopped: dead-man.  Stop where the reference is, count the reason.
      Reject(Refusal::kDeadmanTimeout);
      if (s.lockin.active) EndAcquisition(false);
      StopMotion();
      return;
    }
    const ErmTaskLimits& l = config_.limits;
    // The deepest rho the stick may reach: the insertion limit on the deepest the tip may be
    // (estimate + margin).  A reference already past a limit is held there, never pulled.
    const float margin = FulcrumDepthMargin(config_.fulcrum, s.fulcrum);
    const float rho_lo = std::fmax(l.rho_min_mm, config_.robot.optic_length_mm - config_.robot.max_insertion_mm + margin);
    const float rho_now = s.axis[kRho].desired;
    const float lo[kAxes] = {l.alpha_min_rad, l.beta_min_rad, std::fmin(rho_lo, rho_now)};
    const float hi[kAxes] = {l.alpha_max_rad, l.beta_max_rad, std::fmax(l.rho_max_mm, rho_now)};
    for (int i = 0; i < kAxes; ++i) {
      AxisState& a = s.axis[i];
      const float next = a.desired + a.joystick_rate * dt;
      const float held = Clamp(next, lo[i], hi[i]);
      if (held != next && !a.clamped) {
        const bool insertion = i == kRho && next < lo[i] && rho_lo > l.rho_min_mm;
        Reject(insertion ? Refusal::kInsertionLimit : Refusal::kOutOfRange);
      }
      a.clamped = held != next;
      a.desired = a.target = a.profile_start = held;
    }
  }
}

void ErmController::PiSample(const ErmInputs& in) {
  ErmControllerState& s = state_;
  ++s.pi_samples;
  const Vec3<float> w = WristCentre(config_.robot, in.joints);
  const Vec3<float> n = OpticDirection(s.alpha_measured, s.beta_measured);
  // The instrument: the desired optic direction (the commands' trajectory, never a measurement).
  const Vec3<float> n_desired = OpticDirection(s.axis[kAlpha].desired, s.axis[kBeta].desired);
  const FulcrumMotion motion = s.lockin.active           ? FulcrumMotion::kAcquiring
                               : s.mode == ErmMode::kHold ? FulcrumMotion::kHolding
                                                          : FulcrumMotion::kCommanded;
  const float since_pi_s = s.since_pi_s;
  const FulcrumResult fr = FulcrumObserve(config_.fulcrum, &s.fulcrum, w, n, n_desired, s.since_pi_s, motion);
  s.since_pi_s = 0.0F;
  if (fr == FulcrumResult::kNotFinite) {
    Latch(fw::Fault::kRhoCovarianceBlowUp);
    return;
  }
  // Clamped while still uncertain: the estimate is being learnt, the clamp is a safeguard.
  // Clamped while confident: the geometry contradicts the robot description.
  if (fr == FulcrumResult::kClamped && s.fulcrum.sigma_along_mm < config_.confident_sigma_mm) {
    Latch(fw::Fault::kRhoEstimateOutOfRange);
    return;
  }
  if (fr == FulcrumResult::kJump) {
    s.knock_pending = true;
    s.since_knock_s = 0.0F;
  } else if (s.knock_pending) {
    s.since_knock_s += since_pi_s;
  }
  if (s.lockin.active && fr == FulcrumResult::kJump) {
    EndAcquisition(false);  // knocked: the window spans the knock; a new one once it is over
  } else if (s.lockin.active) {
    const float duration = config_.acquire_period_s * static_cast<float>(config_.acquire_cycles);
    // The instrument: the turn the wiggle alone adds to the desired optic direction.
    const Vec3<float> dn = Sub(OpticDirection(s.axis[kAlpha].desired + s.acquire_offset_rad, s.axis[kBeta].desired),
                               n_desired);
    FulcrumLockInSample(&s.lockin, w, n, dn, s.acquire_time_s / duration, since_pi_s, s.fulcrum.rho_mm);
  }
  // The acquisition: after a hold long enough to know how the patient moves, while the depth
  // is uncertain and a wiggle promises to halve the uncertainty (the RMS turn of the enveloped
  // sinusoid is sqrt((1 - 1.25 r) / 2) of its amplitude, r the taper fraction: 0.43 for a Hann
  // envelope, 0.56 at r = 0.3; the optic's turn is |sin beta| of alpha's).
  float view_err = std::fabs(s.axis[kAlpha].desired - s.alpha_measured);
  if (view_err > kPi) view_err = 2.0F * kPi - view_err;
  view_err *= std::sqrt(n.x * n.x + n.y * n.y);  // an alpha error turns the optic by |sin beta| of it
  const float beta_err = std::fabs(s.axis[kBeta].desired - s.beta_measured);
  if (beta_err > view_err) view_err = beta_err;
  s.view_settled_s = s.mode == ErmMode::kHold && view_err < config_.acquire_settle_band_rad ? s.view_settled_s + since_pi_s : 0.0F;
  const bool knock_over = s.knock_pending && s.since_knock_s >= config_.acquire_after_knock_s;
  const bool quiet = s.view_settled_s >= config_.acquire_settled_s || s.hold_time_s >= config_.acquire_unsettled_s ||
                     knock_over;
  if (s.fulcrum.sigma_along_mm <= config_.acquire_knock_sigma_mm) s.knock_pending = false;  // nothing to learn again
  const float sigma_to_acquire = knock_over ? config_.acquire_knock_sigma_mm : config_.acquire_sigma_mm;
  if (config_.acquire_at_start && s.mode == ErmMode::kHold && s.hold_time_s >= config_.acquire_delay_s && quiet &&
      s.fulcrum.sigma_along_mm > sigma_to_acquire &&
      FulcrumLockInSigma(config_.fulcrum.lockin_leakage, s.fulcrum.excursion_mm,
                         std::sqrt(0.5F - 0.625F * config_.acquire_taper_fraction) * AcquireAmplitudeRad() *
                             std::sqrt(n.x * n.x + n.y * n.y),
                         config_.acquire_sigma_floor_mm) <
          0.5F * s.fulcrum.sigma_along_mm) {
    StartAcquisition(w, n);
  }
  // Follow the fulcrum: the plan about the fresh estimate on the present line.
  ReplanAbout(w, n);
  s.axis[kAlpha].measured = s.alpha_measured;
  s.axis[kBeta].measured = s.beta_measured;
  s.axis[kRho].measured = RhoMeasured(w);
  // Retune (eq. 7): plant gain g = rho' / rho_hat for the angles, 1 for rho.
  const float g = s.rho_plan_mm / s.fulcrum.rho_mm;
  // For alpha the arcs are about the vertical: planned radius rho' |sin beta_p| against the
  // true rho |sin beta|, so the ratio of the sines joins g.
  const float sb_plan = std::fabs(std::sin(s.axis[kBeta].planned));
  const float sb_meas = std::sqrt(n.x * n.x + n.y * n.y);
  const float g_alpha = sb_meas > 1e-3F ? g * sb_plan / sb_meas : g;
  for (AxisState& a : s.axis) a.feedback = a.measured;
  // The joints' lag behind the plan, about F' (planned minus where the wrist is).
  const Spherical<float> at = SphericalFromVector(Sub(w, s.fulcrum_plan));
  float lag[kAxes] = {s.axis[kAlpha].planned - at.alpha_rad, s.axis[kBeta].planned - at.beta_rad,
                      s.axis[kRho].planned - at.rho_mm};
  if (lag[kAlpha] > kPi) lag[kAlpha] -= 2.0F * kPi;
  if (lag[kAlpha] < -kPi) lag[kAlpha] += 2.0F * kPi;
  // A wrist that does not follow its plan (a blocked arm, a drive that stopped) is a tracking
  // fault of the axis that lags most, in mm of wrist travel.  The view error alone is not: a
  // knocked trocar turns the view with the wrist exactly where it was planned.
  {
    int worst = kAlpha;
    float worst_mm = 0.0F;
    for (int i = 0; i < kAxes; ++i) {
      const float mm = std::fabs(lag[i] * s.axis[i].k_arc);
      if (mm > worst_mm) {
        worst_mm = mm;
        worst = i;
      }
    }
    if (worst_mm > config_.max_following_error_mm) {
      const fw::Fault by_axis[kAxes] = {fw::Fault::kTrackingErrorAlpha, fw::Fault::kTrackingErrorBeta,
                                        fw::Fault::kTrackingErrorRho};
      Latch(by_axis[worst]);
      return;
    }
  }
  if (config_.servo_lag_compensation) {
    // The dead-beat design assumes the arm is where the planner put it at each sample.  The
    // drives lag (servo, CAN); what is still to come is the gap between the planned point and
    // the measured wrist centre, both about F'.  Adding it (times the plant gain g) predicts
    // the angle the optic will reach, so the lag stays out of the loop while the measured
    // angle still carries the fulcrum error the PI must remove.  With no lag it adds zero.
    s.axis[kAlpha].feedback += g_alpha * lag[kAlpha];
    s.axis[kBeta].feedback += g * lag[kBeta];
    s.axis[kRho].feedback += lag[kRho];
  }
  s.axis[kAlpha].gains = DeadbeatPiGains(s.a_pi, g_alpha);
  s.axis[kBeta].gains = DeadbeatPiGains(s.a_pi, g);
  s.axis[kRho].gains = DeadbeatPiGains(s.a_pi, 1.0F);
  const fw::Fault track[kAxes] = {fw::Fault::kTrackingErrorAlpha, fw::Fault::kTrackingErrorBeta,
                                  fw::Fault::kTrackingErrorRho};
  const float limit[kAxes] = {config_.max_tracking_error_rad, config_.max_tracking_error_rad,
                              config_.max_tracking_error_rho_mm};
  float request[kAxes];
  float speed2 = 0.0F;  // (L_r - L)^2 summed over the three orthogonal arcs
  for (int i = 0; i < kAxes; ++i) {
    AxisState& a = s.axis[i];
    const float desired = i == kAlpha ? a.desired + s.acquire_offset_rad : a.desired;  // sigma_d + wiggle
    if (std::fabs(desired - a.measured) > limit[i]) {
      Latch(track[i]);
      return;
    }
    const float u = PiStep(a.gains, &a.pi, desired - a.feedback);
    request[i] = a.k_arc * (u - a.origin);  // L_r = K_rho u (Fig. 8)
    const float d = request[i] - a.arc_mm;
    speed2 += d * d;
  }
  // The planner moves the wrist at (L_r - L) / tau: keep that under the speed cap.  Limited,
  // the PI does not integrate this sample (no wind-up); the error stays and is taken up as
  // the wrist gets there.
  const float cap = config_.correction_speed_fraction * workspace_.v_max_mm_s * s.tau_s;
  const bool speed_limited = speed2 > cap * cap;
  const float k = speed_limited ? cap / std::sqrt(speed2) : 1.0F;
  // The planner's speed changes by (L_r - L_r,prev) / tau at once, at the sample: a request
  // that turns round (a correction at the cap that overshoots, the end of a knock's
  // correction) would reverse the drives in one step, +cap to -cap, which saturates d1.
  // The step of that speed is limited too, to what a move's start asks of the drives: in a
  // hold, and during the wiggle where the speed cap binds (now or at the last sample: a
  // wiggle on a knock's correction runs into the cap and turns round there).  In a move at the
  // cap only a reversal is limited (correction_reversal_step_fraction): on a fast, deep breath
  // (8.7 mm at 2 s) its request went +cap to -cap at every PI sample and d1 reversed at full
  // duty, saturated; the hold's limit there cost the lock-in its depth in 8 of 2,400 campaign
  // cases.  A free move or wiggle is left alone (a move keeps its dead-beat response): the
  // dead-beat PI's answer to the encoders' noise steps the speed by up to ~0.4 v_max, and
  // clipping that costs the lock-in its depth (tried: campaign 1,158 -> 1,101 of 1,200).
  float limited_request[kAxes];
  float step2 = 0.0F;
  for (int i = 0; i < kAxes; ++i) {
    const AxisState& a = s.axis[i];
    limited_request[i] = a.arc_mm + (request[i] - a.arc_mm) * k;
    const float d = limited_request[i] - a.arc_requested_mm;
    step2 += d * d;
  }
  const bool calm_hold = s.mode == ErmMode::kHold && !s.lockin.active;
  const bool acquire_capped = s.mode == ErmMode::kAcquire && (speed_limited || s.speed_capped_last);
  const float step_fraction = calm_hold || acquire_capped ? config_.correction_speed_step_fraction
                                                          : config_.correction_reversal_step_fraction;
  const float step_cap = step_fraction * workspace_.v_max_mm_s * s.tau_s;
  const bool step_applies = calm_hold || speed_limited || s.speed_capped_last;
  const bool step_limited = step_applies && step2 > step_cap * step_cap;
  s.speed_capped_last = speed_limited;
  const float ks = step_limited ? step_cap / std::sqrt(step2) : 1.0F;
  const bool limited = speed_limited || step_limited;
  for (int i = 0; i < kAxes; ++i) {
    AxisState& a = s.axis[i];
    a.arc_requested_mm += (limited_request[i] - a.arc_requested_mm) * ks;
    if (limited) a.pi.integral -= a.gains.ki * a.pi.error;
  }
  if (limited) ++s.rate_limited;
}

ErmOutputs ErmController::HoldOutputs() const {
  ErmOutputs o;
  o.position = state_.setpoint;
  o.hold = true;
  return o;
}

ErmOutputs ErmController::PlannerTick() {
  ErmControllerState& s = state_;
  const float a = s.a_tick;
  const float inv_tau = 1.0F / s.tau_s;
  for (AxisState& x : s.axis) {
    x.arc_mm = StateGeneratorStep(a, 1.0F, x.arc_mm, x.arc_requested_mm);  // ERM eq. 6, at dt
    x.arc_rate_mm_s = (x.arc_requested_mm - x.arc_mm) * inv_tau;
    const float inv_k = 1.0F / x.k_arc;
    x.planned = x.origin + x.arc_mm * inv_k;
    x.planned_rate = x.arc_rate_mm_s * inv_k;
  }
  // Path generator: wrist centre on the sphere about F' and its velocity.
  const float al = s.axis[kAlpha].planned, be = s.axis[kBeta].planned, r = s.axis[kRho].planned;
  const OpticFrame<float> frame = OpticDirectionWithDerivatives(al, be);
  const Vec3<float>& n = frame.n;
  const Vec3<float>& n_a = frame.d_alpha;
  const Vec3<float>& n_b = frame.d_beta;
  const Vec3<float> w = Add(s.fulcrum_plan, Scale(n, r));
  const float ad = s.axis[kAlpha].planned_rate, bd = s.axis[kBeta].planned_rate,
              rd = s.axis[kRho].planned_rate;
  const Vec3<float> wd = Add(Scale(n, rd), Scale(Add(Scale(n_a, ad), Scale(n_b, bd)), r));
  ArmJoints<float> q, qd;
  const bool moving = s.mode != ErmMode::kHold;
  if (ArmIkWithRates(moving ? moving_robot_ : config_.robot, w, wd, s.elbow_sign, &q, &qd) != IkStatus::kOk) {
    if (!moving) {  // the point held has left the arm's reach: a fault
      Latch(fw::Fault::kIkUnreachable);
      return HoldOutputs();
    }
    // A move, the joystick or the wiggle reached the edge of the arm's reach (a target accepted
    // about the first estimate, out of reach about the one learnt since): it stops where the
    // arm is, still reach_edge inside the joint ranges, refused and counted; not a fault.
    const ErmOutputs held = HoldOutputs();
    Reject(Refusal::kIkUnreachable);
    RestartFromMeasurement();
    state_.setpoint = held.position;
    return held;
  }
  // Motor speeds (eq. 16) beyond the limit: the choice of tau should prevent it; count it.
  const float k = config_.robot.gear_ratio;
  const float motor_max = config_.robot.motor_max_speed_rad_s;
  if (std::fabs(qd.theta2_rad) * k > motor_max || std::fabs(qd.theta3_rad) * k > motor_max ||
      std::fabs(qd.d1_mm) > motor_max * workspace_.psi_z) {
    ++s.saturation_warnings;
  }
  s.wrist_planned = w;
  s.setpoint = q;
  s.setpoint_rate = qd;
  ErmOutputs o;
  o.position = q;
  o.velocity = qd;
  o.hold = false;
  return o;
}

ErmOutputs ErmController::Step(const ErmInputs& in, float dt) {
  ErmControllerState& s = state_;
  ++s.steps;
  const bool faulted = faults_ != nullptr && faults_->Any();
  if (!config_ok_ || faulted || s.mode == ErmMode::kFaulted) {
    for (uint8_t i = 0; i < in.command_count && in.commands != nullptr; ++i) {
      if (in.commands[i].type == CommandType::kNone) continue;
      // What is latched is in the fault latch (the master's telemetry: first fault); a
      // configuration that failed Init stays refused after its latch is reset.
      Reject(config_ok_ || faulted ? Refusal::kFaultLatched : Refusal::kNotConfigured);
    }
    if (s.mode != ErmMode::kUninitialised) s.mode = ErmMode::kFaulted;
    return HoldOutputs();
  }
  if (!(dt > 0.0F) || !(dt <= config_.pi_period_fraction * config_.tau_floor_s)) {
    Latch(fw::Fault::kConfigInvalid);
    return HoldOutputs();
  }
  const ArmJoints<float>& q = in.joints;
  if (!(Finite(q.d1_mm) && Finite(q.theta2_rad) && Finite(q.theta3_rad) && Finite(in.theta4_rad) &&
        Finite(in.theta5_rad))) {
    Latch(fw::Fault::kMeasurementNotFinite);
    return HoldOutputs();
  }
  if (s.mode == ErmMode::kUninitialised) InitialiseFrom(in);
  // A period that differs by more than 1 % from the one the constants were made for (a
  // different SYNC rate) gets new constants; jitter below that is absorbed.
  if (std::fabs(dt - s.dt_s) > 0.01F * s.dt_s) SetTau(s.tau_s, dt, false);
  s.since_pi_s += dt;
  s.hold_time_s = s.mode == ErmMode::kHold ? s.hold_time_s + dt : 0.0F;

  s.alpha_measured = AlphaFromEncoders(q.theta2_rad, q.theta3_rad, in.theta4_rad);  // ERM eq. 14
  s.beta_measured = BetaFromEncoders(in.theta5_rad);                              // ERM eq. 14

  for (uint8_t i = 0; i < in.command_count && in.commands != nullptr; ++i) {
    HandleCommand(in.commands[i], in, dt);
  }
  AdvanceDesired(dt);
  if (s.ticks_to_pi == 0) {
    PiSample(in);
    if (s.mode == ErmMode::kFaulted) return HoldOutputs();
    s.ticks_to_pi = s.pi_ticks;
  }
  --s.ticks_to_pi;
  return PlannerTick();
}

}  // namespace erm
