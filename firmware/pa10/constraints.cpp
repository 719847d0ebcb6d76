#include "firmware/pa10/constraints.hpp"

#include <cmath>

namespace pa10 {
namespace {

using V3 = Vec3<float>;

float Max3(float a, float b, float c) { return std::fmax(a, std::fmax(b, c)); }

// Generic SDF of an "extruded" shape from per-axis distances (box-style combination).
float Combine2(float a, float b) {
  const float oa = std::fmax(a, 0.0F);
  const float ob = std::fmax(b, 0.0F);
  return std::sqrt(oa * oa + ob * ob) + std::fmin(std::fmax(a, b), 0.0F);
}

V3 Gradient(const ConstraintConfig& c, const V3& p) {
  // Central differences: the primitives' SDFs are Lipschitz, 1 mm is far below their sizes and
  // far above float resolution at arm scale (~1e-7 m).
  const float h = 1e-3F;
  V3 g;
  for (int i = 0; i < 3; ++i) {
    V3 a = p;
    V3 b = p;
    a(i) += h;
    b(i) -= h;
    g(i) = (SignedDistance(c, a) - SignedDistance(c, b)) / (2.0F * h);
  }
  const float n = g.norm();
  if (n > 1e-6F) return g / n;
  return V3::Zero();
}

}  // namespace

float SignedDistance(const ConstraintConfig& c, const V3& p) {
  switch (c.type) {
    case ConstraintType::kSphere:
      return (p - c.point).norm() - c.radius;
    case ConstraintType::kCylinder: {
      const V3 r = p - c.point;
      const float h = r.dot(c.axis);
      const float rho = (r - h * c.axis).norm();
      return Combine2(rho - c.radius, std::fmax(-h, h - c.length));
    }
    case ConstraintType::kBox: {
      const V3 x = c.box_R.transpose() * (p - c.point);
      const V3 q = x.cwiseAbs() - c.half_extents;
      return q.cwiseMax(0.0F).norm() + std::fmin(Max3(q(0), q(1), q(2)), 0.0F);
    }
    case ConstraintType::kCone: {
      const V3 r = p - c.point;
      const float h = r.dot(c.axis);
      const float rho = (r - h * c.axis).norm();
      // Distance to the lateral surface (exact on the apex side of the normal), capped in height.
      const float lateral = rho * std::cos(c.half_angle) - h * std::sin(c.half_angle);
      return Max3(lateral, -h, h - c.length);
    }
    case ConstraintType::kPlane:
      return c.axis.dot(p - c.point);
    default:
      return -1.0F;
  }
}

void ClosestOnCurve(const ConstraintConfig& c, const V3& p, V3* closest, V3* tangent) {
  float best = 1e30F;
  *closest = c.curve_points > 0 ? c.curve[0] : V3::Zero();
  *tangent = V3::UnitZ();
  for (int i = 0; i + 1 < c.curve_points; ++i) {
    const V3 a = c.curve[i];
    const V3 d = c.curve[i + 1] - a;
    const float L2 = d.squaredNorm();
    if (!(L2 > 0.0F)) continue;
    float s = (p - a).dot(d) / L2;
    s = std::fmin(std::fmax(s, 0.0F), 1.0F);
    const V3 x = a + s * d;
    const float e = (p - x).squaredNorm();
    if (e < best) {
      best = e;
      *closest = x;
      *tangent = d / std::sqrt(L2);
    }
  }
}

bool ApplyConstraint(const ConstraintConfig& c, const V3& p, const V3& tool_z, float dt, V3* v, V3* w) {
  const V3 v0 = *v;
  const V3 w0 = *w;
  switch (c.type) {
    case ConstraintType::kNone:
      return false;
    case ConstraintType::kLine: {
      const float s = (p - c.point).dot(c.axis);
      const V3 on_line = c.point + s * c.axis;
      float vs = v->dot(c.axis);
      // Depth stop: no further travel beyond the ends (and no step: the limit is on velocity).
      if (s >= c.s_max && vs > 0.0F) vs = 0.0F;
      if (s <= c.s_min && vs < 0.0F) vs = 0.0F;
      if (vs > 0.0F && dt > 0.0F) vs = std::fmin(vs, std::fmax(c.s_max - s, 0.0F) / dt);
      if (vs < 0.0F && dt > 0.0F) vs = std::fmax(vs, -std::fmax(s - c.s_min, 0.0F) / dt);
      *v = vs * c.axis + c.pull_gain * (on_line - p);
      if (c.lock_orientation) {
        // Only spin about the axis, plus a pull aligning the tool z with the axis.
        *w = w->dot(c.axis) * c.axis + c.pull_gain * tool_z.cross(c.axis);
      }
      break;
    }
    case ConstraintType::kPlane: {
      // In-plane motion kept, the normal component removed, and a drift back onto the plane.
      const float d = c.axis.dot(p - c.point);
      *v = *v - v->dot(c.axis) * c.axis - c.pull_gain * d * c.axis;
      break;
    }
    case ConstraintType::kCurve: {
      V3 x;
      V3 t;
      ClosestOnCurve(c, p, &x, &t);
      *v = v->dot(t) * t + c.pull_gain * (x - p);
      break;
    }
    default: {
      const float d = SignedDistance(c, p);
      const V3 n = Gradient(c, p);
      const float vn = v->dot(n);
      if (d >= 0.0F) {
        // Outside (or on) the boundary: no outward motion, drift back in.
        if (vn > 0.0F) *v -= vn * n;
        *v -= c.pull_gain * d * n;
      } else if (dt > 0.0F && vn > -d / dt) {
        // Inside: outward speed limited so the next period ends on the boundary at most.
        *v -= (vn + d / dt) * n;
      }
      break;
    }
  }
  return (*v - v0).squaredNorm() > 0.0F || (*w - w0).squaredNorm() > 0.0F;
}

}  // namespace pa10
