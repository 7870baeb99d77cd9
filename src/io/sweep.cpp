#include <ntrailer/io/sweep.hpp>

#include <ntrailer/io/dir_writer.hpp>

#include <ntrailer/io/input.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/testbed/random.hpp>
#include <ntrailer/version.hpp>

#include "parallel.hpp"
#include "scenario_schema.hpp"

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

namespace ntrailer {
namespace fs = std::filesystem;

namespace detail {
struct SweepData {
  Scenario base;
  std::string directory;                      // the sweep file's folder
  std::vector<std::vector<YAML::Node>> grid;  // per axis, per value
  mutable PlanCache plans;
};
}  // namespace detail

namespace {

// Sub-stream of the sweep seed that gives each draw index its scenario noise seed (the random
// parameters use the draw index itself as stream), so that both are independent.
constexpr std::uint64_t kNoiseSeedStream = 0x5eed5eed5eedULL;

[[noreturn]] void bad(const std::string& path, const std::string& rule, const std::string& got) {
  throw SweepError(path + ": " + rule + " (got " + got + ")");
}

std::string node_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  YAML::Emitter e;
  e.SetMapFormat(YAML::Flow);
  e.SetSeqFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

double number_at(const YAML::Node& n, const std::string& path) {
  if (!n || !n.IsScalar()) bad(path, "must be a number", n ? node_text(n) : "nothing");
  std::istringstream in(n.Scalar());
  in.imbue(std::locale::classic());
  double v = 0;
  in >> v;
  if (in.fail() || !in.eof() || !std::isfinite(v)) bad(path, "must be a finite number", n.Scalar());
  return v;
}

std::string fnv1a_hex(const std::string& a, const std::string& b) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  auto feed = [&h](const std::string& s) {
    for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ULL;
  };
  feed(a);
  feed(std::string(1, '\0'));
  feed(b);
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)h);
  return buf;
}

// A scenario key path: "a.b[2].c", "a.b[*].c".
struct PathPart {
  std::string key;
  enum { none, index, all } sub{none};
  std::size_t index_value{0};
};

std::vector<PathPart> split_path(const std::string& path, const std::string& where) {
  std::vector<PathPart> parts;
  std::stringstream ss(path);
  for (std::string seg; std::getline(ss, seg, '.');) {
    PathPart p;
    const auto br = seg.find('[');
    p.key = seg.substr(0, br);
    if (p.key.empty()) bad(where, "must be a key path such as initial.beta[0]", "'" + path + "'");
    if (br != std::string::npos) {
      if (seg.back() != ']')
        bad(where, "must be a key path such as initial.beta[0]", "'" + path + "'");
      const std::string inside = seg.substr(br + 1, seg.size() - br - 2);
      if (inside == "*") {
        p.sub = PathPart::all;
      } else if (!inside.empty() && inside.size() <= 9 &&
                 std::all_of(inside.begin(), inside.end(), ::isdigit)) {
        p.sub = PathPart::index;
        p.index_value = std::stoul(inside);
      } else {
        bad(where, "index must be a number below 1e9 or *", "'" + path + "'");
      }
    }
    parts.push_back(p);
  }
  if (parts.empty()) bad(where, "must be a key path", "nothing");
  return parts;
}

std::size_t list_size_at(const detail::Tree& root, const std::vector<PathPart>& parts,
                         std::size_t star, const std::string& where, const std::string& path) {
  const detail::Tree* n = &root;
  for (std::size_t i = 0; i <= star; ++i) {
    if (!n->is_object() || !n->contains(parts[i].key))
      bad(where, "must name a list of the base scenario", "'" + path + "'");
    n = &(*n)[parts[i].key];
    if (i < star && parts[i].sub == PathPart::index) {
      if (!n->is_array() || parts[i].index_value >= n->size())
        bad(where, "must name a list of the base scenario", "'" + path + "'");
      n = &(*n)[parts[i].index_value];
    }
  }
  if (!n->is_array()) bad(where, "must name a list of the base scenario", "'" + path + "'");
  return n->size();
}

// The edit of one key path as a tree for read_scenario_tree's overlay mode: {a: {b: V}}, with
// list elements as tagged {index: ...} or {"*": ...} mappings.
YAML::Node overlay_at(const std::vector<PathPart>& parts, const YAML::Node& value) {
  YAML::Node node = YAML::Clone(value);
  for (std::size_t i = parts.size(); i-- > 0;) {
    const PathPart& p = parts[i];
    if (p.sub != PathPart::none) {
      YAML::Node elements(YAML::NodeType::Map);
      elements.SetTag(detail::kElementsTag);
      elements[p.sub == PathPart::all ? std::string("*") : std::to_string(p.index_value)] = node;
      node = elements;
    }
    YAML::Node parent(YAML::NodeType::Map);
    parent[p.key] = node;
    node = parent;
  }
  return node;
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

std::string got_runs(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f", v);
  return buf;
}

std::string num(double v) {
  return format_number(v);
}
std::string opt(const std::optional<double>& v) {
  return v ? format_number(*v) : std::string();
}

const char* const kMetricColumns[] = {"success",
                                      "converged",
                                      "convergence_time",
                                      "final_error_norm",
                                      "final_e_theta",
                                      "final_e_x",
                                      "final_e_y",
                                      "max_abs_beta",
                                      "folded",
                                      "saturation_fraction",
                                      "max_abs_omega_0",
                                      "omega_0_variation",
                                      "tractor_reversals",
                                      "failed_steps",
                                      "rms_position_error",
                                      "rms_estimation_position_error",
                                      "rms_estimation_orientation_error",
                                      "rms_omega_0_feedback_error",
                                      "rms_omega_0c_feedback_error",
                                      "error"};

}  // namespace

long SweepPlan::grid_points() const noexcept {
  long g = 1;
  for (const SweepAxis& a : grid) g *= long(a.values.size());
  return g;
}

std::vector<std::string> SweepPlan::parameter_columns() const {
  std::vector<std::string> c;
  for (const SweepAxis& a : grid) {
    std::string name;
    for (const std::string& p : a.paths) name += (name.empty() ? "" : "|") + p;
    c.push_back(name);
  }
  for (const SweepDraw& d : draws) c.push_back(d.path);
  return c;
}

namespace {
SweepPlan parse_sweep_checked(const std::string& text, const std::string& source,
                              const std::string& directory);
}  // namespace

SweepPlan parse_sweep(const std::string& text, const std::string& source,
                      const std::string& directory) {
  // The same text rules as a scenario file: no binary data, strict UTF-8 (no surrogates).
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos)
    throw SweepError(source + ": is binary (a NUL byte at offset " + std::to_string(nul) +
                     "); expected a YAML text file");
  if (const std::optional<std::size_t> at = check_utf8(text))
    throw SweepError(source + ": is not UTF-8 text (byte offset " + std::to_string(*at) + ")");
  try {
    return parse_sweep_checked(text, source, directory);
  } catch (const YAML::Exception& e) {
    throw SweepError(source + ":" + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

namespace {
SweepPlan parse_sweep_checked(const std::string& text, const std::string& source,
                              const std::string& directory) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw SweepError(source + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap())
    throw SweepError(source + ": must be a mapping (base, draws, seed, grid, random)");
  for (const auto& kv : root) {
    const std::string k = kv.first.Scalar();
    if (k != "name" && k != "base" && k != "draws" && k != "seed" && k != "grid" && k != "random")
      bad(k, "is not a known key; known keys: name, base, draws, seed, grid, random",
          "'" + k + "'");
  }
  SweepPlan plan;
  plan.source = source;
  if (!root["base"] || !root["base"].IsScalar())
    bad("base", "is required: a built-in scenario name or a scenario file", "nothing");
  plan.base = root["base"].Scalar();
  std::string stem = source.substr(source.find_last_of('/') + 1);
  plan.name = root["name"] ? root["name"].as<std::string>() : stem.substr(0, stem.find('.'));
  auto data = std::make_shared<detail::SweepData>();
  data->directory = directory;
  std::string base_file;
  if (const BuiltinScenario* b = find_builtin_scenario(plan.base)) {
    plan.base_text = b->yaml;
  } else {
    fs::path p(plan.base);
    if (p.is_relative()) p = fs::path(directory) / p;
    try {
      plan.base_text = read_bounded_file(p.string(), kMaxScenarioBytes, "base");
    } catch (const ScenarioError& e) {
      throw SweepError(e.what());
    }
    base_file = p.string();
  }
  // The base is loaded once, its relative files resolved against its own folder.
  try {
    data->base = base_file.empty() ? load_scenario(plan.base) : load_scenario_file(base_file);
  } catch (const ScenarioError& e) {
    throw SweepError(source + ": run 0: " + e.what());
  }
  const detail::Tree base_tree = detail::scenario_tree(data->base);
  if (root["draws"]) {
    const double d = number_at(root["draws"], "draws");
    if (d != std::floor(d) || d < 1 || d > 1e9)
      bad("draws", "must be an integer in [1, 1e9]", num(d));
    plan.draws_per_point = long(d);
  }
  if (root["seed"]) {
    const double s = number_at(root["seed"], "seed");
    if (s != std::floor(s) || s < 0 || s > 9.007199254740992e15)
      bad("seed", "must be an integer in [0, 2^53]", num(s));
    plan.seed = std::uint64_t(s);
  }
  auto note_seed = [&plan](const std::string& path) {
    if (path == "seed") plan.seed_swept = true;
  };
  if (const YAML::Node g = root["grid"]) {
    if (!g.IsSequence()) bad("grid", "must be a list of {path, values}", node_text(g));
    for (std::size_t i = 0; i < g.size(); ++i) {
      const std::string where = "grid[" + std::to_string(i) + "]";
      const YAML::Node a = g[i];
      if (!a.IsMap()) bad(where, "must be a mapping {path, values}", node_text(a));
      for (const auto& kv : a)
        if (kv.first.Scalar() != "path" && kv.first.Scalar() != "paths" &&
            kv.first.Scalar() != "values")
          bad(where + "." + kv.first.Scalar(),
              "is not a known key; known keys: path, paths, values", "'" + kv.first.Scalar() + "'");
      SweepAxis axis;
      if (a["path"]) axis.paths.push_back(a["path"].as<std::string>());
      if (a["paths"]) {
        if (!a["paths"].IsSequence())
          bad(where + ".paths", "must be a list of key paths", node_text(a["paths"]));
        for (const auto& p : a["paths"]) axis.paths.push_back(p.as<std::string>());
      }
      if (axis.paths.empty()) bad(where + ".path", "is required", "nothing");
      for (const std::string& p : axis.paths) {
        split_path(p, where + ".path");
        note_seed(p);
      }
      const YAML::Node v = a["values"];
      if (!v || !v.IsSequence() || v.size() == 0)
        bad(where + ".values", "must be a non-empty list", v ? node_text(v) : "nothing");
      std::vector<YAML::Node> nodes;
      for (const auto& x : v) {
        axis.values.push_back(node_text(x));
        nodes.push_back(YAML::Clone(x));
      }
      plan.grid.push_back(axis);
      data->grid.push_back(std::move(nodes));
    }
  }
  if (const YAML::Node r = root["random"]) {
    if (!r.IsSequence())
      bad("random", "must be a list of {path, uniform|normal|integer}", node_text(r));
    for (std::size_t i = 0; i < r.size(); ++i) {
      const std::string where = "random[" + std::to_string(i) + "]";
      const YAML::Node a = r[i];
      if (!a.IsMap() || !a["path"]) bad(where + ".path", "is required", "nothing");
      SweepDraw d;
      d.path = a["path"].as<std::string>();
      int kinds = 0;
      for (const auto& kv : a) {
        const std::string k = kv.first.Scalar();
        if (k == "path") continue;
        if (k != "uniform" && k != "normal" && k != "integer")
          bad(where + "." + k, "is not a known key; known keys: path, uniform, normal, integer",
              "'" + k + "'");
        ++kinds;
        d.kind = k == "uniform"  ? SweepDraw::Kind::uniform
                 : k == "normal" ? SweepDraw::Kind::normal
                                 : SweepDraw::Kind::integer;
        const YAML::Node ab = kv.second;
        if (!ab.IsSequence() || ab.size() != 2)
          bad(where + "." + k, "must be a list [a, b]", node_text(ab));
        d.a = number_at(ab[0], where + "." + k + "[0]");
        d.b = number_at(ab[1], where + "." + k + "[1]");
        if (d.kind == SweepDraw::Kind::normal ? !(d.b >= 0) : !(d.b >= d.a))
          bad(where + "." + k,
              d.kind == SweepDraw::Kind::normal ? "needs a std. dev. >= 0" : "needs a <= b",
              node_text(ab));
        if (d.kind == SweepDraw::Kind::integer &&
            (d.a != std::floor(d.a) || d.b != std::floor(d.b)))
          bad(where + "." + k, "needs integer bounds", node_text(ab));
        // Every integer of [a, b] must be exact in a double, and b - a + 1 must not overflow.
        constexpr double kMaxExactInteger = 9007199254740992.0;  // 2^53
        if (d.kind == SweepDraw::Kind::integer &&
            !(std::abs(d.a) <= kMaxExactInteger && std::abs(d.b) <= kMaxExactInteger))
          bad(where + "." + k, "needs integer bounds within [-2^53, 2^53]", node_text(ab));
      }
      if (kinds != 1) bad(where, "needs exactly one of uniform, normal, integer", node_text(a));
      const std::vector<PathPart> parts = split_path(d.path, where + ".path");
      note_seed(d.path);
      std::size_t stars = 0, star = 0;
      for (std::size_t k = 0; k < parts.size(); ++k)
        if (parts[k].sub == PathPart::all) ++stars, star = k;
      if (stars > 1) bad(where + ".path", "may hold at most one [*]", "'" + d.path + "'");
      if (stars == 0) {
        plan.draws.push_back(d);
        continue;
      }
      const std::size_t count = list_size_at(base_tree, parts, star, where + ".path", d.path);
      for (std::size_t e = 0; e < count; ++e) {
        SweepDraw one = d;
        const std::size_t at = d.path.find("[*]");
        one.path = d.path.substr(0, at) + "[" + std::to_string(e) + "]" + d.path.substr(at + 3);
        plan.draws.push_back(one);
      }
    }
  }
  // Counted in floating point: the grid's product could overflow an integer.
  double runs = double(plan.draws_per_point);
  for (const SweepAxis& a : plan.grid) runs *= double(a.values.size());
  constexpr double kMaxSweepRuns = 1e6;  // rows held in memory: about 300 MB at the limit
  if (runs > kMaxSweepRuns)
    bad("draws", "the sweep must not exceed 1e6 runs (grid points x draws)", got_runs(runs));
  plan.fingerprint = fnv1a_hex(text, plan.base_text);
  plan.data = data;
  // Run 0 must be a valid scenario: catches wrong paths before any work.
  try {
    sweep_scenario(plan, 0);
  } catch (const ScenarioError& e) {
    throw SweepError(source + ": run 0: " + e.what());
  }
  return plan;
}
}  // namespace

SweepPlan load_sweep_file(const std::string& path) {
  std::string text;
  try {
    text = read_bounded_file(path, kMaxScenarioBytes, "");
  } catch (const ScenarioError& e) {
    throw SweepError(e.what());
  }
  const std::string dir = fs::path(path).parent_path().string();
  return parse_sweep(text, path, dir.empty() ? "." : dir);
}

Scenario sweep_scenario(const SweepPlan& plan, long run, std::vector<std::string>* values) {
  const long group = run / plan.draws_per_point, draw = run % plan.draws_per_point;
  const detail::SweepData& data = *plan.data;
  Scenario sc = data.base;
  // Each value is a typed edit through the field tables; files it names resolve against the
  // sweep file's folder.
  detail::ReadContext edit;
  edit.overlay = true;
  edit.base_dir = data.directory;
  const std::string source = plan.source + " run " + std::to_string(run);
  auto apply = [&](const std::string& path, const YAML::Node& value) {
    try {
      detail::read_scenario_tree(overlay_at(split_path(path, path), value), sc, edit);
    } catch (const YAML::Exception& e) {
      throw ScenarioError(source + ": " + path + ": " + one_line(e.msg));
    }
  };
  std::vector<std::string> vals;
  // Grid: the last axis varies fastest.
  long rest = group;
  std::vector<std::size_t> pick(plan.grid.size());
  for (std::size_t a = plan.grid.size(); a-- > 0;) {
    const long n = long(plan.grid[a].values.size());
    pick[a] = std::size_t(rest % n);
    rest /= n;
  }
  for (std::size_t a = 0; a < plan.grid.size(); ++a) {
    for (const std::string& p : plan.grid[a].paths) apply(p, data.grid[a][pick[a]]);
    vals.push_back(plan.grid[a].values[pick[a]]);
  }
  // Random draws: the same draw index gives the same values at every grid point.
  Random rng(plan.seed, std::uint64_t(draw));
  for (const SweepDraw& d : plan.draws) {
    double x = 0;
    switch (d.kind) {
      case SweepDraw::Kind::uniform:
        x = rng.uniform(d.a, d.b);
        break;
      case SweepDraw::Kind::normal:
        x = rng.normal(d.a, d.b);
        break;
      case SweepDraw::Kind::integer:
        x = d.a + double(rng.next() % std::uint64_t(d.b - d.a + 1));
        break;
    }
    const std::string text = format_number(x);
    apply(d.path, YAML::Node(text));
    vals.push_back(text);
  }
  if (!plan.seed_swept)
    sc.testbed.seed = derive_seed(plan.seed ^ kNoiseSeedStream, std::uint64_t(draw));
  if (values) *values = vals;
  sc.name = data.base.name + "#" + std::to_string(run);
  detail::resolve_scenario(sc, &data.plans);
  return sc;
}

SweepRow run_sweep_run(const SweepPlan& plan, long run) {
  SweepRow row;
  row.run = run;
  row.group = run / plan.draws_per_point;
  row.draw = run % plan.draws_per_point;
  try {
    const Scenario sc = sweep_scenario(plan, run, &row.values);
    row.seed = sc.testbed.seed;
    const RunResult r = run_scenario(sc);
    const RunSummary& s = r.summary;
    row.converged = s.converged;
    row.folded = s.folded;
    row.convergence_time = s.convergence_time;
    row.final_error_norm = s.final_error_norm;
    row.final_e_theta = s.final_error[0];
    row.final_e_x = s.final_error[1];
    row.final_e_y = s.final_error[2];
    for (double b : s.max_abs_beta) row.max_abs_beta = std::max(row.max_abs_beta, b);
    row.saturation_fraction = s.saturation_fraction;
    row.max_abs_omega_0 = s.max_abs_omega_0;
    row.omega_0_variation = s.omega_0_variation;
    row.tractor_reversals = s.tractor_reversals;
    row.failed_steps = long(s.status_counts[int(ControlStatus::invalid_input)] +
                            s.status_counts[int(ControlStatus::numerical_failure)]);
    row.rms_position_error = s.rms_position_error;
    row.rms_estimation_position_error = s.rms_estimation_position_error;
    row.rms_estimation_orientation_error = s.rms_estimation_orientation_error;
    row.rms_omega_0_feedback_error = s.rms_omega_0_feedback_error;
    row.rms_omega_0c_feedback_error = s.rms_omega_0c_feedback_error;
    row.success = row.converged && !row.folded && row.failed_steps == 0;
  } catch (const std::exception& e) {
    row.error = e.what();
  }
  return row;
}

std::string sweep_csv_header(const SweepPlan& plan) {
  std::string h = "run,group,draw,seed";
  for (const std::string& c : plan.parameter_columns()) h += "," + csv_field(c);
  for (const char* c : kMetricColumns) h += std::string(",") + c;
  return h + "\n";
}

std::string sweep_csv_row(const SweepRow& r) {
  std::string s = std::to_string(r.run) + "," + std::to_string(r.group) + "," +
                  std::to_string(r.draw) + "," + std::to_string(r.seed);
  for (const std::string& v : r.values) s += "," + csv_field(v);
  const bool ok = r.error.empty();
  auto m = [&](const std::string& v) { s += "," + (ok ? v : std::string()); };
  s += std::string(",") + (r.success ? "1" : "0");
  m(r.converged ? "1" : "0");
  m(opt(r.convergence_time));
  m(num(r.final_error_norm));
  m(num(r.final_e_theta));
  m(num(r.final_e_x));
  m(num(r.final_e_y));
  m(num(r.max_abs_beta));
  m(r.folded ? "1" : "0");
  m(num(r.saturation_fraction));
  m(num(r.max_abs_omega_0));
  m(num(r.omega_0_variation));
  m(std::to_string(r.tractor_reversals));
  m(std::to_string(r.failed_steps));
  m(opt(r.rms_position_error));
  m(opt(r.rms_estimation_position_error));
  m(opt(r.rms_estimation_orientation_error));
  m(opt(r.rms_omega_0_feedback_error));
  m(opt(r.rms_omega_0c_feedback_error));
  s += "," + csv_field(r.error);
  return s + "\n";
}

namespace {

SweepRow parse_fields(const SweepPlan& plan, const std::vector<std::string>& f,
                      const std::string& where) {
  const std::size_t np = plan.parameter_columns().size();
  const std::size_t expected = 4 + np + std::size(kMetricColumns);
  if (f.size() != expected)
    throw SweepError(where + ": has " + std::to_string(f.size()) + " fields, expected " +
                     std::to_string(expected));
  auto d = [&](std::size_t i) { return std::stod(f[i]); };
  auto o = [&](std::size_t i) {
    return f[i].empty() ? std::optional<double>() : std::optional<double>(std::stod(f[i]));
  };
  SweepRow r;
  r.run = std::stol(f[0]);
  r.group = std::stol(f[1]);
  r.draw = std::stol(f[2]);
  r.seed = std::stoull(f[3]);
  r.values.assign(f.begin() + 4, f.begin() + 4 + long(np));
  std::size_t i = 4 + np;
  r.error = f[expected - 1];
  r.success = f[i] == "1";
  if (!r.error.empty()) return r;
  r.converged = f[i + 1] == "1";
  r.convergence_time = o(i + 2);
  r.final_error_norm = d(i + 3);
  r.final_e_theta = d(i + 4);
  r.final_e_x = d(i + 5);
  r.final_e_y = d(i + 6);
  r.max_abs_beta = d(i + 7);
  r.folded = f[i + 8] == "1";
  r.saturation_fraction = d(i + 9);
  r.max_abs_omega_0 = d(i + 10);
  r.omega_0_variation = d(i + 11);
  r.tractor_reversals = int(std::stol(f[i + 12]));
  r.failed_steps = std::stol(f[i + 13]);
  r.rms_position_error = o(i + 14);
  r.rms_estimation_position_error = o(i + 15);
  r.rms_estimation_orientation_error = o(i + 16);
  r.rms_omega_0_feedback_error = o(i + 17);
  r.rms_omega_0c_feedback_error = o(i + 18);
  return r;
}

// A grid value as aggregate.json gives it: a number as a JSON number (an integer as an integer),
// true/false as a boolean, a list or mapping as an array or object of the same, anything else
// (quoted text included) as a string.
nlohmann::json yaml_value_json(const YAML::Node& n) {
  using nlohmann::json;
  if (n.IsSequence()) {
    json a = json::array();
    for (const auto& e : n) a.push_back(yaml_value_json(e));
    return a;
  }
  if (n.IsMap()) {
    json o = json::object();
    for (const auto& kv : n) o[kv.first.Scalar()] = yaml_value_json(kv.second);
    return o;
  }
  if (!n.IsScalar()) return json(nullptr);
  const std::string& t = n.Scalar();
  if (n.Tag() == "!") return json(t);  // quoted in the sweep file: a string
  if (t == "true" || t == "True" || t == "TRUE") return json(true);
  if (t == "false" || t == "False" || t == "FALSE") return json(false);
  const bool integer = !t.empty() && t.size() <= 15 &&
                       std::all_of(t.begin() + (t[0] == '-' || t[0] == '+'), t.end(), ::isdigit) &&
                       t.size() > std::size_t(t[0] == '-' || t[0] == '+');
  if (integer) return json(std::stoll(t));
  std::istringstream in(t);
  in.imbue(std::locale::classic());
  double v = 0;
  in >> v;
  if (!in.fail() && in.eof() && std::isfinite(v)) return json(v);
  return json(t);
}

nlohmann::json finite_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json stats_json(const std::vector<const SweepRow*>& rows) {
  using nlohmann::json;
  long success = 0, converged = 0, folded = 0, invalid = 0;
  double worst_beta = 0, sat = 0, max_omega = 0;
  std::vector<double> tconv, ferr, var, est, dw, dwc;
  for (const SweepRow* r : rows) {
    if (!r->error.empty()) {
      ++invalid;
      continue;
    }
    success += r->success;
    converged += r->converged;
    folded += r->folded;
    worst_beta = std::max(worst_beta, r->max_abs_beta);
    max_omega = std::max(max_omega, r->max_abs_omega_0);
    sat += r->saturation_fraction;
    if (r->convergence_time) tconv.push_back(*r->convergence_time);
    ferr.push_back(r->final_error_norm);
    var.push_back(r->omega_0_variation);
    if (r->rms_estimation_position_error) est.push_back(*r->rms_estimation_position_error);
    if (r->rms_omega_0_feedback_error) dw.push_back(*r->rms_omega_0_feedback_error);
    if (r->rms_omega_0c_feedback_error) dwc.push_back(*r->rms_omega_0c_feedback_error);
  }
  const long valid = long(rows.size()) - invalid;
  auto pct = [](const std::vector<double>& v) {
    return json{{"p5", finite_or_null(percentile(v, 5))},
                {"p50", finite_or_null(percentile(v, 50))},
                {"p95", finite_or_null(percentile(v, 95))},
                {"max", finite_or_null(percentile(v, 100))}};
  };
  double var_mean = 0;
  for (double v : var) var_mean += v;
  json j = {
      {"runs", rows.size()},
      {"invalid_runs", invalid},
      {"success_count", success},
      {"success_rate", rows.empty() ? json(nullptr) : json(double(success) / double(rows.size()))},
      {"converged_count", converged},
      {"folding_count", folded},
      {"convergence_time", pct(tconv)},
      {"final_error_norm", pct(ferr)},
      {"worst_abs_beta", worst_beta},
      {"max_abs_omega_0", max_omega},
      {"mean_saturation_fraction", valid ? json(sat / double(valid)) : json(nullptr)},
      {"omega_0_variation", pct(var)},
      {"mean_omega_0_variation",
       var.empty() ? json(nullptr) : json(var_mean / double(var.size()))}};
  auto mean_of = [](const std::vector<double>& v) {
    double m = 0;
    for (double e : v) m += e;
    return m / double(v.size());
  };
  if (!est.empty()) j["mean_rms_estimation_position_error"] = mean_of(est);
  if (!dw.empty()) j["mean_rms_omega_0_feedback_error"] = mean_of(dw);
  if (!dwc.empty()) j["mean_rms_omega_0c_feedback_error"] = mean_of(dwc);
  return j;
}

}  // namespace

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const double pos = p / 100.0 * double(v.size() - 1);
  const std::size_t lo = std::size_t(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - double(lo)) * (v[hi] - v[lo]);
}

std::string sweep_aggregate_json(const SweepPlan& plan, const std::vector<SweepRow>& rows,
                                 bool complete) {
  using nlohmann::json;
  json j;
  j["ntrailer_version"] = kVersion;
  j["sweep"] = plan.name;
  j["base"] = plan.base;
  j["fingerprint"] = plan.fingerprint;
  j["complete"] = complete;
  j["runs_total"] = plan.total_runs();
  j["runs_finished"] = rows.size();
  j["draws_per_point"] = plan.draws_per_point;
  j["seed"] = plan.seed;
  std::vector<const SweepRow*> all;
  std::map<long, std::vector<const SweepRow*>> by_group;
  for (const SweepRow& r : rows) {
    all.push_back(&r);
    by_group[r.group].push_back(&r);
  }
  j["success"] = "converged, not folded, no invalid or failed control step";
  j["overall"] = stats_json(all);
  json groups = json::array();
  const std::size_t axes = plan.grid.size();
  const std::vector<std::string> cols = plan.parameter_columns();
  for (const auto& [g, members] : by_group) {
    json grp = stats_json(members);
    json params = json::object();
    // The grid point's values, typed as the sweep file gives them (the last axis varies fastest,
    // as in sweep_scenario).
    long rest = g;
    std::vector<std::size_t> pick(axes);
    for (std::size_t a = axes; a-- > 0;) {
      const long n = long(plan.grid[a].values.size());
      pick[a] = std::size_t(rest % n);
      rest /= n;
    }
    for (std::size_t a = 0; a < axes; ++a)
      params[cols[a]] = yaml_value_json(plan.data->grid[a][pick[a]]);
    grp["group"] = g;
    grp["parameters"] = params;
    groups.push_back(grp);
  }
  j["groups"] = groups;
  return j.dump(2) + "\n";
}

SweepShard parse_shard(const std::string& text, const std::string& key) {
  constexpr long kMaxShards = 1000000;
  const auto fail = [&] {
    throw SweepError(key, "must be K/M with integers 0 <= K < M <= 1000000", "'" + text + "'");
  };
  const std::size_t slash = text.find('/');
  if (slash == std::string::npos) fail();
  const std::string k = text.substr(0, slash), m = text.substr(slash + 1);
  const auto digits = [](const std::string& d) {
    return !d.empty() && d.size() <= 7 && std::all_of(d.begin(), d.end(), ::isdigit);
  };
  if (!digits(k) || !digits(m)) fail();
  SweepShard s;
  s.index = std::stol(k);
  s.count = std::stol(m);
  if (s.count < 1 || s.count > kMaxShards || s.index >= s.count) fail();
  return s;
}

std::vector<long> shard_runs(long total, const SweepShard& shard) {
  std::vector<long> runs;
  for (long i = shard.index; i < total; i += shard.count) runs.push_back(i);
  return runs;
}

std::vector<SweepRow> run_sweep_runs(const SweepPlan& plan, const std::vector<long>& runs, int jobs,
                                     const std::atomic<bool>* stop) {
  std::vector<std::optional<SweepRow>> slots(runs.size());
  detail::parallel_for(
      runs.size(), jobs, [&](std::size_t i) { slots[i] = run_sweep_run(plan, runs[i]); }, stop);
  std::vector<SweepRow> rows;
  rows.reserve(runs.size());
  for (auto& s : slots)
    if (s) rows.push_back(std::move(*s));
  return rows;
}

SweepRow parse_sweep_csv_row(const SweepPlan& plan, const std::string& line,
                             const std::string& where) {
  const std::string l =
      !line.empty() && line.back() == '\n' ? line.substr(0, line.size() - 1) : line;
  try {
    return parse_fields(plan, csv_split(l), where);
  } catch (const SweepError&) {
    throw;
  } catch (const std::exception&) {
    throw SweepError(where + ": cannot be read");
  }
}

std::vector<SweepRow> read_sweep_csv(const SweepPlan& plan, const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SweepError(path + ": cannot be opened");
  std::string line;
  std::getline(in, line);
  if (line + "\n" != sweep_csv_header(plan))
    throw SweepError(path + ": has another header; pass --force to start over");
  const long total = plan.total_runs();
  std::vector<SweepRow> rows;
  std::vector<bool> seen;
  long lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::string where = path + ":" + std::to_string(lineno);
    SweepRow r = parse_sweep_csv_row(plan, line, where);
    if (r.run < 0 || r.run >= total) throw SweepError(where + ": run out of range");
    if (seen.size() < std::size_t(total)) seen.resize(std::size_t(total));
    if (seen[std::size_t(r.run)])
      throw SweepError(where + ": run " + std::to_string(r.run) + " given twice");
    seen[std::size_t(r.run)] = true;
    rows.push_back(std::move(r));
  }
  std::sort(rows.begin(), rows.end(),
            [](const SweepRow& x, const SweepRow& y) { return x.run < y.run; });
  return rows;
}

namespace {

nlohmann::json read_json_file(const fs::path& p) {
  std::ifstream in(p);
  nlohmann::json j;
  try {
    in >> j;
  } catch (const std::exception&) {
    throw SweepError(p.string() + ": cannot be read; pass --force to start over");
  }
  if (!j.is_object()) throw SweepError(p.string() + ": is not a JSON object");
  return j;
}

std::string sweep_shard_json(const SweepPlan& plan, const SweepShard& shard, long in_shard,
                             long finished) {
  std::error_code ec;
  const fs::path dir = fs::absolute(plan.data->directory, ec);
  nlohmann::json j;
  j["ntrailer_version"] = kVersion;
  j["sweep"] = plan.name;
  j["source"] = plan.source;
  j["directory"] = ec ? plan.data->directory : dir.lexically_normal().string();
  j["fingerprint"] = plan.fingerprint;
  j["shard"] = shard.index;
  j["shards"] = shard.count;
  j["assignment"] = "run i belongs to shard i mod shards";
  j["runs_total"] = plan.total_runs();
  j["runs_in_shard"] = in_shard;
  j["runs_finished"] = finished;
  j["complete"] = finished == in_shard;
  return j.dump(2) + "\n";
}

std::string join_longs(const std::vector<long>& v) {
  std::string s;
  for (long x : v) s += (s.empty() ? "" : ", ") + std::to_string(x);
  return s;
}

}  // namespace

std::vector<SweepRow> read_sweep_results(const SweepPlan& plan, const std::string& dir) {
  const fs::path d(dir), csv = d / "runs.csv", agg = d / "aggregate.json";
  std::error_code ec;
  if (!fs::exists(csv, ec) && !fs::exists(agg, ec)) return {};
  if (!fs::exists(agg, ec))
    throw SweepError(agg.string() + ": is missing; pass --force to start over");
  if (read_json_file(agg).value("fingerprint", std::string()) != plan.fingerprint)
    throw SweepError(dir +
                     ": holds a different sweep (its file or base scenario changed); pass "
                     "--force to start over");
  if (!fs::exists(csv, ec)) return {};
  return read_sweep_csv(plan, csv.string());
}

namespace {

// The entries a sweep's or a merge's DirectoryWriter owns.
DirectoryWriterOptions sweep_writer_options(EarlierResults earlier, const std::string& message) {
  DirectoryWriterOptions o;
  o.owned = {"runs.csv", "aggregate.json", "shard.json", "timing.json", "sweep.yaml"};
  o.earlier = earlier;
  o.earlier_message = message;
  return o;
}

void stage_sweep_results(DirectoryWriter& w, const SweepPlan& plan, std::vector<SweepRow> rows,
                         bool complete) {
  std::sort(rows.begin(), rows.end(),
            [](const SweepRow& x, const SweepRow& y) { return x.run < y.run; });
  std::string text = sweep_csv_header(plan);
  for (const SweepRow& r : rows) text += sweep_csv_row(r);
  w.write("runs.csv", text);
  w.write("aggregate.json", sweep_aggregate_json(plan, rows, complete));
}

}  // namespace

void write_sweep_results(const SweepPlan& plan, std::vector<SweepRow> rows, const std::string& dir,
                         bool complete) {
  DirectoryWriter w(dir, sweep_writer_options(EarlierResults::keep, ""));
  stage_sweep_results(w, plan, std::move(rows), complete);
  w.commit();
}

SweepMergeReport merge_sweep_shards(const std::vector<std::string>& dirs, const std::string& out,
                                    bool force) {
  if (dirs.empty()) throw SweepError("merge: needs the shards' directories");
  struct Shard {
    std::string dir;
    nlohmann::json meta;
  };
  std::vector<Shard> shards;
  for (const std::string& dir : dirs) {
    const fs::path meta = fs::path(dir) / "shard.json";
    std::error_code ec;
    if (!fs::exists(meta, ec))
      throw SweepError(dir + ": holds no shard (no shard.json; written by ntrailer sweep --shard)");
    shards.push_back({dir, read_json_file(meta)});
  }
  const auto str = [](const Shard& s, const char* k) {
    const auto it = s.meta.find(k);
    if (it == s.meta.end() || !it->is_string())
      throw SweepError(s.dir + "/shard.json: " + k + ": is missing");
    return it->get<std::string>();
  };
  const auto integer = [](const Shard& s, const char* k) {
    const auto it = s.meta.find(k);
    if (it == s.meta.end() || !it->is_number_integer())
      throw SweepError(s.dir + "/shard.json: " + k + ": is missing");
    return it->get<long>();
  };
  const std::string fingerprint = str(shards.front(), "fingerprint");
  const long count = integer(shards.front(), "shards");
  std::map<long, std::string> by_index;
  std::vector<std::string> twice;
  for (const Shard& s : shards) {
    if (str(s, "fingerprint") != fingerprint)
      throw SweepError(s.dir + ": is a shard of another sweep (fingerprint " +
                       str(s, "fingerprint") + ", " + shards.front().dir + " has " + fingerprint +
                       ")");
    const long m = integer(s, "shards"), k = integer(s, "shard");
    if (m != count)
      throw SweepError(s.dir + ": is shard " + std::to_string(k) + "/" + std::to_string(m) +
                       ", of another split than " + shards.front().dir + " (" +
                       std::to_string(integer(shards.front(), "shard")) + "/" +
                       std::to_string(count) + ")");
    if (k < 0 || k >= m) throw SweepError(s.dir + "/shard.json: shard: out of range");
    if (!s.meta.value("complete", false))
      throw SweepError(s.dir + ": shard " + std::to_string(k) + "/" + std::to_string(m) +
                       " is incomplete (" + std::to_string(integer(s, "runs_finished")) + " of " +
                       std::to_string(integer(s, "runs_in_shard")) +
                       " runs); finish it with --resume");
    const auto [it, fresh] = by_index.emplace(k, s.dir);
    if (!fresh)
      twice.push_back("shard " + std::to_string(k) + " (" + it->second + ", " + s.dir + ")");
  }
  if (!twice.empty()) {
    std::string t;
    for (const std::string& x : twice) t += (t.empty() ? "" : "; ") + x;
    throw SweepError("merge: shards given twice: " + t);
  }
  std::vector<long> missing;
  for (long k = 0; k < count; ++k)
    if (!by_index.count(k)) missing.push_back(k);
  if (!missing.empty())
    throw SweepError("merge: shards missing: " + join_longs(missing) + " (of 0.." +
                     std::to_string(count - 1) + ")");
  // The plan again, from the shards' copy of the sweep file, read as the shards read it.
  const fs::path text_file = fs::path(shards.front().dir) / "sweep.yaml";
  std::string text;
  try {
    text = read_bounded_file(text_file.string(), kMaxScenarioBytes, "");
  } catch (const ScenarioError& e) {
    throw SweepError(e.what());
  }
  const SweepPlan plan =
      parse_sweep(text, str(shards.front(), "source"), str(shards.front(), "directory"));
  if (plan.fingerprint != fingerprint)
    throw SweepError(text_file.string() + ": is not the sweep of its shard.json (fingerprint " +
                     plan.fingerprint + ", shard.json has " + fingerprint +
                     "); the sweep file or its base scenario changed");
  const long total = plan.total_runs();
  std::vector<SweepRow> rows;
  for (const Shard& s : shards) {
    const SweepShard sh{integer(s, "shard"), count};
    const std::string csv = (fs::path(s.dir) / "runs.csv").string();
    std::vector<SweepRow> part = read_sweep_csv(plan, csv);
    for (const SweepRow& r : part)
      if (!sh.contains(r.run))
        throw SweepError(csv + ": run " + std::to_string(r.run) + " is not in shard " +
                         std::to_string(sh.index) + "/" + std::to_string(sh.count));
    const long expected = long(shard_runs(total, sh).size());
    if (long(part.size()) != expected)
      throw SweepError(csv + ": holds " + std::to_string(part.size()) + " runs, shard " +
                       std::to_string(sh.index) + "/" + std::to_string(sh.count) + " has " +
                       std::to_string(expected));
    for (SweepRow& r : part) rows.push_back(std::move(r));
  }
  // Nothing is touched before this: an output that is one of the shards is refused here.
  for (const std::string& dir : dirs) refuse_output_over_input(out, dir, "the shard");
  DirectoryWriter w(out, sweep_writer_options(
                             force ? EarlierResults::replace : EarlierResults::refuse,
                             "holds the results of an earlier sweep; pass --force to replace it"));
  SweepMergeReport report;
  report.name = plan.name;
  report.shards = count;
  report.runs = long(rows.size());
  stage_sweep_results(w, plan, std::move(rows), true);
  w.write("sweep.yaml", text);
  w.commit();
  return report;
}

SweepReport run_sweep(const SweepPlan& plan, const std::string& sweep_text, const std::string& dir,
                      const SweepOptions& options) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const fs::path d(dir);
  const fs::path csv = d / "runs.csv", agg = d / "aggregate.json", meta = d / "shard.json";
  std::error_code ec;
  if (options.force && options.resume)
    throw OutputError(ErrorKind::refused, "--force and --resume exclude each other");
  // Locked for the whole sweep; each checkpoint is one commit of the directory's files.
  DirectoryWriter writer(
      dir, sweep_writer_options(options.force    ? EarlierResults::replace
                                : options.resume ? EarlierResults::keep
                                                 : EarlierResults::refuse,
                                "holds the results of an earlier sweep; pass --resume to continue "
                                "it or --force to replace it"));
  const bool earlier =
      !options.force && (fs::exists(csv, ec) || fs::exists(agg, ec) || fs::exists(meta, ec));
  const long total = plan.total_runs();
  const std::optional<SweepShard> shard = options.shard;
  const std::vector<long> mine =
      shard ? shard_runs(total, *shard) : std::vector<long>{};  // empty: every run
  const long owned = shard ? long(mine.size()) : total;
  // One pointer per run (8 bytes), a row only once it is finished: a sweep near its run limit
  // does not allocate every row before the first run.
  std::vector<std::unique_ptr<SweepRow>> slots(static_cast<std::size_t>(total));
  SweepReport report;
  report.total = owned;
  if (earlier && options.resume) {
    std::vector<SweepRow> kept;
    if (shard) {
      if (fs::exists(agg, ec))
        throw SweepError(dir + ": holds a whole sweep, not shard " + std::to_string(shard->index) +
                         "/" + std::to_string(shard->count) + "; pass --force to start over");
      const nlohmann::json j = read_json_file(meta);
      if (j.value("fingerprint", std::string()) != plan.fingerprint)
        throw SweepError(dir +
                         ": holds a different sweep (its file or base scenario changed); pass "
                         "--force to start over");
      if (j.value("shard", -1L) != shard->index || j.value("shards", -1L) != shard->count)
        throw SweepError(dir + ": holds shard " + std::to_string(j.value("shard", -1L)) + "/" +
                         std::to_string(j.value("shards", -1L)) + ", not " +
                         std::to_string(shard->index) + "/" + std::to_string(shard->count) +
                         "; pass --force to start over");
      if (fs::exists(csv, ec)) kept = read_sweep_csv(plan, csv.string());
      for (const SweepRow& r : kept)
        if (!shard->contains(r.run))
          throw SweepError(csv.string() + ": run " + std::to_string(r.run) + " is not in shard " +
                           std::to_string(shard->index) + "/" + std::to_string(shard->count));
    } else {
      if (fs::exists(meta, ec))
        throw SweepError(dir + ": holds a shard, not the whole sweep; pass --force to start over");
      kept = read_sweep_results(plan, dir);
    }
    for (SweepRow& r : kept) {
      const std::size_t run = std::size_t(r.run);  // read before r is moved from
      slots[run] = std::make_unique<SweepRow>(std::move(r));
      ++report.resumed;
    }
  }
  std::vector<long> todo;
  if (shard) {
    for (long i : mine)
      if (!slots[std::size_t(i)]) todo.push_back(i);
  } else {
    for (long i = 0; i < total; ++i)
      if (!slots[std::size_t(i)]) todo.push_back(i);
  }
  int jobs =
      options.jobs > 0 ? options.jobs : int(std::max(1u, std::thread::hardware_concurrency()));
  jobs = int(std::max<long>(1, std::min<long>(jobs, long(todo.size()))));
  report.jobs = jobs;

  std::mutex mutex;
  std::condition_variable cv;
  std::atomic<std::size_t> next{0};
  long done = report.resumed;
  int running = jobs;
  auto stopped = [&] { return options.stop && options.stop->load(); };

  // Stages the finished rows (and `timing`, at the end) and commits them with sweep.yaml.
  auto write_outputs = [&](bool complete, const std::string& timing) {
    std::vector<SweepRow> rows;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (const auto& s : slots)
        if (s) rows.push_back(*s);
    }
    writer.write("sweep.yaml", sweep_text);
    if (!shard) {
      stage_sweep_results(writer, plan, std::move(rows), complete);
    } else {
      std::string text = sweep_csv_header(plan);
      for (const SweepRow& r : rows) text += sweep_csv_row(r);
      writer.write("runs.csv", text);
      writer.write("shard.json", sweep_shard_json(plan, *shard, owned, long(rows.size())));
    }
    if (!timing.empty()) writer.write("timing.json", timing);
    writer.commit();
  };

  std::vector<std::thread> workers;
  for (int w = 0; w < jobs; ++w)
    workers.emplace_back([&] {
      for (;;) {
        if (stopped()) break;
        const std::size_t i = next.fetch_add(1);
        if (i >= todo.size()) break;
        SweepRow row = run_sweep_run(plan, todo[i]);
        std::lock_guard<std::mutex> lock(mutex);
        slots[std::size_t(todo[i])] = std::make_unique<SweepRow>(std::move(row));
        ++done;
        cv.notify_one();
      }
      std::lock_guard<std::mutex> lock(mutex);
      --running;
      cv.notify_one();
    });

  auto last_checkpoint = clock::now();
  for (;;) {
    long done_now;
    bool finished;
    {
      std::unique_lock<std::mutex> lock(mutex);
      cv.wait_for(lock, std::chrono::milliseconds(200));
      done_now = done;
      finished = running == 0;
    }
    const double elapsed = std::chrono::duration<double>(clock::now() - start).count();
    if (options.progress) options.progress(done_now, owned, elapsed);
    if (finished) break;
    if (std::chrono::duration<double>(clock::now() - last_checkpoint).count() >=
        options.checkpoint_seconds) {
      write_outputs(false, "");
      last_checkpoint = clock::now();
    }
  }
  for (std::thread& t : workers) t.join();
  report.finished =
      long(std::count_if(slots.begin(), slots.end(), [](const auto& s) { return bool(s); }));
  report.complete = report.finished == owned;
  report.ran = report.finished - report.resumed;
  report.seconds = std::chrono::duration<double>(clock::now() - start).count();
  nlohmann::json t = {
      {"jobs", jobs},
      {"hardware_threads", std::thread::hardware_concurrency()},
      {"runs_computed", report.ran},
      {"seconds", report.seconds},
      {"runs_per_second", report.seconds > 0 ? double(report.ran) / report.seconds : 0.0}};
  write_outputs(report.complete, t.dump(2) + "\n");
  return report;
}

}  // namespace ntrailer
