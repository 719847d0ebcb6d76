// `kin pa10 fk Q1 ... Q7` (rad): flange pose and geometric Jacobian of the PA10-7C
// (firmware/pa10/kinematics.hpp, double), metres, base frame, linear-velocity rows first.
// `kin pa10 ik SOLVER Q1 ... Q7 VX VY VZ WX WY WZ`: one IK step (firmware/pa10/ik.hpp, double,
// the controller's defaults): joint velocity, its primary and null-space parts, the weighted
// singular values, the eq. 15/16 weight and the applied damping per singular value, and the
// twist the step realises (J qdot) with its relative error.
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include <string>

#include "firmware/pa10/decomposition.hpp"
#include "firmware/pa10/ik.hpp"
#include "firmware/pa10/kinematics.hpp"
#include "sim_board/apps/kin/kin.hpp"

namespace {
const char kUsage[] =
    "kin pa10 fk Q1 Q2 Q3 Q4 Q5 Q6 Q7   (joint angles in rad)\n"
    "       kin pa10 ik adaptive|pinv|dls Q1 ... Q7 VX VY VZ WX WY WZ   (rad; twist in m/s, rad/s, base frame)";

bool ParseVector(char** argv, int n, double* out) {
  for (int i = 0; i < n; ++i) {
    if (!kin::ParseDouble(argv[i], &out[i])) return false;
  }
  return true;
}

nlohmann::json Array(const double* v, int n) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < n; ++i) a.push_back(v[i]);
  return a;
}

int IkVerb(int argc, char** argv) {
  if (argc != 2 + pa10::kJoints + pa10::kTask) return kin::Usage(kUsage);
  pa10::IkConfig<double> c;
  pa10::DefaultPotentials(&c);
  c.scale_law = pa10::ScaleLaw::kConditionScaled;  // as pa10::DefaultConfig()
  const std::string solver = argv[1];
  if (solver == "adaptive") c.solver = pa10::Solver::kAdaptiveDls;
  else if (solver == "pinv") c.solver = pa10::Solver::kPseudoinverse;
  else if (solver == "dls") c.solver = pa10::Solver::kConstantDls;
  else return kin::Usage(kUsage);
  double v[pa10::kJoints + pa10::kTask];
  if (!ParseVector(argv + 2, pa10::kJoints + pa10::kTask, v)) return kin::Usage(kUsage);
  pa10::JointVec<double> q;
  pa10::Twist<double> p;
  for (int i = 0; i < pa10::kJoints; ++i) q(i) = v[i];
  for (int i = 0; i < pa10::kTask; ++i) p(i) = v[pa10::kJoints + i];
  pa10::IkState<double> st;
  pa10::IkResult<double> r;
  pa10::Jacobian<double> J;
  pa10::IkStep(c, &st, q, p, &r, &J);
  const pa10::Twist<double> done = J * r.primary;
  nlohmann::json o;
  o["solver"] = solver;
  o["qdot"] = Array(r.qdot.data(), pa10::kJoints);
  o["primary"] = Array(r.primary.data(), pa10::kJoints);
  o["null_space"] = Array(r.null.data(), pa10::kJoints);
  o["task_length_m"] = c.task_length;
  o["sigma_weighted"] = Array(r.sigma, pa10::kTask);
  o["damping_eq15"] = Array(r.w, pa10::kTask);
  o["damping_applied"] = Array(r.w_applied, pa10::kTask);
  o["rank"] = r.rank;
  o["condition"] = r.condition;
  o["realised_twist"] = Array(done.data(), pa10::kTask);
  const double n = p.norm();
  o["realisation_error"] = n > 0.0 ? (done - p).norm() / n : 0.0;
  std::printf("%s\n", o.dump().c_str());
  return 0;
}

}  // namespace

int KinPa10(int argc, char** argv) {
  if (argc < 1) return kin::Usage(kUsage);
  if (std::strcmp(argv[0], "ik") == 0) return IkVerb(argc, argv);
  if (std::strcmp(argv[0], "fk") != 0) return kin::Usage(kUsage);
  if (argc != 1 + pa10::kJoints) return kin::Usage(kUsage);
  pa10::JointVec<double> q;
  for (int i = 0; i < pa10::kJoints; ++i) {
    double v = 0.0;
    if (!kin::ParseDouble(argv[1 + i], &v)) return kin::Usage(kUsage);
    q(i) = v;
  }
  pa10::Frames<double> f;
  pa10::ComputeFrames(q, &f);
  pa10::Jacobian<double> J;
  pa10::GeometricJacobian(f, &J);
  nlohmann::json o;
  o["position"] = {f.o[pa10::kJoints](0), f.o[pa10::kJoints](1), f.o[pa10::kJoints](2)};
  nlohmann::json R = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) R.push_back({f.R(r, 0), f.R(r, 1), f.R(r, 2)});
  o["rotation"] = R;
  nlohmann::json Jj = nlohmann::json::array();
  for (int r = 0; r < pa10::kTask; ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (int c = 0; c < pa10::kJoints; ++c) row.push_back(J(r, c));
    Jj.push_back(row);
  }
  o["jacobian"] = Jj;
  o["manipulability"] = pa10::Manipulability(J);
  std::printf("%s\n", o.dump().c_str());
  return 0;
}
