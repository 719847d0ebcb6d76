#include "sim_board/apps/pa10_sim/scenario_json.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

namespace sim {
namespace {

using nlohmann::json;

struct BadPath : std::runtime_error {
  explicit BadPath(const std::string& m) : std::runtime_error(m) {}
};

[[noreturn]] void Fail(const std::string& path, const std::string& what) { throw BadPath(path + ": " + what); }

double Num(const json& j, const std::string& path) {
  if (!j.is_number()) Fail(path, "expected a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) Fail(path, "not finite");
  return v;
}

double Positive(const json& j, const std::string& path) {
  const double v = Num(j, path);
  if (!(v > 0.0)) Fail(path, "must be > 0");
  return v;
}

template <int N>
Eigen::Matrix<double, N, 1> Vec(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != N) Fail(path, "expected an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int i = 0; i < N; ++i) v(i) = Num(j[i], path + "[" + std::to_string(i) + "]");
  return v;
}

void Optional(const json& j, const char* key, const std::string& path, double* out) {
  if (j.contains(key)) *out = Num(j[key], path + "." + key);
}
void OptionalF(const json& j, const char* key, const std::string& path, float* out) {
  if (j.contains(key)) *out = static_cast<float>(Num(j[key], path + "." + key));
}
void OptionalPos(const json& j, const char* key, const std::string& path, float* out) {
  if (j.contains(key)) *out = static_cast<float>(Positive(j[key], path + "." + key));
}

void ParseIk(const json& j, const std::string& path, pa10::ControllerConfig* c) {
  if (!j.is_object()) Fail(path, "expected an object");
  if (j.contains("solver")) {
    if (!j["solver"].is_string() || !ApplySolverName(j["solver"].get<std::string>(), c))
      Fail(path + ".solver", "expected \"adaptive\", \"pinv\" or \"dls\"");
  }
  if (j.contains("scale_law")) {
    const json& s = j["scale_law"];
    if (s == "constant") c->ik.scale_law = pa10::ScaleLaw::kConstant;
    else if (s == "condition") c->ik.scale_law = pa10::ScaleLaw::kConditionScaled;
    else Fail(path + ".scale_law", "expected \"constant\" or \"condition\"");
  }
  OptionalPos(j, "k0", path, &c->ik.k0);
  OptionalPos(j, "alpha", path, &c->ik.alpha);
  OptionalPos(j, "lambda", path, &c->ik.lambda);
  OptionalPos(j, "rank_tol", path, &c->ik.rank_tol);
  OptionalPos(j, "task_length", path, &c->ik.task_length);
  OptionalF(j, "demand_speed", path, &c->ik.demand_speed);
  if (c->ik.demand_speed < 0.0F) Fail(path + ".demand_speed", "must be >= 0 (0: off)");
  if (j.contains("null_space")) {
    if (!j["null_space"].is_boolean()) Fail(path + ".null_space", "expected true or false");
    c->ik.null_space = j["null_space"].get<bool>();
  }
  if (j.contains("warm_start")) {
    if (!j["warm_start"].is_boolean()) Fail(path + ".warm_start", "expected true or false");
    c->ik.eigen.warm_start = j["warm_start"].get<bool>();
  }
  if (j.contains("k_sinc") || j.contains("k_limit")) {
    double ks = 1.0, kl = 1.0;
    Optional(j, "k_sinc", path, &ks);
    Optional(j, "k_limit", path, &kl);
    if (ks < 0 || kl < 0) Fail(path, "k_sinc and k_limit must be >= 0");
    pa10::DefaultPotentials(&c->ik, static_cast<float>(ks), static_cast<float>(kl));
  }
}

void ParseConstraint(const json& j, const std::string& path, pa10::ConstraintConfig* c) {
  if (!j.is_object() || !j.contains("type") || !j["type"].is_string()) Fail(path + ".type", "expected a string");
  const std::string t = j["type"].get<std::string>();
  if (t == "none") c->type = pa10::ConstraintType::kNone;
  else if (t == "line") c->type = pa10::ConstraintType::kLine;
  else if (t == "curve") c->type = pa10::ConstraintType::kCurve;
  else if (t == "sphere") c->type = pa10::ConstraintType::kSphere;
  else if (t == "cylinder") c->type = pa10::ConstraintType::kCylinder;
  else if (t == "box") c->type = pa10::ConstraintType::kBox;
  else if (t == "cone") c->type = pa10::ConstraintType::kCone;
  else Fail(path + ".type", "unknown constraint '" + t + "'");
  if (j.contains("point")) c->point = Vec<3>(j["point"], path + ".point").cast<float>();
  if (j.contains("axis")) {
    const Eigen::Vector3d a = Vec<3>(j["axis"], path + ".axis");
    if (a.norm() < 1e-9) Fail(path + ".axis", "zero vector");
    c->axis = a.normalized().cast<float>();
  }
  OptionalPos(j, "radius", path, &c->radius);
  OptionalPos(j, "length", path, &c->length);
  OptionalF(j, "s_min", path, &c->s_min);
  OptionalF(j, "s_max", path, &c->s_max);
  OptionalPos(j, "half_angle", path, &c->half_angle);
  OptionalPos(j, "pull_gain", path, &c->pull_gain);
  if (j.contains("half_extents")) c->half_extents = Vec<3>(j["half_extents"], path + ".half_extents").cast<float>();
  if (j.contains("lock_orientation")) c->lock_orientation = j["lock_orientation"].get<bool>();
  if (j.contains("curve")) {
    const json& p = j["curve"];
    if (!p.is_array() || p.size() < 2 || p.size() > static_cast<size_t>(pa10::kMaxCurvePoints))
      Fail(path + ".curve", "expected 2.." + std::to_string(pa10::kMaxCurvePoints) + " points");
    for (size_t i = 0; i < p.size(); ++i) c->curve[i] = Vec<3>(p[i], path + ".curve[" + std::to_string(i) + "]").cast<float>();
    c->curve_points = static_cast<int>(p.size());
  }
}

Eigen::Matrix4d Transform(const json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 4) Fail(path, "expected a 4x4 matrix (array of 4 rows)");
  Eigen::Matrix4d T;
  for (int r = 0; r < 4; ++r) T.row(r) = Vec<4>(j[r], path + "[" + std::to_string(r) + "]").transpose();
  return T;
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
    if (!j.is_object()) Fail("$", "expected an object");
    if (j.contains("name")) s->name = j["name"].get<std::string>();
    if (!j.contains("mode") || !j["mode"].is_string()) Fail("$.mode", "expected \"cooperative\", \"velocity\" or \"planner\"");
    const std::string m = j["mode"].get<std::string>();
    if (m == "cooperative") s->mode = pa10::Mode::kCooperative;
    else if (m == "velocity") s->mode = pa10::Mode::kVelocity;
    else if (m == "planner") s->mode = pa10::Mode::kPlanner;
    else Fail("$.mode", "unknown mode '" + m + "'");
    if (!j.contains("duration_s")) Fail("$.duration_s", "missing");
    s->duration_s = Positive(j["duration_s"], "$.duration_s");
    if (j.contains("dt_s")) s->dt_s = Positive(j["dt_s"], "$.dt_s");
    if (!j.contains("q0")) Fail("$.q0", "missing");
    s->q0 = Vec<7>(j["q0"], "$.q0");
    for (int i = 0; i < 7; ++i) {
      if (std::fabs(s->q0(i)) >= pa10::JointLimit<double>(i))
        Fail("$.q0[" + std::to_string(i) + "]", "beyond the joint limit");
    }
    if (j.contains("ik")) ParseIk(j["ik"], "$.ik", &s->cfg);
    if (j.contains("limits")) {
      const json& l = j["limits"];
      OptionalPos(l, "v_max", "$.limits", &s->cfg.v_max);
      OptionalPos(l, "w_max", "$.limits", &s->cfg.w_max);
    }
    if (j.contains("admittance")) {
      const json& a = j["admittance"];
      const std::string p = "$.admittance";
      OptionalPos(a, "mass", p, &s->cfg.adm.mass);
      OptionalPos(a, "damping", p, &s->cfg.adm.damping);
      OptionalPos(a, "inertia", p, &s->cfg.adm.inertia);
      OptionalPos(a, "rot_damping", p, &s->cfg.adm.rot_damping);
      OptionalPos(a, "filter_cutoff_hz", p, &s->cfg.adm.filter_cutoff_hz);
    }
    if (j.contains("constraint")) ParseConstraint(j["constraint"], "$.constraint", &s->cfg.constraint);
    if (j.contains("hand")) {
      const json& h = j["hand"];
      Optional(h, "stiffness", "$.hand", &s->hand.k_lin);
      Optional(h, "damping", "$.hand", &s->hand.d_lin);
      Optional(h, "rot_stiffness", "$.hand", &s->hand.k_rot);
      if (h.contains("path")) {
        const json& p = h["path"];
        if (!p.is_array() || p.empty()) Fail("$.hand.path", "expected a non-empty array of [t, dx, dy, dz]");
        double last_t = -1.0;
        for (size_t i = 0; i < p.size(); ++i) {
          const std::string pp = "$.hand.path[" + std::to_string(i) + "]";
          const Eigen::Vector4d w = Vec<4>(p[i], pp);
          if (w(0) < last_t) Fail(pp, "times must not decrease");
          last_t = w(0);
          s->hand_path.push_back({w(0), w.tail<3>()});
        }
      }
    }
    if (j.contains("twist")) s->twist = Vec<6>(j["twist"], "$.twist");
    if (j.contains("twist_start_s")) s->twist_start_s = Num(j["twist_start_s"], "$.twist_start_s");
    if (j.contains("twist_stop_s")) s->twist_stop_s = Num(j["twist_stop_s"], "$.twist_stop_s");
    if (j.contains("twist_ramp_s")) s->twist_ramp_s = Num(j["twist_ramp_s"], "$.twist_ramp_s");
    if (j.contains("goals")) {
      const json& g = j["goals"];
      if (!g.is_array()) Fail("$.goals", "expected an array");
      for (size_t i = 0; i < g.size(); ++i) {
        const std::string gp = "$.goals[" + std::to_string(i) + "]";
        PlannerGoal goal;
        if (!g[i].contains("t")) Fail(gp + ".t", "missing");
        goal.t = Num(g[i]["t"], gp + ".t");
        if (!g[i].contains("T")) Fail(gp + ".T", "missing");
        goal.T = Transform(g[i]["T"], gp + ".T");
        s->goals.push_back(goal);
      }
    }
    if (j.contains("events")) {
      const json& e = j["events"];
      if (!e.is_array()) Fail("$.events", "expected an array");
      for (size_t i = 0; i < e.size(); ++i) {
        const std::string ep = "$.events[" + std::to_string(i) + "]";
        ScenarioEvent ev;
        if (!e[i].contains("t")) Fail(ep + ".t", "missing");
        ev.t = Num(e[i]["t"], ep + ".t");
        if (!e[i].contains("kind") || !e[i]["kind"].is_string()) Fail(ep + ".kind", "expected a string");
        ev.kind = e[i]["kind"].get<std::string>();
        static const char* kKinds[] = {"nan_wrench", "saturated_wrench", "reset_faults", "nan_twist", "huge_twist"};
        bool known = false;
        for (const char* k : kKinds) known = known || ev.kind == k;
        if (!known) Fail(ep + ".kind", "unknown event '" + ev.kind + "'");
        if (e[i].contains("duration_s")) ev.duration_s = Num(e[i]["duration_s"], ep + ".duration_s");
        s->events.push_back(ev);
      }
    }
  } catch (const BadPath& e) {
    *error = e.what();
    return false;
  } catch (const nlohmann::json::exception& e) {
    *error = std::string("$: ") + e.what();
    return false;
  }
  return true;
}

}  // namespace sim
