// ntrailer: the command-line shell over the library. It parses, calls and prints; nothing else.
//
// Exit codes: 0 success, 2 bad input (scenario or usage), 1 anything else (I/O).
#include <ntrailer/output.hpp>
#include <ntrailer/run.hpp>
#include <ntrailer/scenario.hpp>
#include <ntrailer/version.hpp>

#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>
#include <string>

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;

std::string fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

void print_summary(const ntrailer::Scenario& sc, const ntrailer::RunSummary& s) {
  using ntrailer::Task;
  const bool tracking = s.task == Task::tracking;
  std::cout << s.name << ": "
            << (s.path     ? "path"
                : tracking ? "tracking"
                           : "set-point")
            << ", " << s.trailers << (s.trailers == 1 ? " trailer" : " trailers") << ", "
            << (s.sigma < 0 ? "backward" : "forward") << ", " << fixed(s.duration, 1) << " s at "
            << fixed(1.0 / sc.simulation.control_period, 0) << " Hz (" << s.samples
            << " instants)\n";
  if (s.converged)
    std::cout << "  converged at t = " << fixed(*s.convergence_time, 2) << " s";
  else
    std::cout << "  NOT converged";
  if (s.path)
    std::cout << " (goal's ||We|| <= delta = " << sc.controller.delta << ")";
  else if (tracking)
    std::cout << " (position error <= " << sc.summary.tracking_tolerance << " m)";
  else
    std::cout << " (||We|| <= delta = " << sc.controller.delta << ")";
  std::cout << "; final ||We|| = " << fixed(s.final_error_norm, 4) << "\n";
  if (tracking && s.rms_position_error && !s.path)
    std::cout << "  after " << fixed(*s.settling_time, 1)
              << " s: RMS position error " << fixed(*s.rms_position_error * 1000, 2)
              << " mm, RMS orientation error " << fixed(*s.rms_orientation_error, 4) << " rad\n";
  if (s.path) {
    const ntrailer::PathRunSummary& p = *s.path;
    std::cout << "  path: " << p.segments << (p.segments == 1 ? " segment" : " segments") << ", "
              << fixed(p.length, 2) << " m, " << p.cusps_passed << " cusps passed ("
              << p.cusp_timeouts << " on timeout), goal "
              << (p.goal_reached ? "reached at t = " + fixed(*p.goal_time, 2) + " s"
                                 : "NOT reached")
              << "\n  tracking: RMS position error " << fixed(p.rms_tracking_error * 1000, 2)
              << " mm, max " << fixed(p.max_tracking_error * 1000, 2) << " mm; max |v_Nr| "
              << fixed(p.max_reference_speed, 3) << " m/s\n";
  }
  std::size_t worst = 0;
  for (std::size_t i = 1; i < s.max_abs_beta.size(); ++i)
    if (s.max_abs_beta[i] > s.max_abs_beta[worst]) worst = i;
  std::cout << "  max |beta| " << fixed(s.max_abs_beta[worst], 3) << " rad (joint " << worst + 1
            << ")" << (s.folded ? ", FOLDED" : ", no folding") << "; max |omega_0| "
            << fixed(s.max_abs_omega_0, 3) << " rad/s, max |v_0| " << fixed(s.max_abs_v_0, 3)
            << " m/s; saturated " << fixed(100 * s.saturation_fraction, 1) << " %; "
            << s.tractor_reversals << " tractor reversals\n";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ntrailer " + std::string(ntrailer::kVersion) +
               ": cascaded VFO control of N-trailer robots"};
  app.set_version_flag("--version", std::string(ntrailer::kVersion));
  app.require_subcommand(1);

  std::string scenario_arg, out_dir;
  bool force = false, quiet = false;
  CLI::App* simulate = app.add_subcommand("simulate", "Run a scenario in closed loop");
  simulate->add_option("scenario", scenario_arg, "Built-in scenario name (see `scenarios`) or file")
      ->required();
  simulate->add_option("-o,--output", out_dir, "Directory for trajectory.csv and summary.json")
      ->required();
  simulate->add_flag("-f,--force", force, "Replace the files of an earlier run in the directory");
  simulate->add_flag("-q,--quiet", quiet, "Print nothing on success");

  CLI::App* list = app.add_subcommand("scenarios", "List the built-in scenarios");
  std::string show_name;
  CLI::App* show = app.add_subcommand("show", "Print a built-in scenario's file");
  show->add_option("name", show_name, "Built-in scenario name")->required();
  std::string validate_arg;
  CLI::App* validate = app.add_subcommand("validate", "Check a scenario without running it");
  validate->add_option("scenario", validate_arg, "Built-in scenario name or file")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }

  try {
    if (*list) {
      for (const auto& b : ntrailer::builtin_scenarios())
        std::cout << b.name << std::string(6 - std::min<std::size_t>(5, std::string(b.name).size()), ' ')
                  << b.description << "\n";
      return 0;
    }
    if (*show) {
      const ntrailer::BuiltinScenario* b = ntrailer::find_builtin_scenario(show_name);
      if (!b) {
        std::cerr << "ntrailer: no built-in scenario '" << show_name
                  << "' (`ntrailer scenarios` lists them)\n";
        return kExitBadInput;
      }
      std::cout << b->yaml;
      return 0;
    }
    if (*validate) {
      const ntrailer::Scenario sc = ntrailer::load_scenario(validate_arg);
      std::cout << sc.name << ": valid (" << sc.trailer_count() << " trailers)\n";
      return 0;
    }
    const ntrailer::Scenario sc = ntrailer::load_scenario(scenario_arg);
    const ntrailer::RunResult result = ntrailer::run_scenario(sc);
    ntrailer::write_run(out_dir, sc, result, force);
    if (!quiet) {
      print_summary(sc, result.summary);
      std::cout << "  wrote " << out_dir << "/trajectory.csv (" << result.trajectory.rows()
                << " rows), " << out_dir << "/summary.json\n";
    }
    return 0;
  } catch (const ntrailer::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const ntrailer::InvalidParameter& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  } catch (const ntrailer::OutputError& e) {
    std::cerr << "ntrailer: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "ntrailer: " << e.what() << "\n";
    return kExitFailure;
  }
}
