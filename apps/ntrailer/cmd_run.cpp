// ntrailer simulate, scenarios, show, new, validate.
#include "commands.hpp"

#include <ntrailer/io/dir_writer.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/plotting.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/plan/plan_output.hpp>

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace ntrailer::cli {

namespace {

void print_summary(const Scenario& sc, const RunSummary& s) {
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
    std::cout << "  after " << fixed(*s.settling_time, 1) << " s: RMS position error "
              << fixed(*s.rms_position_error * 1000, 2) << " mm, RMS orientation error "
              << fixed(*s.rms_orientation_error, 4) << " rad\n";
  if (s.path) {
    const PathRunSummary& p = *s.path;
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
  if (s.solver) {
    const SolverRunSummary& r = *s.solver;
    std::cout << "  solver: " << r.failures() << " of " << r.solve_instants()
              << " solves fell back (" << r.budget_fallbacks << " at the CPU budget)";
    if (const char* why = r.failure())
      std::cout << "; every solve fell back: FAILED (" << why << ")";
    std::cout << "\n";
  }
}

}  // namespace

void add_run_commands(CLI::App& app, std::vector<Command>& out) {
  struct Options {
    std::string scenario, dir;
    bool force = false, quiet = false, plot = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* simulate = app.add_subcommand("simulate", "Run a scenario in closed loop");
  simulate->add_option("scenario", o->scenario, "Built-in scenario name (see `scenarios`) or file")
      ->required();
  simulate
      ->add_option("-o,--output", o->dir,
                   "Directory for trajectory.csv, summary.json and scenario.yaml")
      ->required();
  simulate->add_flag("-f,--force", o->force,
                     "Replace the files of an earlier run in the directory");
  simulate->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  simulate->add_flag("--plot", o->plot,
                     "Then render the figures and animation.html into the directory");
  out.push_back({simulate, [o] {
                   const Scenario sc = load_scenario(o->scenario);
                   print_warnings(sc);
                   // Locked from before the run to after the figures: one writer at a time.
                   DirectoryWriter w(o->dir, run_writer_options(o->force));
                   const RunResult result = run_scenario(sc);
                   stage_run(w, "", sc, result);
                   w.commit();
                   if (!o->quiet) {
                     print_summary(sc, result.summary);
                     std::cout << "  wrote " << o->dir << "/trajectory.csv ("
                               << result.trajectory.rows() << " rows), " << o->dir
                               << "/summary.json, " << o->dir << "/scenario.yaml\n";
                   }
                   if (!o->plot) return 0;
                   PlotOptions opt;
                   opt.quiet = o->quiet;
                   std::cout << std::flush;
                   const int rc = render_runs_into({o->dir}, opt, w.staging(), o->dir);
                   if (rc == 0) w.commit();
                   return rc;
                 }});

  CLI::App* list = app.add_subcommand("scenarios", "List the built-in scenarios");
  out.push_back({list, [] {
                   // One column of names, as wide as the longest, then the descriptions.
                   std::size_t width = 0;
                   for (const auto& b : builtin_scenarios())
                     width = std::max(width, std::string(b.name).size());
                   for (const auto& b : builtin_scenarios())
                     std::cout << b.name << std::string(width + 2 - std::string(b.name).size(), ' ')
                               << b.description << "\n";
                   return 0;
                 }});

  auto name = std::make_shared<std::string>();
  CLI::App* show = app.add_subcommand("show", "Print a built-in scenario's file");
  show->add_option("name", *name, "Built-in scenario name")->required();
  out.push_back({show, [name] {
                   const BuiltinScenario* b = find_builtin_scenario(*name);
                   if (!b)  // main prints it as one line, the name shortened
                     throw Error(ErrorKind::refused, "no built-in scenario '" + *name +
                                                         "' (`ntrailer scenarios` lists them)");
                   std::cout << b->yaml;
                   return 0;
                 }});

  struct NewOptions {
    std::string file, from;
    bool force = false;
  };
  auto n = std::make_shared<NewOptions>();
  CLI::App* create = app.add_subcommand(
      "new", "Write a new scenario file from a built-in one, named after the file");
  create->add_option("file", n->file, "Scenario file to write (its stem becomes the name)")
      ->required();
  create->add_option("--from", n->from, "Built-in scenario to start from")->required();
  create->add_flag("-f,--force", n->force, "Overwrite an existing file");
  out.push_back({create, [n] {
                   const std::string name = std::filesystem::path(n->file).stem().string();
                   if (name.empty())
                     throw Error(ErrorKind::invalid_input, "file",
                                 "must end in a file name, whose stem names the scenario",
                                 "'" + n->file + "'");
                   const std::string text = derived_scenario_yaml(n->from, name);
                   parse_scenario(text, n->file, name);  // a copy that does not load is a bug
                   // Refuses an existing file without --force, and anything but a regular file.
                   write_file(n->file, text, n->force);
                   std::cout << "wrote " << n->file << " (scenario " << name << ", from " << n->from
                             << ")\n";
                   return 0;
                 }});

  auto file = std::make_shared<std::string>();
  CLI::App* validate = app.add_subcommand("validate", "Check a scenario without running it");
  validate->add_option("scenario", *file, "Built-in scenario name or file")->required();
  out.push_back({validate, [file] {
                   const Scenario sc = load_scenario(*file);
                   print_warnings(sc);
                   std::cout << sc.name << ": valid (" << sc.trailer_count() << " trailers)\n";
                   return 0;
                 }});
}

}  // namespace ntrailer::cli
