#include "firmware/giru/giru_ctc.hpp"

#include <cmath>

#include "firmware/giru/giru_kinematics.hpp"

namespace giru {

namespace {

bool AllFinite(const float* v, int n) {
  for (int i = 0; i < n; ++i) {
    if (!std::isfinite(v[i])) return false;
  }
  return true;
}

}  // namespace

bool CtcConfigValid(const CtcConfig& c) {
  if (!(c.kp > 0.0F) || !(c.kv > 0.0F) || !std::isfinite(c.kp) || !std::isfinite(c.kv)) {
    return false;
  }
  for (int j = 0; j < kDof; ++j) {
    if (!(c.torque_limit_nm[j] > 0.0F) || !std::isfinite(c.torque_limit_nm[j])) return false;
  }
  return CubeConfigValid(c.cube);
}

void CtcInit(CtcState* s, const float q_rad[kDof]) {
  for (int j = 0; j < kDof; ++j) {
    s->q_d[j] = q_rad[j];
    s->qd_d[j] = 0.0F;
  }
  Position(q_rad, s->x_cmd_last);
  s->q4_cmd_last = q_rad[3];
  s->cube = CubeState{};
  s->approach = ApproachState{};
  ApproachReset(&s->approach, s->x_cmd_last);  // the filter starts at rest at the tool
  s->safe_hold = false;
  s->zero_torque = false;
  s->initialised = true;
}

void CtcResetFaults(CtcState* s, const float q_rad[kDof]) {
  s->faults.Reset();
  CtcInit(s, q_rad);
}

void CtcStep(const CtcConfig& c, CtcState* s, const Dynamics<float>& model, const CtcInput& in,
             float dt, CtcOutput* out) {
  ++s->periods;
  out->command_rejected = false;
  out->setpoint_held = false;
  out->saturated = false;
  out->braking = false;
  for (int k = 0; k < 3; ++k) out->force_n[k] = 0.0F;

  // A bad measurement makes every model output meaningless: no torque at all.
  if (!AllFinite(in.q_rad, kDof) || !AllFinite(in.qd_rad_s, kDof) || !(dt > 0.0F)) {
    s->faults.Raise(fw::Fault::kMeasurementNotFinite);
    s->zero_torque = true;
  }
  if (s->zero_torque) {
    for (int j = 0; j < kDof; ++j) out->tau_nm[j] = 0.0F;
    for (int j = 0; j < kDof; ++j) out->q_d_rad[j] = s->q_d[j];
    for (int k = 0; k < 3; ++k) out->x_d_m[k] = s->x_cmd_last[k];
    for (int k = 0; k < 3; ++k) out->x_m[k] = 0.0F;
    out->cart_error_m = 0.0F;
    out->mode = s->cube.mode;
    out->safe_hold = true;
    return;
  }
  if (!s->initialised) CtcInit(s, in.q_rad);

  for (int j = 0; j < kDof; ++j) {
    const float lo = Tables<float>::hard_min[j];
    const float hi = Tables<float>::hard_max[j];
    if (in.q_rad[j] < lo || in.q_rad[j] > hi) {
      s->faults.Raise(fw::Fault::kGiruJointLimit);
      s->safe_hold = true;
    }
  }

  // Operator command: a NaN sample is rejected, the last valid one is used instead.
  float x_cmd[3];
  float q4_cmd = in.q4_cmd_rad;
  if (AllFinite(in.x_cmd_m, 3) && std::isfinite(in.q4_cmd_rad)) {
    for (int k = 0; k < 3; ++k) {
      x_cmd[k] = in.x_cmd_m[k];
      s->x_cmd_last[k] = x_cmd[k];
    }
    s->q4_cmd_last = q4_cmd;
  } else {
    s->faults.Raise(fw::Fault::kGiruCommandInvalid);
    ++s->rejected_commands;
    out->command_rejected = true;
    for (int k = 0; k < 3; ++k) x_cmd[k] = s->x_cmd_last[k];
    q4_cmd = s->q4_cmd_last;
  }

  float q_d_new[kDof];
  for (int j = 0; j < kDof; ++j) q_d_new[j] = s->q_d[j];
  CubeOutput cube;
  CubeStep(c.cube, &s->cube, x_cmd, dt, &cube);
  out->braking = ApproachStep(c.cube, &s->approach, cube.x_d_m, dt, out->x_d_m);
  if (!s->safe_hold) {
    for (int k = 0; k < 3; ++k) out->force_n[k] = cube.force_n[k];
    // The operator's target is the gate for bad input: unreachable, or an elbow beyond its
    // limits, is held with no motion, as without the braking (the cheap half of the IK; q1
    // and q2 limits are met on the braked point, where the motion then stops).  The braked
    // point is what is tracked.
    const IkStatus gate = ReachableWithinElbowLimits(cube.x_d_m);
    IkSolutions<float> sol;
    const IkStatus st = gate != IkStatus::kOk ? gate : InverseGeometric(out->x_d_m, &sol);
    if (st == IkStatus::kJointLimits) {
      s->faults.Raise(fw::Fault::kGiruJointLimit);
      out->setpoint_held = true;
    } else if (st != IkStatus::kOk) {
      s->faults.Raise(fw::Fault::kGiruOutsideWorkspace);
      out->setpoint_held = true;
    } else if (NearestSolution(sol, s->q_d, true, q_d_new) < 0) {
      s->faults.Raise(fw::Fault::kGiruJointLimit);
      out->setpoint_held = true;
    }
    if (q4_cmd < Tables<float>::joint_min[3] || q4_cmd > Tables<float>::joint_max[3]) {
      s->faults.Raise(fw::Fault::kGiruJointLimit);
      out->setpoint_held = true;
    } else {
      q_d_new[3] = q4_cmd;
    }
    if (out->setpoint_held) {
      ++s->held_setpoints;
      for (int j = 0; j < kDof; ++j) q_d_new[j] = s->q_d[j];
    }
  }
  if (out->setpoint_held || s->safe_hold) {
    // What the controller really tracks is the held setpoint, not the refused target.
    Position(q_d_new, out->x_d_m);
    // ... and the braking continues from there, not from the refused point.
    ApproachReset(&s->approach, out->x_d_m);
  }

  // Desired velocity and acceleration by backward differences of the setpoint.
  const float inv_dt = 1.0F / dt;
  float w[kDof];
  for (int j = 0; j < kDof; ++j) {
    const float qd_new = (q_d_new[j] - s->q_d[j]) * inv_dt;
    const float qdd = c.acceleration_feedforward ? (qd_new - s->qd_d[j]) * inv_dt : 0.0F;
    s->q_d[j] = q_d_new[j];
    s->qd_d[j] = qd_new;
    // Fig. 4: PD in joint space on top of the desired acceleration.
    w[j] = qdd + c.kv * (qd_new - in.qd_rad_s[j]) + c.kp * (q_d_new[j] - in.q_rad[j]);
    out->q_d_rad[j] = q_d_new[j];
  }

  JointTrig<float> trig;
  ComputeTrig(in.q_rad, &trig);
  model.InverseDynamics(trig, in.qd_rad_s, w, out->tau_nm, true);  // eq. 4 with qdd := w
  for (int j = 0; j < kDof; ++j) {
    const float lim = c.torque_limit_nm[j];
    if (out->tau_nm[j] > lim) {
      out->tau_nm[j] = lim;
      out->saturated = true;
    } else if (out->tau_nm[j] < -lim) {
      out->tau_nm[j] = -lim;
      out->saturated = true;
    }
  }
  if (out->saturated) {
    s->faults.Raise(fw::Fault::kGiruTorqueSaturated);
    ++s->saturated_periods;
  }

  PositionFromTrig(trig.s, trig.c, out->x_m);
  float e2 = 0.0F;
  for (int k = 0; k < 3; ++k) {
    const float d = out->x_d_m[k] - out->x_m[k];
    e2 += d * d;
  }
  out->cart_error_m = std::sqrt(e2);
  out->mode = s->cube.mode;
  out->safe_hold = s->safe_hold;
}

}  // namespace giru
