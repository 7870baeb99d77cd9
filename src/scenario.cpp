#include <ntrailer/scenario.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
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
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Null: return "nothing";
    default: return "nothing";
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
      if (best) rule += "; did you mean '" + *best + "'?";
      else rule += " here; known keys: " + join(allowed_);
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
      if (s == ".inf" || s == ".Inf" || s == "+.inf") value = HUGE_VAL;
      else if (s == "-.inf" || s == "-.Inf") value = -HUGE_VAL;
      else if (s == ".nan" || s == ".NaN") value = NAN;
      else fail(path, "must be a number", s.empty() ? "an empty string" : "'" + s + "'");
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

std::string got_number(double v) { return format_number(v); }

// A CSV file of numbers with a header line naming the columns; '#' starts a comment line.
// Returns the columns asked for (optional ones may be missing: empty vectors).
std::map<std::string, std::vector<double>> read_csv_columns(
    const std::string& file, const std::string& key_path, const std::vector<std::string>& required,
    const std::vector<std::string>& optional) {
  std::ifstream in(file);
  if (!in) fail(key_path, "names a file that cannot be opened", "'" + file + "'");
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  auto split = [](const std::string& l) {
    std::vector<std::string> cells;
    std::stringstream ss(l);
    for (std::string c; std::getline(ss, c, ',');) {
      const auto b = c.find_first_not_of(" \t\r"), e = c.find_last_not_of(" \t\r");
      cells.push_back(b == std::string::npos ? "" : c.substr(b, e - b + 1));
    }
    return cells;
  };
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    header = split(line);
    break;
  }
  std::vector<int> index;
  std::string names;
  for (const std::string& r : required) names += (names.empty() ? "" : ", ") + r;
  for (const std::string& r : required) {
    const auto it = std::find(header.begin(), header.end(), r);
    if (it == header.end())
      fail(key_path, "names a CSV file whose header must have the columns " + names,
           "'" + file + "' without '" + r + "'");
    index.push_back(int(it - header.begin()));
  }
  std::vector<std::string> present = required;
  for (const std::string& o : optional) {
    const auto it = std::find(header.begin(), header.end(), o);
    if (it == header.end()) continue;
    index.push_back(int(it - header.begin()));
    present.push_back(o);
  }
  std::map<std::string, std::vector<double>> out;
  for (const std::string& c : present) out[c];
  while (std::getline(in, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != header.size())
      fail(file + ":" + std::to_string(line_no),
           "must have one value per column of the header (" + std::to_string(header.size()) + ")",
           std::to_string(cells.size()) + " values");
    for (std::size_t c = 0; c < present.size(); ++c) {
      const std::string& cell = cells[index[c]];
      double v = 0;
      std::istringstream is(cell);
      is.imbue(std::locale::classic());
      is >> v;
      if (is.fail() || !is.eof() || !std::isfinite(v))
        fail(file + ":" + std::to_string(line_no) + "." + present[c], "must be a finite number",
             "'" + cell + "'");
      out[present[c]].push_back(v);
    }
  }
  if (out[required.front()].size() < 2)
    fail(key_path, "names a CSV file that must hold at least 2 rows of samples",
         std::to_string(out[required.front()].size()) + " in '" + file + "'");
  return out;
}

std::string resolve(const std::string& base_dir, const std::string& file) {
  if (file.empty() || file[0] == '/' || base_dir.empty()) return file;
  return base_dir + "/" + file;
}

// Times must increase strictly; names the first offender.
void require_increasing(const std::vector<double>& t, const std::string& where) {
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      fail(where + "[" + std::to_string(i) + "].t",
           "must be later than the sample before (" + format_number(t[i - 1]) + ")",
           format_number(t[i]));
}

Reference<double> parse_trajectory(const Section& ref, const std::string& base_dir, double sigma) {
  const YAML::Node n = ref.node("trajectory");
  if (!n.IsMap()) fail(ref.child_path("trajectory"), "must be a mapping", shown(n));
  const std::string path = ref.child_path("trajectory");
  if (!n["type"])
    fail(path + ".type", "is required (ellipse, lissajous, line, circle, unicycle or samples)",
         "nothing");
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
  if (type == "line") {
    const Section s(n, path, {"type", "x0", "y0", "heading", "speed"});
    LineTrajectory<double> l;
    l.x0 = s.number_or("x0", 0);
    l.y0 = s.number_or("y0", 0);
    l.heading = s.number("heading");
    l.speed = s.number("speed");
    if (!(l.speed > 0))
      fail(s.child_path("speed"), "must be > 0 for a persistently exciting reference (A2)",
           got_number(l.speed));
    return l;
  }
  if (type == "circle") {
    const Section s(n, path, {"type", "cx", "cy", "radius", "omega", "phase"});
    CircleTrajectory<double> c;
    c.cx = s.number_or("cx", 0);
    c.cy = s.number_or("cy", 0);
    c.radius = s.number("radius");
    c.omega = s.number("omega");
    c.phase = s.number_or("phase", 0);
    if (!(c.radius > 0)) fail(s.child_path("radius"), "must be > 0", got_number(c.radius));
    if (c.omega == 0)
      fail(s.child_path("omega"), "must be non-zero for a persistently exciting reference (A2)",
           got_number(c.omega));
    return c;
  }
  if (type == "unicycle") {
    const Section s(n, path, {"type", "start", "inputs", "file", "segments", "blend"});
    const Section st = s.section("start", {"theta", "x", "y"});
    const Posture<double> start{st.number("theta"), st.number("x"), st.number("y")};
    std::vector<UnicycleInputSample<double>> samples;
    std::string where = s.child_path("inputs");
    const int forms = int(s.has("inputs")) + int(s.has("file")) + int(s.has("segments"));
    if (forms != 1)
      fail(path,
           "needs exactly one of inputs (a list of [t, omega, v]), file (a CSV with columns t, "
           "omega, v) or segments (a list of [duration, omega, v])",
           forms == 0 ? "none" : std::to_string(forms) + " of them");
    if (s.has("blend") && !s.has("segments"))
      fail(s.child_path("blend"), "applies to segments only", shown(s.node("blend")));
    if (s.has("inputs")) {
      const YAML::Node list = s.node("inputs");
      if (!list.IsSequence()) fail(where, "must be a list of [t, omega, v]", shown(list));
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string item = where + "[" + std::to_string(i) + "]";
        if (!list[i].IsSequence() || list[i].size() != 3)
          fail(item, "must be [t, omega, v]", shown(list[i]));
        samples.push_back({Section::as_number(list[i][0], item + ".t"),
                           Section::as_number(list[i][1], item + ".omega"),
                           Section::as_number(list[i][2], item + ".v")});
      }
    } else if (s.has("segments")) {
      where = s.child_path("segments");
      const YAML::Node list = s.node("segments");
      if (!list.IsSequence() || list.size() == 0)
        fail(where, "must be a list of [duration, omega, v]", shown(list));
      const double blend = s.number_or("blend", 1.0);
      if (!(blend > 0)) fail(s.child_path("blend"), "must be > 0", got_number(blend));
      std::vector<UnicycleInputSegment<double>> segments;
      for (std::size_t i = 0; i < list.size(); ++i) {
        const std::string item = where + "[" + std::to_string(i) + "]";
        if (!list[i].IsSequence() || list[i].size() != 3)
          fail(item, "must be [duration, omega, v]", shown(list[i]));
        segments.push_back({Section::as_number(list[i][0], item + ".duration"),
                            Section::as_number(list[i][1], item + ".omega"),
                            Section::as_number(list[i][2], item + ".v")});
        if (!(segments.back().duration > blend))
          fail(item + ".duration", "must be longer than blend (" + format_number(blend) + " s)",
               got_number(segments.back().duration));
        if (!(segments.back().v * sigma > 0))
          fail(item + ".v",
               "must be non-zero with the sign of controller.sigma (" + format_number(sigma) +
                   ") for a persistently exciting reference (A2, Eq. 35)",
               got_number(segments.back().v));
      }
      samples = blend_input_segments(segments, blend);
    } else {
      where = s.child_path("file");
      const std::string file = resolve(base_dir, s.text("file"));
      auto cols = read_csv_columns(file, where, {"t", "omega", "v"}, {});
      for (std::size_t i = 0; i < cols["t"].size(); ++i)
        samples.push_back({cols["t"][i], cols["omega"][i], cols["v"][i]});
    }
    if (samples.size() < 2)
      fail(where, "must list at least 2 samples", std::to_string(samples.size()));
    std::vector<double> t;
    for (const auto& x : samples) t.push_back(x.t);
    require_increasing(t, where);
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (!(samples[i].v * sigma > 0))
        fail(where + "[" + std::to_string(i) + "].v",
             "must be non-zero with the sign of controller.sigma (" + format_number(sigma) +
                 ") for a persistently exciting reference (A2, Eq. 35)",
             format_number(samples[i].v));
    UnicycleTrajectory<double> u(samples, start);
    // The spline between samples must keep the sign too.
    for (std::size_t i = 0; i + 1 < t.size(); ++i)
      for (int j = 1; j < 16; ++j) {
        const double tau = t[i] + (t[i + 1] - t[i]) * j / 16.0;
        if (!(u.v().evaluate(tau).value * sigma > 0))
          fail(where, "must not let the interpolated v_r reach 0 between samples (A2)",
               "v_r = " + format_number(u.v().evaluate(tau).value) +
                   " at t = " + format_number(tau));
      }
    return u;
  }
  if (type == "samples") {
    const Section s(n, path, {"type", "file", "smoothing"});
    const std::string where = s.child_path("file");
    const std::string file = resolve(base_dir, s.text("file"));
    const double smoothing = s.number_or("smoothing", 0);
    if (!(smoothing >= 0)) fail(s.child_path("smoothing"), "must be >= 0", got_number(smoothing));
    auto cols = read_csv_columns(file, where, {"t", "x", "y"}, {"theta"});
    require_increasing(cols["t"], where);
    SampledTrajectory<double> traj(cols["t"], cols["x"], cols["y"], smoothing);
    const std::vector<double>& t = cols["t"];
    for (std::size_t i = 0; i < t.size(); ++i) {
      const CurvePoint<double> p = traj.evaluate(t[i]);
      if (!(p.velocity.norm() > 1e-9))
        fail(where + "[" + std::to_string(i) + "]",
             "the smoothed trajectory must keep moving (v_r != 0, A2)",
             "a speed of " + format_number(p.velocity.norm()) +
                 " m/s at t = " + format_number(t[i]));
      if (!cols["theta"].empty()) {
        // theta is the last trailer's heading: along the velocity forward, against it backward.
        const double heading = std::atan2(sigma * p.velocity.y(), sigma * p.velocity.x());
        if (std::cos(cols["theta"][i] - heading) < 0)
          fail(where + "[" + std::to_string(i) + "].theta",
               "must agree with the direction of travel for controller.sigma (" +
                   format_number(sigma) + "): the heading from the samples is " +
                   format_number(heading),
               format_number(cols["theta"][i]));
      }
    }
    return traj;
  }
  fail(path + ".type", "must be one of: ellipse, lissajous, line, circle, unicycle, samples",
       "'" + type + "'");
}

// reference.path: waypoints (inline or a CSV file), limits, settle_timeout; the plan is built
// here with the controller's model so that a bad path is a load-time error.
PathScenario parse_path(const Section& ref, const Scenario& sc, const std::string& base_dir) {
  const Section p = ref.section("path", {"waypoints", "file", "limits", "settle_timeout"});
  const std::string prefix = p.child_path("");
  std::vector<Waypoint<double>> wps;
  if (p.has("waypoints") == p.has("file"))
    fail(p.child_path("waypoints"),
         "exactly one of waypoints (a list) or file (a CSV with columns x, y[, theta][, time]) "
         "is needed",
         p.has("file") ? "both" : "neither");
  if (p.has("waypoints")) {
    const YAML::Node list = p.node("waypoints");
    if (!list.IsSequence())
      fail(p.child_path("waypoints"), "must be a list of waypoints", shown(list));
    for (std::size_t i = 0; i < list.size(); ++i) {
      const std::string item = p.child_path("waypoints") + "[" + std::to_string(i) + "]";
      Waypoint<double> w;
      if (list[i].IsSequence()) {
        if (list[i].size() != 2 && list[i].size() != 3)
          fail(item, "must be [x, y], [x, y, theta] or a mapping {x, y, theta, time}",
               "a list of " + std::to_string(list[i].size()));
        w.x = Section::as_number(list[i][0], item + "[0]");
        w.y = Section::as_number(list[i][1], item + "[1]");
        if (list[i].size() == 3) w.theta = Section::as_number(list[i][2], item + "[2]");
      } else {
        const Section m(list[i], item, {"x", "y", "theta", "time"});
        w.x = m.number("x");
        w.y = m.number("y");
        if (m.has("theta")) w.theta = m.number("theta");
        if (m.has("time")) w.time = m.number("time");
      }
      wps.push_back(w);
    }
  } else {
    const std::string file = resolve(base_dir, p.text("file"));
    auto cols = read_csv_columns(file, p.child_path("file"), {"x", "y"}, {"theta", "time"});
    for (std::size_t i = 0; i < cols["x"].size(); ++i) {
      Waypoint<double> w;
      w.x = cols["x"][i];
      w.y = cols["y"][i];
      if (!cols["theta"].empty()) w.theta = cols["theta"][i];
      if (!cols["time"].empty()) w.time = cols["time"][i];
      wps.push_back(w);
    }
  }
  PathScenario out;
  out.follower.controller = sc.controller;
  out.follower.first_sigma = sc.controller.vfo.sigma;
  PathLimits<double>& l = out.follower.limits;
  if (p.has("limits")) {
    const Section s =
        p.section("limits", {"max_speed", "min_speed", "max_acceleration",
                             "max_lateral_acceleration", "max_curvature", "wheel_speed_fraction",
                             "max_joint_angle", "cusp_angle", "resolution", "min_spacing"});
    l.max_speed = s.number_or("max_speed", l.max_speed);
    l.min_speed = s.number_or("min_speed", l.min_speed);
    l.max_acceleration = s.number_or("max_acceleration", l.max_acceleration);
    l.max_lateral_acceleration =
        s.number_or("max_lateral_acceleration", l.max_lateral_acceleration);
    l.max_curvature = s.number_or("max_curvature", l.max_curvature);
    l.wheel_speed_fraction = s.number_or("wheel_speed_fraction", l.wheel_speed_fraction);
    l.max_joint_angle = s.number_or("max_joint_angle", l.max_joint_angle);
    l.cusp_angle = s.number_or("cusp_angle", l.cusp_angle);
    l.resolution = s.number_or("resolution", l.resolution);
    l.min_spacing = s.number_or("min_spacing", l.min_spacing);
    require(check_path_limits(l), s.child_path(""));
  }
  out.follower.settle_timeout = p.number_or("settle_timeout", out.follower.settle_timeout);
  if (!(out.follower.settle_timeout > 0))
    fail(p.child_path("settle_timeout"), "must be > 0", got_number(out.follower.settle_timeout));
  require(check_path_follower(out.follower), "controller.");
  try {
    out.plan = build_path(wps, out.follower.first_sigma, l, sc.controller_model());
  } catch (const PathError& e) {
    throw ScenarioError(prefix + e.what());
  }
  return out;
}

}  // namespace

Vehicle<double> Scenario::vehicle() const { return Vehicle<double>(tractor, trailers); }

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
  if (!root || root.IsNull()) throw ScenarioError(source + ": is empty; expected a scenario mapping");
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
                    {"length", "hitch_offset"});
    TrailerParams<double> p;
    p.length = t.number("length");
    p.hitch_offset = t.number("hitch_offset");
    require(check_trailer(p, int(i)), "vehicle.");
    sc.trailers.push_back(p);
  }
  const int n = sc.trailer_count();

  // controller
  const Section ctl = top.section("controller", {"task", "k_a", "k_p", "eta", "sigma", "epsilon",
                                                 "w", "delta", "lengths", "hitch_offsets"});
  const std::string task = ctl.text("task");
  VfoParams<double>& vfo = sc.controller.vfo;
  const bool is_path = task == "path";
  if (task == "set_point") vfo.task = Task::set_point;
  else if (task == "tracking" || is_path)
    vfo.task = Task::tracking;
  else
    fail("controller.task", "must be set_point, tracking or path", "'" + task + "'");
  const bool set_point = vfo.task == Task::set_point;
  vfo.k_a = ctl.number("k_a");
  vfo.k_p = ctl.number("k_p");
  vfo.sigma = ctl.number("sigma");
  vfo.epsilon = ctl.number_or("epsilon", 0);
  if (set_point || is_path) {  // a path uses them at its cusps and goal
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

  // reference
  const Section ref = top.section("reference", {"set_point", "trajectory", "path"});
  const std::string base_dir = source.find('/') == std::string::npos
                                   ? std::string()
                                   : source.substr(0, source.find_last_of('/'));
  if (is_path) {
    for (const char* key : {"set_point", "trajectory"})
      if (ref.has(key))
        fail(ref.child_path(key), "does not apply to the path task (reference.path)",
             shown(ref.node(key)));
    sc.path = parse_path(ref, sc, base_dir);
    sc.reference = SetPoint<double>{sc.path->plan.segments.back().end};
  } else if (ref.has("path")) {
    fail("reference.path", "applies to the path task only (controller.task: path)", "a path");
  } else if (set_point) {
    if (ref.has("trajectory"))
      fail("reference.trajectory", "applies to the tracking task only", "a trajectory");
    const Section s = ref.section("set_point", {"theta", "x", "y"});
    sc.reference = SetPoint<double>{{s.number("theta"), s.number("x"), s.number("y")}};
  } else {
    if (ref.has("set_point"))
      fail("reference.set_point", "applies to the set_point task only", "a set-point");
    sc.reference = parse_trajectory(ref, base_dir, vfo.sigma);
  }

  // initial configuration
  const Section ini = top.section("initial", {"beta", "theta", "x", "y"});
  sc.initial_beta = ini.numbers("beta");
  if (int(sc.initial_beta.size()) != n)
    fail("initial.beta", "must list one joint angle per trailer (" + std::to_string(n) + ")",
         std::to_string(sc.initial_beta.size()) + " values");
  sc.initial_posture = {ini.number("theta"), ini.number("x"), ini.number("y")};

  // simulation
  const Section sim = top.section("simulation", {"duration", "control_period", "substeps"});
  sc.simulation.duration = sim.number("duration");
  sc.simulation.control_period = sim.number_or("control_period", 0.01);
  const double substeps = sim.number_or("substeps", 10);
  if (substeps != std::floor(substeps) || substeps < 1 || substeps > 1e6)
    fail("simulation.substeps", "must be an integer in [1, 1000000]", got_number(substeps));
  sc.simulation.substeps = int(substeps);
  require(check_simulation(sc.simulation));
  if (sc.simulation.periods() > 100'000'000)
    fail("simulation.duration", "must not exceed 1e8 control periods", got_number(sc.simulation.duration));

  // Sampled kinds are defined on their samples' time span only.
  {
    std::optional<std::pair<double, double>> span;
    if (const auto* u = std::get_if<UnicycleTrajectory<double>>(&sc.reference))
      span = std::make_pair(u->start_time(), u->end_time());
    if (const auto* m = std::get_if<SampledTrajectory<double>>(&sc.reference))
      span = std::make_pair(m->start_time(), m->end_time());
    if (span && (span->first > 0 || span->second < sc.simulation.duration))
      fail("simulation.duration",
           "must lie within the reference's samples, t in [" + format_number(span->first) + ", " +
               format_number(span->second) + "] s, from t = 0",
           got_number(sc.simulation.duration));
  }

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
