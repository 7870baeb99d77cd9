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

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace ntrailer {
namespace {

namespace fs = std::filesystem;

constexpr const char* kSource = "case";
#ifdef NTRAILER_PROPERTY_SANITIZED
constexpr int kCaseDivisor = 6;  // the sanitizer build runs a sixth of the cases, shorter
#else
constexpr int kCaseDivisor = 1;
#endif
/// RK4 steps x (N + 3) up to which a run goes at its full requested length; longer ones are cut
/// to kShortPeriods control periods.
constexpr double kFullRunBudget = 4e5 / kCaseDivisor;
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

/// Whether a key path resolves in the tree; `parent_only` resolves all but the last key (a
/// required key that is missing).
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

/// What one case gave: whether the loader accepted it, whether it ran at full length, and what
/// broke the property.
struct Outcome {
  bool accepted{false}, full{false};
  std::vector<std::string> failures;
};

/// Runs one case in a child process, so that a crash (SIGFPE, SIGSEGV, an abort) or a hang is
/// reported as that case's failure and the remaining cases still run (the sweep cases: sweeps
/// have crashed; scenario cases run in this process under a CrashNote).
template <typename Fn>
Outcome isolated(Fn&& fn) {
  constexpr unsigned kCaseSeconds = 60;
  int fds[2];
  if (pipe(fds) != 0) return {false, false, {"pipe failed"}};
  std::fflush(nullptr);
  const pid_t pid = fork();
  if (pid == 0) {
    close(fds[0]);
    alarm(kCaseSeconds);
    const Outcome o = fn();
    std::string bytes{o.accepted ? 'A' : 'R', o.full ? 'F' : 'S'};
    for (const std::string& f : o.failures) bytes += f + '\0';
    for (std::size_t done = 0; done < bytes.size();) {
      const ssize_t n = write(fds[1], bytes.data() + done, bytes.size() - done);
      if (n <= 0) break;
      done += std::size_t(n);
    }
    _exit(0);
  }
  close(fds[1]);
  std::string bytes;
  char buf[4096];
  for (ssize_t n; (n = read(fds[0], buf, sizeof buf)) > 0;) bytes.append(buf, std::size_t(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  Outcome o;
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    o.failures.push_back("crashed: signal " + std::to_string(sig) + " (" + strsignal(sig) + ")" +
                         (sig == SIGALRM ? ", over " + std::to_string(kCaseSeconds) + " s" : ""));
    return o;
  }
  if (bytes.size() < 2) {
    o.failures.push_back("the case's process exited with status " +
                         std::to_string(WEXITSTATUS(status)) +
                         " before it finished (a sanitizer report is on stderr)");
    return o;
  }
  o.accepted = bytes[0] == 'A';
  o.full = bytes[1] == 'F';
  for (std::size_t at = 2; at < bytes.size();) {
    const std::size_t end = bytes.find('\0', at);
    o.failures.push_back(bytes.substr(at, end - at));
    at = end + 1;
  }
  return o;
}

/// While alive, a crash of this process (outside isolated()) prints the case first.
class CrashNote {
 public:
  CrashNote(std::uint64_t seed, int i, const std::string& what) {
    text_ = "\ncrashed in seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " +
            what + "\n";
    current_ = &text_;
    for (const int sig : {SIGSEGV, SIGFPE, SIGABRT, SIGBUS}) std::signal(sig, &CrashNote::on_crash);
  }
  ~CrashNote() { current_ = nullptr; }
  CrashNote(const CrashNote&) = delete;
  CrashNote& operator=(const CrashNote&) = delete;

 private:
  static void on_crash(int sig) {
    if (current_ != nullptr) {
      const ssize_t ignored = write(2, current_->data(), current_->size());
      (void)ignored;
    }
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
  static inline const std::string* current_ = nullptr;
  std::string text_;
};

struct Tally {
  std::vector<std::string> failures;
  int accepted{0}, refused{0}, full{0};
  void fail(std::uint64_t seed, int i, const std::string& what, const std::string& why) {
    failures.push_back("seed " + std::to_string(seed) + " case " + std::to_string(i) + ": " + what +
                       "\n    -> " + why);
  }
  void add(std::uint64_t seed, int i, const std::string& what, const Outcome& o) {
    (o.accepted ? accepted : refused) += 1;
    full += o.full ? 1 : 0;
    for (const std::string& f : o.failures) fail(seed, i, what, f);
  }
  void report(const char* what) const {
    std::printf("%s: %d accepted, %d refused, %zu failures\n", what, accepted, refused,
                failures.size());
    if (full > 0) std::printf("%s: %d accepted cases run at their full length\n", what, full);
    for (const std::string& f : failures) ADD_FAILURE() << f;
  }
};

TEST(ValidateSimulate, AcceptedScenariosRunFiniteAndRefusalsNameAKey) {
  const std::uint64_t seed = property_seed();
  std::printf("NTRAILER_PROPERTY_SEED=%llu\n", static_cast<unsigned long long>(seed));
  CaseMaker maker(seed);
  Tally tally;
  constexpr int kCases = 1200 / kCaseDivisor;
  for (int i = 0; i < kCases; ++i) {
    const CaseMaker::Case c = maker.make(false);
    const CrashNote note(seed, i, c.describe());
    Outcome o;
    Scenario sc;
    try {
      sc = parse_scenario(c.text, kSource);
      o.accepted = true;
    } catch (const ScenarioError& e) {
      const std::string bad = bad_refusal(e.what(), &c.tree, kSource);
      if (!bad.empty()) o.failures.push_back(bad + ": " + e.what());
    } catch (const std::exception& e) {
      o.failures.push_back(std::string("parse_scenario threw a non-ScenarioError: ") + e.what());
    }
    // In this process (a fork per case costs more than the runs): a crash prints the case.
    if (o.accepted) {
      const std::string bad = check_accepted(sc, o.full);
      if (!bad.empty()) o.failures.push_back(bad);
    }
    tally.add(seed, i, c.describe(), o);
  }
  tally.report("scenarios");
}

/// "row R column C = text" for the first cell of a trajectory.csv that is not a finite number
/// (the status and mode columns aside), else "".
std::string non_finite_cell(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  for (int row = 0; std::getline(in, line); ++row) {
    if (row == 0) continue;
    std::istringstream cells(line);
    std::string cell;
    for (int col = 0; std::getline(cells, cell, ','); ++col) {
      const bool word = !cell.empty() && std::isalpha(static_cast<unsigned char>(cell[0])) &&
                        cell.find_first_of("0123456789") == std::string::npos;
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      const bool number = !cell.empty() && *end == '\0';
      if ((number && !std::isfinite(v)) || (!number && !word) || cell == "nan" || cell == "inf")
        return "row " + std::to_string(row) + " column " + std::to_string(col) + " = " + cell;
    }
  }
  return "";
}

// Through the CLI: the same cases, cut to a few periods in the file itself.
TEST(ValidateSimulate, CliSimulateAgreesWithValidate) {
  const std::uint64_t seed = property_seed() + 1000;
  std::printf("NTRAILER_PROPERTY_SEED=%llu (+1000 for the CLI)\n",
              static_cast<unsigned long long>(property_seed()));
  CaseMaker maker(seed);
  Tally tally;
  test::ScratchDir scratch("validate-simulate");
  constexpr int kCases = 60 / kCaseDivisor;
  // First the accepted inputs at the limits of the fuzz corpus and a 999-trailer path, then the
  // random ones.
  std::vector<CaseMaker::Case> fixed;
  const fs::path corpus = fs::path(NTRAILER_SCENARIO_DIR).parent_path() / "fuzz/corpus/validate";
  for (const auto& e : fs::directory_iterator(corpus))
    if (e.path().filename().string().rfind("limit-", 0) == 0) {
      CaseMaker::Case c;
      c.base = "fuzz/corpus/validate/" + e.path().filename().string();
      c.text = test::read_text(e.path());
      c.tree = YAML::Load(c.text);
      fixed.push_back(c);
    }
  std::sort(fixed.begin(), fixed.end(),
            [](const CaseMaker::Case& a, const CaseMaker::Case& b) { return a.base < b.base; });
  {
    CaseMaker::Case c;
    c.base = "bay-parking.yaml";
    c.edits = {"999 trailers", "simulation.duration = 5 control periods"};
    c.tree = YAML::Clone(base_named(c.base).tree);
    YAML::Node trailers(YAML::NodeType::Sequence), beta(YAML::NodeType::Sequence);
    for (int k = 0; k < 999; ++k) {
      trailers.push_back(YAML::Clone(c.tree["vehicle"]["trailers"][0]));
      beta.push_back(0.0);
    }
    c.tree["vehicle"]["trailers"] = trailers;
    c.tree["initial"]["beta"] = beta;
    c.tree["simulation"]["duration"] = 0.05;
    YAML::Emitter out;
    out << c.tree;
    c.text = out.c_str();
    fixed.push_back(c);
  }
  for (int i = 0; i < int(fixed.size()) + kCases; ++i) {
    const CaseMaker::Case c = i < int(fixed.size()) ? fixed[std::size_t(i)] : maker.make(true);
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
    // The first line that is not a warning (warnings come before a refusal).
    const auto errors = [](const test::CliResult& r) {
      std::vector<std::string> lines;
      for (const std::string& l : r.err_lines())
        if (l.rfind("warning: ", 0) != 0) lines.push_back(l);
      return lines;
    };
    const auto first = [&errors](const test::CliResult& r) {
      const auto lines = errors(r);
      return lines.empty() ? std::string() : lines.front();
    };
    if (v.exit_code == 0) {
      ++tally.accepted;
      if (s.exit_code != 0)
        tally.fail(
            seed, i, c.describe(),
            "validate exit 0, simulate exit " + std::to_string(s.exit_code) + ": " + first(s));
      else if (const std::string bad = non_finite_cell(
                   test::read_text(scratch / ("run-" + std::to_string(i)) / "trajectory.csv"));
               !bad.empty())
        tally.fail(seed, i, c.describe(), "simulate wrote " + bad + " in trajectory.csv");
    } else if (v.exit_code == 2) {
      ++tally.refused;
      if (s.exit_code != 2 || first(s) != first(v))
        tally.fail(seed, i, c.describe(),
                   "validate exit 2 '" + first(v) + "', simulate exit " +
                       std::to_string(s.exit_code) + " '" + first(s) + "'");
      if (errors(v).size() != 1)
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

  /// A sweep file: each field either ordinary (so that most files load and the runs are
  /// reached) or at a limit, chosen at random.
  std::string make() {
    std::ostringstream y;
    y << "name: prop\n";
    static const char* const sweep_bases[] = {"e2a",
                                              "e1a",
                                              "e4",
                                              "../testbed/e2a-testbed.yaml",
                                              "../bay-parking.yaml",
                                              "../e2a-joint-limits.yaml"};
    y << "base: " << one_of(sweep_bases) << "\n";
    static const char* const draws_ok[] = {"1", "2", "3"};
    static const char* const draws_limit[] = {"0",
                                              "-1",
                                              "1e300",
                                              "1e6",
                                              "1000000",
                                              "1000001",
                                              "2147483648",
                                              "1.5",
                                              "x",
                                              "9223372036854775807",
                                              "9223372036854775808",
                                              "[]",
                                              "~"};
    if (pick(4) != 0) y << "draws: " << either(draws_ok, draws_limit) << "\n";
    static const char* const seeds_ok[] = {"7", "0"};
    static const char* const seeds_limit[] = {
        "-1", "18446744073709551615", "18446744073709551616", "1e300", "1.5", ".nan"};
    if (pick(2) == 0) y << "seed: " << either(seeds_ok, seeds_limit) << "\n";
    static const char* const paths_ok[] = {"controller.k_a",
                                           "vehicle.trailers[*].hitch_offset",
                                           "vehicle.trailers[2].length",
                                           "initial.beta[2]",
                                           "initial.beta[*]",
                                           "initial.x",
                                           "summary.folding_angle"};
    static const char* const paths_limit[] = {"vehicle.trailers[3].length",
                                              "vehicle.trailers[99999999999999999999].length",
                                              "vehicle.trailers[18446744073709551615].length",
                                              "vehicle.trailers[-1].length",
                                              "vehicle.trailers[].length",
                                              "initial.beta[3]",
                                              "no.such.key",
                                              "",
                                              "simulation.control_period",
                                              "simulation.duration",
                                              "simulation.substeps",
                                              "seed",
                                              "sensors.vision.position_noise",
                                              "vehicle.trailers",
                                              "controller.task"};
    static const char* const values_ok[] = {"0.5", "1", "2", "0.048", "-0.032", "0.1", "-0.1"};
    static const char* const values_limit[] = {
        "0", "1e-300", "1e300", "-1", "1e-9", ".nan", ".inf", "[]", "{}", "2147483648", "x", "~"};
    const int axes = int(pick(4));
    if (axes > 0) {
      y << "grid:\n";
      for (int a = 0; a < axes; ++a) {
        y << "  - paths: [\"" << either(paths_ok, paths_limit) << "\"]\n    values: [";
        const std::size_t nv = pick(6) == 0 ? (pick(2) == 0 ? 0 : 1000 + pick(2)) : 1 + pick(3);
        for (std::size_t v = 0; v < nv; ++v)
          y << (v ? ", " : "") << either(values_ok, values_limit);
        y << "]\n";
      }
    }
    static const char* const kinds[] = {"uniform", "normal", "integer"};
    static const char* const bounds_ok[] = {"0", "0.1", "0.2", "1", "2", "-0.1"};
    static const char* const bounds_limit[] = {"-1",   "1e300",  "-1e300",     "1e-300",
                                               ".inf", "9.3e18", "2147483648", "-2147483649",
                                               ".nan", "0.5",    "0.7"};
    const int randoms = int(pick(3));
    if (randoms > 0) {
      y << "random:\n";
      for (int r = 0; r < randoms; ++r)
        y << "  - {path: \"" << either(paths_ok, paths_limit) << "\", " << one_of(kinds) << ": ["
          << either(bounds_ok, bounds_limit) << ", " << either(bounds_ok, bounds_limit) << "]}\n";
    }
    return y.str();
  }

 private:
  template <std::size_t N>
  const char* one_of(const char* const (&list)[N]) {
    return list[pick(N)];
  }
  template <std::size_t N, std::size_t M>
  const char* either(const char* const (&ok)[N], const char* const (&limit)[M]) {
    return pick(10) < 8 ? one_of(ok) : one_of(limit);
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
  const std::pair<const char*, double> metrics[] = {{"final_error_norm", r.final_error_norm},
                                                    {"final_e_theta", r.final_e_theta},
                                                    {"final_e_x", r.final_e_x},
                                                    {"final_e_y", r.final_e_y},
                                                    {"max_abs_beta", r.max_abs_beta},
                                                    {"saturation_fraction", r.saturation_fraction},
                                                    {"max_abs_omega_0", r.max_abs_omega_0},
                                                    {"omega_0_variation", r.omega_0_variation}};
  for (const auto& [name, v] : metrics)
    if (!std::isfinite(v)) return std::string("row ") + name + " = " + fmt(v);
  const std::pair<const char*, std::optional<double>> optional_metrics[] = {
      {"convergence_time", r.convergence_time},
      {"rms_position_error", r.rms_position_error},
      {"rms_estimation_position_error", r.rms_estimation_position_error},
      {"rms_estimation_orientation_error", r.rms_estimation_orientation_error},
      {"rms_omega_0_feedback_error", r.rms_omega_0_feedback_error},
      {"rms_omega_0c_feedback_error", r.rms_omega_0c_feedback_error}};
  for (const auto& [name, v] : optional_metrics)
    if (v && !std::isfinite(*v)) return std::string("row ") + name + " = " + fmt(*v);
  return "";
}

TEST(ValidateSimulate, AcceptedSweepsRunAndRefusalsNameAKey) {
  const std::uint64_t seed = property_seed() + 2000;
  std::printf("NTRAILER_PROPERTY_SEED=%llu (+2000 for sweeps)\n",
              static_cast<unsigned long long>(property_seed()));
  SweepMaker maker(seed);
  Tally tally;
  const std::string dir = (fs::path(NTRAILER_SCENARIO_DIR) / "sweeps").string();
  constexpr int kCases = 200 / kCaseDivisor;
  // Issue 13's sweep inputs first, then the random ones.
  const std::vector<std::string> fixed = {
      "base: e2a\nrandom:\n  - {path: initial.x, integer: [0, 1e300]}\n",
      "base: e2a\nrandom:\n  - {path: initial.x, integer: [2, 1e300]}\n",
      "base: e2a\nrandom:\n  - {path: initial.x, integer: [-1e300, 1e300]}\n",
      "base: e2a\nrandom:\n  - {path: simulation.substeps, integer: [1, 9.3e18]}\n",
      "base: e2a\ndraws: 1000000\n",
      "base: e2a\ndraws: 1000001\n",
      "base: e2a\ngrid:\n  - paths: [\"vehicle.trailers[99999999999999999999].length\"]\n"
      "    values: [0.3]\n",
      "base: e2a\ngrid:\n  - paths: [\"initial.beta[18446744073709551615]\"]\n    values: [0.1]\n",
      "base: e2a\ngrid:\n  - paths: [\"initial.beta[3]\"]\n    values: [0.1]\n"};
  for (int i = 0; i < int(fixed.size()) + kCases; ++i) {
    const std::string text = i < int(fixed.size()) ? fixed[std::size_t(i)] : maker.make();
    std::string describe = text;
    std::replace(describe.begin(), describe.end(), '\n', ' ');
    // parse_sweep is isolated too: it has crashed on integer draw bounds.
    tally.add(
        seed, i, describe, isolated([&text, &dir] {
          Outcome runs;
          SweepPlan plan;
          try {
            plan = parse_sweep(text, kSource, dir);
            runs.accepted = true;
          } catch (const Error& e) {
            YAML::Node root;
            try {
              root = YAML::Load(text);
            } catch (const YAML::Exception&) {
            }
            std::string bad = bad_refusal(e.what(), root ? &root : nullptr, kSource);
            // A refusal of the base scenario names the base's key after the sweep's "base".
            if (!bad.empty() && std::string(e.what()).rfind("base", 0) == 0) bad.clear();
            if (!bad.empty()) runs.failures.push_back(bad + ": " + e.what());
            return runs;
          } catch (const std::exception& e) {
            runs.failures.push_back(std::string("parse_sweep threw a non-Error: ") + e.what());
            return runs;
          }
          const long total = plan.total_runs();
          if (total < 1 || plan.grid_points() < 1 || plan.draws_per_point < 1) {
            runs.failures.push_back("accepted with total_runs() = " + std::to_string(total) +
                                    ", grid_points() = " + std::to_string(plan.grid_points()));
            return runs;
          }
          for (const long run : {0L, total / 2, total - 1}) {
            const std::string at =
                "run " + std::to_string(run) + " of " + std::to_string(total) + ": ";
            try {
              // A drawn run too long for this test is left to the scenario property.
              try {
                const Scenario sc = sweep_scenario(plan, run);
                if (run_cost(sc) > 20 * kFullRunBudget / kCaseDivisor) continue;
              } catch (const ScenarioError&) {
              }
              const std::string bad = bad_sweep_row(run_sweep_run(plan, run));
              if (!bad.empty()) runs.failures.push_back(at + bad);
            } catch (const std::exception& e) {
              runs.failures.push_back(at + "threw: " + e.what());
            }
          }
          return runs;
        }));
  }
  tally.report("sweeps");
}

// ---------------------------------------------------------------------------------------------
// Sweeps with shards, merge and resume, against random tampering of the files they write and
// read. Seeded random plans (a grid over a gain, random initial positions, 1-3 draws, 1-3
// shards; half of them track samples read from a CSV file) are run whole, in shards and from a
// checkpoint. One file is then tampered with (a byte replaced, a line dropped, doubled or
// swapped, a cell set to a non-number, the file cut, emptied, replaced by a FIFO or a link to
// /dev/zero, the JSON reindented, the data file edited). The property: merge and --resume either
// refuse with a message naming the tampered file (or its directory), or give the bytes of the
// untampered sweep. A checkpoint has no hash of its rows, so its tampering replaces bytes by
// characters that cannot turn one valid number into another (a digit changed to another digit
// is a valid checkpoint of other numbers, by design undetectable there); a shard's runs.csv
// carries its hash in shard.json, so any byte may change there.

std::string slurp(const fs::path& p) {
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) return "";
  std::string s;
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) s.append(buf, n);
  std::fclose(f);
  return s;
}

void spit(const fs::path& p, const std::string& s) {
  std::FILE* f = std::fopen(p.c_str(), "wb");
  ASSERT_NE(f, nullptr) << p;
  std::fwrite(s.data(), 1, s.size(), f);
  std::fclose(f);
}

// aggregate.json names the release that wrote it; the rest must match.
std::string without_version(std::string json) {
  const auto at = json.find("\"ntrailer_version\"");
  if (at != std::string::npos) json.erase(at, json.find('\n', at) - at);
  return json;
}

struct Tampering {
  std::string what;  ///< for the failure message
  bool done{false};  ///< false: the file was left as it was (nothing to tamper with)
};

// Tampers with `file`; `any_byte`: a replaced byte may be any character (else one that cannot
// make another valid number).
Tampering tamper(const fs::path& file, std::mt19937_64& rng, bool any_byte) {
  const auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  std::error_code ec;
  std::string text = slurp(file);
  std::vector<std::string> lines;
  {
    std::stringstream ss(text);
    for (std::string l; std::getline(ss, l);) lines.push_back(l + "\n");
  }
  const auto join = [&lines] {
    std::string t;
    for (const std::string& l : lines) t += l;
    return t;
  };
  const std::size_t op = pick(11);
  Tampering t;
  t.done = true;
  if (op == 0 && !text.empty()) {
    static const char safe[] = {'x', ',', '"', '\n', ' ', 'n', '\0', '}', ':'};
    const std::size_t at = pick(text.size());
    const char c = any_byte ? char(32 + pick(95)) : safe[pick(sizeof safe)];
    t.what = "byte " + std::to_string(at) + " set to " + std::to_string(int(c));
    text[at] = c;
    spit(file, text);
  } else if (op == 1 && lines.size() > 1) {
    const std::size_t at = pick(lines.size());
    t.what = "line " + std::to_string(at + 1) + " dropped";
    lines.erase(lines.begin() + long(at));
    spit(file, join());
  } else if (op == 2 && !lines.empty()) {
    const std::size_t at = pick(lines.size());
    t.what = "line " + std::to_string(at + 1) + " doubled";
    lines.insert(lines.begin() + long(at), lines[at]);
    spit(file, join());
  } else if (op == 3 && lines.size() > 2) {
    const std::size_t a = 1 + pick(lines.size() - 1), b = 1 + pick(lines.size() - 1);
    t.what = "lines " + std::to_string(a + 1) + " and " + std::to_string(b + 1) + " swapped";
    std::swap(lines[a], lines[b]);
    spit(file, join());
  } else if (op == 4 && lines.size() > 1) {
    static const char* const cells[] = {"nan",   "inf", "1.01garbage", "",   "-1",  "99999",
                                        "1e999", " 1",  "0x10",        "+1", "007", "\"\""};
    const std::size_t at = 1 + pick(lines.size() - 1);
    std::vector<std::size_t> commas;
    for (std::size_t k = 0; k < lines[at].size(); ++k)
      if (lines[at][k] == ',') commas.push_back(k);
    if (commas.empty()) return {"", false};
    const std::size_t c = pick(commas.size());
    const std::size_t from = commas[c] + 1;
    const std::size_t to = c + 1 < commas.size() ? commas[c + 1] : lines[at].size() - 1;
    // In a checkpoint only cells that no rule can read as another valid value ("-1", "99999",
    // "007" and "" are valid numbers or an empty optional cell in some columns).
    static const char* const invalid_cells[] = {"nan", "inf",  "1.01garbage", "1e999",
                                                " 1",  "0x10", "+1",          "\"\""};
    const std::string cell =
        any_byte ? cells[pick(std::size(cells))] : invalid_cells[pick(std::size(invalid_cells))];
    t.what = "line " + std::to_string(at + 1) + " cell " + std::to_string(c + 1) + " set to '" +
             cell + "' (was '" + lines[at].substr(from, to - from) + "')";
    lines[at].replace(from, to - from, cell);
    spit(file, join());
  } else if (op == 5 && !text.empty()) {
    const std::size_t at = pick(text.size());
    t.what = "cut at byte " + std::to_string(at);
    spit(file, text.substr(0, at));
  } else if (op == 6) {
    t.what = "emptied";
    spit(file, "");
  } else if (op == 7) {
    t.what = "replaced by a FIFO";
    fs::remove(file, ec);
    if (mkfifo(file.c_str(), 0644) != 0) return {"", false};
  } else if (op == 8) {
    t.what = "replaced by a link to /dev/zero";
    fs::remove(file, ec);
    fs::create_symlink("/dev/zero", file, ec);
  } else if (op == 9) {
    t.what = "removed";
    fs::remove(file, ec);
  } else if (op == 10 && file.extension() == ".json") {
    t.what = "reindented";
    std::string flat;
    for (char c : text)
      if (c != '\n') flat += c;
    spit(file, flat + "\n");
  } else {
    t.what = "a comment line appended";
    spit(file, text + (file.extension() == ".json" ? " " : "# edited\n"));
  }
  return t;
}

// A tracking base reading `dir`/data/samples.csv, or the built-in e2a, and a sweep over it.
std::string make_sweep(const fs::path& dir, std::mt19937_64& rng, bool samples) {
  const auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  std::string base = "e2a";
  if (samples) {
    fs::create_directories(dir / "data");
    std::string csv = "t,x,y,theta\n";
    for (int k = 0; k <= 40; ++k) csv += fmt(0.1 * k) + "," + fmt(0.1 * 0.1 * k) + ",0,0\n";
    spit(dir / "data" / "samples.csv", csv);
    spit(dir / "base.yaml",
         "name: tracked\nvehicle: {tractor: {wheel_radius: 0.0293, wheel_base: 0.15, "
         "max_wheel_speed: 6.0}, trailers: [{length: 0.229, hitch_offset: -0.008}]}\n"
         "controller: {task: tracking, k_a: 2.0, k_p: 1.0, sigma: 1, epsilon: 0.01}\n"
         "reference: {trajectory: {type: samples, file: data/samples.csv}}\n"
         "initial: {beta: [0.0], theta: 0.0, x: 0.0, y: 0.0}\n"
         "simulation: {duration: 0.2, control_period: 0.01, substeps: 10}\n");
    base = "base.yaml";
  }
  std::string y = "base: " + base + "\ndraws: " + std::to_string(1 + pick(3)) +
                  "\nseed: " + std::to_string(pick(1000)) + "\n";
  y += "grid:\n  - path: controller.k_a\n    values: [";
  const std::size_t nv = 1 + pick(3);
  for (std::size_t v = 0; v < nv; ++v) y += (v ? ", " : "") + fmt(1.5 + 0.5 * double(v));
  y += "]\n";
  if (!samples) y += "  - path: simulation.duration\n    values: [0.1]\n";
  if (pick(2) == 0) y += "random:\n  - {path: initial.x, uniform: [-0.05, 0.05]}\n";
  spit(dir / "sw.yaml", y);
  return (dir / "sw.yaml").string();
}

// The property's verdict on one merge or resume after tampering with `file`.
std::string verdict(const std::function<void()>& act, const fs::path& out, const fs::path& file,
                    const std::string& runs, const std::string& aggregate, bool* accepted) {
  *accepted = false;
  try {
    act();
    *accepted = true;
  } catch (const Error& e) {
    const std::string m = e.what();
    const std::string name = file.string(), parent = file.parent_path().string();
    if (m.find('\n') != std::string::npos) return "a refusal over two lines: " + m;
    // A data file that no longer loads is named by the key that names it.
    if (m.find(name) == std::string::npos && m.find(parent) == std::string::npos &&
        m.find(file.filename().string()) == std::string::npos &&
        m.find("reference.trajectory.file") == std::string::npos)
      return "refused without naming " + name + ": " + m;
    return "";
  } catch (const std::exception& e) {
    return std::string("threw a non-Error: ") + e.what();
  }
  if (slurp(out / "runs.csv") != runs) return "accepted, and runs.csv differs";
  if (without_version(slurp(out / "aggregate.json")) != without_version(aggregate))
    return "accepted, and aggregate.json differs";
  return "";
}

TEST(ValidateSimulate, ShardsMergeAndResumeRefuseTamperingOrGiveTheSameBytes) {
  const std::uint64_t seed = property_seed() + 3000;
  std::printf("NTRAILER_PROPERTY_SEED=%llu (+3000 for shards and resume)\n",
              static_cast<unsigned long long>(property_seed()));
  std::mt19937_64 rng(seed);
  const auto pick = [&rng](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const fs::path root = fs::temp_directory_path() / ("ntrailer-tamper-" + std::to_string(getpid()));
  fs::remove_all(root);
  constexpr int kCases = 24 / (kCaseDivisor > 1 ? 3 : 1);
  int refused = 0, harmless = 0;
  for (int i = 0; i < kCases; ++i) {
    const fs::path dir = root / std::to_string(i);
    fs::create_directories(dir);
    const bool samples = i % 2 == 1;
    const std::string file = make_sweep(dir, rng, samples);
    const std::string text = slurp(file);
    const SweepPlan plan = load_sweep_file(file);
    SweepOptions whole_options;
    whole_options.jobs = 1;
    run_sweep(plan, text, (dir / "whole").string(), whole_options);
    const std::string runs = slurp(dir / "whole" / "runs.csv");
    const std::string aggregate = slurp(dir / "whole" / "aggregate.json");
    bool accepted = false;
    const std::string where = "case " + std::to_string(i) + " (seed " + std::to_string(seed) +
                              ", " + (samples ? "samples" : "e2a") + "): ";
    if (i % 3 != 2) {
      // Shards, merged: first untampered (the unsharded bytes), then with one file tampered.
      const long m = 1 + long(pick(3));
      std::vector<std::string> dirs;
      for (long k = 0; k < m; ++k) {
        SweepOptions o;
        o.jobs = 1;
        o.shard = SweepShard{k, m};
        dirs.push_back((dir / ("s" + std::to_string(k))).string());
        run_sweep(plan, text, dirs.back(), o);
      }
      merge_sweep_shards(dirs, (dir / "m0").string(), false);
      ASSERT_EQ(slurp(dir / "m0" / "runs.csv"), runs) << where << "merge differs";
      const std::vector<fs::path> targets = {
          fs::path(dirs[pick(dirs.size())]) / "runs.csv",
          fs::path(dirs[pick(dirs.size())]) / "shard.json", fs::path(dirs[0]) / "sweep.yaml",
          samples ? dir / "data" / "samples.csv" : fs::path(dirs[0]) / "runs.csv"};
      const fs::path target = targets[pick(targets.size())];
      const Tampering t = tamper(target, rng, true);
      if (!t.done) continue;
      const fs::path out = dir / "m1";
      const std::string bad = verdict([&] { merge_sweep_shards(dirs, out.string(), false); }, out,
                                      target, runs, aggregate, &accepted);
      EXPECT_EQ(bad, "") << where << "merge after " << target << " " << t.what;
      (accepted ? harmless : refused) += 1;
    } else {
      // A checkpoint: some rows kept, marked incomplete, then one file tampered, then --resume.
      const fs::path ck = dir / "ck";
      fs::create_directories(ck);
      std::vector<std::string> lines;
      {
        std::stringstream ss(runs);
        for (std::string l; std::getline(ss, l);) lines.push_back(l + "\n");
      }
      std::string kept = lines[0];
      for (std::size_t k = 1; k < lines.size(); ++k)
        if (pick(3) != 0) kept += lines[k];
      spit(ck / "runs.csv", kept);
      std::string agg = aggregate;
      const auto at = agg.find("\"complete\": true");
      ASSERT_NE(at, std::string::npos);
      agg.replace(at, 16, "\"complete\": false");
      spit(ck / "aggregate.json", agg);
      const std::vector<fs::path> targets = {
          ck / "runs.csv", ck / "aggregate.json",
          samples ? dir / "data" / "samples.csv" : ck / "runs.csv"};
      const fs::path target = targets[pick(targets.size())];
      const Tampering t = tamper(target, rng, false);
      if (!t.done) continue;
      SweepOptions o;
      o.jobs = 1;
      o.resume = true;
      // The plan as --resume reads it now (a data file may have changed).
      const std::string bad = verdict(
          [&] {
            const SweepPlan now = load_sweep_file(file);
            run_sweep(now, text, ck.string(), o);
          },
          ck, target, runs, aggregate, &accepted);
      EXPECT_EQ(bad, "") << where << "resume after " << target << " " << t.what;
      (accepted ? harmless : refused) += 1;
    }
  }
  std::printf("shards and resume: %d tamperings refused, %d harmless\n", refused, harmless);
  EXPECT_GT(refused, 0);
  fs::remove_all(root);
}

}  // namespace
}  // namespace ntrailer
