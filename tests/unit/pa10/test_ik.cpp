#include <Eigen/Dense>
#include <algorithm>
#include <vector>

#include "CppUTest/TestHarness.h"
#include "firmware/pa10/decomposition.hpp"
#include "firmware/pa10/ik.hpp"
#include "tests/unit/pa10/test_support.hpp"

using pa10test::JV;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Mat7 = Eigen::Matrix<double, 7, 7>;

namespace {

pa10::Twist<double> RandomTwist(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  pa10::Twist<double> t;
  for (int i = 0; i < 6; ++i) t(i) = u(*rng);
  return t;
}

// J# by eq. 13 with Eigen's full SVD: V S^T (S S^T + W)^-1 U^T.
Eigen::Matrix<double, 7, 6> SrInverseEq13(const pa10::Jacobian<double>& J, const double* w) {
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix<double, 6, 7> S = Eigen::Matrix<double, 6, 7>::Zero();
  Mat6 W = Mat6::Zero();
  for (int i = 0; i < 6; ++i) {
    S(i, i) = svd.singularValues()(i);
    W(i, i) = w[i];
  }
  return svd.matrixV() * S.transpose() * (S * S.transpose() + W).inverse() * svd.matrixU().transpose();
}

// The task weighting W = diag(1/L, 1/L, 1/L, 1, 1, 1) of ik.hpp, applied by hand.
Mat6 Weighting(double L) {
  Mat6 W = Mat6::Identity();
  for (int i = 0; i < 3; ++i) W(i, i) = 1.0 / L;
  return W;
}

}  // namespace

TEST_GROUP(Pa10Ik) {
  std::mt19937 rng{777};
  pa10::IkConfig<double> cfg;
  pa10::IkState<double> st;
  // Formula checks run the Jacobi sweeps to full double precision; the default tolerance
  // (looser, for speed) is exercised by the warm/cold and closed-loop tests.
  void setup() override {
    cfg.null_space = false;
    cfg.eigen.tol = 1e-15;
  }
};

// The J^T J Jacobi decomposition reproduces the singular values of an independent SVD.
TEST(Pa10Ik, SingularValuesMatchEigenSvd) {
  pa10::EigenConfig<double> ec;
  ec.warm_start = false;
  ec.tol = 1e-15;  // full precision: this test checks the algorithm, not the default stopping point
  for (int n = 0; n < 300; ++n) {
    const JV q = pa10test::RandomQ(&rng);
    const pa10::Jacobian<double> J = pa10::GeometricJacobian(q);
    pa10::EigenState<double> es;
    pa10::SingularSystem<double> ss;
    pa10::DecomposeJacobian(ec, &es, J, &ss);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(J);
    for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(svd.singularValues()(i), ss.sigma[i], 1e-7 * svd.singularValues()(0));
    CHECK_TRUE((ss.V.transpose() * ss.V - Mat7::Identity()).cwiseAbs().maxCoeff() < 1e-12);
    // J^T J = V diag(lambda) V^T
    const Mat7 A = J.transpose() * J;
    CHECK_TRUE((ss.V * ss.lambda.asDiagonal() * ss.V.transpose() - A).cwiseAbs().maxCoeff() < 1e-12);
  }
}

// Eq. 14 as implemented (through v_i v_i^T J^T) equals eq. 13 from U, S, V, and eq. 12
// J^T (J J^T + M1^-1)^-1 with M1^-1 = U W U^T, for the adaptive weights of eq. 15.
TEST(Pa10Ik, SrInverseMatchesEq13AndEq12) {
  for (int law = 0; law < 2; ++law) {
    cfg.scale_law = law == 0 ? pa10::ScaleLaw::kConstant : pa10::ScaleLaw::kConditionScaled;
    for (int n = 0; n < 200; ++n) {
      const JV q = pa10test::RandomQ(&rng);
      const pa10::Twist<double> p = RandomTwist(&rng);
      pa10::IkResult<double> r;
      pa10::Jacobian<double> Jraw;
      pa10::IkStep(cfg, &st, q, p, &r, &Jraw);
      // The formulas act on the weighted task Jw = W J, pw = W p.
      const Mat6 Wt = Weighting(cfg.task_length);
      const pa10::Jacobian<double> J = Wt * Jraw;
      const pa10::Twist<double> pw = Wt * p;
      const Eigen::Matrix<double, 7, 1> ref13 = SrInverseEq13(J, r.w_applied) * pw;
      CHECK_TRUE((ref13 - r.qdot).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + ref13.norm()));
      Eigen::JacobiSVD<Eigen::MatrixXd> svd(J, Eigen::ComputeFullU);
      Mat6 W = Mat6::Zero();
      for (int i = 0; i < 6; ++i) W(i, i) = r.w_applied[i];
      const Mat6 M1inv = svd.matrixU() * W * svd.matrixU().transpose();
      const Eigen::Matrix<double, 7, 1> ref12 = J.transpose() * (J * J.transpose() + M1inv).inverse() * pw;
      CHECK_TRUE((ref12 - r.qdot).cwiseAbs().maxCoeff() < 1e-9 * (1.0 + ref12.norm()));
    }
  }
}

// Eq. 15/16 weights recomputed by hand from the reported singular values.
TEST(Pa10Ik, AdaptiveWeightsFollowEq15And16) {
  JV q;
  q << 0.2, 0.7, -0.3, 1.1, 0.5, 0.9, 0.2;
  pa10::IkResult<double> r;
  cfg.k0 = 0.05;
  pa10::IkStep(cfg, &st, q, pa10::Twist<double>::Zero().eval(), &r);
  LONGS_EQUAL(6, r.rank);
  const double smax = r.sigma[0];
  for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(0.05 * std::pow(1.0 - r.sigma[i] / smax, 12), r.w[i], 1e-15);
  DOUBLES_EQUAL(0.0, r.w[0], 1e-18);  // the largest singular value is never damped
  cfg.scale_law = pa10::ScaleLaw::kConditionScaled;
  cfg.alpha = 0.003;
  pa10::IkStep(cfg, &st, q, pa10::Twist<double>::Zero().eval(), &r);
  const double kappa = smax / r.sigma[5];
  for (int i = 0; i < 6; ++i) {
    const double rho = r.sigma[i] / smax;
    DOUBLES_EQUAL(0.003 * kappa * (1.0 - rho) * smax * smax * std::pow(1.0 - rho, 12), r.w[i], 1e-15);
  }
  DOUBLES_EQUAL(kappa, r.condition, 1e-9 * kappa);
}

// At the elbow singularity the rank threshold (s_i > 1e-3 s_max) drops r to 5, the exponent
// of eq. 15 follows, and the lost direction gets the full k0.
TEST(Pa10Ik, RankDropsAtTheElbowSingularity) {
  JV q;
  q << 0.2, 0.7, -0.3, 0.0, 0.5, 0.9, 0.2;
  pa10::IkResult<double> r;
  pa10::IkStep(cfg, &st, q, pa10::Twist<double>::Zero().eval(), &r);
  LONGS_EQUAL(5, r.rank);
  DOUBLES_EQUAL(cfg.k0, r.w[5], 1e-7);  // s_6 is ~1e-8 (rounding), not exactly 0
  DOUBLES_EQUAL(cfg.k0 * std::pow(1.0 - r.sigma[3] / r.sigma[0], 10), r.w[3], 1e-15);
  CHECK_TRUE(r.manipulability < 1e-6);
}

// Comparison solvers: eq. 3 pseudoinverse and eq. 4 constant-lambda DLS.
TEST(Pa10Ik, PseudoinverseAndConstantDlsMatchTheirFormulas) {
  for (int n = 0; n < 100; ++n) {
    const JV q = pa10test::RandomQ(&rng);
    const pa10::Twist<double> p = RandomTwist(&rng);
    pa10::IkResult<double> r;
    pa10::Jacobian<double> J;
    cfg.solver = pa10::Solver::kPseudoinverse;
    pa10::IkStep(cfg, &st, q, p, &r, &J);
    const Eigen::Matrix<double, 7, 1> pinv = J.transpose() * (J * J.transpose()).inverse() * p;
    // Both are ill-conditioned like kappa^2 (J J^T); compare within that.
    const double k2 = r.condition * r.condition;
    if (r.rank == 6) CHECK_TRUE((pinv - r.qdot).cwiseAbs().maxCoeff() < 1e-13 * k2 * (1.0 + pinv.norm()));
    cfg.solver = pa10::Solver::kConstantDls;
    cfg.lambda = 0.01;
    pa10::IkStep(cfg, &st, q, p, &r, &J);
    const Mat6 Wt = Weighting(cfg.task_length);
    const pa10::Jacobian<double> Jw = Wt * J;
    const Eigen::Matrix<double, 7, 1> dls =
        Jw.transpose() * (Jw * Jw.transpose() + 0.01 * Mat6::Identity()).inverse() * (Wt * p);
    CHECK_TRUE((dls - r.qdot).cwiseAbs().maxCoeff() < 1e-10 * (1.0 + dls.norm()));
  }
}

// Warm start equivalence: along a trajectory of small steps (a control period), the
// warm-started decomposition gives the same singular values, J# pdot and projector as a cold
// one; it needs fewer sweeps.
TEST(Pa10Ik, WarmStartEqualsColdStart) {
  pa10::IkConfig<double> warm = cfg, cold = cfg;
  warm.eigen.tol = cold.eigen.tol = pa10::EigenConfig<double>().tol;  // the default
  warm.null_space = cold.null_space = true;
  pa10::DefaultPotentials(&warm);
  pa10::DefaultPotentials(&cold);
  cold.eigen.warm_start = false;
  pa10::IkState<double> sw, sc;
  const JV q0 = pa10test::RandomQ(&rng, 0.6);
  JV phase;
  for (int i = 0; i < 7; ++i) phase(i) = 0.7 * i;
  int warm_sweeps = 0, cold_sweeps = 0;
  double worst_p = 0.0, worst_n = 0.0;
  const pa10::Twist<double> p = RandomTwist(&rng);
  for (int k = 0; k < 3000; ++k) {
    // Each joint swings +-0.4 rad; at most ~1e-3 rad per period, like a 500 Hz loop at 0.5 rad/s.
    JV q;
    for (int i = 0; i < 7; ++i) q(i) = q0(i) + 0.4 * std::sin(0.0025 * k + phase(i));
    pa10::IkResult<double> rw, rc;
    pa10::IkStep(warm, &sw, q, p, &rw);
    pa10::IkStep(cold, &sc, q, p, &rc);
    for (int i = 0; i < 6; ++i) DOUBLES_EQUAL(rc.sigma[i], rw.sigma[i], 1e-9);
    // Both stop at the default tolerance (1e-9 of the diagonal): equal to ~tol/gap.
    worst_p = std::max(worst_p, (rw.primary - rc.primary).cwiseAbs().maxCoeff() / (1.0 + rc.primary.norm()));
    worst_n = std::max(worst_n, (rw.null - rc.null).cwiseAbs().maxCoeff() / (1.0 + rc.null.norm()));
    warm_sweeps += rw.sweeps;
    cold_sweeps += rc.sweeps;
  }
  printf("\nwarm/cold: worst primary %.3g, worst null %.3g, sweeps %d vs %d\n", worst_p, worst_n, warm_sweeps, cold_sweeps);
  CHECK_TRUE(worst_p < 1e-6);
  CHECK_TRUE(worst_n < 1e-6);
  CHECK_TRUE(warm_sweeps * 10 < cold_sweeps * 7);
}

// Same equivalence in float (the target type), over a long run so that the accumulated
// rotations of the warm V would show any loss of orthogonality.
TEST(Pa10Ik, WarmStartEqualsColdStartInFloatOverALongRun) {
  pa10::IkConfig<float> warm, cold;
  pa10::DefaultPotentials(&warm);
  pa10::DefaultPotentials(&cold);
  cold.eigen.warm_start = false;
  pa10::IkState<float> sw, sc;
  pa10::JointVec<float> q;
  q << 0.1F, 0.6F, -0.2F, 1.2F, 0.3F, 0.9F, 0.0F;
  pa10::Twist<float> p;
  p << 0.05F, -0.02F, 0.03F, 0.1F, 0.0F, -0.1F;
  float worst = 0.0F;
  int max_warm_sweeps = 0;
  for (int k = 0; k < 20000; ++k) {
    const float t = 0.001F * static_cast<float>(k);
    q(0) = 0.1F + 0.5F * std::sin(0.3F * t);
    q(3) = 1.2F + 0.4F * std::sin(0.2F * t);
    q(5) = 0.9F * std::cos(0.25F * t);
    pa10::IkResult<float> rw, rc;
    pa10::IkStep(warm, &sw, q, p, &rw);
    pa10::IkStep(cold, &sc, q, p, &rc);
    worst = std::max(worst, (rw.qdot - rc.qdot).cwiseAbs().maxCoeff() / (1.0F + rc.qdot.norm()));
    if (k > 0) max_warm_sweeps = std::max(max_warm_sweeps, rw.sweeps);
  }
  CHECK_TRUE(worst < 2e-3F);
  CHECK_TRUE(max_warm_sweeps <= 3);
  CHECK_TRUE((sw.eigen.V.transpose() * sw.eigen.V - pa10::Mat7<float>::Identity()).cwiseAbs().maxCoeff() < 1e-5F);
}

// Null space (eq. 17/18): the secondary velocity does not move the flange (J qdot_ker = 0) and
// equals (I - J^+ J) H with the eq. 3 pseudoinverse.
TEST(Pa10Ik, NullSpaceProjectionDoesNotMoveTheFlange) {
  pa10::DefaultPotentials(&cfg);
  cfg.null_space = true;
  for (int n = 0; n < 200; ++n) {
    const JV q = pa10test::RandomQ(&rng);
    pa10::IkResult<double> r;
    pa10::Jacobian<double> J;
    pa10::IkStep(cfg, &st, q, pa10::Twist<double>::Zero().eval(), &r, &J);
    JV H;
    for (int i = 0; i < 7; ++i) H(i) = -pa10::PotentialGradient(cfg.potential[i], q(i));
    // Only the exact kernel is used, whatever the rank: the flange never moves.
    CHECK_TRUE((J * r.null).cwiseAbs().maxCoeff() < 1e-12);
    if (r.rank < 6) continue;
    const Eigen::Matrix<double, 7, 6> Jp = J.transpose() * (J * J.transpose()).inverse();
    const JV ref = (Mat7::Identity() - Jp * J) * H;
    CHECK_TRUE((ref - r.null).cwiseAbs().maxCoeff() < 1e-8);
  }
}

// Near the elbow singularity the adaptive solution stays bounded where the pseudoinverse
// blows up (the point of the paper).
TEST(Pa10Ik, AdaptiveDampingBoundsSpeedNearSingularity) {
  JV q;
  q << 0.2, 0.7, -0.3, 1e-4, 0.5, 0.9, 0.2;
  pa10::Twist<double> p = pa10::Twist<double>::Zero();
  const pa10::Pose<double> pose = pa10::ForwardKinematics(q);
  p.head<3>() = (pose.p - Eigen::Vector3d(0, 0, 0.317)).normalized() * 0.01;  // 1 cm/s outward
  pa10::IkResult<double> ra, rp;
  pa10::IkStep(cfg, &st, q, p, &ra);
  cfg.solver = pa10::Solver::kPseudoinverse;
  cfg.rank_tol = 1e-9;
  pa10::IkStep(cfg, &st, q, p, &rp);
  CHECK_TRUE(ra.qdot.norm() < 1.0);
  CHECK_TRUE(rp.qdot.norm() > 10.0);
}

// One-step twist realisation (scale-free damping): wherever the weighted s_min/s_max > 0.1,
// the adaptive solver's joint velocity realises the commanded twist within 1 %, checked with an
// independent model (textbook DH chain, finite-difference Jacobian, Eigen's SVD for the ratio).
// Twists at the controller's limits (0.15 m/s, 0.8 rad/s), random directions.
TEST(Pa10Ik, OneStepTwistRealisedWithinOnePercentAwayFromSingularities) {
  pa10::IkConfig<double> c;  // defaults, as on the target but in double
  c.scale_law = pa10::ScaleLaw::kConditionScaled;
  c.null_space = false;
  const Mat6 Wt = Weighting(c.task_length);
  int checked = 0;
  double worst = 0.0, worst_unweighted_lin = 0.0;
  for (int n = 0; n < 4000; ++n) {
    const JV q = pa10test::RandomQ(&rng, 0.9);
    const pa10::Jacobian<double> Jref = pa10test::NumericJacobian(q);
    Eigen::JacobiSVD<Eigen::MatrixXd> svd(Wt * Jref);
    const double ratio = svd.singularValues()(5) / svd.singularValues()(0);
    if (ratio <= 0.1) continue;
    pa10::Twist<double> p = RandomTwist(&rng);
    p.head<3>() *= 0.15 / p.head<3>().norm();
    p.tail<3>() *= 0.8 / p.tail<3>().norm();
    pa10::IkState<double> s;
    pa10::IkResult<double> r;
    pa10::IkStep(c, &s, q, p, &r);
    const pa10::Twist<double> done = Jref * r.qdot;
    const double e = (Wt * (done - p)).norm() / (Wt * p).norm();
    worst = std::max(worst, e);
    worst_unweighted_lin = std::max(worst_unweighted_lin, (done - p).head<3>().norm() / p.head<3>().norm());
    ++checked;
  }
  printf("\none-step realisation, %d poses with ratio > 0.1: worst %.3f %% (weighted), linear part %.3f %%\n", checked,
         100 * worst, 100 * worst_unweighted_lin);
  CHECK_TRUE(checked >= 300);
  CHECK_TRUE(worst <= 0.01);
}

// The eq. 17/18 rate along the kernel is the directional derivative of the total potential:
// alpha_gradient = -d/ds Gamma_tot(q + s v) at s = 0, here by central differences of eq. 20
// itself (Potential, not PotentialGradient).
TEST(Pa10Ik, KernelRateIsTheNumericDerivativeOfThePotentialAlongTheKernel) {
  pa10::DefaultPotentials(&cfg);
  cfg.null_space = true;
  auto total = [this](const JV& q) {
    double g = 0.0;
    for (int i = 0; i < 7; ++i) g += pa10::Potential(cfg.potential[i], q(i));
    return g;
  };
  for (int n = 0; n < 300; ++n) {
    const JV q = pa10test::RandomQ(&rng);
    pa10::IkResult<double> r;
    pa10::IkStep(cfg, &st, q, pa10::Twist<double>::Zero().eval(), &r);
    DOUBLES_EQUAL(1.0, r.kernel.norm(), 1e-12);
    const double h = 1e-6;
    const double d = (total(q + h * r.kernel) - total(q - h * r.kernel)) / (2.0 * h);
    DOUBLES_EQUAL(-d, r.alpha_gradient, 1e-6 * (1.0 + std::fabs(d)));
  }
}

namespace {
// Brute force of BarrierConfig, independent of BarrierRate: each bound's hdot by a finite
// difference of h along the joint motion, the admissible rates on a fine grid of [-a_max, a_max].
constexpr int kGrid = 4000;
struct BruteBarrier {
  std::vector<double> ok_limits, ok_all;  // admissible alphas (limits only; limits and floors)
  double best_floor = 0.0;                // within the limits, the alpha with the most floor slack
};
BruteBarrier Brute(const pa10::IkConfig<double>& c, const JV& q, const JV& qp, const JV& v, double a_max) {
  BruteBarrier b;
  const double rate = 1.0 / c.barrier.horizon_s, eps = 1e-7;
  double best = -1e30;
  for (int k = -kGrid; k <= kGrid; ++k) {
    const double a = a_max * k / kGrid;
    const JV qd = qp + a * v;
    bool lim = true;
    double slack = 1e30;  // min over the floors of hdot + h/T
    for (int i = 0; i < 7; ++i) {
      const double s = q(i) < 0 ? -1.0 : 1.0;
      auto h_lim = [&](double t) { return pa10::JointLimit<double>(i) - c.barrier.limit_margin_rad - s * (q(i) + t * qd(i)); };
      if ((h_lim(eps) - h_lim(-eps)) / (2 * eps) < -rate * h_lim(0) - 1e-9) lim = false;
      if (c.barrier.floor_rad[i] > 0) {
        auto h_f = [&](double t) { return s * (q(i) + t * qd(i)) - c.barrier.floor_rad[i]; };
        slack = std::min(slack, (h_f(eps) - h_f(-eps)) / (2 * eps) + rate * h_f(0));
      }
    }
    if (lim) b.ok_limits.push_back(a);
    if (lim && slack >= -1e-9) b.ok_all.push_back(a);
    if (lim && slack > best) best = slack, b.best_floor = a;
  }
  return b;
}
}  // namespace

// The barrier rate (ours, BarrierConfig) is the admissible rate nearest the preferred one, with
// the joint limits before the q6 floor, the floor dropped (and a conflict reported) when no rate
// meets both, and never beyond the speed cap: against a brute-force scan of the constraints.
TEST(Pa10Ik, BarrierRateIsTheAdmissibleRateNearestThePreferredOne) {
  cfg.barrier.enabled = true;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int clamped = 0, conflicts = 0;
  for (int n = 0; n < 1000; ++n) {
    JV q = pa10test::RandomQ(&rng);
    if (n % 2 == 0) q(5) = 0.4 * u(rng);                                         // near the q6 floor
    if (n % 3 == 0) q(0) = (pa10::JointLimit<double>(0) - 0.2 * std::fabs(u(rng))) * (u(rng) < 0 ? -1 : 1);
    JV v = JV::Zero(), qp = JV::Zero();
    for (int i = 0; i < 7; ++i) v(i) = u(rng), qp(i) = 0.3 * u(rng);
    v.normalize();
    const double pref = 0.3 * u(rng);
    double a_max = 1e30;
    for (int i = 0; i < 7; ++i) {
      a_max = std::min(a_max, std::min(cfg.barrier.speed_fraction * pa10::SpeedLimit<double>(i), cfg.barrier.max_speed) /
                                  std::fabs(v(i)));
    }
    bool conflict = false;
    const double a = pa10::BarrierRate(cfg, q, qp, v, pref, 1.0, &conflict);
    CHECK_TRUE(std::fabs(a) <= a_max * (1 + 1e-12));
    const BruteBarrier b = Brute(cfg, q, qp, v, a_max);
    if (b.ok_limits.empty()) {  // not even the limits can be met within the cap
      CHECK_TRUE(conflict);
      continue;
    }
    const double step = a_max / kGrid;
    CHECK_EQUAL(b.ok_all.empty(), conflict);
    if (b.ok_all.empty()) {
      // No rate keeps the floor: as much of it as the limits allow.
      DOUBLES_EQUAL(b.best_floor, a, 1.5 * step + 1e-9);
      ++conflicts;
      continue;
    }
    // Linear constraints: the admissible set is an interval, the answer pref clamped into it.
    const double want = std::min(std::max(pref, b.ok_all.front()), b.ok_all.back());
    DOUBLES_EQUAL(want, a, 1.5 * step + 1e-9);
    if (std::fabs(want - pref) > 1e-9) ++clamped;
  }
  printf("\nbarrier: %d of 1000 rates clamped, %d floor conflicts\n", clamped, conflicts);
  CHECK_TRUE(clamped > 50);
  CHECK_TRUE(conflicts > 10);
}
