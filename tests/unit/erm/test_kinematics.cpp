// ERM kinematics (section 5.1, eqs. 14-15) against independent computations: a chain of
// homogeneous transforms (Eigen, double), numeric derivatives, round trips.
#include <Eigen/Geometry>
#include <cmath>

#include "CppUTest/TestHarness.h"
#include "firmware/erm/erm_kinematics.hpp"

using erm::ArmJoints;
using erm::Vec3;

namespace {
const erm::ErmRobot kRobot;

// Independent FK: base -> translate d1 -> rot z th2 -> translate l2 -> rot z th3 -> translate l3.
Eigen::Vector3d ChainFk(double d1, double t2, double t3) {
  Eigen::Affine3d t = Eigen::Translation3d(0, 0, d1) * Eigen::AngleAxisd(t2, Eigen::Vector3d::UnitZ()) *
                      Eigen::Translation3d(kRobot.l2_mm, 0, 0) * Eigen::AngleAxisd(t3, Eigen::Vector3d::UnitZ()) *
                      Eigen::Translation3d(kRobot.l3_mm, 0, 0);
  return t.translation();
}

// Independent optic direction: rotate the wrist frame by theta4 about z, then the optic (which
// at theta5 = 0 points up from the fulcrum along +z) by theta5 about the wrist's y axis.  With
// beta = -theta5 this must equal (sin b cos a, sin b sin a, cos b).
Eigen::Vector3d ChainOptic(double t2, double t3, double t4, double t5) {
  const Eigen::Matrix3d rz = Eigen::AngleAxisd(t2 + t3 + t4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const Eigen::Matrix3d ry = Eigen::AngleAxisd(-t5, Eigen::Vector3d::UnitY()).toRotationMatrix();
  return rz * ry * Eigen::Vector3d::UnitZ();
}
}  // namespace

TEST_GROUP(ErmKinematics){};

TEST(ErmKinematics, WristCentreMatchesTransformChain) {
  for (double t2 = -1.5; t2 <= 1.5; t2 += 0.37) {
    for (double t3 = -2.9; t3 <= 2.9; t3 += 0.41) {
      const ArmJoints<double> q{123.0, t2, t3};
      const Vec3<double> w = erm::WristCentre(kRobot, q);
      const Eigen::Vector3d e = ChainFk(123.0, t2, t3);
      DOUBLES_EQUAL(e.x(), w.x, 1e-9);
      DOUBLES_EQUAL(e.y(), w.y, 1e-9);
      DOUBLES_EQUAL(e.z(), w.z, 1e-12);
    }
  }
}

TEST(ErmKinematics, InverseKinematicsRoundTripBothElbows) {
  for (double t2 = -1.5; t2 <= 1.5; t2 += 0.1) {
    for (double t3 = 0.09; t3 <= 2.96; t3 += 0.13) {
      for (double sign = -1; sign <= 1; sign += 2) {
        const ArmJoints<double> q{250.0, t2, sign * t3};
        ArmJoints<double> back;
        CHECK(erm::ArmIk(kRobot, erm::WristCentre(kRobot, q), sign, &back) == erm::IkStatus::kOk);
        DOUBLES_EQUAL(q.theta2_rad, back.theta2_rad, 1e-9);
        DOUBLES_EQUAL(q.theta3_rad, back.theta3_rad, 1e-9);
        DOUBLES_EQUAL(q.d1_mm, back.d1_mm, 1e-12);
      }
    }
  }
}

TEST(ErmKinematics, InverseKinematicsRefusesUnreachableAndLimits) {
  ArmJoints<double> q;
  CHECK(erm::ArmIk(kRobot, Vec3<double>{1000.0, 0.0, 100.0}, 1.0, &q) == erm::IkStatus::kOutOfReach);
  // Reachable only with theta3 < 5 deg (nearly stretched).
  CHECK(erm::ArmIk(kRobot, Vec3<double>{967.5, 0.0, 100.0}, 1.0, &q) == erm::IkStatus::kJointLimit);
  // theta2 beyond 90 deg: a point behind the base.
  CHECK(erm::ArmIk(kRobot, Vec3<double>{-600.0, -100.0, 100.0}, 1.0, &q) == erm::IkStatus::kJointLimit);
  CHECK(erm::ArmIk(kRobot, Vec3<double>{600.0, 0.0, 600.0}, 1.0, &q) == erm::IkStatus::kJointLimit);
  CHECK(erm::ArmIk(kRobot, Vec3<double>{NAN, 0.0, 100.0}, 1.0, &q) == erm::IkStatus::kNotFinite);
}

TEST(ErmKinematics, PlanarJacobianMatchesNumericDerivative) {  // ERM eq. 15
  const double h = 1e-6;
  for (double t2 = -1.4; t2 <= 1.4; t2 += 0.35) {
    for (double t3 = 0.1; t3 <= 2.9; t3 += 0.4) {
      const erm::Jacobian2<double> j = erm::PlanarJacobian(kRobot, t2, t3);
      const Eigen::Vector3d d2 = (ChainFk(0, t2 + h, t3) - ChainFk(0, t2 - h, t3)) / (2 * h);
      const Eigen::Vector3d d3 = (ChainFk(0, t2, t3 + h) - ChainFk(0, t2, t3 - h)) / (2 * h);
      DOUBLES_EQUAL(d2.x(), j.j11, 1e-5);
      DOUBLES_EQUAL(d2.y(), j.j21, 1e-5);
      DOUBLES_EQUAL(d3.x(), j.j12, 1e-5);
      DOUBLES_EQUAL(d3.y(), j.j22, 1e-5);
    }
  }
}

TEST(ErmKinematics, JointRatesInvertTheJacobian) {
  const ArmJoints<double> q{200.0, 0.3, 1.1};
  const Vec3<double> wd{12.0, -7.0, 3.0};
  const ArmJoints<double> qd = erm::ArmJointRates(kRobot, q, wd);
  const erm::Jacobian2<double> j = erm::PlanarJacobian(kRobot, q.theta2_rad, q.theta3_rad);
  DOUBLES_EQUAL(wd.x, j.j11 * qd.theta2_rad + j.j12 * qd.theta3_rad, 1e-9);
  DOUBLES_EQUAL(wd.y, j.j21 * qd.theta2_rad + j.j22 * qd.theta3_rad, 1e-9);
  DOUBLES_EQUAL(wd.z, qd.d1_mm, 1e-12);
}

TEST(ErmKinematics, FastIkWithRatesAgreesWithReference) {
  for (double t2 = -1.4; t2 <= 1.4; t2 += 0.2) {
    for (double t3 = -2.9; t3 <= 2.9; t3 += 0.3) {
      if (std::fabs(t3) < 0.1) continue;
      const double sign = t3 < 0 ? -1 : 1;
      const ArmJoints<double> q{300.0, t2, t3};
      const Vec3<double> w = erm::WristCentre(kRobot, q);
      const Vec3<double> wd{5.0, 9.0, -2.0};
      ArmJoints<double> a, ad;
      CHECK(erm::ArmIkWithRates(kRobot, w, wd, sign, &a, &ad) == erm::IkStatus::kOk);
      const ArmJoints<double> ref_rates = erm::ArmJointRates(kRobot, q, wd);
      DOUBLES_EQUAL(t2, a.theta2_rad, 1e-9);
      DOUBLES_EQUAL(t3, a.theta3_rad, 1e-9);
      DOUBLES_EQUAL(ref_rates.theta2_rad, ad.theta2_rad, 1e-9);
      DOUBLES_EQUAL(ref_rates.theta3_rad, ad.theta3_rad, 1e-9);
      DOUBLES_EQUAL(ref_rates.d1_mm, ad.d1_mm, 1e-12);
      // The float version used on target stays close.
      ArmJoints<float> af, adf;
      const Vec3<float> wf{static_cast<float>(w.x), static_cast<float>(w.y), static_cast<float>(w.z)};
      const Vec3<float> wdf{5.0F, 9.0F, -2.0F};
      CHECK(erm::ArmIkWithRates(kRobot, wf, wdf, static_cast<float>(sign), &af, &adf) == erm::IkStatus::kOk);
      DOUBLES_EQUAL(t2, af.theta2_rad, 2e-4);
      DOUBLES_EQUAL(t3, af.theta3_rad, 2e-4);
    }
  }
}

TEST(ErmKinematics, Eq14OpticDirectionMatchesWristChain) {  // ERM eq. 14
  for (double t4 = -1.0; t4 <= 1.0; t4 += 0.4) {
    for (double t5 = 0.1; t5 <= 1.3; t5 += 0.3) {
      const double t2 = 0.2, t3 = 1.0;
      const double a = erm::AlphaFromEncoders(t2, t3, t4), b = erm::BetaFromEncoders(t5);
      DOUBLES_EQUAL(t2 + t3 + t4, a, 1e-15);
      DOUBLES_EQUAL(-t5, b, 1e-15);
      const Vec3<double> n = erm::OpticDirection(a, b);
      const Eigen::Vector3d e = ChainOptic(t2, t3, t4, t5);
      DOUBLES_EQUAL(e.x(), n.x, 1e-12);
      DOUBLES_EQUAL(e.y(), n.y, 1e-12);
      DOUBLES_EQUAL(e.z(), n.z, 1e-12);
    }
  }
}

TEST(ErmKinematics, WristFromFulcrumIsReadBackByEq14) {
  const ArmJoints<double> q{260.0, -0.4, 1.5};
  const Vec3<double> w = erm::WristCentre(kRobot, q);
  const erm::Spherical<double> s{0.3, -0.84, 210.0};
  const Vec3<double> f = erm::Sub(w, erm::Scale(erm::OpticDirection(s.alpha_rad, s.beta_rad), s.rho_mm));
  double t4 = 0, t5 = 0;
  erm::WristFromFulcrum(kRobot, q, f, &t4, &t5);
  DOUBLES_EQUAL(s.alpha_rad, erm::AlphaFromEncoders(q.theta2_rad, q.theta3_rad, t4), 1e-12);
  DOUBLES_EQUAL(s.beta_rad, erm::BetaFromEncoders(t5), 1e-12);
  // The fulcrum estimated with the true rho is the true fulcrum.
  const Vec3<double> fe = erm::FulcrumFromRho(w, erm::OpticDirection(s.alpha_rad, s.beta_rad), s.rho_mm);
  DOUBLES_EQUAL(f.x, fe.x, 1e-9);
  DOUBLES_EQUAL(f.y, fe.y, 1e-9);
  DOUBLES_EQUAL(f.z, fe.z, 1e-9);
  // And the sphere about it returns the wrist centre.
  const Vec3<double> wb = erm::WristOnSphere(f, erm::SphericalFromVector(erm::Sub(w, f)));
  DOUBLES_EQUAL(w.x, wb.x, 1e-9);
  DOUBLES_EQUAL(w.y, wb.y, 1e-9);
  DOUBLES_EQUAL(w.z, wb.z, 1e-9);
}

TEST(ErmKinematics, OpticDirectionDerivativesAreNumeric) {
  const double a = 0.4, b = -0.7, h = 1e-6;
  const erm::OpticFrame<double> fr = erm::OpticDirectionWithDerivatives(a, b);
  const Vec3<double> n = erm::OpticDirection(a, b);
  DOUBLES_EQUAL(n.x, fr.n.x, 1e-15);
  DOUBLES_EQUAL(n.y, fr.n.y, 1e-15);
  DOUBLES_EQUAL(n.z, fr.n.z, 1e-15);
  const Vec3<double> da = fr.d_alpha, db = fr.d_beta;
  const Vec3<double> na = erm::Scale(erm::Sub(erm::OpticDirection(a + h, b), erm::OpticDirection(a - h, b)), 1 / (2 * h));
  const Vec3<double> nb = erm::Scale(erm::Sub(erm::OpticDirection(a, b + h), erm::OpticDirection(a, b - h)), 1 / (2 * h));
  DOUBLES_EQUAL(na.x, da.x, 1e-8);
  DOUBLES_EQUAL(na.y, da.y, 1e-8);
  DOUBLES_EQUAL(na.z, da.z, 1e-8);
  DOUBLES_EQUAL(nb.x, db.x, 1e-8);
  DOUBLES_EQUAL(nb.y, db.y, 1e-8);
  DOUBLES_EQUAL(nb.z, db.z, 1e-8);
}
