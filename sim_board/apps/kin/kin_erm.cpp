// `kin erm VERB ...`: the ERM firmware's analysis and kinematics functions on the command line
// (the firmware's own templates, instantiated in double).  Angles on the command line: degrees
// where the flag says _deg, radians for fk/ik; lengths in mm.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "firmware/erm/erm_analysis.hpp"
#include "firmware/erm/erm_controller.hpp"
#include "firmware/erm/erm_kinematics.hpp"
#include "firmware/erm/erm_manipulability.hpp"
#include "firmware/erm/erm_pi.hpp"
#include "sim_board/apps/kin/kin.hpp"

namespace {

constexpr double kDeg = erm::kPiD / 180.0;

const char kUsage[] =
    "kin erm VERB ...\n"
    "  errors --rho-mm R --rho-error-mm E --beta-deg B            eqs. 3-4 (R is rho')\n"
    "  gamma --rho-mm R --rho-error-mm E --e-alpha-mm EA --beta-deg B   eq. 5\n"
    "  workspace [--n2 N --n3 M]   (N x M <= 1e7)                 eqs. 17-20 over eq. 18\n"
    "  tau --arc-mm L [--tau-floor-s F]                           eq. 13\n"
    "  fk D1_MM TH2 TH3 TH4 TH5                                   radians; wrist centre, optic\n"
    "  ik X_MM Y_MM Z_MM [--elbow +1|-1]                          PRR inverse kinematics\n"
    "  gains --tau-s TAU --period-s T --rho-plan-mm RP --rho-mm R  eq. 7 (ours and as printed)\n"
    "  error-grid --rho-error-mm E [--n-beta N --n-rho M]         Figs. 3-4 data\n"
    "  psi-grid [--n2 N --n3 M]                                   Fig. 13 data\n"
    "  fig14 [--rho-true-mm R --rho-est-mm E --beta-from-deg B0 --beta-to-deg B1\n"
    "         --duration-s D --lag-ms L --every N]   controller + ideal arm: Figs. 14-15 data";

// --name value pairs; positional arguments are refused.
bool ParseFlags(int argc, char** argv, int first, std::map<std::string, double>* out) {
  for (int i = first; i < argc; i += 2) {
    if (std::strncmp(argv[i], "--", 2) != 0 || i + 1 >= argc) {
      std::fprintf(stderr, "kin erm: expected --flag VALUE at '%s'\n", argv[i]);
      return false;
    }
    double v = 0;
    if (!kin::ParseDouble(argv[i + 1], &v)) return false;
    (*out)[argv[i] + 2] = v;
  }
  return true;
}

bool Need(const std::map<std::string, double>& f, const char* name, double* v) {
  auto it = f.find(name);
  if (it == f.end()) {
    std::fprintf(stderr, "kin erm: missing --%s\n", name);
    return false;
  }
  *v = it->second;
  return true;
}

double Opt(const std::map<std::string, double>& f, const char* name, double dflt) {
  auto it = f.find(name);
  return it == f.end() ? dflt : it->second;
}

bool OnlyKnown(const std::map<std::string, double>& f, std::initializer_list<const char*> known) {
  for (const auto& kv : f) {
    bool ok = false;
    for (const char* k : known) ok |= kv.first == k;
    if (!ok) {
      std::fprintf(stderr, "kin erm: unknown flag --%s\n", kv.first.c_str());
      return false;
    }
  }
  return true;
}

void Print(const nlohmann::json& j) { std::printf("%s\n", j.dump().c_str()); }

unsigned GridCount(double v, unsigned lo, unsigned hi, bool* ok) {
  if (v < lo || v > hi || v != std::floor(v)) {
    *ok = false;
    return 0;
  }
  return static_cast<unsigned>(v);
}

// A grid's whole size: each count alone is bounded, their product too, so no combination of
// counts runs for hours (100000 x 100000 samples would) or prints gigabytes.
bool GridTotalOk(unsigned a, unsigned b, double max_total) {
  if (static_cast<double>(a) * static_cast<double>(b) <= max_total) return true;
  std::fprintf(stderr, "kin erm: grid of %u x %u points is over %.0f\n", a, b, max_total);
  return false;
}

}  // namespace

int KinErm(int argc, char** argv) {
  if (argc < 1) return kin::Usage(kUsage);
  const std::string verb = argv[0];
  const erm::ErmRobot robot;
  const erm::ErmControllerConfig defaults;
  std::map<std::string, double> f;

  if (verb == "errors") {
    double r, e, b;
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"rho-mm", "rho-error-mm", "beta-deg"}) ||
        !Need(f, "rho-mm", &r) || !Need(f, "rho-error-mm", &e) || !Need(f, "beta-deg", &b) || r <= 0) {
      return kin::Usage(kUsage);
    }
    Print({{"phi_deg", erm::AltitudeError(r, e, b * kDeg) / kDeg}, {"e_mm", erm::InsertionError(r, e, b * kDeg)}});
    return 0;
  }
  if (verb == "gamma") {
    double r, e, ea, b;
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"rho-mm", "rho-error-mm", "e-alpha-mm", "beta-deg"}) ||
        !Need(f, "rho-mm", &r) || !Need(f, "rho-error-mm", &e) || !Need(f, "e-alpha-mm", &ea) ||
        !Need(f, "beta-deg", &b) || r <= 0) {
      return kin::Usage(kUsage);
    }
    Print({{"gamma_deg", erm::CouplingAltitudeChange(r, e, ea, b * kDeg) / kDeg}});
    return 0;
  }
  if (verb == "workspace") {
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"n2", "n3"})) return kin::Usage(kUsage);
    bool ok = true;
    const unsigned n2 = GridCount(Opt(f, "n2", defaults.psi_grid_theta2), 2, 100000, &ok);
    const unsigned n3 = GridCount(Opt(f, "n3", defaults.psi_grid_theta3), 2, 100000, &ok);
    if (!ok || !GridTotalOk(n2, n3, 1e7)) return kin::Usage(kUsage);
    const erm::WorkspacePsi<double> w = erm::ComputeWorkspacePsi<double>(robot, n2, n3);
    Print({{"psi_z", w.psi_z},
           {"psi_xy_min", w.psi_xy_min},
           {"psi_min", w.psi_min},
           {"v_max_mm_s", w.v_max_mm_s},
           {"l2_mm", robot.l2_mm},
           {"l3_mm", robot.l3_mm},
           {"theta2_at_min_deg", w.theta2_at_min / kDeg},
           {"theta3_at_min_deg", w.theta3_at_min / kDeg},
           {"gear_ratio", robot.gear_ratio},
           {"lead_mm_per_rev", robot.lead_mm_per_rev},
           {"motor_max_speed_rad_s", robot.motor_max_speed_rad_s},
           {"samples", w.samples}});
    return 0;
  }
  if (verb == "tau") {
    double l;
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"arc-mm", "tau-floor-s"}) || !Need(f, "arc-mm", &l)) {
      return kin::Usage(kUsage);
    }
    // The float default printed as the decimal it was written as (0.6, not 0.6000000238).
    const double floor_s = Opt(f, "tau-floor-s", std::round(defaults.tau_floor_s * 1e6) / 1e6);
    if (floor_s <= 0) return kin::Usage(kUsage);
    const erm::WorkspacePsi<double> w =
        erm::ComputeWorkspacePsi<double>(robot, defaults.psi_grid_theta2, defaults.psi_grid_theta3);
    Print({{"tau_s", erm::TauForArc(l, w.v_max_mm_s, floor_s)},
           {"tau_unfloored_s", std::fabs(l) / w.v_max_mm_s},
           {"v_max_mm_s", w.v_max_mm_s},
           {"tau_floor_s", floor_s}});
    return 0;
  }
  if (verb == "fk") {
    if (argc != 6) return kin::Usage(kUsage);
    double v[5];
    for (int i = 0; i < 5; ++i) {
      if (!kin::ParseDouble(argv[1 + i], &v[i])) return kin::Usage(kUsage);
    }
    const erm::ArmJoints<double> q{v[0], v[1], v[2]};
    const erm::Vec3<double> w = erm::WristCentre(robot, q);
    const double a = erm::AlphaFromEncoders(v[1], v[2], v[3]), b = erm::BetaFromEncoders(v[4]);
    const erm::Vec3<double> n = erm::OpticDirection(a, b);
    Print({{"wrist_mm", {w.x, w.y, w.z}},
           {"optic_dir", {-n.x, -n.y, -n.z}},  // unit, wrist centre -> tip (into the patient)
           {"alpha_rad", a},
           {"beta_rad", b},
           {"alpha_deg", a / kDeg},
           {"beta_deg", b / kDeg}});
    return 0;
  }
  if (verb == "ik") {
    if (argc < 4) return kin::Usage(kUsage);
    double x, y, z;
    if (!kin::ParseDouble(argv[1], &x) || !kin::ParseDouble(argv[2], &y) || !kin::ParseDouble(argv[3], &z) ||
        !ParseFlags(argc, argv, 4, &f) || !OnlyKnown(f, {"elbow"})) {
      return kin::Usage(kUsage);
    }
    const double elbow = Opt(f, "elbow", 1.0);
    if (elbow != 1.0 && elbow != -1.0) return kin::Usage(kUsage);
    erm::ArmJoints<double> q;
    const erm::IkStatus st = erm::ArmIk(robot, erm::Vec3<double>{x, y, z}, elbow, &q);
    const char* names[] = {"ok", "out_of_reach", "joint_limit", "not_finite"};
    nlohmann::json j = {{"status", names[static_cast<int>(st)]}};
    if (st == erm::IkStatus::kOk || st == erm::IkStatus::kJointLimit) {
      j["d1_mm"] = q.d1_mm;
      j["theta2_rad"] = q.theta2_rad;
      j["theta3_rad"] = q.theta3_rad;
    }
    Print(j);
    return 0;
  }
  if (verb == "gains") {
    double tau, t, rp, r;
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"tau-s", "period-s", "rho-plan-mm", "rho-mm"}) ||
        !Need(f, "tau-s", &tau) || !Need(f, "period-s", &t) || !Need(f, "rho-plan-mm", &rp) ||
        !Need(f, "rho-mm", &r) || tau <= 0 || t <= 0 || rp <= 0 || r <= 0) {
      return kin::Usage(kUsage);
    }
    const float a = static_cast<float>(std::exp(-t / tau));
    const erm::PiGains ours = erm::DeadbeatPiGains(a, static_cast<float>(rp / r));
    const erm::PiGains paper = erm::PaperEq7Gains(a, static_cast<float>(r), static_cast<float>(rp));
    const erm::CharPoly2 p = erm::ClosedLoopCharPoly(a, static_cast<float>(rp / r), ours);
    Print({{"a", a},
           {"kp", ours.kp},
           {"ki", ours.ki},
           {"paper_kp", paper.kp},
           {"paper_ki", paper.ki},
           {"char_poly", {1.0, p.c1, p.c0}},
           {"t_le_tau_over_10", t <= tau / 10}});
    return 0;
  }
  if (verb == "error-grid") {
    double e;
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"rho-error-mm", "n-beta", "n-rho"}) ||
        !Need(f, "rho-error-mm", &e)) {
      return kin::Usage(kUsage);
    }
    bool ok = true;
    const unsigned nb = GridCount(Opt(f, "n-beta", 91), 2, 10000, &ok);
    const unsigned nr = GridCount(Opt(f, "n-rho", 76), 2, 10000, &ok);
    ok = ok && GridTotalOk(nb, nr, 1e6);
    if (!ok) return kin::Usage(kUsage);
    // The axes of Figs. 3-4: beta 0..90 deg, rho 130..280 mm (rho here is rho').
    std::vector<double> betas, rhos;
    for (unsigned i = 0; i < nb; ++i) betas.push_back(90.0 * i / (nb - 1));
    for (unsigned k = 0; k < nr; ++k) rhos.push_back(130.0 + 150.0 * k / (nr - 1));
    std::vector<std::vector<double>> phi, ins;
    for (double r : rhos) {
      std::vector<double> prow, erow;
      for (double b : betas) {
        prow.push_back(erm::AltitudeError(r, e, b * kDeg) / kDeg);
        erow.push_back(erm::InsertionError(r, e, b * kDeg));
      }
      phi.push_back(prow);
      ins.push_back(erow);
    }
    Print({{"rho_error_mm", e}, {"beta_deg", betas}, {"rho_mm", rhos}, {"phi_deg", phi}, {"e_mm", ins}});
    return 0;
  }
  if (verb == "psi-grid") {
    if (!ParseFlags(argc, argv, 1, &f) || !OnlyKnown(f, {"n2", "n3"})) return kin::Usage(kUsage);
    bool ok = true;
    const unsigned n2 = GridCount(Opt(f, "n2", 37), 2, 2000, &ok);
    const unsigned n3 = GridCount(Opt(f, "n3", 67), 2, 2000, &ok);
    if (!ok || !GridTotalOk(n2, n3, 1e6)) return kin::Usage(kUsage);
    std::vector<double> t2s, t3s;
    for (unsigned i = 0; i < n2; ++i) {
      t2s.push_back(robot.theta2_min_rad + (robot.theta2_max_rad - robot.theta2_min_rad) * i / (n2 - 1));
    }
    // |theta3| from 5 to 170 deg, both signs, ascending.
    const double a3 = robot.theta3_abs_min_rad, b3 = robot.theta3_abs_max_rad;
    for (unsigned k = n3; k-- > 0;) t3s.push_back(-(a3 + (b3 - a3) * k / (n3 - 1)));
    for (unsigned k = 0; k < n3; ++k) t3s.push_back(a3 + (b3 - a3) * k / (n3 - 1));
    std::vector<std::vector<double>> psi;
    for (double t3 : t3s) {
      std::vector<double> row;
      for (double t2 : t2s) row.push_back(erm::PsiXy(robot, t2, t3));
      psi.push_back(row);
    }
    std::vector<double> t2d, t3d;
    for (double v : t2s) t2d.push_back(v / kDeg);
    for (double v : t3s) t3d.push_back(v / kDeg);
    Print({{"theta2_deg", t2d}, {"theta3_deg", t3d}, {"psi_xy", psi}, {"psi_z", erm::PsiZ<double>(robot)}});
    return 0;
  }
  if (verb == "fig14") {
    if (!ParseFlags(argc, argv, 1, &f) ||
        !OnlyKnown(f, {"rho-true-mm", "rho-est-mm", "beta-from-deg", "beta-to-deg", "duration-s", "lag-ms", "every"})) {
      return kin::Usage(kUsage);
    }
    const double rho_true = Opt(f, "rho-true-mm", 250.0), rho_est = Opt(f, "rho-est-mm", 200.0);
    const double b0 = Opt(f, "beta-from-deg", -48.1), b1 = Opt(f, "beta-to-deg", -43.1);
    const double duration = Opt(f, "duration-s", 4.0), lag = Opt(f, "lag-ms", 0.0) * 1e-3;
    bool ok = true;
    const unsigned every = GridCount(Opt(f, "every", 10), 1, 100000, &ok);
    if (!ok || rho_true < 50 || rho_true > 400 || rho_est < 50 || rho_est > 400 || duration <= 0 ||
        duration > 120 || lag < 0 || lag > 1) {
      return kin::Usage(kUsage);
    }
    // The section-6 experiment: the controller (float, as on target) against an arm that follows
    // its setpoints through a first-order lag (0 = exactly), a true fulcrum rho_true from the
    // wrist centre, while the controller starts from rho_est.
    erm::ErmControllerConfig cfg;
    cfg.rho_initial_mm = static_cast<float>(rho_est);
    fw::FaultLatch faults;
    erm::ErmController ctl(cfg, &faults);
    if (!ctl.Init()) return kin::Usage(kUsage);
    const double dt = cfg.control_period_s;
    erm::ArmJoints<double> q{250.0, -0.4, 1.5};
    const erm::Vec3<double> w0 = erm::WristCentre(robot, q);
    const erm::Vec3<double> fulcrum =
        erm::Sub(w0, erm::Scale(erm::OpticDirection(0.2, b0 * kDeg), rho_true));
    nlohmann::json t = nlohmann::json::array(), bd = t, br = t, bm = t, am = t, re = t, rt = t;
    const int steps = static_cast<int>(duration / dt);
    const erm::ErmCommand* pending = nullptr;
    erm::ErmCommand cmd;
    double beta_offset = 0;  // planning -> measured coordinates of beta at the command
    for (int k = -200; k < steps; ++k) {
      erm::ErmInputs in;
      in.joints = {static_cast<float>(q.d1_mm), static_cast<float>(q.theta2_rad), static_cast<float>(q.theta3_rad)};
      double t4 = 0, t5 = 0;
      erm::WristFromFulcrum(robot, q, fulcrum, &t4, &t5);
      in.theta4_rad = static_cast<float>(t4);
      in.theta5_rad = static_cast<float>(t5);
      if (k == 0) {
        cmd = erm::ErmCommand::Absolute(ctl.state().alpha_measured, static_cast<float>(b1 * kDeg),
                                        ctl.state().axis[erm::kRho].target);
        pending = &cmd;
        in.commands = pending;
        in.command_count = 1;
      }
      const erm::ErmOutputs o = ctl.Step(in, static_cast<float>(dt));
      if (k == 0) beta_offset = ctl.state().axis[erm::kBeta].measured - ctl.state().axis[erm::kBeta].planned;
      const double g = lag > 0 ? dt / lag : 1.0;
      if (!o.hold) {
        q.d1_mm += g * (o.position.d1_mm - q.d1_mm);
        q.theta2_rad += g * (o.position.theta2_rad - q.theta2_rad);
        q.theta3_rad += g * (o.position.theta3_rad - q.theta3_rad);
      }
      if (k >= 0 && k % static_cast<int>(every) == 0) {
        const erm::ErmControllerState& s = ctl.state();
        t.push_back(k * dt);
        bd.push_back(s.axis[erm::kBeta].desired / kDeg);
        br.push_back((s.axis[erm::kBeta].pi.output + beta_offset) / kDeg);
        bm.push_back(s.beta_measured / kDeg);
        am.push_back(s.alpha_measured / kDeg);
        re.push_back(s.fulcrum.rho_mm);
        rt.push_back(erm::Norm(erm::Sub(erm::WristCentre(robot, q), fulcrum)));
      }
    }
    Print({{"t_s", t},
           {"beta_desired_deg", bd},
           {"beta_required_deg", br},
           {"beta_deg", bm},
           {"alpha_deg", am},
           {"rho_estimate_mm", re},
           {"rho_true_mm", rt},
           {"tau_s", ctl.state().tau_s},
           {"faults", faults.Any()}});
    return 0;
  }
  std::fprintf(stderr, "kin erm: unknown verb '%s'\n", verb.c_str());
  return kin::Usage(kUsage);
}
