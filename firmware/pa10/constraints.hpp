#pragma once
// Virtual constraints on the admittance output (paper section 4.1, after Kragic et al. 2005):
// the tool tip either moves along a line/curve (a drilling axis) or stays inside a primitive
// (sphere, cylinder, box, cone).  They act on the Cartesian velocity reference only, so the
// IK and the joint servos never see a step.
#include <Eigen/Core>
#include <cstdint>

#include "firmware/pa10/kinematics.hpp"

namespace pa10 {

// kPlane: the tool moves in the plane through `point` with unit normal `axis` (a planar
// fixture, the 2-D sibling of kLine: a cut along a plane); appended, so the numbers stay.
enum class ConstraintType : uint8_t { kNone = 0, kLine, kCurve, kSphere, kCylinder, kBox, kCone, kPlane };

constexpr int kMaxCurvePoints = 8;

struct ConstraintConfig {
  ConstraintType type = ConstraintType::kNone;
  Vec3<float> point = Vec3<float>::Zero();    // line point, sphere centre, cylinder base, box centre, cone apex (m)
  Vec3<float> axis = Vec3<float>::UnitZ();    // unit: line direction, cylinder/cone axis (into the cone), plane normal
  float radius = 0.0F;                        // m (sphere, cylinder)
  float length = 0.0F;                        // m: cylinder/cone height
  float s_min = -1e3F;                        // m: line travel limits along the axis (depth stop)
  float s_max = 1e3F;
  float half_angle = 0.0F;                    // rad (cone)
  Vec3<float> half_extents = Vec3<float>::Zero();  // m (box, in the box frame)
  Mat3<float> box_R = Mat3<float>::Identity();     // box frame in the base frame
  Vec3<float> curve[kMaxCurvePoints];         // polyline vertices (m)
  int curve_points = 0;
  float pull_gain = 5.0F;                     // 1/s: drift back onto the line / into the primitive
  bool lock_orientation = false;              // line: tool z kept on the axis, only spin about it
};

// Signed distance of p to the primitive boundary (m, negative inside); for a plane, the
// distance along its normal (negative behind it).
float SignedDistance(const ConstraintConfig& c, const Vec3<float>& p);

// Constrains the flange twist (v, w) at tool position p and tool z axis; dt is the period (s).
// Returns true when the constraint changed the velocity.
bool ApplyConstraint(const ConstraintConfig& c, const Vec3<float>& p, const Vec3<float>& tool_z,
                     float dt, Vec3<float>* v, Vec3<float>* w);

// Closest point of the polyline and its unit tangent.
void ClosestOnCurve(const ConstraintConfig& c, const Vec3<float>& p, Vec3<float>* closest,
                    Vec3<float>* tangent);

}  // namespace pa10
