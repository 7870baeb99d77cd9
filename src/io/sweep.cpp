#include <ntrailer/io/sweep.hpp>

#include <ntrailer/io/dir_writer.hpp>

#include <ntrailer/io/input.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/testbed/random.hpp>
#include <ntrailer/version.hpp>

#include "parallel.hpp"
#include "scenario_schema.hpp"
#include "yaml_reader.hpp"

#include <yaml-cpp/yaml.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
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

// The sweep's fingerprint: FNV-1a of its text and its base's (the 0.2.0 fingerprint, which
// sweeps that read no data file keep), then of each data file's content hash.
std::string sweep_fingerprint(const std::string& text, const std::string& base_text,
                              const std::vector<std::string>& data_hashes) {
  if (data_hashes.empty()) return fnv1a_hex(text, base_text);
  std::string all = base_text;
  for (const std::string& h : data_hashes) all += std::string(1, '\0') + h;
  return fnv1a_hex(text, all);
}

// A grid value that may name a file (text that is not a number or a flag, or a list or mapping
// holding such text).
bool may_name_file(const YAML::Node& n) {
  if (n.IsSequence() || n.IsMap()) {
    for (const auto& e : n)
      if (may_name_file(n.IsMap() ? e.second : e)) return true;
    return false;
  }
  if (!n.IsScalar()) return false;
  const std::string& t = n.Scalar();
  return !parse_number_cell(t) && t != "true" && t != "false" && t != "True" && t != "False";
}

// Applies each grid value that may name a file to the base alone, on this thread, so that the
// open FileReadLog records the files the runs will read (an error is the run's, not ours).
void read_grid_files(const detail::SweepData& data, const std::vector<SweepAxis>& grid) {
  detail::ReadContext edit;
  edit.overlay = true;
  edit.base_dir = data.directory;
  for (std::size_t a = 0; a < grid.size(); ++a)
    for (const YAML::Node& value : data.grid[a]) {
      if (!may_name_file(value)) continue;
      for (const std::string& path : grid[a].paths) try {
          Scenario sc = data.base;
          detail::read_scenario_tree(overlay_at(split_path(path, path), value), sc, edit);
        } catch (const std::exception&) {
        }
    }
}

SweepPlan parse_sweep_checked(const std::string& text, const std::string& source,
                              const std::string& directory) {
  YAML::Node root;
  try {
    root = YAML::Load(detail::join_surrogate_escapes(text));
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
  // Every file read from here on (the base, its data files, files the grid's values name) is
  // logged with its content hash for the fingerprint.
  FileReadLog read_log;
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
  plan.data = data;
  // Run 0 must be a valid scenario: catches wrong paths before any work.
  try {
    sweep_scenario(plan, 0);
  } catch (const ScenarioError& e) {
    throw SweepError(source + ": run 0: " + e.what());
  }
  read_grid_files(*data, plan.grid);
  plan.inputs.push_back({source, content_hash(text)});
  plan.inputs.push_back({base_file.empty() ? plan.base : base_file, content_hash(plan.base_text)});
  std::vector<std::string> data_hashes;
  for (const FileReadLog::Entry& e : read_log.entries())
    if (e.path != base_file) {
      plan.inputs.push_back({e.path, e.hash});
      data_hashes.push_back(e.hash);
    }
  plan.fingerprint = sweep_fingerprint(text, plan.base_text, data_hashes);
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

namespace {

// The value picked on each axis at grid point `group`: the last axis varies fastest.
std::vector<std::size_t> grid_pick(const SweepPlan& plan, long group) {
  long rest = group;
  std::vector<std::size_t> pick(plan.grid.size());
  for (std::size_t a = plan.grid.size(); a-- > 0;) {
    const long n = long(plan.grid[a].values.size());
    pick[a] = std::size_t(rest % n);
    rest /= n;
  }
  return pick;
}

// The random draws' values at draw index `draw`, as text: the same draw index gives the same
// values at every grid point.
std::vector<std::string> draw_values(const SweepPlan& plan, long draw) {
  Random rng(plan.seed, std::uint64_t(draw));
  std::vector<std::string> out;
  out.reserve(plan.draws.size());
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
    out.push_back(format_number(x));
  }
  return out;
}

}  // namespace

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
  const std::vector<std::size_t> pick = grid_pick(plan, group);
  for (std::size_t a = 0; a < plan.grid.size(); ++a) {
    for (const std::string& p : plan.grid[a].paths) apply(p, data.grid[a][pick[a]]);
    vals.push_back(plan.grid[a].values[pick[a]]);
  }
  const std::vector<std::string> drawn = draw_values(plan, draw);
  for (std::size_t k = 0; k < plan.draws.size(); ++k) {
    apply(plan.draws[k].path, YAML::Node(drawn[k]));
    vals.push_back(drawn[k]);
  }
  if (!plan.seed_swept)
    sc.testbed.seed = derive_seed(plan.seed ^ kNoiseSeedStream, std::uint64_t(draw));
  if (values) *values = vals;
  sc.name = data.base.name + "#" + std::to_string(run);
  detail::resolve_scenario(sc, &data.plans);
  return sc;
}

SweepRunIdentity sweep_run_identity(const SweepPlan& plan, long run) {
  SweepRunIdentity id;
  id.group = run / plan.draws_per_point;
  id.draw = run % plan.draws_per_point;
  const std::vector<std::size_t> pick = grid_pick(plan, id.group);
  for (std::size_t a = 0; a < plan.grid.size(); ++a)
    id.values.push_back(plan.grid[a].values[pick[a]]);
  for (std::string& v : draw_values(plan, id.draw)) id.values.push_back(std::move(v));
  if (!plan.seed_swept) {
    id.seed = derive_seed(plan.seed ^ kNoiseSeedStream, std::uint64_t(id.draw));
  } else {
    // The value set at "seed" (the last one applied wins, as in sweep_scenario), read as the
    // scenario reads a seed: decimal digits.
    std::optional<std::string> text;
    for (std::size_t a = 0; a < plan.grid.size(); ++a)
      for (const std::string& p : plan.grid[a].paths)
        if (p == "seed") text = id.values[a];
    for (std::size_t k = 0; k < plan.draws.size(); ++k)
      if (plan.draws[k].path == "seed") text = id.values[plan.grid.size() + k];
    if (text && !text->empty() && text->size() <= 20 &&
        std::all_of(text->begin(), text->end(), [](char c) { return c >= '0' && c <= '9'; })) {
      errno = 0;
      const unsigned long long v = std::strtoull(text->c_str(), nullptr, 10);
      if (errno != ERANGE) id.seed = std::uint64_t(v);
    }
  }
  return id;
}

SweepRow run_sweep_run(const SweepPlan& plan, long run) {
  SweepRow row;
  row.run = run;
  row.group = run / plan.draws_per_point;
  row.draw = run % plan.draws_per_point;
  try {
    const Scenario sc = sweep_scenario(plan, run, &row.values);
    row.seed = sc.testbed.seed;
    static_cast<RunMetrics&>(row) = run_metrics(run_scenario(sc).summary);
  } catch (const std::exception& e) {
    row.error = e.what();
  }
  return row;
}

std::string sweep_csv_header(const SweepPlan& plan) {
  std::string h = "run,group,draw,seed";
  for (const std::string& c : plan.parameter_columns()) h += "," + csv_field(c);
  for (const MetricInfo& m : metric_table()) h += std::string(",") + m.name;
  return h + ",error\n";
}

std::string sweep_csv_row(const SweepRow& r) {
  std::string s = std::to_string(r.run) + "," + std::to_string(r.group) + "," +
                  std::to_string(r.draw) + "," + std::to_string(r.seed);
  for (const std::string& v : r.values) s += "," + csv_field(v);
  // A run whose scenario was invalid has no figures: success 0, the other cells empty.
  const bool ok = r.error.empty();
  for (const MetricInfo& m : metric_table())
    s += "," +
         (ok || std::string(m.name) == "success" ? csv_field(metric_cell(m, r)) : std::string());
  s += "," + csv_field(r.error);
  return s + "\n";
}

namespace {

// The strict reading of one runs.csv row, cell by cell: "<where>: <column>: <rule> (got
// '<cell>')". The rules are the writer's (sweep_csv_row): identity cells are integers, flags
// "0"/"1", metric cells finite numbers, optional ones empty or a number, an invalid run's metric
// cells all empty.
class RowCells {
 public:
  RowCells(const std::vector<std::string>& f, const std::vector<std::string>& names,
           const std::string& where)
      : f_(f), names_(names), where_(where) {}

  [[noreturn]] void fail(std::size_t i, const std::string& rule) const {
    throw SweepError(where_ + ": " + names_[i] + ": " + rule + " (got '" + shorten(f_[i]) + "')");
  }
  long long integer(std::size_t i, long long lo, long long hi) const {
    const auto v = parse_integer_cell(f_[i], lo, hi);
    if (!v)
      fail(i, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return *v;
  }
  std::uint64_t seed(std::size_t i) const {
    const auto v = parse_unsigned_cell(f_[i]);
    if (!v) fail(i, "must be an integer in [0, 2^64)");
    return *v;
  }
  bool flag(std::size_t i) const {
    const auto v = parse_flag_cell(f_[i]);
    if (!v) fail(i, "must be 0 or 1");
    return *v;
  }
  double number(std::size_t i) const {
    const auto v = parse_number_cell(f_[i]);
    if (!v) fail(i, "must be a finite number");
    return *v;
  }
  std::optional<double> optional_number(std::size_t i) const {
    if (f_[i].empty()) return std::nullopt;
    const auto v = parse_number_cell(f_[i]);
    if (!v) fail(i, "must be a finite number or empty");
    return v;
  }
  void empty(std::size_t i) const {
    if (!f_[i].empty()) fail(i, "must be empty in the row of an invalid run");
  }

 private:
  const std::vector<std::string>& f_;
  const std::vector<std::string>& names_;
  const std::string& where_;
};

// The writer's cap on an invalid run's message, with room: a longer error cell is not ours.
constexpr std::size_t kMaxErrorCellBytes = 16384;

// A row read by its columns' names (the plan's header says which column holds which figure),
// each cell whole and strictly: identity cells integers in range, metric cells as the metrics
// table reads them (parse_number_cell: finite numbers only), an invalid run's metric cells empty.
SweepRow parse_fields(const SweepPlan& plan, const std::vector<std::string>& f,
                      const std::string& where) {
  std::string head = sweep_csv_header(plan);
  head.pop_back();
  const std::vector<std::string> header = csv_split(head);
  if (f.size() != header.size())
    throw SweepError(where + ": has " + std::to_string(f.size()) + " fields, expected " +
                     std::to_string(header.size()) + " (the columns of this sweep's runs.csv)");
  const std::size_t expected = header.size();
  const std::size_t first_metric = 4 + plan.parameter_columns().size();
  const RowCells c(f, header, where);
  constexpr long long kMaxLong = std::numeric_limits<long>::max();
  SweepRow r;
  r.run = long(c.integer(0, 0, std::max<long long>(0, plan.total_runs() - 1)));
  r.group = long(c.integer(1, 0, kMaxLong));
  r.draw = long(c.integer(2, 0, kMaxLong));
  r.seed = c.seed(3);
  r.values.assign(f.begin() + 4, f.begin() + long(first_metric));
  r.error = f[expected - 1];
  if (r.error.size() > kMaxErrorCellBytes)
    c.fail(expected - 1, "must be at most " + std::to_string(kMaxErrorCellBytes) + " bytes");
  const auto success_at = std::find(header.begin(), header.end(), "success");
  const std::size_t si = std::size_t(success_at - header.begin());
  if (!r.error.empty()) {
    // The writer leaves every figure of an invalid run empty but success, which is 0.
    for (std::size_t k = first_metric; k + 1 < expected; ++k)
      if (k != si) c.empty(k);
    if (c.flag(si)) c.fail(si, "must be 0 in the row of an invalid run");
    r.success = false;
    return r;
  }
  const std::vector<std::string> names(header.begin() + long(first_metric), header.end() - 1),
      cells(f.begin() + long(first_metric), f.end() - 1);
  try {
    static_cast<RunMetrics&>(r) = read_metric_cells(names, cells);
  } catch (const Error& e) {
    throw SweepError(where + ": " + e.what());
  }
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
  long failures[kFailureCount] = {};
  double worst_beta = 0, sat = 0, max_omega = 0;
  std::vector<double> tconv, ferr, var, est, dw, dwc;
  for (const SweepRow* r : rows) {
    if (!r->error.empty()) {
      ++invalid;
      continue;
    }
    success += r->success;
    ++failures[int(r->failure)];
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
  json reasons = json::object();
  for (int f = 1; f < kFailureCount; ++f)
    if (failures[f] > 0) reasons[to_string(Failure(f))] = failures[f];
  j["failure_counts"] = reasons;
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
  // The files the sweep read, when it read data files (resume names the one that changed).
  if (plan.inputs.size() > 2)
    for (const SweepPlan::Input& in : plan.inputs)
      j["inputs"].push_back({{"file", in.file}, {"hash", in.hash}});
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
  j["success"] = success_rule();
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

void check_sweep_row(const SweepPlan& plan, const SweepRow& row, const std::string& where) {
  const long total = plan.total_runs();
  const auto fail = [&](const std::string& column, const std::string& rule,
                        const std::string& got) {
    throw SweepError(where + ": " + column + ": " + rule + " (got '" + shorten(got) + "')");
  };
  if (row.run < 0 || row.run >= total)
    fail("run", "must be a run of this sweep, in [0, " + std::to_string(total - 1) + "]",
         std::to_string(row.run));
  const SweepRunIdentity id = sweep_run_identity(plan, row.run);
  const std::string of_run = " of run " + std::to_string(row.run) + " in this sweep's plan";
  if (row.group != id.group)
    fail("group", "must be " + std::to_string(id.group) + ", the grid point" + of_run,
         std::to_string(row.group));
  if (row.draw != id.draw)
    fail("draw", "must be " + std::to_string(id.draw) + ", the draw index" + of_run,
         std::to_string(row.draw));
  // An invalid run's row may have no seed: its scenario failed before the seed was set.
  if (id.seed && row.seed != *id.seed && !(row.seed == 0 && !row.error.empty()))
    fail("seed", "must be " + std::to_string(*id.seed) + ", the noise seed" + of_run,
         std::to_string(row.seed));
  if (!id.seed && row.error.empty() && row.seed == 0)
    fail("seed", "must be the seed the sweep sets" + of_run, std::to_string(row.seed));
  const std::vector<std::string> cols = plan.parameter_columns();
  if (row.values.size() != id.values.size())
    fail("values", "must be " + std::to_string(id.values.size()) + " varied values",
         std::to_string(row.values.size()));
  for (std::size_t k = 0; k < id.values.size(); ++k)
    if (row.values[k] != id.values[k])
      fail(cols[k], "must be '" + shorten(id.values[k]) + "', the value" + of_run, row.values[k]);
  if (row.error.empty() && row.success != (row.failure == Failure::none))
    fail("success",
         std::string("must be ") + (row.success ? "0" : "1") +
             ": a run succeeds exactly when it has no failure reason",
         row.success ? "1" : "0");
}

SweepRow parse_sweep_csv_row(const SweepPlan& plan, const std::string& line,
                             const std::string& where) {
  const std::string l =
      !line.empty() && line.back() == '\n' ? line.substr(0, line.size() - 1) : line;
  SweepRow r = parse_fields(plan, csv_split(l), where);
  check_sweep_row(plan, r, where);
  return r;
}

namespace {

// The longest runs.csv record this plan's writer can write: the identity (4 integers), each
// varied value quoted (every byte doubled at worst), 19 numbers of at most 24 characters, the
// error cell, with room.
std::size_t max_record_bytes(const SweepPlan& plan) {
  std::size_t values = 0;
  for (const SweepAxis& a : plan.grid) {
    std::size_t longest = 0;
    for (const std::string& v : a.values) longest = std::max(longest, v.size());
    values += 2 * longest + 3;
  }
  values += plan.draws.size() * 32;
  return 4096 + values + 2 * kMaxErrorCellBytes;
}

// A CSV record is complete when its quotes are balanced (a quoted field may hold a newline).
bool balanced_quotes(const std::string& record) {
  return std::count(record.begin(), record.end(), '"') % 2 == 0;
}

}  // namespace

std::vector<SweepRow> read_sweep_csv(const SweepPlan& plan, const std::string& path) {
  const long total = plan.total_runs();
  const std::string header = sweep_csv_header(plan);
  const std::size_t record = max_record_bytes(plan);
  // At most every run once, each at most `record` bytes, after the header.
  const std::size_t cap = header.size() + std::size_t(total) * (record + 1);
  std::vector<SweepRow> rows;
  try {
    BoundedLineReader in(path, cap, std::max(record, header.size()));
    std::string line;
    if (!in.next(line) || line + "\n" != header)
      throw SweepError(path + ":1: is not this sweep's runs.csv header (run,group,draw,seed, " +
                       std::to_string(plan.parameter_columns().size()) +
                       " varied columns and the metric columns)");
    std::vector<bool> seen(std::size_t(total), false);
    while (in.next(line)) {
      const std::string where = path + ":" + std::to_string(in.line_number());
      while (!balanced_quotes(line)) {
        std::string more;
        if (line.size() > record || !in.next(more))
          throw SweepError(where + ": has a quoted field that does not end");
        line += "\n" + more;
      }
      if (line.empty()) throw SweepError(where + ": is an empty line (runs.csv has none)");
      SweepRow r = parse_sweep_csv_row(plan, line, where);
      if (seen[std::size_t(r.run)])
        throw SweepError(where + ": run: " + std::to_string(r.run) + " is given twice");
      seen[std::size_t(r.run)] = true;
      rows.push_back(std::move(r));
    }
  } catch (const ScenarioError& e) {  // the file itself: a FIFO, a device, too large...
    throw SweepError(e.what());
  }
  std::sort(rows.begin(), rows.end(),
            [](const SweepRow& x, const SweepRow& y) { return x.run < y.run; });
  return rows;
}

namespace {

using nlohmann::json;

// shard.json is small (its inputs list aside): this bounds it whatever a file claims.
constexpr std::size_t kMaxShardJsonBytes = 1 << 20;

// aggregate.json's size bound for this plan: a header, then each grid point's statistics (about
// 1.5 KB) and its parameters (each value escaped, 6 bytes per byte at worst), with room.
std::size_t max_aggregate_bytes(const SweepPlan& plan) {
  std::size_t values = 0;
  for (const SweepAxis& a : plan.grid) {
    std::size_t longest = 0;
    for (const std::string& v : a.values) longest = std::max(longest, v.size());
    values += 6 * longest + 256;
  }
  return (std::size_t(1) << 20) + std::size_t(plan.grid_points()) * (8192 + values);
}

// A JSON value as a message shows it after "got".
std::string shown_json(const json& v) {
  return shorten(v.dump(-1, ' ', false, json::error_handler_t::replace));
}

// An object read back from a file we wrote: bounded (a regular file only, at most max_bytes),
// parsed without exceptions escaping in nlohmann's words; `remedy` ends the message of a file
// that is not a JSON object.
json read_json_object(const fs::path& p, std::size_t max_bytes, const std::string& remedy) {
  std::string text;
  try {
    text = read_bounded_file(p.string(), max_bytes, "");
  } catch (const ScenarioError& e) {
    throw SweepError(std::string(e.what()) + "; " + remedy);
  }
  if (const auto at = check_utf8(text))
    throw SweepError(p.string() + ": is not UTF-8 text (byte offset " + std::to_string(*at) +
                     "); " + remedy);
  json j = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (j.is_discarded()) throw SweepError(p.string() + ": is not valid JSON; " + remedy);
  if (!j.is_object()) throw SweepError(p.string() + ": is not a JSON object; " + remedy);
  return j;
}

// Typed keys of a JSON object read back: "<file>: <key>: <rule> (got <value>)".
struct JsonFields {
  const json& j;
  std::string file;

  [[noreturn]] void fail(const char* key, const std::string& rule) const {
    const auto it = j.find(key);
    throw SweepError(file + ": " + key + ": " + rule + " (got " +
                     (it == j.end() ? std::string("nothing") : shown_json(*it)) + ")");
  }
  std::string text(const char* key) const {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_string()) fail(key, "must be a string");
    return it->get<std::string>();
  }
  long integer(const char* key, long lo, long hi) const {
    const auto it = j.find(key);
    const std::string rule =
        "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    if (it == j.end() || !(it->is_number_integer() || it->is_number_unsigned())) fail(key, rule);
    if (it->is_number_unsigned() ? it->get<std::uint64_t>() > std::uint64_t(hi)
                                 : (it->get<std::int64_t>() < lo || it->get<std::int64_t>() > hi))
      fail(key, rule);
    return long(it->get<std::int64_t>());
  }
  bool flag(const char* key) const {
    const auto it = j.find(key);
    if (it == j.end() || !it->is_boolean()) fail(key, "must be true or false");
    return it->get<bool>();
  }
};

// The inputs list as shard.json and aggregate.json store it.
json inputs_json(const SweepPlan& plan) {
  json a = json::array();
  for (const SweepPlan::Input& in : plan.inputs)
    a.push_back({{"file", in.file}, {"hash", in.hash}});
  return a;
}

// Why results fingerprinted `stored` are not of `plan`: the first input whose content hash
// differs from the one stored with the results (`stored_inputs`, may be absent), else the
// sweep file or its base scenario.
std::string changed_input(const SweepPlan& plan, const json* stored_inputs) {
  // The list is in the order the files were read (the sweep, the base, then data files), which
  // the plan fixes: compared entry by entry, as paths may be spelt from another folder.
  if (stored_inputs && stored_inputs->is_array()) {
    const json& then = *stored_inputs;
    for (std::size_t k = 0; k < plan.inputs.size(); ++k) {
      const SweepPlan::Input& in = plan.inputs[k];
      if (k >= then.size() || !then[k].is_object() || !then[k].contains("hash") ||
          !then[k]["hash"].is_string())
        return in.file + " is read now and was not then";
      const std::string was = then[k]["hash"].get<std::string>();
      if (was != in.hash)
        return in.file + " changed (content hash " + was + " then, " + in.hash + " now)";
    }
    if (then.size() > plan.inputs.size()) return "a file read then is not read now";
  }
  return "its file or base scenario changed";
}

std::string sweep_shard_json(const SweepPlan& plan, const SweepShard& shard, long in_shard,
                             long finished, const std::string& csv_text) {
  std::error_code ec;
  const fs::path dir = fs::absolute(plan.data->directory, ec);
  json j;
  j["ntrailer_version"] = kVersion;
  j["sweep"] = plan.name;
  j["source"] = plan.source;
  j["directory"] = ec ? plan.data->directory : dir.lexically_normal().string();
  j["fingerprint"] = plan.fingerprint;
  j["inputs"] = inputs_json(plan);
  j["shard"] = shard.index;
  j["shards"] = shard.count;
  j["assignment"] = "run i belongs to shard i mod shards";
  j["runs_total"] = plan.total_runs();
  j["runs_in_shard"] = in_shard;
  j["runs_finished"] = finished;
  j["runs_csv_hash"] = content_hash(csv_text);
  j["complete"] = finished == in_shard;
  return j.dump(2) + "\n";
}

// shard.json of a shard directory, every key typed and bounded. The plan is not known yet (merge
// reads it from the shard): only bounds that need no plan here.
struct ShardMeta {
  std::string dir, file, fingerprint, source, directory;
  long shard{0}, shards{1}, runs_total{0}, runs_in_shard{0}, runs_finished{0};
  bool complete{false};
  std::optional<std::string> runs_csv_hash;
  json inputs;
};

constexpr long kMaxShards = 1000000;  // parse_shard's bound
constexpr long kMaxRuns = 1000000;    // parse_sweep's bound

ShardMeta read_shard_meta(const std::string& dir, const std::string& remedy) {
  ShardMeta m;
  m.dir = dir;
  m.file = (fs::path(dir) / "shard.json").string();
  const json j = read_json_object(m.file, kMaxShardJsonBytes, remedy);
  const JsonFields f{j, m.file};
  m.fingerprint = f.text("fingerprint");
  m.source = f.text("source");
  m.directory = f.text("directory");
  m.shards = f.integer("shards", 1, kMaxShards);
  m.shard = f.integer("shard", 0, m.shards - 1);
  m.runs_total = f.integer("runs_total", 1, kMaxRuns);
  m.runs_in_shard = f.integer("runs_in_shard", 0, m.runs_total);
  m.runs_finished = f.integer("runs_finished", 0, m.runs_in_shard);
  m.complete = f.flag("complete");
  if (m.complete != (m.runs_finished == m.runs_in_shard))
    f.fail("complete", "must say whether runs_finished == runs_in_shard");
  if (j.contains("runs_csv_hash")) m.runs_csv_hash = f.text("runs_csv_hash");
  if (j.contains("inputs")) {
    if (!j["inputs"].is_array()) f.fail("inputs", "must be a list of {file, hash}");
    m.inputs = j["inputs"];
  }
  return m;
}

// The first input whose content hash differs between two shards' shard.json.
// Why shard b is not of a's sweep: the first input both read (the same file at the same place of
// their lists) whose content hash differs, else their fingerprints.
std::string changed_input_between(const ShardMeta& a, const ShardMeta& b) {
  const auto entry = [](const json& list, std::size_t k) -> std::optional<SweepPlan::Input> {
    if (!list.is_array() || k >= list.size() || !list[k].is_object()) return std::nullopt;
    const json& e = list[k];
    if (!e.contains("file") || !e["file"].is_string() || !e.contains("hash") ||
        !e["hash"].is_string())
      return std::nullopt;
    return SweepPlan::Input{e["file"].get<std::string>(), e["hash"].get<std::string>()};
  };
  const std::size_t n = b.inputs.is_array() ? b.inputs.size() : 0;
  for (std::size_t k = 0; k < n; ++k) {
    const auto ea = entry(a.inputs, k), eb = entry(b.inputs, k);
    if (!ea || !eb || ea->file != eb->file) break;  // another sweep: its fingerprint says it
    if (ea->hash != eb->hash)
      return ": is a shard of another sweep than " + a.dir + " (" + eb->file +
             " changed between them: content hash " + ea->hash + ", " + eb->hash + ")";
  }
  return ": is a shard of another sweep (fingerprint " + b.fingerprint + ", " + a.dir + " has " +
         a.fingerprint + ")";
}

std::string join_longs(const std::vector<long>& v) {
  std::string s;
  for (long x : v) s += (s.empty() ? "" : ", ") + std::to_string(x);
  return s;
}

// The bytes of a runs.csv, bounded as read_sweep_csv bounds it, for its content hash.
std::string runs_csv_bytes(const SweepPlan& plan, const std::string& path) {
  const std::size_t cap =
      sweep_csv_header(plan).size() + std::size_t(plan.total_runs()) * (max_record_bytes(plan) + 1);
  try {
    return read_bounded_file(path, cap, "");
  } catch (const ScenarioError& e) {
    throw SweepError(e.what());
  }
}

}  // namespace

std::vector<SweepRow> read_sweep_results(const SweepPlan& plan, const std::string& dir) {
  const fs::path d(dir), csv = d / "runs.csv", agg = d / "aggregate.json";
  std::error_code ec;
  const auto present = [&](const fs::path& p) { return fs::exists(fs::symlink_status(p, ec)); };
  if (!present(csv) && !present(agg)) return {};
  const std::string start_over = "pass --force to start over";
  if (!present(agg)) throw SweepError(agg.string() + ": is missing; " + start_over);
  const json j = read_json_object(agg, max_aggregate_bytes(plan), start_over);
  const JsonFields f{j, agg.string()};
  if (f.text("fingerprint") != plan.fingerprint) {
    const auto it = j.find("inputs");
    throw SweepError(dir + ": holds a different sweep (" +
                     changed_input(plan, it == j.end() ? nullptr : &*it) + "); " + start_over);
  }
  if (!present(csv)) return {};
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
  const std::string rerun = "run that shard again into its directory with --force";
  std::vector<ShardMeta> shards;
  for (const std::string& dir : dirs) {
    const fs::path meta = fs::path(dir) / "shard.json";
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(meta, ec)))
      throw SweepError(dir + ": holds no shard (no shard.json; written by ntrailer sweep --shard)");
    shards.push_back(read_shard_meta(dir, rerun));
  }
  const ShardMeta& first = shards.front();
  const long count = first.shards;
  // Every shard once, none missing: as many directories as shards (checked before any loop over
  // the shard count).
  for (const ShardMeta& s : shards) {
    if (s.fingerprint != first.fingerprint)
      throw SweepError(s.dir + changed_input_between(first, s));
    if (s.shards != count)
      throw SweepError(s.dir + ": is shard " + std::to_string(s.shard) + "/" +
                       std::to_string(s.shards) + ", of another split than " + first.dir + " (" +
                       std::to_string(first.shard) + "/" + std::to_string(count) + ")");
  }
  std::map<long, std::string> by_index;
  std::vector<std::string> twice;
  for (const ShardMeta& s : shards) {
    if (!s.complete)
      throw SweepError(s.dir + ": shard " + std::to_string(s.shard) + "/" + std::to_string(count) +
                       " is incomplete (" + std::to_string(s.runs_finished) + " of " +
                       std::to_string(s.runs_in_shard) + " runs); finish it with --resume");
    const auto [it, fresh] = by_index.emplace(s.shard, s.dir);
    if (!fresh)
      twice.push_back("shard " + std::to_string(s.shard) + " (" + it->second + ", " + s.dir + ")");
  }
  if (!twice.empty()) {
    std::string t;
    for (const std::string& x : twice) t += (t.empty() ? "" : "; ") + x;
    throw SweepError("merge: shards given twice: " + t);
  }
  if (long(dirs.size()) != count) {
    std::vector<long> missing;
    for (long k = 0; k < count && missing.size() < 20; ++k)
      if (!by_index.count(k)) missing.push_back(k);
    throw SweepError("merge: shards missing: " + join_longs(missing) +
                     (count - long(dirs.size()) > long(missing.size()) ? ", ..." : "") +
                     " (of 0.." + std::to_string(count - 1) + ")");
  }
  // The plan again, from the shards' copy of the sweep file, read as the shards read it.
  const fs::path text_file = fs::path(first.dir) / "sweep.yaml";
  std::string text;
  try {
    text = read_bounded_file(text_file.string(), kMaxScenarioBytes, "");
  } catch (const ScenarioError& e) {
    throw SweepError(std::string(e.what()) + "; " + rerun);
  }
  SweepPlan plan;
  try {
    plan = parse_sweep(text, first.source, first.directory);
  } catch (const Error& e) {  // named after the copy read, which is what to look at
    throw SweepError(text_file.string() + ": " + e.what());
  }
  if (plan.fingerprint != first.fingerprint)
    throw SweepError(text_file.string() + ": is not the sweep its shards ran: " +
                     changed_input(plan, &first.inputs) + "; run the shards again");
  const long total = plan.total_runs();
  std::vector<SweepRow> rows;
  for (const ShardMeta& s : shards) {
    const SweepShard sh{s.shard, count};
    const long expected = long(shard_runs(total, sh).size());
    if (s.runs_total != total)
      throw SweepError(s.file + ": runs_total: must be " + std::to_string(total) +
                       ", the runs of the sweep (got " + std::to_string(s.runs_total) + ")");
    if (s.runs_in_shard != expected)
      throw SweepError(s.file + ": runs_in_shard: must be " + std::to_string(expected) +
                       ", the runs of shard " + std::to_string(sh.index) + "/" +
                       std::to_string(count) + " (got " + std::to_string(s.runs_in_shard) + ")");
    const std::string csv = (fs::path(s.dir) / "runs.csv").string();
    std::vector<SweepRow> part = read_sweep_csv(plan, csv);
    for (const SweepRow& r : part)
      if (!sh.contains(r.run))
        throw SweepError(csv + ": run " + std::to_string(r.run) + " is not in shard " +
                         std::to_string(sh.index) + "/" + std::to_string(sh.count));
    if (long(part.size()) != expected)
      throw SweepError(csv + ": holds " + std::to_string(part.size()) + " runs, shard " +
                       std::to_string(sh.index) + "/" + std::to_string(sh.count) + " has " +
                       std::to_string(expected));
    // Each row read back and checked first (its message is the most precise), then the whole
    // file against the hash its shard wrote: a number edited to another valid number.
    if (s.runs_csv_hash) {
      const std::string h = content_hash(runs_csv_bytes(plan, csv));
      if (h != *s.runs_csv_hash)
        throw SweepError(csv + ": is not the runs.csv its shard wrote (content hash " + h +
                         ", shard.json has " + *s.runs_csv_hash + "); " + rerun);
    }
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
      const std::string start_over = "pass --force to start over";
      const ShardMeta m = read_shard_meta(dir, start_over);
      if (m.fingerprint != plan.fingerprint)
        throw SweepError(dir + ": holds a different sweep (" + changed_input(plan, &m.inputs) +
                         "); " + start_over);
      if (m.shard != shard->index || m.shards != shard->count)
        throw SweepError(dir + ": holds shard " + std::to_string(m.shard) + "/" +
                         std::to_string(m.shards) + ", not " + std::to_string(shard->index) + "/" +
                         std::to_string(shard->count) + "; " + start_over);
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
      writer.write("shard.json", sweep_shard_json(plan, *shard, owned, long(rows.size()), text));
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
