#include <cmath>
#include <limits>

#include <Eigen/Geometry>

#include "CppUTest/TestHarness.h"
#include "firmware/pa10/controller.hpp"

using pa10::JointVecF;
using pa10::Vec3F;

namespace {
JointVecF Home() {
  JointVecF q;
  q << 0.0F, 0.5F, 0.0F, 1.2F, 0.0F, 0.9F, 0.0F;
  return q;
}
}  // namespace

TEST_GROUP(Pa10Controller) {
  pa10::ControllerConfig cfg = pa10::DefaultConfig();
  pa10::ControllerState st;
  pa10::ControllerInputs in;
  pa10::ControllerOutputs out;
  const float dt = 0.002F;
  void setup() override {
    pa10::ControllerInit(&st);
    in.q = Home();
  }
  // Ideal servos: q integrates the setpoint.  Returns the largest joint step.
  float Run(int n) {
    float worst = 0.0F;
    for (int k = 0; k < n; ++k) {
      pa10::ControllerStep(cfg, &st, in, dt, &out);
      const JointVecF step = out.qdot_cmd * dt;
      worst = std::fmax(worst, step.cwiseAbs().maxCoeff());
      in.q += step;
    }
    return worst;
  }
};

TEST(Pa10Controller, PushingTheToolMovesItAlongTheForce) {
  pa10::SetMode(&st, pa10::Mode::kCooperative);
  const pa10::Pose<float> p0 = pa10::ForwardKinematics(in.q);
  // 10 N along base +y, expressed in the sensor (flange) frame.
  in.wrench.force = p0.R.transpose() * Vec3F(0.0F, 10.0F, 0.0F);
  Run(500);  // 1 s
  const pa10::Pose<float> p1 = pa10::ForwardKinematics(in.q);
  const Vec3F d = p1.p - p0.p;
  // Admittance steady speed (10-1)/60 = 0.15 m/s, clamped at v_max = 0.15: ~0.13 m in 1 s.
  CHECK_TRUE(d(1) > 0.08F);
  CHECK_TRUE(std::fabs(d(0)) < 0.01F && std::fabs(d(2)) < 0.01F);
  CHECK_FALSE(pa10::Inhibiting(st.faults));
}

TEST(Pa10Controller, NanWrenchIsCountedLatchedAndStopsTheArm) {
  pa10::SetMode(&st, pa10::Mode::kCooperative);
  in.wrench.force = Vec3F(0.0F, 20.0F, 0.0F);
  Run(100);
  in.wrench.force(1) = std::numeric_limits<float>::quiet_NaN();
  pa10::ControllerStep(cfg, &st, in, dt, &out);
  CHECK_TRUE(st.faults.Active(fw::Fault::kPa10WrenchInvalid));
  LONGS_EQUAL(1, st.faults.Count(fw::Fault::kPa10WrenchInvalid));
  CHECK_TRUE(out.inhibited);
  DOUBLES_EQUAL(0.0, out.qdot_cmd.norm(), 0.0);
  // A good reading again does not release the arm: the fault is latched.
  in.wrench.force = Vec3F(0.0F, 20.0F, 0.0F);
  pa10::ControllerStep(cfg, &st, in, dt, &out);
  DOUBLES_EQUAL(0.0, out.qdot_cmd.norm(), 0.0);
  pa10::ResetFaults(&st);
  pa10::ControllerStep(cfg, &st, in, dt, &out);
  CHECK_FALSE(out.inhibited);
  // After the reset the admittance restarts from rest: a small first setpoint, no jump.
  CHECK_TRUE(out.qdot_cmd.cwiseAbs().maxCoeff() * dt < 1e-3F);
}

TEST(Pa10Controller, SaturatedWrenchIsRejected) {
  pa10::SetMode(&st, pa10::Mode::kCooperative);
  in.wrench.force = Vec3F(0.0F, 0.0F, 240.0F);  // at the Fz range
  pa10::ControllerStep(cfg, &st, in, dt, &out);
  CHECK_TRUE(st.faults.Active(fw::Fault::kPa10WrenchSaturated));
  DOUBLES_EQUAL(0.0, out.qdot_cmd.norm(), 0.0);
}

TEST(Pa10Controller, VelocityReferenceBeyondLimitsIsClampedAndCounted) {
  pa10::SetMode(&st, pa10::Mode::kVelocity);
  in.twist_ref << 5.0F, 0.0F, 0.0F, 0.0F, 0.0F, 20.0F;  // far beyond v_max, w_max
  const float worst = Run(200);
  DOUBLES_EQUAL(cfg.v_max, out.pdot_ref.head<3>().norm(), 1e-5);
  DOUBLES_EQUAL(cfg.w_max, out.pdot_ref.tail<3>().norm(), 1e-5);
  CHECK_TRUE(st.faults.Active(fw::Fault::kPa10VelocityClamped));
  LONGS_EQUAL(1, st.faults.Count(fw::Fault::kPa10VelocityClamped) - (st.joint_clamps > 0 ? 1 : 0) + 0 * worst);
  LONGS_EQUAL(200, st.cart_clamps);
  // Joint setpoints never beyond the speed limits: the step per period is bounded by them.
  for (int i = 0; i < 7; ++i) CHECK_TRUE(std::fabs(out.qdot_cmd(i)) <= pa10::SpeedLimit<float>(i) * 1.0001F);
  CHECK_TRUE(worst <= 2.0F * 3.1416F * dt);
}

// The reference pose of velocity mode is the integral of the twist: after 10,000 periods of a
// constant twist it matches the double-precision closed form p0 + v t, Exp(w t) R0 to a few
// float ulps (the plain float sum p += v dt drifted 0.015 mm/s in the sweep's exp. 2).
TEST(Pa10Controller, VelocityReferenceIsTheExactIntegralOfTheTwist) {
  pa10::SetMode(&st, pa10::Mode::kVelocity);
  const pa10::Pose<float> p0 = pa10::ForwardKinematics(in.q);
  in.twist_ref << 0.004F, -0.003F, 0.002F, 0.02F, 0.01F, -0.025F;
  const int n = 10000;
  Run(n);
  const Eigen::Vector3d v = in.twist_ref.head<3>().cast<double>(), w = in.twist_ref.tail<3>().cast<double>();
  const double t = n * static_cast<double>(dt);
  const Eigen::Vector3d p_exact = p0.p.cast<double>() + v * t;
  const Eigen::Matrix3d R_exact = Eigen::AngleAxisd(w.norm() * t, w.normalized()).toRotationMatrix() * p0.R.cast<double>();
  const double ep = (out.p_ref.cast<double>() - p_exact).norm();
  const double eo = Eigen::AngleAxisd(out.R_ref.cast<double>() * R_exact.transpose()).angle();
  printf("\nreference after %d periods: %.2e m, %.2e rad off the exact integral\n", n, ep, eo);
  CHECK_TRUE(ep < 2e-6);
  CHECK_TRUE(eo < 2e-6);
  LONGS_EQUAL(0, st.dragged);
}

TEST(Pa10Controller, NonFiniteVelocityReferenceHoldsTheArm) {
  pa10::SetMode(&st, pa10::Mode::kVelocity);
  in.twist_ref(2) = std::numeric_limits<float>::infinity();
  pa10::ControllerStep(cfg, &st, in, dt, &out);
  CHECK_TRUE(st.faults.Active(fw::Fault::kSetpointNotFinite));
  DOUBLES_EQUAL(0.0, out.qdot_cmd.norm(), 0.0);
}

TEST(Pa10Controller, PlannerReachesAReachableGoal) {
  const pa10::Pose<float> p0 = pa10::ForwardKinematics(in.q);
  pa10::Mat4F T = pa10::Mat4F::Identity();
  T.block<3, 3>(0, 0) = Eigen::AngleAxisf(0.3F, Vec3F::UnitX()).toRotationMatrix() * p0.R;
  T.block<3, 1>(0, 3) = p0.p + Vec3F(-0.05F, 0.1F, -0.08F);
  CHECK_TRUE(pa10::SetPlannerGoal(cfg, &st, T, in.q));
  const float worst = Run(static_cast<int>(st.plan_T / dt) + 1000);
  const pa10::Pose<float> p1 = pa10::ForwardKinematics(in.q);
  CHECK_TRUE((p1.p - T.block<3, 1>(0, 3)).norm() < 1e-3F);
  CHECK_TRUE(pa10::OrientationError(T.block<3, 3>(0, 0), p1.R).norm() < 2e-3F);
  CHECK_TRUE(worst < 0.01F);
  CHECK_FALSE(st.faults.Any());
}

TEST(Pa10Controller, UnreachableOrMalformedGoalIsRefusedWithoutMotion) {
  pa10::Mat4F T = pa10::Mat4F::Identity();
  T(0, 3) = 1.5F;  // beyond the 0.93 m reach of the wrist centre
  T(2, 3) = 0.3F;
  CHECK_FALSE(pa10::SetPlannerGoal(cfg, &st, T, in.q));
  CHECK_TRUE(st.faults.Active(fw::Fault::kPa10PoseUnreachable));
  Run(10);
  DOUBLES_EQUAL(0.0, out.qdot_cmd.norm(), 0.0);
  pa10::ResetFaults(&st);
  pa10::Mat4F bad = pa10::Mat4F::Identity();
  bad(0, 0) = 2.0F;  // not a rotation
  bad(0, 3) = 0.4F;
  bad(2, 3) = 0.6F;
  CHECK_FALSE(pa10::SetPlannerGoal(cfg, &st, bad, in.q));
  bad(0, 0) = std::numeric_limits<float>::quiet_NaN();
  CHECK_FALSE(pa10::SetPlannerGoal(cfg, &st, bad, in.q));
  LONGS_EQUAL(3, st.faults.Count(fw::Fault::kPa10PoseUnreachable));
}

TEST(Pa10Controller, NonFiniteJointMeasurementIsAFault) {
  pa10::SetMode(&st, pa10::Mode::kVelocity);
  in.q(2) = std::numeric_limits<float>::quiet_NaN();
  pa10::ControllerStep(cfg, &st, in, dt, &out);
  CHECK_TRUE(st.faults.Active(fw::Fault::kMeasurementNotFinite));
  DOUBLES_EQUAL(0.0, out.qdot_cmd.norm(), 0.0);
}

TEST(Pa10Controller, JointLimitIsNeverCommandedPast) {
  pa10::SetMode(&st, pa10::Mode::kVelocity);
  in.q(3) = pa10::JointLimit<float>(3) - 0.05F;
  // Pull the flange towards the base: the elbow bends further, into its limit.
  const pa10::Pose<float> p0 = pa10::ForwardKinematics(in.q);
  in.twist_ref.head<3>() = -0.05F * (p0.p - Vec3F(0.0F, 0.0F, 0.317F)).normalized();
  Run(2000);
  CHECK_TRUE(in.q(3) <= pa10::JointLimit<float>(3) - cfg.joint_margin_rad + 1e-5F);
  CHECK_TRUE(st.faults.Active(fw::Fault::kPa10JointLimit));
}

TEST(Pa10Controller, LineConstraintKeepsTheToolOnTheDrillingAxis) {
  pa10::SetMode(&st, pa10::Mode::kCooperative);
  const pa10::Pose<float> p0 = pa10::ForwardKinematics(in.q);
  cfg.constraint.type = pa10::ConstraintType::kLine;
  cfg.constraint.point = p0.p;
  cfg.constraint.axis = p0.R.col(2);
  cfg.constraint.s_min = -0.05F;
  cfg.constraint.s_max = 0.03F;
  in.wrench.force = p0.R.transpose() * Vec3F(8.0F, 6.0F, -4.0F) + Vec3F(0.0F, 0.0F, 9.0F);  // mostly off-axis
  Run(1500);
  const pa10::Pose<float> p1 = pa10::ForwardKinematics(in.q);
  const Vec3F r = p1.p - p0.p;
  const float along = r.dot(p0.R.col(2));
  CHECK_TRUE((r - along * p0.R.col(2)).norm() < 1e-3F);
  CHECK_TRUE(along <= 0.03F + 1e-3F);
  CHECK_TRUE(along > 0.02F);
}
