#pragma once
// GIRU haptic controller: virtual-cube rule base (Fig. 6) -> inverse geometric model ->
// computed-torque control (Fig. 4-5), float, one call per haptic period.
//
//   tau = A(q) (qdd_d + Kv (qd_d - qd) + Kp (q_d - q)) + C(q, qd) qd + Q(q)
//
// evaluated as ONE recursive Newton-Euler pass with the commanded acceleration in place of
// qdd (paper eq. 4), so A, C and Q are never formed.  q_d comes from the IK of the cube's
// desired point (nearest solution to the previous setpoint, inside the soft joint limits);
// qd_d and qdd_d are backward differences of q_d over the period.
//
// Bad input and its safe response (each counted in the fault latch; latched until
// CtcResetFaults):
//   non-finite operator command      kGiruCommandInvalid    sample rejected, last valid kept
//   desired point outside workspace  kGiruOutsideWorkspace  setpoint held (no motion)
//   IK solutions beyond soft limits  kGiruJointLimit        setpoint held (no motion)
//   measured q beyond hard limits    kGiruJointLimit        safe hold: setpoint frozen until reset
//   non-finite measurement           kMeasurementNotFinite  zero torque until reset
//   |tau_j| > limit                  kGiruTorqueSaturated   torque clipped
#include <cstdint>

#include "firmware/core/fault.hpp"
#include "firmware/giru/giru_cube.hpp"
#include "firmware/giru/giru_dynamics.hpp"
#include "firmware/giru/giru_params.hpp"

namespace giru {

struct CtcConfig {
  float kp = 100000.0F;  // 1/s^2, paper section III
  float kv = 100.0F;     // 1/s
  float torque_limit_nm[kDof] = {static_cast<float>(kTorqueLimit[0]),
                                 static_cast<float>(kTorqueLimit[1]),
                                 static_cast<float>(kTorqueLimit[2]),
                                 static_cast<float>(kTorqueLimit[3])};
  bool acceleration_feedforward = true;  // qdd_d term on/off
  CubeConfig cube;
};

bool CtcConfigValid(const CtcConfig& c);

struct CtcInput {
  float x_cmd_m[3];     // operator's Cartesian command (end-effector point, frame 0)
  float q4_cmd_rad;     // operator's roll of the handle (not constrained by the cube)
  float q_rad[kDof];    // measured joint positions
  float qd_rad_s[kDof]; // measured joint velocities
};

struct CtcOutput {
  float tau_nm[kDof];
  float q_d_rad[kDof];
  float x_d_m[3];         // desired point after the rule base and the braking for the faces
  float x_m[3];           // measured end-effector point (FK of q)
  float force_n[3];       // force fed back to the operator
  float cart_error_m;     // |x_d - x|
  CubeMode mode;
  bool command_rejected;  // this period's command was not used
  bool setpoint_held;     // IK refused the target: q_d kept
  bool saturated;
  bool braking;           // the desired point was braked for a face this period
  bool safe_hold;         // latched hold (hard limit / bad measurement)
};

struct CtcState {
  bool initialised = false;
  bool safe_hold = false;
  bool zero_torque = false;
  float q_d[kDof] = {};
  float qd_d[kDof] = {};
  float x_cmd_last[3] = {};
  float q4_cmd_last = 0.0F;
  CubeState cube;
  ApproachState approach;  // the desired point braked for the faces (walls at speed)
  fw::FaultLatch faults;
  uint32_t periods = 0;
  uint32_t rejected_commands = 0;
  uint32_t held_setpoints = 0;
  uint32_t saturated_periods = 0;
};

// Starts the controller at the measured configuration (setpoint = measurement).
void CtcInit(CtcState* s, const float q_rad[kDof]);

// One haptic period; dt in seconds (> 0).
void CtcStep(const CtcConfig& c, CtcState* s, const Dynamics<float>& model, const CtcInput& in,
             float dt, CtcOutput* out);

// Explicit reset of the latched faults and of the safe hold; the setpoint restarts at the
// measured configuration.
void CtcResetFaults(CtcState* s, const float q_rad[kDof]);

}  // namespace giru
