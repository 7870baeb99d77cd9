#include <ntrailer/scenario.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace ntrailer {
namespace {

// Files beyond this size are refused before parsing: a scenario is a few hundred bytes.
constexpr std::size_t kMaxScenarioBytes = 16u << 20;

int edit_distance(const std::string& a, const std::string& b) {
  std::vector<int> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = int(j);
  for (std::size_t i = 1; i <= a.size(); ++i) {
    int diag = row[0];
    row[0] = int(i);
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const int up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// How a node is shown after "got": the scalar as written, else its kind.
std::string shown(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Scalar: {
      std::string s = n.Scalar();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return s.empty() ? "an empty string" : s;
    }
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Null:
      return "nothing";
    default:
      return "nothing";
  }
}

[[noreturn]] void fail(const std::string& path, const std::string& rule, const std::string& got) {
  throw ScenarioError(path + ": " + rule + " (got " + got + ")");
}

// A mapping in the scenario, read key by key; keys it was not built with are rejected.
class Section {
 public:
  Section(const YAML::Node& node, std::string path, std::vector<std::string> allowed)
      : node_(node), path_(std::move(path)), allowed_(std::move(allowed)) {
    if (!node_.IsMap()) fail(path_.empty() ? "scenario" : path_, "must be a mapping", shown(node_));
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (std::find(allowed_.begin(), allowed_.end(), key) != allowed_.end()) continue;
      std::string rule = "is not a known key";
      const std::string* best = nullptr;
      int best_d = 3;
      for (const auto& a : allowed_) {
        const int d = edit_distance(key, a);
        if (d < best_d) best_d = d, best = &a;
      }
      if (best)
        rule += "; did you mean '" + *best + "'?";
      else
        rule += " here; known keys: " + join(allowed_);
      fail(child_path(key), rule, "'" + key + "'");
    }
  }

  bool has(const std::string& key) const { return bool(node_[key]); }
  std::string child_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }
  YAML::Node node(const std::string& key) const {
    const YAML::Node n = node_[key];
    if (!n) fail(child_path(key), "is required", "nothing");
    return n;
  }
  Section section(const std::string& key, std::vector<std::string> allowed) const {
    return Section(node(key), child_path(key), std::move(allowed));
  }

  double number(const std::string& key) const { return as_number(node(key), child_path(key)); }
  double number_or(const std::string& key, double fallback) const {
    return has(key) ? number(key) : fallback;
  }
  std::string text(const std::string& key) const {
    const YAML::Node n = node(key);
    if (!n.IsScalar()) fail(child_path(key), "must be a string", shown(n));
    return n.Scalar();
  }
  std::string text_or(const std::string& key, const std::string& fallback) const {
    return has(key) ? text(key) : fallback;
  }
  bool flag_or(const std::string& key, bool fallback) const {
    if (!has(key)) return fallback;
    const YAML::Node n = node(key);
    if (n.IsScalar()) {
      const std::string& s = n.Scalar();
      if (s == "true" || s == "True" || s == "on" || s == "yes") return true;
      if (s == "false" || s == "False" || s == "off" || s == "no") return false;
    }
    fail(child_path(key), "must be true or false", shown(n));
  }
  std::vector<double> numbers(const std::string& key) const {
    const YAML::Node n = node(key);
    if (!n.IsSequence()) fail(child_path(key), "must be a list of numbers", shown(n));
    std::vector<double> v;
    v.reserve(n.size());
    for (std::size_t i = 0; i < n.size(); ++i)
      v.push_back(as_number(n[i], child_path(key) + "[" + std::to_string(i) + "]"));
    return v;
  }

  static double as_number(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar()) fail(path, "must be a number", shown(n));
    const std::string& s = n.Scalar();
    double value = 0;
    std::istringstream in(s);
    in.imbue(std::locale::classic());
    in >> value;
    if (in.fail() || !in.eof()) {
      // YAML's own spellings of the special values.
      if (s == ".inf" || s == ".Inf" || s == "+.inf")
        value = HUGE_VAL;
      else if (s == "-.inf" || s == "-.Inf")
        value = -HUGE_VAL;
      else if (s == ".nan" || s == ".NaN")
        value = NAN;
      else
        fail(path, "must be a number", s.empty() ? "an empty string" : "'" + s + "'");
    }
    if (!std::isfinite(value)) fail(path, "must be a finite number", s);
    return value;
  }

 private:
  static std::string join(const std::vector<std::string>& v) {
    std::string s;
    for (const auto& x : v) s += (s.empty() ? "" : ", ") + x;
    return s;
  }
  YAML::Node node_;
  std::string path_;
  std::vector<std::string> allowed_;
};

void require(const CheckResult& c, const std::string& prefix = "") {
  if (!c) throw ScenarioError(check_message(c, prefix));
}

std::string got_number(double v) {
  return format_number(v);
}

Reference<double> parse_trajectory(const Section& ref) {
  const YAML::Node n = ref.node("trajectory");
  if (!n.IsMap()) fail(ref.child_path("trajectory"), "must be a mapping", shown(n));
  const std::string path = ref.child_path("trajectory");
  if (!n["type"]) fail(path + ".type", "is required (ellipse or lissajous)", "nothing");
  const std::string type = n["type"].IsScalar() ? n["type"].Scalar() : shown(n["type"]);
  if (type == "ellipse") {
    const Section s(n, path, {"type", "ax", "ay", "omega", "phase", "cx", "cy"});
    EllipseTrajectory<double> e;
    e.ax = s.number("ax");
    e.ay = s.number("ay");
    e.omega = s.number("omega");
    e.phase = s.number_or("phase", 0);
    e.cx = s.number_or("cx", 0);
    e.cy = s.number_or("cy", 0);
    if (!(e.ax > 0)) fail(s.child_path("ax"), "must be > 0", got_number(e.ax));
    if (!(e.ay > 0)) fail(s.child_path("ay"), "must be > 0", got_number(e.ay));
    if (e.omega == 0)
      fail(s.child_path("omega"), "must be non-zero for a persistently exciting reference (A2)",
           got_number(e.omega));
    return e;
  }
  if (type == "lissajous") {
    const Section s(n, path, {"type", "ax", "ay", "wx", "wy", "px", "py", "cx", "cy"});
    LissajousTrajectory<double> l;
    l.ax = s.number("ax");
    l.ay = s.number("ay");
    l.wx = s.number("wx");
    l.wy = s.number("wy");
    l.px = s.number_or("px", 0);
    l.py = s.number_or("py", 0);
    l.cx = s.number_or("cx", 0);
    l.cy = s.number_or("cy", 0);
    if (!(l.ax > 0)) fail(s.child_path("ax"), "must be > 0", got_number(l.ax));
    if (!(l.ay > 0)) fail(s.child_path("ay"), "must be > 0", got_number(l.ay));
    if (l.wx == 0) fail(s.child_path("wx"), "must be non-zero", got_number(l.wx));
    if (l.wy == 0) fail(s.child_path("wy"), "must be non-zero", got_number(l.wy));
    return l;
  }
  fail(path + ".type", "must be one of: ellipse, lissajous", "'" + type + "'");
}

}  // namespace

bool Scenario::has_joint_limits() const noexcept {
  for (const TrailerParams<double>& t : trailers)
    if (t.joint_limit < Constants<double>::infinity()) return true;
  return false;
}

Vehicle<double> Scenario::vehicle() const {
  return Vehicle<double>(tractor, trailers);
}

Vehicle<double> Scenario::controller_model() const {
  std::vector<TrailerParams<double>> model = trailers;
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!model_lengths.empty()) model[i].length = model_lengths[i];
    if (!model_hitch_offsets.empty()) model[i].hitch_offset = model_hitch_offsets[i];
  }
  return Vehicle<double>(tractor, model);
}

StateVector<double, kDynamic> Scenario::initial_state() const {
  const int n = trailer_count();
  StateVector<double, kDynamic> q(n + 3);
  for (int i = 0; i < n; ++i) q[i] = initial_beta[i];
  q[n] = initial_posture.theta;
  q[n + 1] = initial_posture.x;
  q[n + 2] = initial_posture.y;
  return q;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::string& default_name) {
  if (yaml_text.size() > kMaxScenarioBytes)
    throw ScenarioError(source + ": is " + std::to_string(yaml_text.size()) +
                        " bytes; a scenario file may have at most " +
                        std::to_string(kMaxScenarioBytes) + " bytes");
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                        std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root || root.IsNull())
    throw ScenarioError(source + ": is empty; expected a scenario mapping");
  if (!root.IsMap())
    throw ScenarioError(source + ": must be a mapping of scenario sections (got " + shown(root) +
                        ")");

  const Section top(root, "",
                    {"name", "description", "vehicle", "controller", "reference", "initial",
                     "simulation", "summary"});
  Scenario sc;
  sc.name = top.text_or("name", default_name.empty() ? source : default_name);
  sc.description = top.text_or("description", "");

  // vehicle
  const Section veh = top.section("vehicle", {"tractor", "trailers"});
  const Section tr = veh.section("tractor", {"wheel_radius", "wheel_base", "max_wheel_speed"});
  sc.tractor.wheel_radius = tr.number("wheel_radius");
  sc.tractor.wheel_base = tr.number("wheel_base");
  sc.tractor.max_wheel_speed = tr.number_or("max_wheel_speed", Constants<double>::infinity());
  require(check_tractor(sc.tractor), "vehicle.");
  const YAML::Node trailers = veh.node("trailers");
  if (!trailers.IsSequence() || trailers.size() == 0)
    fail("vehicle.trailers", "must be a list of at least 1 trailer", shown(trailers));
  for (std::size_t i = 0; i < trailers.size(); ++i) {
    const Section t(trailers[i], "vehicle.trailers[" + std::to_string(i) + "]",
                    {"length", "hitch_offset", "joint_limit"});
    TrailerParams<double> p;
    p.length = t.number("length");
    p.hitch_offset = t.number("hitch_offset");
    p.joint_limit = t.number_or("joint_limit", p.joint_limit);
    require(check_trailer(p, int(i)), "vehicle.");
    sc.trailers.push_back(p);
  }
  const int n = sc.trailer_count();

  // controller
  const Section ctl =
      top.section("controller", {"task", "k_a", "k_p", "eta", "sigma", "epsilon", "w", "delta",
                                 "lengths", "hitch_offsets", "joint_guard"});
  const std::string task = ctl.text("task");
  VfoParams<double>& vfo = sc.controller.vfo;
  if (task == "set_point")
    vfo.task = Task::set_point;
  else if (task == "tracking")
    vfo.task = Task::tracking;
  else
    fail("controller.task", "must be set_point or tracking", "'" + task + "'");
  const bool set_point = vfo.task == Task::set_point;
  vfo.k_a = ctl.number("k_a");
  vfo.k_p = ctl.number("k_p");
  vfo.sigma = ctl.number("sigma");
  vfo.epsilon = ctl.number_or("epsilon", 0);
  if (set_point) {
    vfo.eta = ctl.number("eta");
    sc.controller.w = ctl.number("w");
    sc.controller.delta = ctl.number("delta");
  } else {
    for (const char* key : {"eta", "w", "delta"})
      if (ctl.has(key))
        fail(ctl.child_path(key), "applies to the set_point task only", shown(ctl.node(key)));
  }
  require(check_controller(sc.controller));
  for (const char* key : {"lengths", "hitch_offsets"}) {
    if (!ctl.has(key)) continue;
    std::vector<double> v = ctl.numbers(key);
    if (int(v.size()) != n)
      fail(ctl.child_path(key), "must list one value per trailer (" + std::to_string(n) + ")",
           std::to_string(v.size()) + " values");
    for (int i = 0; i < n; ++i) {
      const std::string path = ctl.child_path(key) + "[" + std::to_string(i) + "]";
      if (std::string(key) == "lengths" && !(v[i] > 0)) fail(path, "must be > 0", got_number(v[i]));
      if (std::string(key) == "hitch_offsets" && v[i] == 0)
        fail(path, "must be non-zero for a non-standard N-trailer", got_number(v[i]));
    }
    (std::string(key) == "lengths" ? sc.model_lengths : sc.model_hitch_offsets) = std::move(v);
  }

  if (ctl.has("joint_guard")) {
    const Section g = ctl.section(
        "joint_guard", {"guard", "recovery", "block_factor", "block_time", "release_fraction",
                        "pull_up_speed", "max_pull_up_time", "pull_up_alignment", "pull_up_gain"});
    JointGuardParams<double>& jg = sc.joint_guard;
    jg.guard = g.flag_or("guard", jg.guard);
    jg.recovery = g.flag_or("recovery", jg.recovery);
    jg.block_factor = g.number_or("block_factor", jg.block_factor);
    jg.block_time = g.number_or("block_time", jg.block_time);
    jg.release_fraction = g.number_or("release_fraction", jg.release_fraction);
    jg.pull_up_speed = g.number_or("pull_up_speed", jg.pull_up_speed);
    jg.max_pull_up_time = g.number_or("max_pull_up_time", jg.max_pull_up_time);
    jg.pull_up_alignment = g.number_or("pull_up_alignment", jg.pull_up_alignment);
    jg.pull_up_gain = g.number_or("pull_up_gain", jg.pull_up_gain);
  }

  // reference
  const Section ref = top.section("reference", {"set_point", "trajectory"});
  if (set_point) {
    if (ref.has("trajectory"))
      fail("reference.trajectory", "applies to the tracking task only", "a trajectory");
    const Section s = ref.section("set_point", {"theta", "x", "y"});
    sc.reference = SetPoint<double>{{s.number("theta"), s.number("x"), s.number("y")}};
  } else {
    if (ref.has("set_point"))
      fail("reference.set_point", "applies to the set_point task only", "a set-point");
    sc.reference = parse_trajectory(ref);
  }

  // initial configuration
  const Section ini = top.section("initial", {"beta", "theta", "x", "y"});
  sc.initial_beta = ini.numbers("beta");
  if (int(sc.initial_beta.size()) != n)
    fail("initial.beta", "must list one joint angle per trailer (" + std::to_string(n) + ")",
         std::to_string(sc.initial_beta.size()) + " values");
  sc.initial_posture = {ini.number("theta"), ini.number("x"), ini.number("y")};
  for (int i = 0; i < n; ++i)
    if (!(std::abs(sc.initial_beta[i]) <= sc.trailers[i].joint_limit))
      fail("initial.beta[" + std::to_string(i) + "]",
           "must lie within vehicle.trailers[" + std::to_string(i) + "].joint_limit (" +
               got_number(sc.trailers[i].joint_limit) + ")",
           got_number(sc.initial_beta[i]));

  // simulation
  const Section sim = top.section("simulation", {"duration", "control_period", "substeps"});
  sc.simulation.duration = sim.number("duration");
  sc.simulation.control_period = sim.number_or("control_period", 0.01);
  const double substeps = sim.number_or("substeps", 10);
  if (substeps != std::floor(substeps) || substeps < 1 || substeps > 1e6)
    fail("simulation.substeps", "must be an integer in [1, 1000000]", got_number(substeps));
  sc.simulation.substeps = int(substeps);
  require(check_simulation(sc.simulation));
  sc.joint_guard.control_period = sc.simulation.control_period;
  require(check_joint_guard(sc.joint_guard), "controller.");
  if (sc.simulation.periods() > 100'000'000)
    fail("simulation.duration", "must not exceed 1e8 control periods",
         got_number(sc.simulation.duration));

  // summary options
  if (top.has("summary")) {
    const Section sum =
        top.section("summary", {"folding_angle", "settling_time", "tracking_tolerance", "w"});
    SummaryOptions& o = sc.summary;
    o.folding_angle = sum.number_or("folding_angle", o.folding_angle);
    if (!(o.folding_angle > 0))
      fail("summary.folding_angle", "must be > 0", got_number(o.folding_angle));
    if (sum.has("settling_time")) {
      o.settling_time = sum.number("settling_time");
      if (!(*o.settling_time >= 0 && *o.settling_time <= sc.simulation.duration))
        fail("summary.settling_time", "must lie in [0, simulation.duration]",
             got_number(*o.settling_time));
    }
    o.tracking_tolerance = sum.number_or("tracking_tolerance", o.tracking_tolerance);
    if (!(o.tracking_tolerance > 0))
      fail("summary.tracking_tolerance", "must be > 0", got_number(o.tracking_tolerance));
    o.w = sum.number_or("w", o.w);
    if (!(o.w > 0 && o.w <= 1)) fail("summary.w", "must lie in (0, 1]", got_number(o.w));
  }
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(path + ": cannot be opened");
  in.seekg(0, std::ios::end);
  const auto size = in.tellg();
  if (size < 0) throw ScenarioError(path + ": cannot be read");
  if (std::size_t(size) > kMaxScenarioBytes)
    throw ScenarioError(path + ": is " + std::to_string(std::size_t(size)) +
                        " bytes; a scenario file may have at most " +
                        std::to_string(kMaxScenarioBytes) + " bytes");
  in.seekg(0);
  std::string text(std::size_t(size), '\0');
  in.read(text.data(), size);
  if (!in) throw ScenarioError(path + ": cannot be read");
  std::string stem = path.substr(path.find_last_of('/') + 1);
  stem = stem.substr(0, stem.find_last_of('.'));
  return parse_scenario(text, path, stem);
}

const BuiltinScenario* find_builtin_scenario(const std::string& name) {
  for (const BuiltinScenario& b : builtin_scenarios())
    if (name == b.name) return &b;
  return nullptr;
}

Scenario load_scenario(const std::string& name_or_path) {
  if (const BuiltinScenario* b = find_builtin_scenario(name_or_path))
    return parse_scenario(b->yaml, b->name);
  return load_scenario_file(name_or_path);
}

}  // namespace ntrailer
