#include <ntrailer/io/compare.hpp>

#include <ntrailer/io/dir_writer.hpp>

#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/sweep.hpp>
#include <ntrailer/testbed/random.hpp>

#include "parallel.hpp"
#include "scenario_schema.hpp"
#include "yaml_reader.hpp"

#include <nlohmann/json.hpp>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <mutex>
#include <set>

namespace ntrailer {
namespace {

namespace fs = std::filesystem;

// Noise seeds k >= 1 of a comparison: a stream of their own (k = 0 is the scenario's seed).
constexpr std::uint64_t kCompareSeedStream = 0xc0a1be5eedULL;

const std::vector<ControllerType> kAllTypes{ControllerType::vfo, ControllerType::nmpc,
                                            ControllerType::lqr, ControllerType::pure_pursuit};

std::uint64_t seed_of(const Scenario& sc, int k) {
  return k == 0 ? sc.testbed.seed : derive_seed(sc.testbed.seed ^ kCompareSeedStream, k);
}

std::string settling_of(const Scenario& sc) {
  if (sc.path) return "the path's tracking instants (cusps and goal excluded)";
  if (sc.controller.vfo.task == Task::set_point) return "none (set-point task: no tracking error)";
  return "t >= " + format_number(sc.summary.settling_time.value_or(sc.simulation.duration / 2)) +
         " s";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}
// Four significant digits for the tables a reader compares by eye.
std::string short_num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

// The runs of one scenario x controller.
struct Group {
  std::vector<const CompareRow*> rows;
  const CompareRow* refused{nullptr};
};
std::vector<std::vector<Group>> groups(const CompareResult& r) {
  std::vector<std::vector<Group>> g(r.scenarios.size(), std::vector<Group>(r.controllers.size()));
  for (const CompareRow& row : r.rows) {
    const std::size_t s = std::size_t(
        std::find(r.scenarios.begin(), r.scenarios.end(), row.scenario) - r.scenarios.begin());
    const std::size_t c =
        std::size_t(std::find(r.controllers.begin(), r.controllers.end(), row.controller) -
                    r.controllers.begin());
    if (!row.refused.empty())
      g[s][c].refused = &row;
    else
      g[s][c].rows.push_back(&row);
  }
  return g;
}

std::string md_escape(const std::string& s) {
  std::string o;
  for (char c : s) o += c == '|' ? std::string("\\|") : std::string(1, c);
  return o;
}

}  // namespace

std::vector<ControllerType> parse_controller_list(const std::string& text, const std::string& key) {
  std::vector<ControllerType> out;
  std::vector<std::string> names;
  for (ControllerType t : kAllTypes) names.emplace_back(to_string(t));
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(',', start);
    const std::string name = text.substr(start, end == std::string::npos ? end : end - start);
    if (name.empty())
      throw ScenarioError(
          key,
          "must be a comma-separated list of vfo, nmpc, lqr, pure_pursuit without empty "
          "entries",
          "'" + one_line(shorten(text)) + "'");
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end()) {
      std::string rule = "must name vfo, nmpc, lqr or pure_pursuit";
      if (const auto best = closest_name(name, names)) rule += "; did you mean '" + *best + "'?";
      throw ScenarioError(key, rule, "'" + one_line(shorten(name)) + "'");
    }
    const ControllerType t = kAllTypes[std::size_t(it - names.begin())];
    if (std::find(out.begin(), out.end(), t) != out.end())
      throw ScenarioError(key, "must name each controller once", "'" + name + "' twice");
    out.push_back(t);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

CompareResult run_comparison(const std::vector<Scenario>& scenarios, const CompareOptions& options,
                             std::vector<KeptRun>* keep_runs) {
  if (scenarios.empty()) throw ScenarioError("SCENARIO", "must name at least one scenario", "none");
  if (options.controllers.empty())
    throw ScenarioError("--controllers", "must name at least one controller", "none");
  if (options.seeds < 1 || options.seeds > kMaxCompareSeeds)
    throw ScenarioError("--seeds",
                        "must be an integer in [1, " + std::to_string(kMaxCompareSeeds) + "]",
                        std::to_string(options.seeds));
  CompareResult result;
  result.controllers = options.controllers;
  std::set<std::string> names;
  for (const Scenario& sc : scenarios) {
    if (!names.insert(sc.name).second)
      throw ScenarioError("SCENARIO", "must name each scenario once (the tables are keyed by name)",
                          "'" + one_line(shorten(sc.name)) + "' twice");
    result.scenarios.push_back(sc.name);
    result.settling.push_back(settling_of(sc));
  }

  // Each scenario x controller, its type applied and checked once (a refusal is a row).
  struct Variant {
    std::size_t scenario;
    ControllerType type;
    std::optional<Scenario> sc;
    std::string refused;
    int seeds;
  };
  std::vector<Variant> variants;
  detail::PlanCache plans;
  for (std::size_t s = 0; s < scenarios.size(); ++s) {
    for (ControllerType t : options.controllers) {
      Variant v{s, t, std::nullopt, "", scenarios[s].testbed.any_enabled() ? options.seeds : 1};
      Scenario sc = scenarios[s];
      sc.comparator.type = t;
      try {
        detail::resolve_scenario(sc, &plans);
        v.sc = std::move(sc);
      } catch (const ScenarioError& e) {
        v.refused = e.what();
      }
      variants.push_back(std::move(v));
    }
  }
  // The runs: variant x seed, in the tables' order.
  struct Task {
    std::size_t variant;
    int seed;
  };
  std::vector<Task> tasks;
  for (std::size_t v = 0; v < variants.size(); ++v)
    for (int k = 0; k < (variants[v].sc ? variants[v].seeds : 1); ++k) tasks.push_back({v, k});
  std::vector<CompareRow> rows(tasks.size());
  std::vector<std::optional<KeptRun>> kept(variants.size());
  using Clock = std::chrono::steady_clock;
  const Clock::time_point started = Clock::now();
  std::mutex progress_mutex;
  long done = 0;
  detail::parallel_for(tasks.size(), options.jobs, [&](std::size_t i) {
    const Variant& v = variants[tasks[i].variant];
    CompareRow& row = rows[i];
    row.scenario = scenarios[v.scenario].name;
    row.controller = v.type;
    row.seed_index = tasks[i].seed;
    row.seed = seed_of(scenarios[v.scenario], tasks[i].seed);
    if (!v.sc) {
      row.refused = v.refused;
      return;
    }
    Scenario sc = *v.sc;
    sc.testbed.seed = row.seed;
    // The run's own name says its controller: summary.json's `name`, the overlays' label.
    sc.name = row.scenario + " (" + to_string(v.type) + ")";
    try {
      RunResult r = run_scenario(sc, &row.step_cpu_seconds);
      static_cast<RunMetrics&>(row) = run_metrics(r.summary);
      if (keep_runs && tasks[i].seed == 0) {
        KeptRun k;
        k.scenario = row.scenario;
        k.controller = v.type;
        k.run_scenario = std::move(sc);
        k.result = std::move(r);
        kept[tasks[i].variant] = std::move(k);
      }
    } catch (const Error& e) {
      // A type this build cannot run, or a check only the controller's constructor makes.
      if (e.kind() != ErrorKind::refused && e.kind() != ErrorKind::invalid_input) throw;
      CompareRow refused;
      refused.scenario = row.scenario;
      refused.controller = row.controller;
      refused.seed_index = row.seed_index;
      refused.seed = row.seed;
      refused.refused = e.what();
      row = std::move(refused);
    }
    if (options.progress) {
      const std::lock_guard<std::mutex> lock(progress_mutex);
      options.progress(++done, long(tasks.size()),
                       std::chrono::duration<double>(Clock::now() - started).count());
    }
  });
  result.rows = std::move(rows);
  if (keep_runs)
    for (auto& k : kept)
      if (k) keep_runs->push_back(std::move(*k));
  return result;
}

std::string comparison_csv(const CompareResult& r) {
  std::string s = "scenario,controller,seed_index,seed,refused";
  for (const MetricInfo& m : metric_table()) s += std::string(",") + m.name;
  s += "\n";
  for (const CompareRow& row : r.rows) {
    s += csv_field(row.scenario) + "," + to_string(row.controller) + "," +
         std::to_string(row.seed_index) + "," + std::to_string(row.seed) + "," +
         csv_field(row.refused);
    // A refused type has no figures: success 0, the other cells empty.
    const bool ran = row.refused.empty();
    for (const MetricInfo& m : metric_table())
      s += "," + (ran || std::string(m.name) == "success" ? csv_field(metric_cell(m, row))
                                                          : std::string());
    s += "\n";
  }
  return s;
}

std::string failure_summary(const std::vector<const CompareRow*>& rows) {
  std::size_t count[kFailureCount] = {};
  for (const CompareRow* row : rows)
    if (row->refused.empty()) ++count[int(row->failure)];
  std::vector<int> order;
  for (int f = 1; f < kFailureCount; ++f)
    if (count[f] > 0) order.push_back(f);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return count[a] > count[b]; });
  std::string s;
  for (int f : order)
    s += (s.empty() ? "" : ", ") + std::string(to_string(Failure(f))) + " " +
         std::to_string(count[f]);
  return s;
}

std::string comparison_markdown(const CompareResult& r) {
  const auto g = groups(r);
  std::string s = "# Comparison\n\n";
  s += "Each scenario run with every controller on the same plant, sensors, drives and wheel "
       "scaling; over the same noise seeds (common random numbers) when the scenario has "
       "testbed models. Success (one rule per task kind, docs/outputs.md): " +
       std::string(success_rule()) +
       ". Failures: the first reason of each failed run, and how many runs it failed. "
       "Convergence time over the successful runs; RMS error: mean over the seeds of each run's "
       "RMS position error after the settling time; max error, max |beta|: the largest over the "
       "seeds; violations: instants with some |beta_i| above its limit, summed; saturation and "
       "omega_0 variation: means. CPU time per control step: timing.md.\n";
  for (std::size_t si = 0; si < r.scenarios.size(); ++si) {
    s += "\n## " + md_escape(r.scenarios[si]) + "\n\nSettling time: " + r.settling[si] + ".\n\n";
    s += "| controller | runs | success | failures | convergence p50 [s] | convergence p95 [s] | "
         "RMS error [m] | max error [m] | max \\|beta\\| [rad] | violations | saturation | "
         "omega_0 variation [rad/s^2] | solver failures |\n";
    s += "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t ci = 0; ci < r.controllers.size(); ++ci) {
      const Group& gr = g[si][ci];
      const std::string name = to_string(r.controllers[ci]);
      if (gr.refused) {
        s += "| " + name + " | refused: " + md_escape(gr.refused->refused) +
             " | | | | | | | | | | | |\n";
        continue;
      }
      const double n = double(gr.rows.size());
      std::vector<double> conv;
      double rms = 0, max_err = 0, beta = 0, sat = 0, var = 0;
      std::size_t ok = 0, viol = 0, fails = 0, with_rms = 0;
      bool has_err = false;
      for (const CompareRow* row : gr.rows) {
        if (row->success) {
          ++ok;
          if (row->convergence_time) conv.push_back(*row->convergence_time);
        }
        if (row->rms_position_error) rms += *row->rms_position_error, ++with_rms;
        if (row->max_position_error)
          max_err = std::max(max_err, *row->max_position_error), has_err = true;
        beta = std::max(beta, row->max_abs_beta);
        viol += row->joint_limit_violations;
        sat += row->saturation_fraction;
        var += row->omega_0_variation;
        fails += row->solver_failures;
      }
      const auto pct = [&](double p) {
        return conv.empty() ? std::string("-") : short_num(percentile(conv, p));
      };
      s += "| " + name + " | " + std::to_string(gr.rows.size()) + " | " +
           short_num(100.0 * double(ok) / n) + " % | " +
           md_escape(ok == gr.rows.size() ? std::string("-") : failure_summary(gr.rows)) + " | " +
           pct(50) + " | " + pct(95) + " | " +
           (with_rms ? short_num(rms / double(with_rms)) : std::string("-")) + " | " +
           (has_err ? short_num(max_err) : std::string("-")) + " | " + short_num(beta) + " | " +
           std::to_string(viol) + " | " + short_num(sat / n) + " | " + short_num(var / n) + " | " +
           std::to_string(fails) + " |\n";
    }
  }
  return s;
}

std::string comparison_console_summary(const CompareResult& r) {
  const auto g = groups(r);
  std::string s;
  for (std::size_t si = 0; si < r.scenarios.size(); ++si)
    for (std::size_t ci = 0; ci < r.controllers.size(); ++ci) {
      const Group& gr = g[si][ci];
      s += "  " + one_line(shorten(r.scenarios[si])) + " / " + to_string(r.controllers[ci]) + ": ";
      if (gr.refused) {
        s += "refused: " + one_line(shorten(gr.refused->refused)) + "\n";
        continue;
      }
      std::size_t ok = 0;
      for (const CompareRow* row : gr.rows) ok += row->success;
      s += std::to_string(ok) + "/" + std::to_string(gr.rows.size()) + " succeeded";
      const std::string why = failure_summary(gr.rows);
      if (!why.empty()) s += " (" + why + ")";
      s += "\n";
    }
  return s;
}

namespace {
struct Cpu {
  std::size_t steps{0};
  double p50{0}, p99{0}, max{0};
};
Cpu cpu_of(const Group& g) {
  std::vector<double> all;
  for (const CompareRow* row : g.rows)
    all.insert(all.end(), row->step_cpu_seconds.begin(), row->step_cpu_seconds.end());
  Cpu c;
  c.steps = all.size();
  if (all.empty()) return c;
  c.p50 = percentile(all, 50);
  c.p99 = percentile(all, 99);
  c.max = *std::max_element(all.begin(), all.end());
  return c;
}
}  // namespace

std::string comparison_timing_json(const CompareResult& r) {
  using nlohmann::ordered_json;
  const auto g = groups(r);
  ordered_json j;
  j["clock"] = "CLOCK_THREAD_CPUTIME_ID around each control step";
  j["unit"] = "s";
  ordered_json list = ordered_json::array();
  for (std::size_t si = 0; si < r.scenarios.size(); ++si)
    for (std::size_t ci = 0; ci < r.controllers.size(); ++ci) {
      const Group& gr = g[si][ci];
      ordered_json e{{"scenario", r.scenarios[si]}, {"controller", to_string(r.controllers[ci])}};
      if (gr.refused) {
        e["refused"] = gr.refused->refused;
      } else {
        const Cpu c = cpu_of(gr);
        e["steps"] = c.steps;
        e["p50"] = c.p50;
        e["p99"] = c.p99;
        e["max"] = c.max;
      }
      list.push_back(e);
    }
  j["timing"] = list;
  return j.dump(2) + "\n";
}

std::string comparison_timing_markdown(const CompareResult& r) {
  const auto g = groups(r);
  std::string s =
      "# CPU time per control step\n\nThis thread's CPU time (CLOCK_THREAD_CPUTIME_ID) around "
      "each controller step, over every seed; it depends on the machine and its load.\n";
  for (std::size_t si = 0; si < r.scenarios.size(); ++si) {
    s += "\n## " + md_escape(r.scenarios[si]) + "\n\n";
    s += "| controller | steps | p50 [us] | p99 [us] | max [us] |\n|---|---|---|---|---|\n";
    for (std::size_t ci = 0; ci < r.controllers.size(); ++ci) {
      const Group& gr = g[si][ci];
      const std::string name = to_string(r.controllers[ci]);
      if (gr.refused) {
        s += "| " + name + " | refused | | | |\n";
        continue;
      }
      const Cpu c = cpu_of(gr);
      s += "| " + name + " | " + std::to_string(c.steps) + " | " + short_num(1e6 * c.p50) + " | " +
           short_num(1e6 * c.p99) + " | " + short_num(1e6 * c.max) + " |\n";
    }
  }
  return s;
}

namespace {
// A folder name from a scenario name: path separators and control characters replaced.
std::string sanitized(const std::string& name) {
  std::string o;
  for (char c : name)
    o += (c == '/' || c == '\\' || c == '\0' || static_cast<unsigned char>(c) < 0x20) ? '_' : c;
  if (o.empty() || o == "." || o == "..") o = "_" + o;
  return o;
}

// The run folder of each scenario, unique: a name that is a folder name as it stands keeps it;
// the others get their sanitized name, followed by "-K" (K the scenario's index, as often as
// needed) when another scenario has it already ("a/b" and "a_b": "a_b" and "a_b-0").
std::vector<std::string> scenario_folders(const std::vector<std::string>& names) {
  std::vector<std::string> out(names.size());
  std::set<std::string> taken;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (sanitized(names[i]) == names[i] && taken.insert(names[i]).second) out[i] = names[i];
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (!out[i].empty()) continue;
    std::string f = sanitized(names[i]);
    while (!taken.insert(f).second) f += "-" + std::to_string(i);
    out[i] = f;
  }
  return out;
}

std::string scenario_folder(const CompareResult& r, const std::string& scenario) {
  const std::size_t si = std::size_t(std::find(r.scenarios.begin(), r.scenarios.end(), scenario) -
                                     r.scenarios.begin());
  if (si >= r.scenarios.size()) return sanitized(scenario);
  return scenario_folders(r.scenarios)[si];
}
}  // namespace

std::vector<std::string> kept_run_dirs(const std::string& dir, const CompareResult& r,
                                       const std::string& scenario) {
  std::vector<std::string> out;
  const auto g = groups(r);
  const std::size_t si = std::size_t(std::find(r.scenarios.begin(), r.scenarios.end(), scenario) -
                                     r.scenarios.begin());
  if (si >= r.scenarios.size()) return out;
  for (std::size_t ci = 0; ci < r.controllers.size(); ++ci)
    if (!g[si][ci].refused && !g[si][ci].rows.empty())
      out.push_back(
          (fs::path(dir) / "runs" / scenario_folder(r, scenario) / to_string(r.controllers[ci]))
              .string());
  return out;
}

void check_comparison_dir(const std::string& dir, bool force, const std::string& key) {
  const fs::path d(dir);
  std::error_code ec;
  if (fs::exists(d / "comparison.csv", ec) && !force)
    throw OutputError(ErrorKind::refused,
                      dir + ": holds an earlier comparison; pass --force to replace it");
  fs::create_directories(d, ec);
  if (ec || ::access(d.c_str(), W_OK | X_OK) != 0)
    throw OutputError(ErrorKind::refused,
                      key + ": cannot write into '" + one_line(shorten(dir)) + "' (" +
                          (ec ? ec.message() : std::string(strerror(errno))) + ")");
}

std::string comparison_figure_dir(const std::string& dir, const CompareResult& result,
                                  const std::string& scenario) {
  return (fs::path(dir) / "figures" / scenario_folder(result, scenario)).string();
}

DirectoryWriterOptions comparison_writer_options(bool force) {
  DirectoryWriterOptions o;
  o.owned = {"comparison.csv", "comparison.md", "timing.json", "timing.md", "runs/", "figures/"};
  o.earlier = force ? EarlierResults::replace : EarlierResults::refuse;
  o.earlier_message = "holds an earlier comparison; pass --force to replace it";
  return o;
}

void stage_comparison(DirectoryWriter& w, const CompareResult& result,
                      const std::vector<KeptRun>& kept) {
  for (const KeptRun& k : kept)
    stage_run(
        w,
        (fs::path("runs") / scenario_folder(result, k.scenario) / to_string(k.controller)).string(),
        k.run_scenario, k.result);
  w.write("timing.json", comparison_timing_json(result));
  w.write("timing.md", comparison_timing_markdown(result));
  w.write("comparison.md", comparison_markdown(result));
  w.write("comparison.csv", comparison_csv(result));
}

void write_comparison(const std::string& dir, const CompareResult& result,
                      const std::vector<KeptRun>& kept, bool force) {
  DirectoryWriter w(dir, comparison_writer_options(force));
  stage_comparison(w, result, kept);
  w.commit();
}

}  // namespace ntrailer
