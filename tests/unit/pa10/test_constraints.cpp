#include <cmath>
#include <random>

#include "CppUTest/TestHarness.h"
#include "firmware/pa10/constraints.hpp"

using V3 = pa10::Vec3<float>;

TEST_GROUP(Pa10Constraints) {
  pa10::ConstraintConfig c;
  std::mt19937 rng{99};
};

TEST(Pa10Constraints, LineKeepsOnlyTheAxialComponent) {
  c.type = pa10::ConstraintType::kLine;
  c.point = V3(0.5F, 0.0F, 0.3F);
  c.axis = V3(0.0F, 0.0F, -1.0F);
  V3 v(0.03F, -0.02F, -0.01F), w(0.1F, 0.2F, 0.3F);
  CHECK_TRUE(pa10::ApplyConstraint(c, c.point, V3::UnitZ(), 0.002F, &v, &w));
  DOUBLES_EQUAL(0.0, v(0), 1e-7);
  DOUBLES_EQUAL(0.0, v(1), 1e-7);
  DOUBLES_EQUAL(-0.01, v(2), 1e-7);
  // Off the line: pulled back perpendicular to it.
  V3 v2(0.0F, 0.0F, 0.0F);
  pa10::ApplyConstraint(c, c.point + V3(0.01F, 0.0F, 0.0F), V3::UnitZ(), 0.002F, &v2, &w);
  CHECK_TRUE(v2(0) < 0.0F);
}

TEST(Pa10Constraints, LineDepthStopHoldsAtTheEnd) {
  c.type = pa10::ConstraintType::kLine;
  c.point = V3::Zero();
  c.axis = V3::UnitX();
  c.s_min = 0.0F;
  c.s_max = 0.04F;  // 40 mm drilling depth
  V3 w = V3::Zero();
  V3 v(0.1F, 0.0F, 0.0F);
  pa10::ApplyConstraint(c, V3(0.0399F, 0.0F, 0.0F), V3::UnitZ(), 0.002F, &v, &w);
  DOUBLES_EQUAL(0.0001 / 0.002, v(0), 2e-3);  // only what is left of the travel in this period
  v = V3(0.01F, 0.0F, 0.0F);
  pa10::ApplyConstraint(c, V3(0.04F, 0.0F, 0.0F), V3::UnitZ(), 0.002F, &v, &w);
  DOUBLES_EQUAL(0.0, v(0), 1e-7);
  v = V3(-0.01F, 0.0F, 0.0F);  // withdrawing is allowed
  pa10::ApplyConstraint(c, V3(0.04F, 0.0F, 0.0F), V3::UnitZ(), 0.002F, &v, &w);
  DOUBLES_EQUAL(-0.01, v(0), 1e-7);
}

TEST(Pa10Constraints, LockedOrientationOnlySpinsAboutTheAxis) {
  c.type = pa10::ConstraintType::kLine;
  c.axis = V3::UnitZ();
  c.lock_orientation = true;
  V3 v = V3::Zero(), w(0.3F, -0.2F, 0.5F);
  pa10::ApplyConstraint(c, V3::Zero(), V3::UnitZ(), 0.002F, &v, &w);
  DOUBLES_EQUAL(0.0, w(0), 1e-7);
  DOUBLES_EQUAL(0.0, w(1), 1e-7);
  DOUBLES_EQUAL(0.5, w(2), 1e-7);
}

TEST(Pa10Constraints, CurveFollowsTheSegmentTangent) {
  c.type = pa10::ConstraintType::kCurve;
  c.curve[0] = V3(0, 0, 0);
  c.curve[1] = V3(0.1F, 0, 0);
  c.curve[2] = V3(0.1F, 0.1F, 0);
  c.curve_points = 3;
  V3 v(0.02F, 0.03F, 0.01F), w = V3::Zero();
  pa10::ApplyConstraint(c, V3(0.1F, 0.05F, 0), V3::UnitZ(), 0.002F, &v, &w);
  DOUBLES_EQUAL(0.0, v(0), 1e-6);
  DOUBLES_EQUAL(0.03, v(1), 1e-6);
  DOUBLES_EQUAL(0.0, v(2), 1e-6);
}

// Signed distances against brute-force membership tests on random points.
TEST(Pa10Constraints, SignedDistancesAgreeWithMembership) {
  std::uniform_real_distribution<float> u(-0.3F, 0.3F);
  pa10::ConstraintConfig prims[4];
  prims[0].type = pa10::ConstraintType::kSphere;
  prims[0].radius = 0.1F;
  prims[1].type = pa10::ConstraintType::kCylinder;
  prims[1].radius = 0.05F;
  prims[1].length = 0.2F;
  prims[2].type = pa10::ConstraintType::kBox;
  prims[2].half_extents = V3(0.1F, 0.05F, 0.2F);
  prims[3].type = pa10::ConstraintType::kCone;
  prims[3].half_angle = 0.3F;
  prims[3].length = 0.25F;
  for (int k = 0; k < 4; ++k) {
    for (int n = 0; n < 2000; ++n) {
      const V3 p(u(rng), u(rng), u(rng));
      bool inside = false;
      const float rho = std::sqrt(p(0) * p(0) + p(1) * p(1));
      switch (k) {
        case 0: inside = p.norm() < 0.1F; break;
        case 1: inside = rho < 0.05F && p(2) > 0 && p(2) < 0.2F; break;
        case 2: inside = std::fabs(p(0)) < 0.1F && std::fabs(p(1)) < 0.05F && std::fabs(p(2)) < 0.2F; break;
        case 3: inside = p(2) > 0 && p(2) < 0.25F && rho < p(2) * std::tan(0.3F); break;
      }
      const float d = pa10::SignedDistance(prims[k], p);
      if (std::fabs(d) > 1e-5F) CHECK_EQUAL(inside, d < 0.0F);
    }
  }
}

// Inside a primitive: the outward speed is limited so that the next period ends on the
// boundary; on/outside it, outward motion is removed and the tool drifts back in.
TEST(Pa10Constraints, PrimitiveNeverLetsTheToolOut) {
  c.type = pa10::ConstraintType::kSphere;
  c.point = V3::Zero();
  c.radius = 0.1F;
  const float dt = 0.002F;
  V3 p(0.0F, 0.0F, 0.0F);
  V3 w = V3::Zero();
  float worst = -1.0F;
  for (int k = 0; k < 5000; ++k) {
    V3 v(0.05F, 0.02F, 0.03F);  // the hand keeps pushing outwards
    pa10::ApplyConstraint(c, p, V3::UnitZ(), dt, &v, &w);
    p += v * dt;
    worst = std::fmax(worst, pa10::SignedDistance(c, p));
  }
  CHECK_TRUE(worst < 1e-4F);
  CHECK_TRUE(p.norm() > 0.099F);  // it slid along to the wall, not stopped short
}
