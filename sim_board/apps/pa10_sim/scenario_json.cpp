#include "sim_board/apps/pa10_sim/scenario_json.hpp"

#include <Eigen/Geometry>
#include <cmath>

namespace sim {
namespace {

using nlohmann::json;
using scenario::Value;

// Numbers that become floats on the firmware side stay well inside float's range.
constexpr double kBig = 1e6;
constexpr double kTiny = 1e-12;

double Positive(const Value& v) { return v.Number(kTiny, kBig); }

template <int N>
Eigen::Matrix<double, N, 1> Vec(const Value& v, double lim = kBig) {
  Eigen::Matrix<double, N, 1> out;
  v.Numbers(N, -lim, lim, out.data());
  return out;
}

void OptionalF(const Value& j, const char* key, float* out) {
  if (j.Has(key)) *out = static_cast<float>(j[key].Number(-kBig, kBig));
}
void OptionalPos(const Value& j, const char* key, float* out) {
  if (j.Has(key)) *out = static_cast<float>(Positive(j[key]));
}

void ParseIk(const Value& j, pa10::ControllerConfig* c) {
  j.Keys({"solver", "scale_law", "k0", "alpha", "lambda", "rank_tol", "task_length", "demand_speed", "null_space",
          "barrier", "warm_start", "k_sinc", "k_limit"});
  if (j.Has("solver")) {
    static const pa10::Solver kSolvers[] = {pa10::Solver::kAdaptiveDls, pa10::Solver::kPseudoinverse,
                                            pa10::Solver::kConstantDls};
    c->ik.solver = kSolvers[j["solver"].OneOf({"adaptive", "pinv", "dls"})];
  }
  if (j.Has("scale_law")) {
    c->ik.scale_law = j["scale_law"].OneOf({"constant", "condition"}) == 0 ? pa10::ScaleLaw::kConstant
                                                                          : pa10::ScaleLaw::kConditionScaled;
  }
  OptionalPos(j, "k0", &c->ik.k0);
  OptionalPos(j, "alpha", &c->ik.alpha);
  OptionalPos(j, "lambda", &c->ik.lambda);
  OptionalPos(j, "rank_tol", &c->ik.rank_tol);
  OptionalPos(j, "task_length", &c->ik.task_length);
  if (j.Has("demand_speed")) c->ik.demand_speed = static_cast<float>(j["demand_speed"].Number(0.0, kBig));  // 0: off
  c->ik.null_space = j.Bool("null_space", c->ik.null_space);
  c->ik.barrier.enabled = j.Bool("barrier", c->ik.barrier.enabled);
  c->ik.eigen.warm_start = j.Bool("warm_start", c->ik.eigen.warm_start);
  if (j.Has("k_sinc") || j.Has("k_limit")) {
    const double ks = j.Number("k_sinc", 0.0, kBig, 1.0);
    const double kl = j.Number("k_limit", 0.0, kBig, 1.0);
    pa10::DefaultPotentials(&c->ik, static_cast<float>(ks), static_cast<float>(kl));
  }
}

void ParseConstraint(const Value& j, pa10::ConstraintConfig* c) {
  j.Keys({"type", "point", "axis", "radius", "length", "s_min", "s_max", "half_angle", "pull_gain", "half_extents",
          "rotation", "lock_orientation", "curve"});
  static const pa10::ConstraintType kTypes[] = {pa10::ConstraintType::kNone,     pa10::ConstraintType::kLine,
                                                pa10::ConstraintType::kCurve,    pa10::ConstraintType::kSphere,
                                                pa10::ConstraintType::kCylinder, pa10::ConstraintType::kBox,
                                                pa10::ConstraintType::kCone,     pa10::ConstraintType::kPlane};
  c->type = kTypes[j["type"].OneOf({"none", "line", "curve", "sphere", "cylinder", "box", "cone", "plane"})];
  if (j.Has("point")) c->point = Vec<3>(j["point"]).cast<float>();
  if (j.Has("axis")) {
    const Eigen::Vector3d a = Vec<3>(j["axis"]);
    if (a.norm() < 1e-9) j["axis"].Fail("zero vector");
    c->axis = a.normalized().cast<float>();
  }
  OptionalPos(j, "radius", &c->radius);
  OptionalPos(j, "length", &c->length);
  OptionalF(j, "s_min", &c->s_min);
  OptionalF(j, "s_max", &c->s_max);
  OptionalPos(j, "half_angle", &c->half_angle);
  OptionalPos(j, "pull_gain", &c->pull_gain);
  if (j.Has("half_extents")) c->half_extents = Vec<3>(j["half_extents"]).cast<float>();
  if (j.Has("rotation")) {
    // The box's frame in the base frame (its columns are the box axes).
    if (c->type != pa10::ConstraintType::kBox) j["rotation"].Fail("only a box has an orientation");
    double R[9];
    j["rotation"].Rotation(R);
    for (int r = 0; r < 3; ++r)
      for (int k = 0; k < 3; ++k) c->box_R(r, k) = static_cast<float>(R[3 * r + k]);
  }
  c->lock_orientation = j.Bool("lock_orientation", c->lock_orientation);
  if (j.Has("curve")) {
    const Value p = j["curve"];
    const size_t n = p.Size(2, static_cast<size_t>(pa10::kMaxCurvePoints));
    for (size_t i = 0; i < n; ++i) c->curve[i] = Vec<3>(p[i]).cast<float>();
    c->curve_points = static_cast<int>(n);
  }
}

Eigen::Matrix4d Transform(const Value& j) {
  if (!j.json().is_array() || j.json().size() != 4) j.Fail("expected a 4x4 matrix (array of 4 rows)");
  Eigen::Matrix4d T;
  for (size_t r = 0; r < 4; ++r) T.row(static_cast<int>(r)) = Vec<4>(j[r]).transpose();
  return T;
}

void Parse(const Value& j, Scenario* s) {
  j.Keys({"name", "description", "comment", "mode", "duration_s", "dt_s", "q0", "ik", "limits", "admittance",
          "constraint", "hand", "twist", "twist_start_s", "twist_stop_s", "twist_ramp_s", "goals", "events"});
  if (j.Has("name")) s->name = j["name"].String();
  if (j.Has("description")) j["description"].String();
  if (j.Has("comment")) j["comment"].String();
  static const pa10::Mode kModes[] = {pa10::Mode::kCooperative, pa10::Mode::kVelocity, pa10::Mode::kPlanner};
  s->mode = kModes[j["mode"].OneOf({"cooperative", "velocity", "planner"})];
  // Bounded run: an hour of simulated time at most, periods of 0.1 ms .. 100 ms (the period
  // count, duration / dt, then fits easily and a run cannot go on unbounded).
  s->duration_s = j["duration_s"].Number(1e-3, 3600.0);
  s->dt_s = j.Number("dt_s", 1e-4, 0.1, s->dt_s);
  if (s->dt_s > s->duration_s) j["dt_s"].Fail("longer than duration_s: no period would run");
  const Value q0 = j["q0"];
  s->q0 = Vec<7>(q0);
  for (size_t i = 0; i < 7; ++i) {
    if (std::fabs(s->q0(static_cast<int>(i))) >= pa10::JointLimit<double>(static_cast<int>(i))) q0[i].Fail("beyond the joint limit");
  }
  if (j.Has("ik")) ParseIk(j["ik"], &s->cfg);
  if (j.Has("limits")) {
    const Value l = j["limits"];
    l.Keys({"v_max", "w_max"});
    OptionalPos(l, "v_max", &s->cfg.v_max);
    OptionalPos(l, "w_max", &s->cfg.w_max);
  }
  if (j.Has("admittance")) {
    const Value a = j["admittance"];
    a.Keys({"mass", "damping", "inertia", "rot_damping", "filter_cutoff_hz"});
    OptionalPos(a, "mass", &s->cfg.adm.mass);
    OptionalPos(a, "damping", &s->cfg.adm.damping);
    OptionalPos(a, "inertia", &s->cfg.adm.inertia);
    OptionalPos(a, "rot_damping", &s->cfg.adm.rot_damping);
    OptionalPos(a, "filter_cutoff_hz", &s->cfg.adm.filter_cutoff_hz);
  }
  if (j.Has("constraint")) ParseConstraint(j["constraint"], &s->cfg.constraint);
  if (j.Has("hand")) {
    const Value h = j["hand"];
    h.Keys({"stiffness", "damping", "rot_stiffness", "path"});
    s->hand.k_lin = h.Number("stiffness", -kBig, kBig, s->hand.k_lin);
    s->hand.d_lin = h.Number("damping", -kBig, kBig, s->hand.d_lin);
    s->hand.k_rot = h.Number("rot_stiffness", -kBig, kBig, s->hand.k_rot);
    if (h.Has("path")) {
      const Value p = h["path"];
      const size_t n = p.Size(1, 100000);
      double last_t = -1.0;
      for (size_t i = 0; i < n; ++i) {
        const Eigen::Vector4d w = Vec<4>(p[i]);
        if (w(0) < last_t) p[i].Fail("times must not decrease");
        last_t = w(0);
        s->hand_path.push_back({w(0), w.tail<3>()});
      }
    }
  }
  if (j.Has("twist")) s->twist = Vec<6>(j["twist"]);
  s->twist_start_s = j.Number("twist_start_s", -kBig, 1e9, s->twist_start_s);
  s->twist_stop_s = j.Number("twist_stop_s", -kBig, 1e9, s->twist_stop_s);
  s->twist_ramp_s = j.Number("twist_ramp_s", -kBig, kBig, s->twist_ramp_s);
  if (j.Has("goals")) {
    const Value g = j["goals"];
    const size_t n = g.Size(0, 10000);
    for (size_t i = 0; i < n; ++i) {
      g[i].Keys({"t", "T"});
      PlannerGoal goal;
      goal.t = g[i]["t"].Number(0.0, 3600.0);
      goal.T = Transform(g[i]["T"]);
      s->goals.push_back(goal);
    }
  }
  if (j.Has("events")) {
    const Value e = j["events"];
    const size_t n = e.Size(0, 10000);
    for (size_t i = 0; i < n; ++i) {
      e[i].Keys({"t", "kind", "duration_s"});
      ScenarioEvent ev;
      ev.t = e[i]["t"].Number(0.0, 3600.0);
      e[i]["kind"].OneOf({"nan_wrench", "saturated_wrench", "reset_faults", "nan_twist", "huge_twist"});
      ev.kind = e[i]["kind"].String();
      ev.duration_s = e[i].Number("duration_s", 0.0, 3600.0, 0.0);
      s->events.push_back(ev);
    }
  }
}

}  // namespace

bool ApplySolverName(const std::string& name, pa10::ControllerConfig* c) {
  if (name == "adaptive") c->ik.solver = pa10::Solver::kAdaptiveDls;
  else if (name == "pinv") c->ik.solver = pa10::Solver::kPseudoinverse;
  else if (name == "dls") c->ik.solver = pa10::Solver::kConstantDls;
  else return false;
  return true;
}

bool ParseScenario(const json& j, Scenario* s, std::string* error) {
  try {
    Parse(Value(j), s);
  } catch (const scenario::Error& e) {
    *error = e.message;
    return false;
  }
  return true;
}

}  // namespace sim
