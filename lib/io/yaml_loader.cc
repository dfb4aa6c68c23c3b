#include "perchland/io/yaml_loader.h"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <set>
#include <sstream>

namespace perchland {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Reads typed values from a YAML map and remembers the problems, each naming the file and
// the full key path. Unknown keys are problems too: a typo must not silently drop a bound.
class Reader {
 public:
  Reader(std::string file, std::vector<std::string>* problems)
      : file_(std::move(file)), problems_(problems) {}

  void Problem(const std::string& key, const std::string& what) {
    problems_->push_back(file_ + ": " + key + ": " + what);
  }

  // Child map `key` of `node` (required unless `optional`).
  YAML::Node Map(const YAML::Node& node, const std::string& prefix, const std::string& key,
                 const std::set<std::string>& allowed, bool optional = false) {
    const std::string path = Join(prefix, key);
    YAML::Node child = node[key];
    if (!child) {
      if (!optional) Problem(path, "missing key");
      return YAML::Node();
    }
    if (!child.IsMap()) {
      Problem(path, "expected a map");
      return YAML::Node();
    }
    CheckKeys(child, path, allowed);
    return child;
  }

  void CheckKeys(const YAML::Node& map, const std::string& path,
                 const std::set<std::string>& allowed) {
    for (const auto& kv : map) {
      if (!kv.first.IsScalar()) {  // a "? [a, b]" or "? {a: b}" key
        Problem(path.empty() ? "(top level)" : path, "a key that is not a name");
        continue;
      }
      const std::string k = kv.first.Scalar();
      if (!allowed.count(k)) Problem(Join(path, k), "unknown key");
    }
  }

  // Parses a finite number; `null_ok` lets "null"/"~" stand for an absent bound.
  bool Number(const YAML::Node& v, const std::string& path, double* out, bool null_ok = false) {
    if (v.IsNull() && null_ok) return false;
    if (!v.IsScalar()) {
      Problem(path, "expected a number");
      return false;
    }
    const std::string s = v.Scalar();
    const char* begin = s.c_str();
    char* end = nullptr;
    const double d = std::strtod(begin, &end);
    const bool special = s == ".nan" || s == ".NaN" || s == ".NAN" || s == ".inf" || s == ".Inf" ||
                         s == "-.inf" || s == "-.Inf" || s == "+.inf";
    if (special || (end != begin && *end == '\0' && !std::isfinite(d))) {
      Problem(path, "non-finite value '" + s + "'");
      return false;
    }
    if (end == begin || *end != '\0') {
      Problem(path, "not a number: '" + s + "'");
      return false;
    }
    *out = d;
    return true;
  }

  // Required (or optional, keeping *out) scalar `key` of map `node`, times `scale`.
  void Get(const YAML::Node& node, const std::string& prefix, const std::string& key, double* out,
           double scale = 1.0, bool optional = false) {
    if (!node) return;
    const YAML::Node v = node[key];
    if (!v) {
      if (!optional) Problem(Join(prefix, key), "missing key");
      return;
    }
    double d;
    if (Number(v, Join(prefix, key), &d)) *out = d * scale;
  }

  void GetInt(const YAML::Node& node, const std::string& prefix, const std::string& key, int* out) {
    double d = *out;
    Get(node, prefix, key, &d);
    if (d != std::floor(d) || d < 1 || d > 1e6) {
      Problem(Join(prefix, key), "expected a positive integer");
      return;
    }
    *out = static_cast<int>(d);
  }

  // An interval [lo, hi]; null on a side means unbounded. Optional keys leave *out alone.
  void GetInterval(const YAML::Node& node, const std::string& prefix, const std::string& key,
                   Interval* out, double scale = 1.0, bool optional = false) {
    if (!node) return;
    const std::string path = Join(prefix, key);
    const YAML::Node v = node[key];
    if (!v) {
      if (!optional) Problem(path, "missing key");
      return;
    }
    if (!v.IsSequence() || v.size() != 2) {
      Problem(path, "expected [lo, hi] (null for an open side)");
      return;
    }
    Interval iv;
    double d;
    if (Number(v[0], path + "[0]", &d, true)) iv.lo = d * scale;
    if (Number(v[1], path + "[1]", &d, true)) iv.hi = d * scale;
    if (iv.lo > iv.hi) {
      std::ostringstream os;
      os << "lower bound " << v[0].Scalar() << " is above upper bound " << v[1].Scalar();
      Problem(path, os.str());
      return;
    }
    *out = iv;
  }

  template <size_t N>
  void GetArray(const YAML::Node& node, const std::string& prefix, const std::string& key,
                std::array<double, N>* out) {
    if (!node) return;
    const std::string path = Join(prefix, key);
    const YAML::Node v = node[key];
    if (!v) {
      Problem(path, "missing key");
      return;
    }
    if (!v.IsSequence() || v.size() != N) {
      Problem(path, "expected a list of " + std::to_string(N) + " numbers");
      return;
    }
    for (size_t i = 0; i < N; ++i) {
      double d;
      if (Number(v[i], path + "[" + std::to_string(i) + "]", &d)) (*out)[i] = d;
    }
  }

  static std::string Join(const std::string& a, const std::string& b) {
    return a.empty() ? b : a + "." + b;
  }

 private:
  std::string file_;
  std::vector<std::string>* problems_;
};

YAML::Node ParseFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open file");
  try {
    YAML::Node root = YAML::LoadFile(path);
    if (!root.IsMap()) throw InputError(path + ": top level must be a map");
    return root;
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": malformed YAML: " + e.what());
  }
}

void ReadConstraintSet(Reader& r, const YAML::Node& node, const std::string& path,
                       StateConstraintSet* set) {
  if (!node) return;
  r.GetInterval(node, path, "x", &set->x, 1.0, true);
  r.GetInterval(node, path, "z", &set->z, 1.0, true);
  r.GetInterval(node, path, "u", &set->u, 1.0, true);
  r.GetInterval(node, path, "w", &set->w, 1.0, true);
  r.GetInterval(node, path, "airspeed", &set->airspeed, 1.0, true);
  r.GetInterval(node, path, "alpha_deg", &set->alpha, kDeg, true);
  r.GetInterval(node, path, "theta_deg", &set->theta, kDeg, true);
  r.GetInterval(node, path, "omega_y", &set->omega_y, 1.0, true);
}

const std::set<std::string> kConstraintKeys = {"x",        "z",         "u",         "w",
                                               "airspeed", "alpha_deg", "theta_deg", "omega_y"};

}  // namespace

void ThrowIfProblems(const std::string& where, const std::vector<std::string>& problems) {
  if (problems.empty()) return;
  std::string msg = where.empty() ? "" : where + ": ";
  msg += problems.size() == 1 ? problems[0] : std::to_string(problems.size()) + " problems:";
  if (problems.size() > 1)
    for (const auto& p : problems) msg += "\n  " + p;
  throw InputError(msg);
}

namespace {

// What a YAML library call may still throw past the reader's checks, as the InputError of the
// file (found by fuzzing: a key that is not a scalar).
template <typename Load>
auto Guarded(const std::string& path, const Load& load) {
  try {
    return load();
  } catch (const YAML::Exception& e) {
    throw InputError(path + ": malformed YAML: " + e.what());
  }
}

AircraftParams ReadAircraftFile(const std::string& path) {
  const YAML::Node root = ParseFile(path);
  std::vector<std::string> problems;
  Reader r(path, &problems);
  AircraftParams a;
  r.CheckKeys(root, "",
              {"name", "mass",     "Jy",       "S",         "b",          "c",       "rho",
               "g",    "e",        "S_prop",   "C_prop",    "k_motor",    "M_blend", "alpha0_blend",
               "CD_p", "CL_0",     "CL_alpha", "CL_q",      "CL_delta_e", "CD_q",    "CD_delta_e",
               "Cm_0", "Cm_alpha", "Cm_q",     "Cm_delta_e"});
  if (root["name"] && root["name"].IsScalar()) a.name = root["name"].Scalar();
  struct Field {
    const char* key;
    double* value;
  };
  const Field fields[] = {
      {"mass", &a.mass},
      {"Jy", &a.Jy},
      {"S", &a.S},
      {"b", &a.b},
      {"c", &a.c},
      {"rho", &a.rho},
      {"g", &a.g},
      {"e", &a.e},
      {"S_prop", &a.S_prop},
      {"C_prop", &a.C_prop},
      {"k_motor", &a.k_motor},
      {"M_blend", &a.M_blend},
      {"alpha0_blend", &a.alpha0_blend},
      {"CD_p", &a.CD_p},
      {"CL_0", &a.CL_0},
      {"CL_alpha", &a.CL_alpha},
      {"CL_q", &a.CL_q},
      {"CL_delta_e", &a.CL_delta_e},
      {"CD_q", &a.CD_q},
      {"CD_delta_e", &a.CD_delta_e},
      {"Cm_0", &a.Cm_0},
      {"Cm_alpha", &a.Cm_alpha},
      {"Cm_q", &a.Cm_q},
      {"Cm_delta_e", &a.Cm_delta_e},
  };
  const size_t before = problems.size();
  for (const Field& f : fields) r.Get(root, "", f.key, f.value);
  if (problems.size() == before) {
    for (const std::string& p : ValidateAircraft(a)) problems.push_back(path + ": " + p);
  }
  ThrowIfProblems("", problems);
  return a;
}

void ReadStartNetTimingWindInputs(Reader& r, const YAML::Node& root, Scenario* s) {
  const YAML::Node start = r.Map(root, "", "start", {"x", "z", "airspeed"});
  r.Get(start, "start", "x", &s->x0);
  r.Get(start, "start", "z", &s->z0);
  r.Get(start, "start", "airspeed", &s->airspeed0);

  const YAML::Node net = r.Map(root, "", "net", {"x", "z"});
  r.Get(net, "net", "x", &s->net_x);
  r.GetInterval(net, "net", "z", &s->net_z);

  const YAML::Node timing =
      r.Map(root, "", "timing", {"tf", "tf_start", "Tp", "dt", "headwind_stretch"});
  // t_f fixed (a number) or free within an interval ([lo, hi]: docs/method.md, "Free arrival
  // time"), its search starting at tf_start (default: the interval's point nearest 24 s).
  if (timing && timing["tf"] && timing["tf"].IsSequence()) {
    Interval range;
    r.GetInterval(timing, "timing", "tf", &range);
    s->tf_range = range;
    s->tf = std::clamp(s->tf, range.lo, range.hi);
    if (timing["tf_start"]) r.Get(timing, "timing", "tf_start", &s->tf);
  } else {
    if (timing && timing["tf_start"])
      r.Problem("timing.tf_start", "only with a free t_f (timing.tf: [lo, hi])");
    r.Get(timing, "timing", "tf", &s->tf);
  }
  r.Get(timing, "timing", "Tp", &s->Tp);
  r.Get(timing, "timing", "dt", &s->dt);
  r.Get(timing, "timing", "headwind_stretch", &s->headwind_stretch);

  const YAML::Node wind = r.Map(root, "", "wind", {"us", "ws"});
  r.Get(wind, "wind", "us", &s->wind_us);
  r.Get(wind, "wind", "ws", &s->wind_ws);

  const YAML::Node inputs = r.Map(root, "", "inputs", {"delta_e_deg", "delta_t"});
  r.GetInterval(inputs, "inputs", "delta_e_deg", &s->delta_e, kDeg);
  r.GetInterval(inputs, "inputs", "delta_t", &s->delta_t);
}

void ReadGeneration(Reader& r, const YAML::Node& root, GenerationSpec* g) {
  const YAML::Node gen = r.Map(root, "", "generation",
                               {"thrust_weight", "input_rate_weight", "before_tf", "at_tf",
                                "after_tf", "initial_guess_end"});
  r.Get(gen, "generation", "thrust_weight", &g->thrust_weight);
  r.Get(gen, "generation", "input_rate_weight", &g->input_rate_weight);
  if (!gen) return;
  ReadConstraintSet(r, r.Map(gen, "generation", "before_tf", kConstraintKeys),
                    "generation.before_tf", &g->before_tf);
  ReadConstraintSet(r, r.Map(gen, "generation", "at_tf", kConstraintKeys), "generation.at_tf",
                    &g->at_tf);
  ReadConstraintSet(r, r.Map(gen, "generation", "after_tf", kConstraintKeys), "generation.after_tf",
                    &g->after_tf);
  const std::string p = "generation.initial_guess_end";
  const YAML::Node guess = r.Map(gen, "generation", "initial_guess_end",
                                 {"x", "z", "airspeed", "alpha_deg", "theta_deg", "omega_y"});
  r.Get(guess, p, "x", &g->guess_x);
  r.Get(guess, p, "z", &g->guess_z);
  r.Get(guess, p, "airspeed", &g->guess_airspeed);
  r.Get(guess, p, "alpha_deg", &g->guess_alpha, kDeg);
  r.Get(guess, p, "theta_deg", &g->guess_theta, kDeg);
  r.Get(guess, p, "omega_y", &g->guess_omega_y);
}

void ReadNmpc(Reader& r, const YAML::Node& root, NmpcSpec* m) {
  const YAML::Node nmpc = r.Map(root, "", "nmpc",
                                {"horizon", "Qx", "terminal_factor", "Qu", "alpha_deg", "theta_deg",
                                 "omega_y", "position_corridor", "airspeed_corridor"});
  if (!nmpc) return;
  r.GetInt(nmpc, "nmpc", "horizon", &m->horizon);
  r.GetArray(nmpc, "nmpc", "Qx", &m->Qx);
  r.Get(nmpc, "nmpc", "terminal_factor", &m->terminal_factor);
  r.GetArray(nmpc, "nmpc", "Qu", &m->Qu);
  r.GetInterval(nmpc, "nmpc", "alpha_deg", &m->alpha, kDeg);
  r.GetInterval(nmpc, "nmpc", "theta_deg", &m->theta, kDeg);
  r.GetInterval(nmpc, "nmpc", "omega_y", &m->omega_y);
  const YAML::Node pc =
      r.Map(nmpc, "nmpc", "position_corridor", {"z_floor", "z_slope", "z_ceiling"});
  r.Get(pc, "nmpc.position_corridor", "z_floor", &m->corridor_z_floor);
  r.Get(pc, "nmpc.position_corridor", "z_slope", &m->corridor_z_slope);
  r.Get(pc, "nmpc.position_corridor", "z_ceiling", &m->corridor_z_ceiling);
  const YAML::Node ac = r.Map(nmpc, "nmpc", "airspeed_corridor", {"va_max", "va_slope"});
  r.Get(ac, "nmpc.airspeed_corridor", "va_max", &m->corridor_va_max);
  r.Get(ac, "nmpc.airspeed_corridor", "va_slope", &m->corridor_va_slope);
}

void ReadGustsAndSuccess(Reader& r, const YAML::Node& root, Scenario* s) {
  GustSpec& gs = s->gusts;
  const YAML::Node gusts = r.Map(
      root, "", "gusts", {"sigma_u", "sigma_w", "L_u", "L_w", "airspeed", "noise_std", "clip"});
  r.Get(gusts, "gusts", "sigma_u", &gs.sigma_u);
  r.Get(gusts, "gusts", "sigma_w", &gs.sigma_w);
  r.Get(gusts, "gusts", "L_u", &gs.L_u);
  r.Get(gusts, "gusts", "L_w", &gs.L_w);
  r.Get(gusts, "gusts", "airspeed", &gs.airspeed);
  r.Get(gusts, "gusts", "noise_std", &gs.noise_std);
  r.Get(gusts, "gusts", "clip", &gs.clip);

  const YAML::Node success = r.Map(root, "", "success", {"airspeed_fraction", "z"});
  r.Get(success, "success", "airspeed_fraction", &s->success.airspeed_fraction);
  r.GetInterval(success, "success", "z", &s->success.z);
}

// The optional `plant:` section (problem/plant.h); every key optional, defaults as the model.
void ReadPlant(Reader& r, const YAML::Node& root, PlantSpec* p) {
  const YAML::Node plant =
      r.Map(root, "", "plant", {"wind_error", "wind_changes", "mismatch", "sensors", "actuator"},
            /*optional=*/true);
  if (!plant) return;
  const YAML::Node we = r.Map(plant, "plant", "wind_error", {"us", "ws"}, true);
  r.Get(we, "plant.wind_error", "us", &p->wind_error_us, 1.0, true);
  r.Get(we, "plant.wind_error", "ws", &p->wind_error_ws, 1.0, true);
  if (const YAML::Node changes = plant["wind_changes"]) {
    if (!changes.IsSequence()) {
      r.Problem("plant.wind_changes", "expected a list of {time, us, ws, ramp}");
    } else {
      for (size_t i = 0; i < changes.size(); ++i) {
        const std::string key = "plant.wind_changes[" + std::to_string(i) + "]";
        if (!changes[i].IsMap()) {
          r.Problem(key, "expected a map {time, us, ws, ramp}");
          continue;
        }
        r.CheckKeys(changes[i], key, {"time", "us", "ws", "ramp"});
        WindChange c;
        r.Get(changes[i], key, "time", &c.time);
        r.Get(changes[i], key, "us", &c.us, 1.0, true);
        r.Get(changes[i], key, "ws", &c.ws, 1.0, true);
        r.Get(changes[i], key, "ramp", &c.ramp, 1.0, true);
        p->wind_changes.push_back(c);
      }
    }
  }
  ModelMismatch& m = p->mismatch;
  const YAML::Node mm = r.Map(plant, "plant", "mismatch",
                              {"lift", "drag", "moment", "mass", "inertia", "propeller"}, true);
  r.Get(mm, "plant.mismatch", "lift", &m.lift, 1.0, true);
  r.Get(mm, "plant.mismatch", "drag", &m.drag, 1.0, true);
  r.Get(mm, "plant.mismatch", "moment", &m.moment, 1.0, true);
  r.Get(mm, "plant.mismatch", "mass", &m.mass, 1.0, true);
  r.Get(mm, "plant.mismatch", "inertia", &m.inertia, 1.0, true);
  r.Get(mm, "plant.mismatch", "propeller", &m.propeller, 1.0, true);
  SensorNoise& n = p->sensors.noise;
  const YAML::Node sn = r.Map(plant, "plant", "sensors",
                              {"default_noise_factor", "position", "velocity", "airspeed",
                               "alpha_deg", "theta_deg", "omega_y", "delay_steps"},
                              true);
  double factor = 0.0;
  r.Get(sn, "plant.sensors", "default_noise_factor", &factor, 1.0, true);
  if (factor != 0.0) n = DefaultSensorNoise().Scaled(factor);
  r.Get(sn, "plant.sensors", "position", &n.position, 1.0, true);
  r.Get(sn, "plant.sensors", "velocity", &n.velocity, 1.0, true);
  r.Get(sn, "plant.sensors", "airspeed", &n.airspeed, 1.0, true);
  r.Get(sn, "plant.sensors", "alpha_deg", &n.alpha, kDeg, true);
  r.Get(sn, "plant.sensors", "theta_deg", &n.theta, kDeg, true);
  r.Get(sn, "plant.sensors", "omega_y", &n.omega_y, 1.0, true);
  double delay = 0.0;
  r.Get(sn, "plant.sensors", "delay_steps", &delay, 1.0, true);
  p->sensors.delay_steps = delay == 0.0 ? 0 : delay == 1.0 ? 1 : -1;  // -1: ValidatePlant says
  const YAML::Node ac = r.Map(plant, "plant", "actuator", {"time_constant", "delay_steps"}, true);
  r.Get(ac, "plant.actuator", "time_constant", &p->actuator.time_constant, 1.0, true);
  delay = 0.0;
  r.Get(ac, "plant.actuator", "delay_steps", &delay, 1.0, true);
  p->actuator.delay_steps = delay == 0.0 ? 0 : delay == 1.0 ? 1 : -1;
}

Scenario ReadScenarioFile(const std::string& path) {
  const YAML::Node root = ParseFile(path);
  std::vector<std::string> problems;
  Reader r(path, &problems);
  Scenario s;
  r.CheckKeys(root, "",
              {"name", "start", "net", "timing", "wind", "inputs", "generation", "nmpc", "gusts",
               "success", "plant"});
  if (root["name"] && root["name"].IsScalar()) s.name = root["name"].Scalar();
  ReadStartNetTimingWindInputs(r, root, &s);
  ReadGeneration(r, root, &s.generation);
  ReadNmpc(r, root, &s.nmpc);
  ReadGustsAndSuccess(r, root, &s);
  ReadPlant(r, root, &s.plant);
  if (problems.empty()) {
    for (const std::string& p : ValidateScenario(s)) problems.push_back(path + ": " + p);
  }
  ThrowIfProblems("", problems);
  return s;
}

}  // namespace

AircraftParams LoadAircraft(const std::string& path) {
  return Guarded(path, [&] { return ReadAircraftFile(path); });
}

Scenario LoadScenario(const std::string& path) {
  return Guarded(path, [&] { return ReadScenarioFile(path); });
}

}  // namespace perchland
