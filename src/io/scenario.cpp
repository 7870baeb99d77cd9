#include <ntrailer/io/scenario.hpp>

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

namespace ntrailer {
namespace {

// Refuses, before parsing, what is not a scenario text: binary data, bytes that are not UTF-8,
// and flow collections nested beyond kMaxScenarioDepth (which would only cost stack and time).
void check_text(const std::string& text, const std::string& source) {
  std::size_t line = 1, column = 0;
  int depth = 0;
  char quote = 0;
  bool comment = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    ++column;
    if (c == 0)
      throw ScenarioError(source + ": is binary (a NUL byte at offset " + std::to_string(i) +
                          "); expected a YAML text file");
    if (c >= 0x80) {
      // One UTF-8 sequence: a lead byte and 1-3 continuation bytes (no overlongs, <= U+10FFFF).
      const int extra = (c >= 0xc2 && c <= 0xdf)   ? 1
                        : (c >= 0xe0 && c <= 0xef) ? 2
                        : (c >= 0xf0 && c <= 0xf4) ? 3
                                                   : -1;
      bool valid = extra > 0 && i + std::size_t(extra) < text.size();
      for (int k = 1; valid && k <= extra; ++k)
        valid = (static_cast<unsigned char>(text[i + std::size_t(k)]) & 0xc0) == 0x80;
      if (valid && extra == 2 && c == 0xe0) valid = static_cast<unsigned char>(text[i + 1]) >= 0xa0;
      if (valid && extra == 3 && c == 0xf0) valid = static_cast<unsigned char>(text[i + 1]) >= 0x90;
      if (valid && extra == 3 && c == 0xf4) valid = static_cast<unsigned char>(text[i + 1]) < 0x90;
      if (!valid) {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", unsigned(c));
        throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                            ": is not UTF-8 text (byte " + hex + ")");
      }
      i += std::size_t(extra);
      continue;
    }
    if (c == '\n') {
      ++line, column = 0;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (quote) {
      if (c == '\\' && quote == '"')
        ++i, ++column;
      else if (c == static_cast<unsigned char>(quote))
        quote = 0;
      continue;
    }
    if (c == '#' && (i == 0 || text[i - 1] == ' ' || text[i - 1] == '\t' || text[i - 1] == '\n'))
      comment = true;
    else if (c == '"' || c == '\'')
      quote = char(c);
    else if (c == '[' || c == '{') {
      if (++depth > kMaxScenarioDepth)
        throw ScenarioError(source + ":" + std::to_string(line) + ":" + std::to_string(column) +
                            ": is nested more than " + std::to_string(kMaxScenarioDepth) +
                            " levels deep; a scenario needs 4");
    } else if ((c == ']' || c == '}') && depth > 0)
      --depth;
  }
}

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
      std::string s = one_line(n.Scalar());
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
    std::vector<std::string> seen;
    for (const auto& kv : node_) {
      if (!kv.first.IsScalar())
        fail(path_.empty() ? "scenario" : path_, "keys must be plain names", shown(kv.first));
      const std::string key = kv.first.Scalar();
      if (std::find(seen.begin(), seen.end(), key) != seen.end())
        fail(child_path(one_line(key)), "is given twice; each key may appear once",
             "a second '" + one_line(key) + "'");
      seen.push_back(key);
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
      fail(child_path(one_line(key)), rule, "'" + one_line(key) + "'");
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
    const std::string got = s.empty() ? "an empty string" : "'" + one_line(s) + "'";
    // YAML's own spellings of the special values.
    for (const char* inf : {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf",
                            "-.INF", ".nan", ".NaN", ".NAN"})
      if (s == inf) fail(path, "must be a finite number", one_line(s));
    // A plain decimal number, as YAML's core schema writes it: optional sign, digits, point,
    // exponent. No hex, no "inf"/"nan" words, no thousands separators.
    const char* first = s.data();
    const char* last = s.data() + s.size();
    if (first != last && *first == '+' && last - first > 1 && first[1] != '-') ++first;
    if (first == last ||
        !(std::isdigit(static_cast<unsigned char>(*first)) || *first == '.' || *first == '-'))
      fail(path, "must be a number", got);
    double value = 0;
    const auto res = std::from_chars(first, last, value, std::chars_format::general);
    if (res.ec == std::errc::result_out_of_range)
      fail(path, "must be a finite number within the range of double", got);
    if (res.ec != std::errc() || res.ptr != last) fail(path, "must be a number", got);
    if (!std::isfinite(value)) fail(path, "must be a finite number", got);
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

// Integral values as integers ("1000000", not "1e+06"), others in their shortest form.
std::string got_number(double v) {
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  return format_number(v);
}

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

// The paper's tuning advice, checked on a scenario that is otherwise valid. Never an error: a
// user may have reasons (folding admissible, footnote 3; a deliberate model mismatch).
std::vector<std::string> scenario_warnings(const Scenario& sc) {
  std::vector<std::string> w;
  const VfoParams<double>& v = sc.controller.vfo;
  const auto num = [](double x) { return format_number(x); };

  // Remark 2, 1: k_p in (0, 5) from experience; 2: k_a = 2 k_p.
  if (v.k_p >= 5)
    w.push_back("controller.k_p: " + num(v.k_p) +
                " is above the (0, 5) that Remark 2 suggests; expect a high control cost and "
                "sensitivity to measurement noise");
  if (v.k_a < v.k_p)
    w.push_back("controller.k_a: " + num(v.k_a) + " is below k_p = " + num(v.k_p) +
                "; Remark 2 takes k_a = 2 k_p = " + num(2 * v.k_p) +
                " since orienting is the crucial VFO subprocess; expect a slow, wide approach");

  // Remark 3: one sigma serves all joints only with hitch offsets of one sign; Eq. 36 then asks
  // sigma = -sgn(L_hi) to avoid folding.
  int positive = 0, negative = 0;
  for (const TrailerParams<double>& t : sc.trailers) (t.hitch_offset > 0 ? positive : negative)++;
  if (positive > 0 && negative > 0) {
    w.push_back("vehicle.trailers: hitch offsets of both signs (" + std::to_string(positive) +
                " positive, " + std::to_string(negative) +
                " negative): heterogeneous hitching, no sigma satisfies Eq. 36 for every joint and "
                "the vehicle may fold (Remark 3)");
  } else {
    const double wanted = positive > 0 ? -1 : 1;
    if (v.sigma != wanted)
      w.push_back(std::string("controller.sigma: ") + num(v.sigma) + " drives " +
                  (v.sigma > 0 ? "forward" : "backward") + " with " +
                  (positive > 0 ? "positive" : "negative") +
                  " hitch offsets; Eq. 36 asks sigma = " + num(wanted) +
                  " (-sgn(L_h)), otherwise the vehicle may fold");
  }

  // The controller's model against the vehicle: a different sign inverts that joint's inner loop.
  for (std::size_t i = 0; i < sc.model_hitch_offsets.size() && i < sc.trailers.size(); ++i)
    if ((sc.model_hitch_offsets[i] > 0) != (sc.trailers[i].hitch_offset > 0))
      w.push_back("controller.hitch_offsets[" + std::to_string(i) + "]: " +
                  num(sc.model_hitch_offsets[i]) + " has the opposite sign of vehicle.trailers[" +
                  std::to_string(i) + "].hitch_offset = " + num(sc.trailers[i].hitch_offset) +
                  "; the inner loop (Eq. 20) then turns that joint the wrong way");

  // Eq. 34: for tracking, 0 < epsilon < inf_t |v_Nr(t)|; A2: v_Nr(t) != 0. The minimum speed is
  // exact for an ellipse and sampled for a Lissajous curve.
  if (v.task == Task::tracking) {
    double min_speed = 0, max_speed = 0, at = 0;
    if (const auto* e = std::get_if<EllipseTrajectory<double>>(&sc.reference)) {
      min_speed = std::abs(e->omega) * std::min(e->ax, e->ay);
      max_speed = std::abs(e->omega) * std::max(e->ax, e->ay);
    } else if (const auto* l = std::get_if<LissajousTrajectory<double>>(&sc.reference)) {
      const double T = sc.simulation.duration;
      const long samples = std::min<long>(4096, std::max<long>(2, sc.simulation.periods() + 1));
      min_speed = HUGE_VAL;
      for (long k = 0; k < samples; ++k) {
        const double t = T * double(k) / double(samples - 1);
        const double speed = l->evaluate(t).velocity.norm();
        if (speed < min_speed) min_speed = speed, at = t;
        max_speed = std::max(max_speed, speed);
      }
    }
    // A2 (v_Nr != 0) as far as sampling can tell: a speed dip below 1e-3 of the peak.
    if (min_speed <= 1e-3 * max_speed)
      w.push_back("reference.trajectory: its speed falls to " + num(min_speed) +
                  " m/s at t = " + num(at) + " s (peak " + num(max_speed) +
                  " m/s); A2 asks v_Nr != 0: theta_Nr turns abruptly where it nearly stops");
    else if (v.epsilon >= min_speed)
      w.push_back("controller.epsilon: " + num(v.epsilon) +
                  " is not below the reference's minimum speed " + num(min_speed) +
                  " m/s (Eq. 34); theta_a freezes on the reference and tracking may stall");
  }

  // Tiny offsets: the inner loop's gain L_i / |L_hi| per joint multiplies the command.
  for (std::size_t i = 0; i < sc.trailers.size(); ++i) {
    const double gain = sc.trailers[i].length / std::abs(sc.trailers[i].hitch_offset);
    if (gain > 1e3) {
      w.push_back("vehicle.trailers[" + std::to_string(i) +
                  "].hitch_offset: L / |L_h| = " + num(gain) +
                  " makes the inner loop (Eq. 9, 20) ill-conditioned; commands will saturate "
                  "the wheels");
      break;
    }
  }

  // The guard's bound (joint_guard.hpp) is for the controller's model fed the true joints.
  if (sc.has_joint_limits() &&
      (sc.testbed.any_enabled() || !sc.model_lengths.empty() || !sc.model_hitch_offsets.empty()))
    w.push_back(
        "vehicle.trailers: joint limits with testbed models or a model that differs from the "
        "vehicle: the guard holds the limits for the model and the measured joints; estimation, "
        "encoder and drive errors can carry the true joints past them (see summary.json "
        "joint_limits.violations)");
  return w;
}

// --- testbed sections: sensors:, estimation:, actuators:, seed:, controller.wheel_radius/base --

bool flag_or(const Section& s, const std::string& key, bool fallback) {
  if (!s.has(key)) return fallback;
  const YAML::Node n = s.node(key);
  if (n.IsScalar()) {
    const std::string& v = n.Scalar();
    if (v == "true" || v == "yes" || v == "on") return true;
    if (v == "false" || v == "no" || v == "off") return false;
  }
  fail(s.child_path(key), "must be true or false", shown(n));
}

int integer_in(const Section& s, const std::string& key, int fallback, int lo, int hi) {
  if (!s.has(key)) return fallback;
  const double v = s.number(key);
  if (v != std::floor(v) || v < lo || v > hi)
    fail(s.child_path(key),
         "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]",
         got_number(v));
  return int(v);
}

double nonnegative_or(const Section& s, const std::string& key, double fallback) {
  const double v = s.number_or(key, fallback);
  if (!(v >= 0)) fail(s.child_path(key), "must be >= 0", got_number(v));
  return v;
}

double positive_or(const Section& s, const std::string& key, double fallback) {
  const double v = s.number_or(key, fallback);
  if (!(v > 0)) fail(s.child_path(key), "must be > 0", got_number(v));
  return v;
}

void parse_controller_model_tractor(const Section& ctl, Scenario& sc) {
  if (ctl.has("wheel_radius")) sc.model_wheel_radius = positive_or(ctl, "wheel_radius", 1);
  if (ctl.has("wheel_base")) sc.model_wheel_base = positive_or(ctl, "wheel_base", 1);
}

std::uint64_t parse_seed(const Section& top) {
  const YAML::Node n = top.node("seed");
  const std::string s = n.IsScalar() ? n.Scalar() : "";
  const bool digits = !s.empty() && s.size() <= 20 &&
                      std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  errno = 0;
  const unsigned long long v = digits ? std::strtoull(s.c_str(), nullptr, 10) : 0;
  if (!digits || errno == ERANGE) fail("seed", "must be an integer in [0, 2^64)", shown(n));
  return std::uint64_t(v);
}

void parse_vision(const Section& s, const SimulationParams<double>& sim, VisionParams<double>& v) {
  v.enabled = flag_or(s, "enabled", true);
  if (s.has("period") && s.has("rate"))
    fail(s.child_path("rate"), "excludes period (give one of them)", shown(s.node("rate")));
  const double period = s.has("rate") ? 1.0 / positive_or(s, "rate", 25)
                                      : positive_or(s, "period", 4 * sim.control_period);
  const double m = period / sim.control_period;
  if (std::fabs(m - std::round(m)) > 1e-6 || std::round(m) < 1 || m > 1e6)
    fail(s.child_path(s.has("rate") ? "rate" : "period"),
         "must give a period that is a positive integer multiple of simulation.control_period",
         got_number(s.has("rate") ? s.number("rate") : period));
  v.period_steps = int(std::round(m));
  v.latency = nonnegative_or(s, "latency", v.latency);
  v.position_resolution = nonnegative_or(s, "position_resolution", v.position_resolution);
  v.orientation_resolution = nonnegative_or(s, "orientation_resolution", v.orientation_resolution);
  v.position_noise = nonnegative_or(s, "position_noise", v.position_noise);
  v.orientation_noise = nonnegative_or(s, "orientation_noise", v.orientation_noise);
  v.dropout_probability = nonnegative_or(s, "dropout", v.dropout_probability);
  if (!(v.latency < period))
    fail(s.child_path("latency"), "must be less than the vision period", got_number(v.latency));
  if (!(v.dropout_probability < 1))
    fail(s.child_path("dropout"), "must lie in [0, 1)", got_number(v.dropout_probability));
}

void parse_testbed(const Section& top, Scenario& sc) {
  TestbedParams<double>& tb = sc.testbed;
  const int n = sc.trailer_count();
  if (top.has("seed")) tb.seed = parse_seed(top);
  if (top.has("sensors")) {
    const Section sen = top.section("sensors", {"vision", "joint_encoders", "wheel_encoders"});
    if (sen.has("vision"))
      parse_vision(sen.section("vision", {"enabled", "period", "rate", "latency",
                                          "position_resolution", "orientation_resolution",
                                          "position_noise", "orientation_noise", "dropout"}),
                   sc.simulation, tb.vision);
    if (sen.has("joint_encoders")) {
      const Section j =
          sen.section("joint_encoders", {"enabled", "bits", "noise", "offset", "offsets"});
      JointEncoderParams<double>& e = tb.joint_encoders;
      e.enabled = flag_or(j, "enabled", true);
      e.bits = integer_in(j, "bits", e.bits, 0, 32);
      e.noise = nonnegative_or(j, "noise", e.noise);
      e.offset = j.number_or("offset", 0);
      if (j.has("offsets")) {
        const std::vector<double> o = j.numbers("offsets");
        if (int(o.size()) != n)
          fail(j.child_path("offsets"),
               "must list one value per trailer (" + std::to_string(n) + ")",
               std::to_string(o.size()) + " values");
        tb.joint_offsets = Eigen::Map<const Eigen::VectorXd>(o.data(), n);
      }
    }
    if (sen.has("wheel_encoders")) {
      const Section w = sen.section("wheel_encoders",
                                    {"enabled", "pulses_per_revolution", "wheel_radius", "track"});
      WheelEncoderParams<double>& e = tb.wheel_encoders;
      e.enabled = flag_or(w, "enabled", true);
      e.pulses_per_revolution =
          integer_in(w, "pulses_per_revolution", e.pulses_per_revolution, 1, 1 << 30);
      e.wheel_radius = positive_or(w, "wheel_radius", e.wheel_radius);
      e.track = positive_or(w, "track", e.track);
    }
  }
  if (top.has("estimation")) {
    const Section e =
        top.section("estimation", {"enabled", "odometry", "vision_weight", "initial_error"});
    EstimatorParams<double>& p = tb.estimator;
    p.enabled = flag_or(e, "enabled", true);
    const std::string odo = e.text_or("odometry", "pbe");
    if (odo == "pbe")
      p.source = OdometrySource::prediction;
    else if (odo == "mbe")
      p.source = OdometrySource::measurement;
    else
      fail(e.child_path("odometry"), "must be pbe or mbe", "'" + odo + "'");
    p.vision_weight = e.number_or("vision_weight", p.vision_weight);
    if (!(p.vision_weight >= 0 && p.vision_weight <= 1))
      fail(e.child_path("vision_weight"), "must lie in [0, 1] (w_1 + w_2 = 1, Eq. 42)",
           got_number(p.vision_weight));
    if (e.has("initial_error")) {
      const Section i = e.section("initial_error", {"theta", "x", "y"});
      p.initial_error = {i.number_or("theta", 0), i.number_or("x", 0), i.number_or("y", 0)};
    }
    if (p.enabled && p.source == OdometrySource::measurement && !tb.wheel_encoders.enabled)
      fail(e.child_path("odometry"), "mbe needs sensors.wheel_encoders", "'mbe'");
  }
  if (top.has("actuators")) {
    const Section a =
        top.section("actuators", {"enabled", "time_constant", "max_wheel_speed", "speed_factor"});
    ActuatorParams<double>& p = tb.actuators;
    p.enabled = flag_or(a, "enabled", true);
    p.time_constant = nonnegative_or(a, "time_constant", p.time_constant);
    p.max_wheel_speed = positive_or(a, "max_wheel_speed", p.max_wheel_speed);
    if (a.has("speed_factor")) {
      if (a.node("speed_factor").IsMap()) {
        const Section f = a.section("speed_factor", {"right", "left"});
        p.right_speed_factor = positive_or(f, "right", 1);
        p.left_speed_factor = positive_or(f, "left", 1);
      } else {
        p.right_speed_factor = p.left_speed_factor = positive_or(a, "speed_factor", 1);
      }
    }
  }
  require(check_testbed(tb, sc.simulation.control_period));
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
  TractorParams<double> t = tractor;
  if (model_wheel_radius) t.wheel_radius = *model_wheel_radius;
  if (model_wheel_base) t.wheel_base = *model_wheel_base;
  return Vehicle<double>(t, model);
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
  check_text(yaml_text, source);
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ScenarioError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                        std::to_string(e.mark.column + 1) + ": not valid YAML: " +
                        // yaml-cpp reports its nesting limit (about 500 levels) as "bad file".
                        (e.msg == YAML::ErrorMsg::BAD_FILE
                             ? std::string("nested too deeply; a scenario needs 4 levels")
                             : one_line(e.msg)));
  }
  if (!root || root.IsNull())
    throw ScenarioError(source + ": is empty; expected a scenario mapping");
  if (!root.IsMap())
    throw ScenarioError(source + ": must be a mapping of scenario sections (got " + shown(root) +
                        ")");

  const Section top(root, "",
                    {"name", "description", "vehicle", "controller", "reference", "initial",
                     "simulation", "summary", "seed", "sensors", "estimation", "actuators"});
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
  if (trailers.size() > std::size_t(kMaxScenarioTrailers))
    fail("vehicle.trailers",
         "must list at most " + std::to_string(kMaxScenarioTrailers) + " trailers",
         std::to_string(trailers.size()) + " trailers");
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
  const Section ctl = top.section(
      "controller", {"task", "k_a", "k_p", "eta", "sigma", "epsilon", "w", "delta", "lengths",
                     "hitch_offsets", "wheel_radius", "wheel_base", "joint_guard"});
  const std::string task = ctl.text("task");
  VfoParams<double>& vfo = sc.controller.vfo;
  const bool is_path = task == "path";
  if (task == "set_point")
    vfo.task = Task::set_point;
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

  if (ctl.has("joint_guard")) {
    const Section g =
        ctl.section("joint_guard",
                    {"guard", "recovery", "block_factor", "block_time", "release_fraction",
                     "pull_up_speed", "max_pull_up_time", "pull_up_alignment", "pull_up_gain",
                     "pull_up_turn_fraction", "approach_distance", "approach_offset",
                     "predictive_release", "release_horizon", "release_check_interval", "reserve"});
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
    jg.pull_up_turn_fraction = g.number_or("pull_up_turn_fraction", jg.pull_up_turn_fraction);
    jg.approach_distance = g.number_or("approach_distance", jg.approach_distance);
    jg.approach_offset = g.number_or("approach_offset", jg.approach_offset);
    jg.predictive_release = g.flag_or("predictive_release", jg.predictive_release);
    jg.reserve = g.number_or("reserve", jg.reserve);
    jg.release_horizon = g.number_or("release_horizon", jg.release_horizon);
    jg.release_check_interval = g.number_or("release_check_interval", jg.release_check_interval);
  }
  parse_controller_model_tractor(ctl, sc);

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
  for (std::size_t i = 0; i < sc.trailers.size(); ++i)
    if (!(sc.joint_guard.reserve < sc.trailers[i].joint_limit))
      fail("controller.joint_guard.reserve",
           "must be below every joint limit (vehicle.trailers[" + std::to_string(i) +
               "].joint_limit = " + got_number(sc.trailers[i].joint_limit) + ")",
           got_number(sc.joint_guard.reserve));
  // Bounded memory and time: run_scenario logs every instant, and integrates every substep.
  const double instants = double(sc.simulation.periods()) + 1;
  const double columns = 24.0 + 4.0 * n;  // trajectory.csv: t, q, 22 signals, 3 N poses, status
  if (instants * columns > kMaxTrajectoryValues)
    fail("simulation.duration",
         "must keep the log within " + got_number(kMaxTrajectoryValues) +
             " values (instants x columns); this run would log " + got_number(instants) +
             " instants x " + got_number(columns) + " columns",
         got_number(sc.simulation.duration));
  if (double(sc.simulation.periods()) * sc.simulation.substeps > kMaxIntegrationSteps)
    fail("simulation.substeps",
         "must keep control periods x substeps within " + got_number(kMaxIntegrationSteps) +
             " integration steps",
         got_number(sc.simulation.substeps));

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
    if (set_point)
      for (const char* key : {"settling_time", "tracking_tolerance", "w"})
        if (sum.has(key))
          fail(sum.child_path(key),
               "applies to the tracking task only (set-point uses controller.w and delta)",
               shown(sum.node(key)));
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
  parse_testbed(top, sc);
  sc.warnings = scenario_warnings(sc);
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
