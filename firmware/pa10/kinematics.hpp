#pragma once
// PA10-7C kinematics: standard Denavit-Hartenberg model (DESIGN.md §5, paper Fig. 9),
// forward kinematics, 6x7 geometric Jacobian, manipulability (eq. 24) and condition number
// (eq. 25).  Templated on the scalar: double for the 1e-9 host tests, float on the target.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace pa10 {

constexpr int kJoints = 7;
constexpr int kTask = 6;

template <typename T>
using JointVec = Eigen::Matrix<T, kJoints, 1>;
template <typename T>
using Twist = Eigen::Matrix<T, kTask, 1>;  // (v [m/s]; w [rad/s]) in the base frame
template <typename T>
using Jacobian = Eigen::Matrix<T, kTask, kJoints>;
template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// Standard DH, a_i = 0 for every link: A_i = RotZ(q_i) TransZ(d_i) RotX(alpha_i).
// d in metres; alpha is -90, 90, -90, 90, -90, 90, 0 deg, so sin(alpha) is +-1 and
// cos(alpha) is 0 except the last (1): stored as integers to keep the hot path exact.
constexpr double kD[kJoints] = {0.317, 0.0, 0.450, 0.0, 0.480, 0.0, 0.070};
constexpr int kSinAlpha[kJoints] = {-1, 1, -1, 1, -1, 1, 0};
constexpr int kCosAlpha[kJoints] = {0, 0, 0, 0, 0, 0, 1};

// Joint limits (PA10-7C datasheet-like values, our statement; the paper gives none):
//   S1 +-177, S2 +-91, S3 +-174, E1 +-137, E2 +-255, W1 +-165, W2 +-255 deg;
//   speed S1,S2 1 rad/s, S3,E1 2 rad/s, E2,W1,W2 2*pi rad/s (57, 114, 360 deg/s).
constexpr double kDegToRad = 0.017453292519943295;
constexpr double kLimitDeg[kJoints] = {177.0, 91.0, 174.0, 137.0, 255.0, 165.0, 255.0};
constexpr double kSpeedLimit[kJoints] = {1.0, 1.0, 2.0, 2.0, 6.283185307179586, 6.283185307179586,
                                         6.283185307179586};  // rad/s

template <typename T>
T JointLimit(int i) {
  return static_cast<T>(kLimitDeg[i] * kDegToRad);
}
template <typename T>
T SpeedLimit(int i) {
  return static_cast<T>(kSpeedLimit[i]);
}

template <typename T>
struct Pose {
  Vec3<T> p = Vec3<T>::Zero();            // m, flange origin in the base frame
  Mat3<T> R = Mat3<T>::Identity();        // flange orientation in the base frame
};

// Frame origins and z axes of frames 0..7 (frame 0 = base), the ingredients of both FK and J.
template <typename T>
struct Frames {
  Vec3<T> o[kJoints + 1];
  Vec3<T> z[kJoints + 1];
  Mat3<T> R;  // rotation of frame 7
};

template <typename T>
void ComputeFrames(const JointVec<T>& q, Frames<T>* f) {
  Mat3<T> R = Mat3<T>::Identity();
  Vec3<T> o = Vec3<T>::Zero();
  f->o[0] = o;
  f->z[0] = R.col(2);
  for (int i = 0; i < kJoints; ++i) {
    const T c = std::cos(q(i));
    const T s = std::sin(q(i));
    const T sa = static_cast<T>(kSinAlpha[i]);
    const T ca = static_cast<T>(kCosAlpha[i]);
    // Columns of A_i's rotation: x = (c, s, 0), y = (-s ca, c ca, sa), z = (s sa, -c sa, ca).
    const Vec3<T> x = R.col(0) * c + R.col(1) * s;
    const Vec3<T> y0 = R.col(1) * c - R.col(0) * s;  // RotZ(q) y axis
    const Vec3<T> zprev = R.col(2);
    o = o + zprev * static_cast<T>(kD[i]);
    const Vec3<T> y = y0 * ca + zprev * sa;
    const Vec3<T> z = zprev * ca - y0 * sa;
    R.col(0) = x;
    R.col(1) = y;
    R.col(2) = z;
    f->o[i + 1] = o;
    f->z[i + 1] = z;
  }
  f->R = R;
}

template <typename T>
Pose<T> ForwardKinematics(const JointVec<T>& q) {
  Frames<T> f;
  ComputeFrames(q, &f);
  Pose<T> pose;
  pose.p = f.o[kJoints];
  pose.R = f.R;
  return pose;
}

// Geometric Jacobian of the flange: column i = (z_{i-1} x (o_7 - o_{i-1}); z_{i-1}).
template <typename T>
void GeometricJacobian(const Frames<T>& f, Jacobian<T>* J) {
  const Vec3<T>& on = f.o[kJoints];
  for (int i = 0; i < kJoints; ++i) {
    J->template block<3, 1>(0, i) = f.z[i].cross(on - f.o[i]);
    J->template block<3, 1>(3, i) = f.z[i];
  }
}

template <typename T>
Jacobian<T> GeometricJacobian(const JointVec<T>& q) {
  Frames<T> f;
  ComputeFrames(q, &f);
  Jacobian<T> J;
  GeometricJacobian(f, &J);
  return J;
}

// Paper eq. 24: psi = sqrt(det(J J^T)) (= product of the singular values).
template <typename T>
T Manipulability(const Jacobian<T>& J) {
  const Eigen::Matrix<T, kTask, kTask> A = J * J.transpose();
  const T d = A.determinant();
  return d > T(0) ? std::sqrt(d) : T(0);
}

// Paper eq. 25: kappa = sigma_1 / sigma_m; infinite when sigma_m == 0.
template <typename T>
T ConditionNumber(T sigma_max, T sigma_min) {
  if (!(sigma_min > T(0))) return static_cast<T>(HUGE_VAL);
  return sigma_max / sigma_min;
}

// Position of the wrist centre (frame 5 origin = intersection of the wrist axes) and of the
// shoulder centre: their distance fixes the elbow angle |q4| (the arm is S-R-S).
constexpr double kShoulderHeight = 0.317;  // m
constexpr double kUpperArm = 0.450;        // m
constexpr double kForearm = 0.480;         // m
constexpr double kFlange = 0.070;          // m

}  // namespace pa10
