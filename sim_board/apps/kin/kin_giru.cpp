// kin giru fk Q1 Q2 Q3 Q4   (rad)  -> {"position":[x,y,z],"rotation":[[..],[..],[..]]} (m)
// kin giru ik X Y Z         (m)    -> [[q1,q2,q3], ...] all solutions (rad), or exit 3 with
//                                     the reason on stderr if the point is unreachable.
// The firmware's double instantiation of the GIRU geometric models (Table 1, eq. 2-3).
#include <cstdio>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>

#include "firmware/giru/giru_kinematics.hpp"
#include "sim_board/apps/kin/kin.hpp"

namespace {
const char kUsage[] = "kin giru fk Q1 Q2 Q3 Q4 | kin giru ik X Y Z";
// atan2(-0, u) is -0: print it as 0.
double Clean(double v) { return v == 0.0 ? 0.0 : v; }
}  // namespace

int KinGiru(int argc, char** argv) {
  if (argc < 1) return kin::Usage(kUsage);
  const char* verb = argv[0];
  if (std::strcmp(verb, "fk") == 0) {
    if (argc != 5) return kin::Usage(kUsage);
    double q[giru::kDof];
    for (int j = 0; j < giru::kDof; ++j) {
      if (!kin::ParseDouble(argv[1 + j], &q[j])) return kin::Usage(kUsage);
    }
    const giru::Frame<double> f = giru::ForwardGeometric(q);
    nlohmann::json out;
    out["position"] = {f.p[0], f.p[1], f.p[2]};
    nlohmann::json rot = nlohmann::json::array();
    for (int i = 0; i < 3; ++i) rot.push_back({f.R[i][0], f.R[i][1], f.R[i][2]});
    out["rotation"] = rot;
    std::cout << out.dump() << "\n";
    return 0;
  }
  if (std::strcmp(verb, "ik") == 0) {
    if (argc != 4) return kin::Usage(kUsage);
    double p[3];
    for (int k = 0; k < 3; ++k) {
      if (!kin::ParseDouble(argv[1 + k], &p[k])) return kin::Usage(kUsage);
    }
    giru::IkSolutions<double> sol;
    const giru::IkStatus st = giru::InverseGeometric(p, &sol);
    if (st != giru::IkStatus::kOk) {
      const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
      std::fprintf(stderr,
                   "kin giru ik: unreachable: (%g, %g, %g) m, |p| = %g m; the reachable set "
                   "needs R5-R2 <= |p| <= R2+R5 (%g..%g m) and px^2+py^2 >= w^2, "
                   "w = (|p|^2+R2^2-R5^2)/(2 R2)\n",
                   p[0], p[1], p[2], r, giru::kR5 - giru::kR2, giru::kR2 + giru::kR5);
      return 3;
    }
    nlohmann::json out = nlohmann::json::array();
    for (int i = 0; i < sol.count; ++i) out.push_back({Clean(sol.q[i][0]), Clean(sol.q[i][1]), Clean(sol.q[i][2])});
    std::cout << out.dump() << "\n";
    return 0;
  }
  std::fprintf(stderr, "kin giru: unknown verb '%s'\n", verb);
  return kin::Usage(kUsage);
}
