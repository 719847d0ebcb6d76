// `kin pa10 fk Q1 ... Q7` (rad): flange pose and geometric Jacobian of the PA10-7C
// (firmware/pa10/kinematics.hpp, double), metres, base frame, linear-velocity rows first.
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

#include "firmware/pa10/decomposition.hpp"
#include "firmware/pa10/kinematics.hpp"
#include "sim_board/apps/kin/kin.hpp"

namespace {
const char kUsage[] = "kin pa10 fk Q1 Q2 Q3 Q4 Q5 Q6 Q7   (joint angles in rad)";
}

int KinPa10(int argc, char** argv) {
  if (argc < 1) return kin::Usage(kUsage);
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
