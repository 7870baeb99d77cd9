// validate <=> simulate, as a seeded random property: scenarios and sweep files are generated near
// every limit of the schema (the shipped files, resolved, with fields set to boundary values,
// lists resized, sections grafted from other files and the timing pushed to its edges). Whatever
// the loader accepts must run: no exception, only finite numbers in the log and the summary.
// Whatever it refuses must say so in one line that starts with a key path of the file (or the
// source name). Through the CLI: `validate` exit 0 implies `simulate` exit 0; `validate` exit 2
// implies `simulate` exit 2 with the same first line.
//
// The seed is NTRAILER_PROPERTY_SEED (default 1); every failure prints it with the case's base
// file and its edits, which regenerate the case.
#include "../cli/cli_runner.hpp"
#include "finite_run.hpp"

#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/io/sweep.hpp>

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace ntrailer {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSource = "case";
/// RK4 steps x (N + 3) up to which a run goes at its full requested length; longer ones are cut
/// to kShortPeriods control periods.
constexpr double kFullRunBudget = 4e5;
constexpr long kShortPeriods = 5;

std::uint64_t property_seed() {
  const char* s = std::getenv("NTRAILER_PROPERTY_SEED");
  return s != nullptr ? std::strtoull(s, nullptr, 10) : 1;
}

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// ---------------------------------------------------------------------------------------------
// The scenario tree and its key paths ("vehicle.trailers[0].length").

struct Site {
  std::string path;
  YAML::Node node;
};

void collect(const YAML::Node& n, const std::string& path, std::vector<Site>& scalars,
             std::vector<Site>& sequences) {
  if (n.IsScalar()) {
    scalars.push_back({path, n});
  } else if (n.IsSequence()) {
    sequences.push_back({path, n});
    for (std::size_t i = 0; i < n.size(); ++i)
      collect(n[i], path + "[" + std::to_string(i) + "]", scalars, sequences);
  } else if (n.IsMap()) {
    for (const auto& kv : n) {
      const std::string key = kv.first.as<std::string>();
      collect(kv.second, path.empty() ? key : path + "." + key, scalars, sequences);
    }
  }
}

/// The node at a key path, or an invalid node. `parent_only` resolves all but the last key.
bool key_path_exists(const YAML::Node& root, const std::string& path, bool parent_only) {
  std::vector<std::string> parts;  // keys and "[i]"
  std::string cur;
  for (std::size_t i = 0; i < path.size(); ++i) {
    const char c = path[i];
    if (c == '.' || c == '[') {
      if (!cur.empty()) parts.push_back(cur);
      cur = c == '[' ? "[" : "";
    } else if (c == ']') {
      parts.push_back(cur + "]");
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) parts.push_back(cur);
  if (parts.empty()) return false;
  if (parent_only) parts.pop_back();
  YAML::Node n = YAML::Clone(root);
  for (const std::string& p : parts) {
    if (p.front() == '[') {
      if (!n.IsSequence()) return false;
      char* end = nullptr;
      const unsigned long i = std::strtoul(p.c_str() + 1, &end, 10);
      if (*end != ']' || i >= n.size()) return false;
      n = n[i];
    } else {
      if (!n.IsMap() || !n[p]) return false;
      n = n[p];
    }
  }
  return true;
}

/// Why a refusal message breaks the rule (one line, "<key path or source>: ..."), or "".
std::string bad_refusal(const std::string& message, const YAML::Node* root,
                        const std::string& source) {
  if (message.empty()) return "empty message";
  if (message.find('\n') != std::string::npos || message.find('\r') != std::string::npos)
    return "message not one line";
  const auto colon = message.find(": ");
  if (colon == std::string::npos) return "message has no '<key path>: '";
  const std::string head = message.substr(0, colon);
  if (head == source) return "";
  if (root == nullptr) return "message does not start with the source name";
  if (key_path_exists(*root, head, false) || key_path_exists(*root, head, true)) return "";
  return "message names '" + head + "', not a key path of the file";
}

// ---------------------------------------------------------------------------------------------
// Bases: every shipped scenario and built-in, resolved (every key written out, data inline).

struct Base {
  std::string name;
  YAML::Node tree;
};

const std::vector<Base>& bases() {
  static const std::vector<Base> all = [] {
    std::vector<Base> b;
    const fs::path dir = NTRAILER_SCENARIO_DIR;
    std::vector<fs::path> files;
    for (const fs::path& d : {dir, dir / "testbed"})
      for (const auto& e : fs::directory_iterator(d))
        if (e.path().extension() == ".yaml") files.push_back(e.path());
    std::sort(files.begin(), files.end());
    for (const fs::path& f : files)
      b.push_back({f.lexically_relative(dir).string(),
                   YAML::Load(scenario_to_yaml(load_scenario_file(f.string())))});
    for (const BuiltinScenario& s : builtin_scenarios())
      b.push_back({std::string("builtin ") + s.name,
                   YAML::Load(scenario_to_yaml(parse_scenario(s.yaml, s.name)))});
    return b;
  }();
  return all;
}

const Base& base_named(const std::string& name) {
  for (const Base& b : bases())
    if (b.name == name) return b;
  throw std::runtime_error("no base " + name);
}

// ---------------------------------------------------------------------------------------------
// Edits near the limits.

std::vector<std::string> boundary_values(const std::string& text) {
  std::vector<std::string> v = {"0",
                                "-0.0",
                                "1e-300",
                                "-1e-300",
                                "4.9e-324",
                                "1e300",
                                "-1e300",
                                "1.7976931348623157e308",
                                "1",
                                "-1",
                                "0.5",
                                "1e-9",
                                "2147483647",
                                "2147483648",
                                "-2147483649",
                                "9223372036854775807",
                                "18446744073709551616",
                                "1e19",
                                ".inf",
                                "-.inf",
                                ".nan"};
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);
  if (end != text.c_str() && *end == '\0' && std::isfinite(x)) {
    for (const double f : {-1.0, 1 + 1e-9, 1 - 1e-9, 1 + 1e-15, 1e3, 1e-3, 1e9, 1e-9, 1e150})
      v.push_back(fmt(x * f));
    v.push_back(fmt(std::nextafter(x, 1e308)));
    v.push_back(fmt(std::nextafter(x, -1e308)));
    v.push_back(fmt(x + 1));
    v.push_back(fmt(x - 1));
  } else {
    for (const char* s : {"", "true", "false", "set_point", "tracking", "path", "pbe", "none",
                          "lissajous", "ellipse", "line", "circle", "unicycle", "samples", "~"})
      v.push_back(s);
  }
  return v;
}

class CaseMaker {
 public:
  explicit CaseMaker(std::uint64_t seed) : rng_(seed) {}

  struct Case {
    std::string base;
    std::vector<std::string> edits;
    YAML::Node tree;
    std::string text;
    std::string describe() const {
      std::string d = "base " + base + ", edits:";
      for (const std::string& e : edits) d += " [" + e + "]";
      return d;
    }
  };

  /// A case from a random base with 1-3 edits; `short_base` first cuts the base's duration to
  /// kShortPeriods control periods (for the CLI, whose runs are always at full length).
  Case make(bool short_base) {
    const std::vector<Base>& b = bases();
    Case c;
    const Base& base = b[pick(b.size())];
    c.base = base.name;
    c.tree = YAML::Clone(base.tree);
    if (short_base) {
      const double tp = c.tree["simulation"]["control_period"].as<double>();
      c.tree["simulation"]["duration"] = fmt(kShortPeriods * tp);
    }
    const int n = 1 + int(pick(3));
    for (int i = 0; i < n; ++i) c.edits.push_back(edit(c.tree));
    YAML::Emitter out;
    out << c.tree;
    c.text = out.c_str();
    return c;
  }

  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }

 private:
  std::string edit(YAML::Node& tree) {
    switch (pick(10)) {
      case 0:
        return resize_list(tree);
      case 1:
        return set_trailer_count(tree);
      case 2:
        return graft(tree);
      case 3:
      case 4:
        return timing(tree);
      default:
        return set_scalar(tree);
    }
  }

  std::string set_scalar(YAML::Node& tree) {
    std::vector<Site> scalars, sequences;
    collect(tree, "", scalars, sequences);
    if (scalars.empty()) return "none";
    Site& s = scalars[pick(scalars.size())];
    const std::vector<std::string> values = boundary_values(s.node.Scalar());
    const std::string v = values[pick(values.size())];
    s.node = v;
    return s.path + " = " + (v.empty() ? "''" : v);
  }

  std::string resize_list(YAML::Node& tree) {
    std::vector<Site> scalars, sequences;
    collect(tree, "", scalars, sequences);
    if (sequences.empty()) return "none";
    Site& s = sequences[pick(sequences.size())];
    const std::size_t n = s.node.size();
    const std::size_t op = pick(3);
    if (op == 0 && n > 0) {
      YAML::Node shorter(YAML::NodeType::Sequence);
      for (std::size_t i = 0; i + 1 < n; ++i) shorter.push_back(YAML::Clone(s.node[i]));
      s.node = shorter;
      return s.path + ": drop the last element";
    }
    if (op == 1 && n > 0) {
      s.node.push_back(YAML::Clone(s.node[n - 1]));
      return s.path + ": repeat the last element";
    }
    s.node = YAML::Node(YAML::NodeType::Sequence);
    return s.path + " = []";
  }

  std::string set_trailer_count(YAML::Node& tree) {
    static const int counts[] = {0, 1, 2, 7, 50, 999, 1000, 1001};
    const int k = counts[pick(std::size(counts))];
    const bool matched = pick(4) != 0;  // resize the per-trailer lists with the trailers
    std::vector<Site> scalars, sequences;
    collect(tree, "", scalars, sequences);
    const std::size_t n = tree["vehicle"]["trailers"].size();
    for (Site& s : sequences) {
      const bool per_trailer =
          s.path == "vehicle.trailers" ||
          (matched && s.node.size() == n &&
           (s.path == "initial.beta" || s.path.find("model") != std::string::npos));
      if (!per_trailer || s.node.size() == 0) continue;
      YAML::Node resized(YAML::NodeType::Sequence);
      for (int i = 0; i < k; ++i) resized.push_back(YAML::Clone(s.node[std::size_t(i) % n]));
      s.node = resized;
    }
    return std::to_string(k) + " trailers" + (matched ? "" : " (other lists kept)");
  }

  std::string graft(YAML::Node& tree) {
    switch (pick(4)) {
      case 0: {  // the testbed: sensors, estimation, actuators, seed
        const Base& donor = base_named("testbed/e4-testbed.yaml");
        for (const char* key : {"sensors", "estimation", "actuators", "seed"})
          if (donor.tree[key]) tree[key] = YAML::Clone(donor.tree[key]);
        return "testbed sections from testbed/e4-testbed.yaml";
      }
      case 1: {  // joint limits on every trailer
        static const char* limits[] = {"0.6", "1e-300", "0", "3.1415926535897931", "3.15", "1e300"};
        const std::string l = limits[pick(std::size(limits))];
        for (YAML::Node t : tree["vehicle"]["trailers"]) t["joint_limit"] = l;
        return "every vehicle.trailers[i].joint_limit = " + l;
      }
      case 2: {  // the joint guard of e2a-joint-limits
        const Base& donor = base_named("e2a-joint-limits.yaml");
        tree["controller"]["joint_guard"] = YAML::Clone(donor.tree["controller"]["joint_guard"]);
        for (std::size_t i = 0; i < tree["vehicle"]["trailers"].size(); ++i)
          tree["vehicle"]["trailers"][i]["joint_limit"] = "0.6";
        return "joint limits and guard from e2a-joint-limits.yaml";
      }
      default: {  // the path task of bay-parking
        const Base& donor = base_named("bay-parking.yaml");
        tree["controller"]["task"] = "path";
        tree["reference"] = YAML::Clone(donor.tree["reference"]);
        return "controller.task and reference from bay-parking.yaml";
      }
    }
  }

  std::string timing(YAML::Node& tree) {
    YAML::Node sim = tree["simulation"];
    const double tp = sim["control_period"].as<double>();
    const double d = sim["duration"].as<double>();
    switch (pick(4)) {
      case 0: {  // duration not a multiple of the period
        static const double fracs[] = {1e-7, 1e-5, 0.4999999, 0.5, 0.5000001, 0.9999};
        const double f = fracs[pick(std::size(fracs))];
        const double k = std::floor(d / tp);
        sim["duration"] = fmt((k + f) * tp);
        return "simulation.duration = (" + fmt(k) + " + " + fmt(f) + ") control periods";
      }
      case 1: {  // period near 0, the duration kept a multiple or not
        static const double periods[] = {1e-300, 1e-12, 1e-9, 1e-6, 4.9e-324};
        const double p = periods[pick(std::size(periods))];
        sim["control_period"] = fmt(p);
        if (pick(2) == 0) sim["duration"] = fmt(p * double(1 + pick(10)));
        return "simulation.control_period = " + fmt(p) + ", duration " + sim["duration"].Scalar();
      }
      case 2: {  // duration against the period
        static const double ratios[] = {1e-300, 0.4, 0.5, 0.6, 1, 1.5, 1e15, 1e300, 9.3e18};
        const double r = ratios[pick(std::size(ratios))];
        sim["duration"] = fmt(r * tp);
        return "simulation.duration = " + fmt(r) + " control periods";
      }
      default: {
        static const char* substeps[] = {"0",          "1",   "1000000", "2147483647",
                                         "2147483648", "1e9", "-1",      "1.5"};
        const std::string s = substeps[pick(std::size(substeps))];
        sim["substeps"] = s;
        return "simulation.substeps = " + s;
      }
    }
  }

  std::mt19937_64 rng_;
};

// ---------------------------------------------------------------------------------------------
// The property, in the library.

double run_cost(const Scenario& sc) {
  return (double(sc.simulation.periods()) + 1) * double(sc.simulation.substeps) *
         double(sc.trailer_count() + 3);
}

/// What breaks the property for an accepted scenario, or "".
std::string check_accepted(const Scenario& sc, bool& ran_full) {
  const long k = sc.simulation.periods();
  const double steps = double(k) * double(sc.simulation.substeps);
  if (k < 1 || !(steps <= kMaxIntegrationSteps))
    return "accepted with simulation.periods() = " + std::to_string(k) + " (" + fmt(steps) +
           " RK4 steps)";
  Scenario run = sc;
  ran_full = run_cost(sc) <= kFullRunBudget;
  if (!ran_full) run.simulation.duration = double(kShortPeriods) * run.simulation.control_period;
  try {
    const RunResult r = run_scenario(run);
    const std::string bad = test::first_non_finite(r);
    if (!bad.empty()) return std::string(ran_full ? "full" : "shortened") + " run wrote " + bad;
    if (r.trajectory.rows() != std::size_t(run.simulation.periods()) + 1)
      return "run logged " + std::to_string(r.trajectory.rows()) + " rows for " +
             std::to_string(run.simulation.periods()) + " periods";
  } catch (const std::exception& e) {
    return std::string(ran_full ? "full" : "shortened") + " run threw: " + e.what();
  }
  return "";
}

struct Tally {
  std::vector<std::string> failures;
  int accepted{0}, refused{0}, full{0};
  void fail(std::uint64_t seed, int i, const std::string& what, const std::string& why) {
    failures.push_back("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + what +
                       "\n    -> " + why);
  }
  void report(const char* what) const {
    std::printf("%s: %d accepted (%d run at full length), %d refused, %zu failures\n", what,
                accepted, full, refused, failures.size());
    for (const std::string& f : failures) ADD_FAILURE() << f;
  }
};

TEST(ValidateSimulate, AcceptedScenariosRunFiniteAndRefusalsNameAKey) {
  const std::uint64_t seed = property_seed();
  std::printf("NTRAILER_PROPERTY_SEED=%llu\n", static_cast<unsigned long long>(seed));
  CaseMaker maker(seed);
  Tally tally;
  constexpr int kCases = 1500;
  for (int i = 0; i < kCases; ++i) {
    const CaseMaker::Case c = maker.make(false);
    Scenario sc;
    try {
      sc = parse_scenario(c.text, kSource);
    } catch (const ScenarioError& e) {
      ++tally.refused;
      const std::string bad = bad_refusal(e.what(), &c.tree, kSource);
      if (!bad.empty()) tally.fail(seed, i, c.describe(), bad + ": " + e.what());
      continue;
    } catch (const std::exception& e) {
      tally.fail(seed, i, c.describe(),
                 std::string("parse_scenario threw a non-ScenarioError: ") + e.what());
      continue;
    }
    ++tally.accepted;
    bool full = false;
    const std::string bad = check_accepted(sc, full);
    tally.full += full ? 1 : 0;
    if (!bad.empty()) tally.fail(seed, i, c.describe(), bad);
  }
  tally.report("scenarios");
}

// Through the CLI: the same cases, cut to a few periods in the file itself.
TEST(ValidateSimulate, CliSimulateAgreesWithValidate) {
  const std::uint64_t seed = property_seed() + 1000;
  std::printf("NTRAILER_PROPERTY_SEED=%llu (+1000 for the CLI)\n",
              static_cast<unsigned long long>(property_seed()));
  CaseMaker maker(seed);
  Tally tally;
  test::ScratchDir scratch("validate-simulate");
  constexpr int kCases = 40;
  for (int i = 0; i < kCases; ++i) {
    const CaseMaker::Case c = maker.make(true);
    const fs::path file = scratch / ("case-" + std::to_string(i) + ".yaml");
    test::write_text(file, c.text);
    // Long accepted runs are the library test's business; the CLI would write them whole.
    try {
      const Scenario sc = parse_scenario(c.text, kSource);
      if (sc.simulation.periods() >= 1 && run_cost(sc) > 50 * kFullRunBudget) continue;
    } catch (const std::exception&) {
    }
    const test::CliResult v = test::run_cli(scratch, {"validate", file.string()});
    const test::CliResult s = test::run_cli(
        scratch,
        {"simulate", file.string(), "-o", (scratch / ("run-" + std::to_string(i))).string(), "-q"});
    const auto first = [](const test::CliResult& r) {
      const auto lines = r.err_lines();
      return lines.empty() ? std::string() : lines.front();
    };
    if (v.exit_code == 0) {
      ++tally.accepted;
      if (s.exit_code != 0)
        tally.fail(
            seed, i, c.describe(),
            "validate exit 0, simulate exit " + std::to_string(s.exit_code) + ": " + first(s));
    } else if (v.exit_code == 2) {
      ++tally.refused;
      if (s.exit_code != 2 || first(s) != first(v))
        tally.fail(seed, i, c.describe(),
                   "validate exit 2 '" + first(v) + "', simulate exit " +
                       std::to_string(s.exit_code) + " '" + first(s) + "'");
      if (v.err_lines().size() != 1)
        tally.fail(seed, i, c.describe(), "validate's refusal is not one line: " + v.err);
    } else {
      tally.fail(seed, i, c.describe(),
                 "validate exit " + std::to_string(v.exit_code) + ": " + first(v));
    }
    std::error_code ec;
    fs::remove_all(scratch / ("run-" + std::to_string(i)), ec);
  }
  tally.report("CLI");
}

// ---------------------------------------------------------------------------------------------
// Sweep files near their limits.

class SweepMaker {
 public:
  explicit SweepMaker(std::uint64_t seed) : rng_(seed) {}

  std::string make(std::string& describe) {
    std::ostringstream y;
    y << "name: prop\n";
    static const char* sweep_bases[] = {"e2a",
                                        "e1a",
                                        "e4",
                                        "../testbed/e2a-testbed.yaml",
                                        "../bay-parking.yaml",
                                        "../e2a-joint-limits.yaml"};
    y << "base: " << one_of(sweep_bases) << "\n";
    static const char* draws[] = {"0",          "1",     "2",   "3",
                                  "-1",         "1e300", "1e6", "1000001",
                                  "2147483648", "1.5",   "x",   "9223372036854775807"};
    if (pick(4) != 0) y << "draws: " << one_of(draws) << "\n";
    static const char* seeds[] = {
        "0", "-1", "18446744073709551615", "18446744073709551616", "1e300", "1.5", "7"};
    if (pick(2) == 0) y << "seed: " << one_of(seeds) << "\n";
    static const char* paths[] = {"controller.k_a",
                                  "vehicle.trailers[*].hitch_offset",
                                  "vehicle.trailers[2].length",
                                  "vehicle.trailers[3].length",
                                  "vehicle.trailers[99999999999999999999].length",
                                  "vehicle.trailers[-1].length",
                                  "initial.beta[2]",
                                  "initial.beta[3]",
                                  "initial.beta[*]",
                                  "initial.x",
                                  "no.such.key",
                                  "simulation.control_period",
                                  "simulation.substeps",
                                  "seed",
                                  "sensors.vision.position_noise",
                                  "summary.folding_angle",
                                  "vehicle.trailers"};
    static const char* values[] = {"0",    "1e-300", "1e300", "-1",     "0.5", "1e-9",
                                   ".nan", "2",      "0.048", "-0.032", "[]",  "2147483648"};
    const int axes = int(pick(4));
    if (axes > 0) {
      y << "grid:\n";
      for (int a = 0; a < axes; ++a) {
        y << "  - paths: [\"" << one_of(paths) << "\"]\n    values: [";
        const std::size_t nv = pick(5) == 0 ? 1000 + pick(2) : pick(4);
        for (std::size_t v = 0; v < nv; ++v) y << (v ? ", " : "") << one_of(values);
        y << "]\n";
      }
    }
    static const char* kinds[] = {"uniform", "normal", "integer"};
    static const char* bounds[] = {"0",      "1",          "-1",         "1e300",  "-1e300",
                                   "0.5",    "0.7",        "2",          "1e-300", ".inf",
                                   "9.3e18", "2147483648", "-2147483649"};
    const int randoms = int(pick(3));
    if (randoms > 0) {
      y << "random:\n";
      for (int r = 0; r < randoms; ++r)
        y << "  - {path: \"" << one_of(paths) << "\", " << one_of(kinds) << ": [" << one_of(bounds)
          << ", " << one_of(bounds) << "]}\n";
    }
    describe = y.str();
    return describe;
  }

 private:
  template <std::size_t N>
  const char* one_of(const char* const (&list)[N]) {
    return list[pick(N)];
  }
  std::size_t pick(std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_);
  }
  std::mt19937_64 rng_;
};

std::string bad_sweep_row(const SweepRow& r) {
  if (!r.error.empty()) {
    if (r.error.find('\n') != std::string::npos) return "row error not one line: " + r.error;
    return "";
  }
  for (const double v :
       {r.final_error_norm, r.final_e_theta, r.final_e_x, r.final_e_y, r.max_abs_beta,
        r.saturation_fraction, r.max_abs_omega_0, r.omega_0_variation})
    if (!std::isfinite(v)) return "row metric = " + fmt(v);
  for (const auto& o : {r.convergence_time, r.rms_position_error, r.rms_estimation_position_error,
                        r.rms_estimation_orientation_error, r.rms_omega_0_feedback_error,
                        r.rms_omega_0c_feedback_error})
    if (o && !std::isfinite(*o)) return "row metric = " + fmt(*o);
  return "";
}

TEST(ValidateSimulate, AcceptedSweepsRunAndRefusalsNameAKey) {
  const std::uint64_t seed = property_seed() + 2000;
  std::printf("NTRAILER_PROPERTY_SEED=%llu (+2000 for sweeps)\n",
              static_cast<unsigned long long>(property_seed()));
  SweepMaker maker(seed);
  Tally tally;
  const std::string dir = (fs::path(NTRAILER_SCENARIO_DIR) / "sweeps").string();
  constexpr int kCases = 150;
  for (int i = 0; i < kCases; ++i) {
    std::string text;
    maker.make(text);
    std::string describe = text;
    std::replace(describe.begin(), describe.end(), '\n', ' ');
    describe = describe.size() > 600 ? describe.substr(0, 600) + "..." : describe;
    SweepPlan plan;
    try {
      plan = parse_sweep(text, kSource, dir);
    } catch (const Error& e) {
      ++tally.refused;
      const YAML::Node root = YAML::Load(text);
      std::string bad = bad_refusal(e.what(), &root, kSource);
      // A refusal about the base scenario names the base's key, after the sweep's "base".
      if (!bad.empty() && std::string(e.what()).rfind("base", 0) == 0) bad.clear();
      if (!bad.empty()) tally.fail(seed, i, describe, bad + ": " + e.what());
      continue;
    } catch (const std::exception& e) {
      tally.fail(seed, i, describe, std::string("parse_sweep threw a non-Error: ") + e.what());
      continue;
    }
    ++tally.accepted;
    const long total = plan.total_runs();
    if (total < 1 || plan.grid_points() < 1 || plan.draws_per_point < 1) {
      tally.fail(seed, i, describe,
                 "accepted with total_runs() = " + std::to_string(total) +
                     ", grid_points() = " + std::to_string(plan.grid_points()));
      continue;
    }
    for (const long run : {0L, total / 2, total - 1}) {
      try {
        // A drawn run too long for this test is left to the scenario property.
        try {
          const Scenario sc = sweep_scenario(plan, run);
          if (run_cost(sc) > 20 * kFullRunBudget) continue;
        } catch (const ScenarioError&) {
        }
        const SweepRow row = run_sweep_run(plan, run);
        const std::string bad = bad_sweep_row(row);
        if (!bad.empty()) tally.fail(seed, i, describe, "run " + std::to_string(run) + ": " + bad);
      } catch (const std::exception& e) {
        tally.fail(seed, i, describe, "run " + std::to_string(run) + " threw: " + e.what());
      }
    }
  }
  tally.report("sweeps");
}

}  // namespace
}  // namespace ntrailer
