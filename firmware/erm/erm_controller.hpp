#pragma once
// The ERM Cartesian controller (ERM paper, sections 3-5): one Step per control period on
// the master node.
//
// Per Step (control period dt, 500 Hz-1 kHz):
//   measured joints + passive wrist -> alpha, beta (eq. 14)
//   commands -> validated targets (alpha*, beta*, rho*) -> desired spherical trajectory
//   (trapezoidal profile lasting profile_duration_tau * tau, or the joystick's rate)
//   every PI period T (= pi_period_fraction * tau <= tau / 10, a whole number of Steps):
//     fulcrum estimate (erm_fulcrum.hpp), re-plan about it, dead-beat PI per variable
//     (erm_pi.hpp) retuned with the estimate, requested arc L_r = K_rho (u - origin), limited
//     so the wrist never moves faster than a fraction of v_max (eq. 20)
//   every Step: state generator (eq. 6 at the control rate, which after T/dt steps is eq. 6
//   at period T exactly), path generator on the sphere of radius rho' about the planning
//   fulcrum F', inverse kinematics -> joint position and velocity setpoints.
//
// Planning sphere.  At each new command and at every PI sample the controller re-plans:
// F' = W - rho_hat n from the measured wrist centre and the latest estimate, rho' = rho_hat,
// and the planner and PI states are re-expressed about F' so the setpoints do not jump.  So
// the sphere follows a breathing or knocked fulcrum across the optic at once, and a move
// whose estimate improves on the way stops pushing the optic along its axis.  alpha and beta are absolute
// (encoder) angles and never change meaning; rho numbers (targets, presets) are relative to
// the planning fulcrum and are shifted at a re-plan so the *physical* depth of the optic is
// held: a revision of the estimate never moves the optic along its axis by itself.  The rho
// loop's feedback is |W - F'| (exact kinematics about F').
//
// Corrections within the motors' limits.  The dead-beat PI asks for K_P e at once (K_P ~ 20
// at T = tau / 10): a fulcrum knocked 3 mm would ask the wrist for ~60 mm in one planner time
// constant.  The request is limited so that the planner's speed (L_r - L) / tau stays under
// correction_speed_fraction * v_max (eq. 20, the speed no joint saturates at anywhere in the
// workspace), with conditional integration (no wind-up); commanded moves never reach it
// (their peak is v_max / 4), so their dead-beat response is untouched.  In a hold the change
// of that speed at one PI sample is limited too (correction_speed_step_fraction * v_max): a
// correction at the cap that ends turned the request round, +cap to -cap in one sample, and
// saturated d1.  A re-plan carries the planner's lead over (it used to re-derive it from the
// PI's unlimited output, undoing the limits).
//
// Depth.  The insertion limit is checked on the deepest the tip may be: the estimate minus
// its margin (FulcrumDepthMargin: k sigma along the optic + the fulcrum's observed
// excursion).  A target that goes no deeper (or no further outside the task range) than the
// present pose is never refused for depth or range, so a first estimate far off still lets
// the robot move, and learn, where it is.
//
// Faults (fw::FaultLatch, latched until ResetFaults()): non-finite measurement, bad dt,
// tracking error beyond limits, IK of the point held unreachable (a move that reaches the
// edge of the arm's reach stops and is refused, Refusal::kIkUnreachable), fulcrum estimate
// numerically broken, or confidently outside its plausible range.  While latched: no motion (hold, zero velocity), commands
// refused (Refusal::kFaultLatched).  Bad commands are never faults: each is refused with a
// reason (an erm::Refusal, erm_refusal.hpp) and counted per reason; nothing moves.
//
// Units: mm, rad, s; joint setpoints d1 in mm, theta2/theta3 in rad; velocities per second.
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/erm/erm_commands.hpp"
#include "firmware/erm/erm_kinematics.hpp"
#include "firmware/erm/erm_manipulability.hpp"
#include "firmware/erm/erm_pi.hpp"
#include "firmware/erm/erm_fulcrum.hpp"
#include "firmware/erm/erm_robot.hpp"
#include "firmware/erm/erm_refusal.hpp"

namespace erm {

constexpr int kPresetSlots = 10;  // AESOP offered 3

struct ErmControllerConfig {
  ErmRobot robot;
  ErmTaskLimits limits;
  FulcrumConfig fulcrum;
  float control_period_s = 0.001F;     // nominal Step period (1 kHz; 0.002 for 500 Hz)
  float tau_floor_s = 0.6F;            // comfort floor on tau (section 6)
  float pi_period_fraction = 0.1F;     // T / tau, <= 0.1 (section 3: T <= tau / 10)
  float profile_duration_tau = 5.0F;   // the desired trapezoid lasts 5 tau (3 s at 0.6 s, Fig. 14)
  float profile_accel_fraction = 0.2F; // of the duration, accelerating (and as much braking)
  float voice_step_mm = 10.0F;         // optic-tip displacement of one voice word
  float min_tip_lever_mm = 20.0F;      // floor on the tip radius when turning mm into rad
  float joystick_tip_speed_mm_s = 10.0F;  // tip speed at full deflection
  float joystick_wrist_speed_fraction = 0.8F;  // cap, as a fraction of v_max, on the wrist speed
  float joystick_timeout_s = 0.15F;    // dead-man: no joystick event for this long = stop
  float rho_initial_mm = 200.0F;       // estimate before any motion
  // |sigma_d - sigma| at a PI sample.  Generous: a trocar knocked 15 mm at rho = 130 mm turns
  // the view by 6.6 deg, which the loop corrects and is no fault; a loop that diverges is.
  float max_tracking_error_rad = 15.0F * kDegToRad;
  float max_tracking_error_rho_mm = 15.0F;
  float max_following_error_mm = 10.0F;  // planned wrist centre vs measured, per spherical axis
  // Feed the PIs the angle the optic will have once the joints reach their last setpoint
  // (measured angle + g * the joints' lag expressed in planning coordinates), so the servo lag
  // of the drives and the CAN delay do not enter the dead-beat loop (see PiSample).
  bool servo_lag_compensation = true;
  float correction_speed_fraction = 0.8F;  // cap on the planner's wrist speed, of v_max (eq. 20)
  float correction_speed_step_fraction = 0.4F;  // cap on its change at one PI sample, of v_max
  // In a move at the speed cap (with or without the wiggle) only a reversal is limited: the
  // request turning round from +cap to -cap (a step of 1.6 v_max) on a fast, deep breath.
  float correction_reversal_step_fraction = 1.0F;
  // Moves (and the targets they may go to) keep this far inside the joint ranges: a move whose
  // planned point reaches this edge stops with the arm still inside the ranges by the servo's
  // lag, holds there and is refused (Refusal::kIkUnreachable), where the hard range would be a
  // fault.
  float reach_edge_rad = 1.0F * kDegToRad;  // theta2, |theta3|
  float reach_edge_mm = 2.0F;               // d1
  float confident_sigma_mm = 10.0F;    // an estimate clamped at its range with sigma below this: fault
  // Acquisition wiggle (erm_fulcrum.hpp, lock-in): while the depth is uncertain and the robot
  // has held for acquire_delay_s, the optic turns +-acquire_turn_rad in alpha, acquire_cycles
  // times at acquire_period_s, inside a tapered envelope, if that promises to halve the
  // uncertainty (a breathing patient leaks into it).  The surgeon's commands do not wait for
  // it: the wiggle is added to the moves they command (a move's trapezoid peaks at a quarter
  // of v_max, the joystick is capped at the speed the wiggle leaves), and only a stop, the
  // joystick's dead-man, a knock (a jump of the fulcrum) or a fault ends it early.
  bool acquire_at_start = true;        // (at start, and after anything that widened the uncertainty)
  float acquire_sigma_mm = 10.0F;      // wiggle when sigma_along is above this
  float acquire_turn_rad = 1.5F * kDegToRad;  // optic turn amplitude (<= 2 deg in alpha)
  float acquire_period_s = 0.5F;
  uint8_t acquire_cycles = 12;
  // The envelope: a sin^2 ramp over this fraction of the acquisition at each end, flat between
  // (0.5: a Hann envelope).  The depth the lock-in finds is the breath's mean weighted by the
  // window times the envelope squared: the flatter the envelope, the more of a slow breath it
  // averages out (share of the breath along the optic that stays, 5 / 6 / 8 s breath: 0.66 /
  // 0.75 / 0.85 with 0.5, 0.47 / 0.61 / 0.76 with 0.3), while the instrument (window times
  // envelope) stays smooth enough that the breath across the optic leaks < 7e-4 of its
  // excursion per unit of RMS turn (computed; lockin_leakage allows 0.002).
  float acquire_taper_fraction = 0.3F;
  float acquire_speed_fraction = 0.7F; // of v_max: the wiggle's peak wrist speed at most
  float acquire_sigma_floor_mm = 1.0F;
  float acquire_delay_s = 0.5F;        // hold this long first (the patient's motion level)
  // ... and let a move settle first: the view inside this band for acquire_settled_s (so a
  // move's own settling is never stretched by a wiggle), or, if it never settles (a wrong depth
  // on a breathing patient slows the correction), a hold of acquire_unsettled_s.
  float acquire_settle_band_rad = 0.3F * kDegToRad;
  float acquire_settled_s = 0.5F;
  float acquire_unsettled_s = 6.0F;
  // After a knock (a jump of the fulcrum, which widens sigma_along by its size) the wiggle
  // starts once no jump has been seen for acquire_after_knock_s, without waiting for the view
  // to settle: the wiggle is added to the PI's correction of the view as it is to a move, and
  // the depth the knock made uncertain is learnt again at once.
  // It runs while sigma_along is above acquire_knock_sigma_mm (a knock too small to reach
  // acquire_sigma_mm still moved the fulcrum along the optic by about its size).
  float acquire_after_knock_s = 0.5F;
  float acquire_knock_sigma_mm = 3.0F;
  uint16_t psi_grid_theta2 = 37;       // workspace sweep at Init (5 deg steps)
  uint16_t psi_grid_theta3 = 166;      // |theta3| 5..170 deg, 1 deg steps
};

// One Step's inputs.  Commands are events that arrived since the previous Step.
struct ErmInputs {
  ArmJoints<float> joints;    // measured d1 (mm), theta2, theta3 (rad)
  float theta4_rad = 0.0F;    // passive wrist encoders
  float theta5_rad = 0.0F;
  const ErmCommand* commands = nullptr;
  uint8_t command_count = 0;
};

struct ErmOutputs {
  ArmJoints<float> position;  // joint position setpoints: d1 mm, theta2/theta3 rad
  ArmJoints<float> velocity;  // joint velocity setpoints: mm/s, rad/s
  bool hold = true;           // true: not running (uninitialised or faulted): hold, velocity 0
};

enum class ErmMode : uint8_t { kUninitialised = 0, kHold, kProfile, kJoystick, kFaulted, kAcquire };
enum Axis : uint8_t { kAlpha = 0, kBeta = 1, kRho = 2, kAxes = 3 };

// One spherical variable's loop (units: rad for alpha/beta, mm for rho).
struct AxisState {
  float target = 0.0F;        // commanded end point
  float desired = 0.0F;       // sigma_d, the desired spherical trajectory (Fig. 8)
  float profile_start = 0.0F;
  float measured = 0.0F;      // sigma at the last PI sample (rho: |W - F'|)
  float feedback = 0.0F;      // what the PI compared with sigma_d (measured + lag correction)
  float joystick_rate = 0.0F; // unit/s
  bool clamped = false;       // joystick reference held at a limit
  PiGains gains;
  PiState pi;                 // u = "referred" trajectory, in planning coordinates
  float origin = 0.0F;        // planning origin sigma_0
  float k_arc = 1.0F;         // K_rho: mm of arc per unit (rho', rho' |sin beta|, 1)
  float arc_mm = 0.0F;        // L (eq. 6)
  float arc_rate_mm_s = 0.0F; // L dot
  float arc_requested_mm = 0.0F;  // L_r
  float planned = 0.0F;       // sigma_0 + L / K_rho
  float planned_rate = 0.0F;
};

struct ErmPreset {
  bool valid = false;
  float alpha_rad = 0.0F, beta_rad = 0.0F, rho_mm = 0.0F;
};

// Refused commands, per reason (indexed by Refusal number; those refused because a fault is
// latched are Of(Refusal::kFaultLatched)).
struct ErmRejections {
  uint32_t by_reason[kRefusalCount] = {};
  uint32_t total = 0;
  Refusal last = Refusal::kNone;
  uint32_t Of(Refusal r) const {
    const auto n = static_cast<uint8_t>(r);
    return n < kRefusalCount ? by_reason[n] : 0;
  }
};

struct ErmControllerState {
  ErmMode mode = ErmMode::kUninitialised;
  AxisState axis[kAxes];
  FulcrumState fulcrum;
  Vec3<float> fulcrum_plan;       // F' (mm, base frame)
  float rho_plan_mm = 0.0F;       // rho' of the current plan
  float elbow_sign = 1.0F;
  float tau_s = 0.0F;             // time constant of the planner and the PI (eq. 6)
  float move_tau_s = 0.0F;        // the current move's tau from eq. 13 (= tau_s unless acquiring)
  float pi_period_s = 0.0F;       // T
  float dt_s = 0.0F;              // period the constants below were computed for
  uint16_t pi_ticks = 1;          // T / dt
  uint16_t ticks_to_pi = 0;
  float since_pi_s = 0.0F;        // time since the last PI sample (the estimator's dt)
  float a_pi = 0.0F;              // e^{-T/tau}
  float a_tick = 0.0F;            // e^{-dt/tau}
  float profile_time_s = 0.0F;
  float profile_duration_s = 0.0F;
  float joystick_idle_s = 0.0F;
  FulcrumLockIn lockin;           // acquisition in progress
  float acquire_time_s = 0.0F;
  float hold_time_s = 0.0F;       // since the controller started holding (the acquisition's delay)
  float view_settled_s = 0.0F;    // holding with the view inside acquire_settle_band_rad, this long
  float acquire_amp_rad = 0.0F;   // alpha amplitude
  float acquire_offset_rad = 0.0F;  // the wiggle's alpha, added to axis[kAlpha].desired for the PI
  float acquire_envelope_rad = 0.0F;  // its present amplitude (|offset| <= this; 0: no wiggle)
  uint32_t acquisitions = 0;      // wiggles started
  bool knock_pending = false;     // a knock widened sigma_along and no wiggle has started since
  float since_knock_s = 0.0F;     // time since the last jump of the fulcrum (while pending)
  bool acquired = false;          // the last wiggle's lock-in was taken
  float alpha_measured = 0.0F;    // eq. 14, this Step
  float beta_measured = 0.0F;
  Vec3<float> wrist_planned;      // mm
  ArmJoints<float> setpoint;
  ArmJoints<float> setpoint_rate;
  ErmPreset presets[kPresetSlots];
  ErmRejections rejections;
  Refusal last_command_result = Refusal::kNone;  // kNone = accepted
  uint32_t steps = 0;
  uint32_t pi_samples = 0;
  uint32_t replans = 0;
  uint32_t saturation_warnings = 0;  // a joint setpoint rate beyond the motor's speed
  uint32_t rate_limited = 0;         // PI samples whose request was limited to the speed cap
  bool speed_capped_last = false;    // the last PI sample's request was at the speed cap
  float rho_relabel_total_mm = 0.0F; // sum of the re-plans' rho relabels: desired rho minus this
                                     // is the physical depth asked for, whatever the re-plans
  bool relabel_presets = false;      // set by ResetFaults, consumed by the re-initialisation
};

class ErmController {
 public:
  ErmController(const ErmControllerConfig& config, fw::FaultLatch* faults)
      : config_(config), faults_(faults) {}

  // Validates the configuration (kConfigInvalid latched and false if bad) and sweeps the
  // workspace for psi (eqs. 17-20) once.  Must precede Step.
  bool Init();

  // One control period.  dt in s (> 0 and <= tau_floor / 10).
  ErmOutputs Step(const ErmInputs& in, float dt);

  // False when the next Step runs the PI update (a PI period falls due, or a new move's first
  // sample, which is always on the Step after its command).  A command handed over then is
  // still handled, but its re-plan pushes the sample one Step later; a caller that hands at
  // most one command per Step and only when this is true (the master, erm_master.cpp) never
  // has a re-plan and a PI update in one Step, and never delays the PI loop and its
  // tracking-error check, whatever the commands are (refused ones included).
  bool ReadyForCommand() const { return state_.ticks_to_pi != 0; }

  // Explicit reset: clears the latch; the controller restarts from the next measurement,
  // holding where the arm is.
  void ResetFaults();

  const ErmControllerState& state() const { return state_; }
  const ErmControllerConfig& config() const { return config_; }
  const WorkspacePsi<float>& workspace() const { return workspace_; }

 private:
  void Latch(fw::Fault f);
  // Holds where the arm is from the next measurement on, keeping the estimate, the presets and
  // the counters (ResetFaults, and a move stopped at the edge of the arm's reach).
  void RestartFromMeasurement();
  void Reject(Refusal reason);
  void InitialiseFrom(const ErmInputs& in);
  void SetTau(float tau, float dt, bool new_move);
  void Replan(const ErmInputs& in);
  void ReplanAbout(const Vec3<float>& w, const Vec3<float>& n);
  void HandleCommand(const ErmCommand& c, const ErmInputs& in, float dt);
  bool TryMove(float alpha, float beta, float rho, float dt);
  Refusal CheckTarget(float alpha, float beta, float rho) const;
  void StopMotion();
  // The wrist speed the joystick's rates are capped by: v_max, less the wiggle's share while an
  // acquisition runs, so the two together stay within v_max.
  float JoystickSpeedMmS() const {
    return state_.lockin.active ? (1.0F - config_.acquire_speed_fraction) * workspace_.v_max_mm_s : workspace_.v_max_mm_s;
  }
  float AcquireAmplitudeRad() const;
  void StartAcquisition(const Vec3<float>& w, const Vec3<float>& n);
  void EndAcquisition(bool completed);
  void AdvanceDesired(float dt);
  void PiSample(const ErmInputs& in);
  ErmOutputs PlannerTick();
  ErmOutputs HoldOutputs() const;
  float RhoMeasured(const Vec3<float>& w) const;
  float TipLeverMm() const;

  ErmControllerConfig config_;
  fw::FaultLatch* faults_;
  ErmControllerState state_;
  WorkspacePsi<float> workspace_;
  ErmRobot moving_robot_;  // config_.robot with the joint ranges narrowed by the reach edge
  bool config_ok_ = false;
};

}  // namespace erm
