#include <cmath>
#include <random>

#include "CppUTest/TestHarness.h"
#include <Eigen/Geometry>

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

// Plane: the in-plane velocity is kept, the normal one removed, and a point off the plane
// drifts back along the normal at pull_gain times its distance.
TEST(Pa10Constraints, PlaneKeepsTheInPlaneMotionAndPullsBackOn) {
  c.type = pa10::ConstraintType::kPlane;
  c.point = V3(0.4F, 0.1F, 0.5F);
  c.axis = V3(1.0F, 1.0F, 1.0F).normalized();
  const V3 v_in(0.03F, -0.02F, 0.05F);
  const V3 n = c.axis;
  // Expected from components computed independently: a tangent basis of the plane.
  const V3 t1 = V3(1.0F, -1.0F, 0.0F).normalized();
  const V3 t2 = n.cross(t1);
  const V3 expect = v_in.dot(t1) * t1 + v_in.dot(t2) * t2;
  V3 v = v_in, w = V3::Zero();
  CHECK_TRUE(pa10::ApplyConstraint(c, c.point, V3::UnitZ(), 0.002F, &v, &w));
  for (int i = 0; i < 3; ++i) DOUBLES_EQUAL(expect(i), v(i), 1e-6);
  const V3 off = c.point + t1 * 0.02F + n * 0.003F;  // 3 mm in front of the plane
  DOUBLES_EQUAL(0.003, pa10::SignedDistance(c, off), 1e-6);
  v = v_in;
  pa10::ApplyConstraint(c, off, V3::UnitZ(), 0.002F, &v, &w);
  DOUBLES_EQUAL(-c.pull_gain * 0.003, v.dot(n), 1e-6);
}

// A box with an orientation: its signed distance against membership tested in the box's own
// frame, the point rotated by an independently built rotation (Rz Ry Rx by angle-axis).
TEST(Pa10Constraints, OrientedBoxSignedDistanceAgreesWithMembership) {
  std::uniform_real_distribution<float> u(-0.3F, 0.3F);
  c.type = pa10::ConstraintType::kBox;
  c.point = V3(0.5F, -0.1F, 0.6F);
  c.half_extents = V3(0.12F, 0.05F, 0.2F);
  const Eigen::Matrix3f R = (Eigen::AngleAxisf(0.6F, V3::UnitZ()) * Eigen::AngleAxisf(-0.4F, V3::UnitY()) *
                             Eigen::AngleAxisf(0.9F, V3::UnitX())).toRotationMatrix();
  c.box_R = R;
  int inside_count = 0;
  for (int n = 0; n < 4000; ++n) {
    const V3 local(u(rng), u(rng), u(rng));
    const V3 p = c.point + R * local;
    const bool inside = std::fabs(local(0)) < 0.12F && std::fabs(local(1)) < 0.05F && std::fabs(local(2)) < 0.2F;
    inside_count += inside ? 1 : 0;
    const float d = pa10::SignedDistance(c, p);
    if (std::fabs(d) > 1e-5F) CHECK_EQUAL(inside, d < 0.0F);
  }
  CHECK(inside_count > 100);
  // The same box unrotated gives a different answer somewhere: the orientation is used.
  const V3 p = c.point + R * V3(0.11F, 0.0F, 0.0F);  // inside, near the rotated x face
  CHECK(pa10::SignedDistance(c, p) < 0.0F);
  pa10::ConstraintConfig flat = c;
  flat.box_R = Eigen::Matrix3f::Identity();
  CHECK(pa10::SignedDistance(flat, p) != pa10::SignedDistance(c, p));
}
