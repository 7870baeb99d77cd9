// ntrailer compare: every scenario with every controller type, side by side (io/compare.hpp).
#include "commands.hpp"

#include <ntrailer/io/compare.hpp>
#include <ntrailer/io/dir_writer.hpp>
#include <ntrailer/io/plotting.hpp>

#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace ntrailer::cli {

namespace {
constexpr int kMaxCompareJobs = 1024;
}  // namespace

void add_compare_commands(CLI::App& app, std::vector<Command>& out) {
  struct Options {
    std::vector<std::string> scenarios;
    std::string dir, controllers{"vfo,nmpc,lqr,pure_pursuit"};
    int seeds = 1, jobs = 1;
    bool no_figures = false, force = false, quiet = false;
  };
  auto o = std::make_shared<Options>();
  CLI::App* cmp = app.add_subcommand(
      "compare",
      "Run every scenario with every controller (vfo, nmpc, lqr, pure_pursuit) on the same "
      "plant and noise; write comparison.csv, comparison.md, timing.json and overlay figures");
  cmp->add_option("scenarios", o->scenarios, "Built-in scenario names or scenario files")
      ->required();
  cmp->add_option("-o,--output", o->dir, "Directory for the comparison's files")->required();
  cmp->add_option("--controllers", o->controllers,
                  "Comma-separated controller types, each once (default vfo,nmpc,lqr,"
                  "pure_pursuit)");
  cmp->add_option("--seeds", o->seeds,
                  "Noise seeds per scenario and controller, the same for every controller "
                  "(scenarios with testbed models; default 1)")
      ->check(finite_range(1, kMaxCompareSeeds, false, true));
  cmp->add_option("-j,--jobs", o->jobs, "Threads (default 1; 0: all cores)")
      ->check(finite_range(0, kMaxCompareJobs, false, true));
  cmp->add_flag("--no-figures", o->no_figures, "Skip the overlay figures");
  cmp->add_flag("--force", o->force, "Replace an earlier comparison in the directory");
  cmp->add_flag("-q,--quiet", o->quiet, "Print nothing on success");
  out.push_back({cmp, [o] {
                   CompareOptions opt;
                   opt.controllers = parse_controller_list(o->controllers);
                   opt.seeds = o->seeds;
                   opt.jobs = o->jobs;
                   std::vector<Scenario> scenarios;
                   for (const std::string& s : o->scenarios) scenarios.push_back(load_scenario(s));
                   check_comparison_dir(o->dir, o->force);
                   // Locked for the whole comparison; runs, tables and figures staged, then
                   // committed together.
                   DirectoryWriter w(o->dir, comparison_writer_options(o->force));
                   const bool tty = !o->quiet && isatty(STDERR_FILENO);
                   if (tty) opt.progress = draw_progress;
                   std::vector<KeptRun> kept;
                   const CompareResult r = run_comparison(scenarios, opt, &kept);
                   if (tty) std::fprintf(stderr, "\n");
                   stage_comparison(w, r, kept);
                   int status = 0;
                   if (!o->no_figures)
                     for (const std::string& name : r.scenarios) {
                       const std::vector<std::string> dirs = kept_run_dirs(w.staging(), r, name);
                       if (dirs.size() < 2) continue;  // an overlay needs two runs
                       PlotOptions p;
                       p.quiet = true;
                       p.animation = false;
                       p.formats = {"png"};
                       if (const int rc = render_runs_into(
                               dirs, p, comparison_figure_dir(w.staging(), r, name),
                               comparison_figure_dir(o->dir, r, name));
                           rc != 0)
                         status = rc;
                     }
                   w.commit();
                   if (!o->quiet) {
                     std::size_t refused = 0;
                     for (const CompareRow& row : r.rows) refused += !row.refused.empty();
                     std::cout << "compared " << r.scenarios.size() << " scenario(s) x "
                               << r.controllers.size() << " controller(s): " << r.rows.size()
                               << " rows (" << refused << " refused)\n"
                               << comparison_console_summary(r) << "  wrote " << o->dir
                               << "/comparison.csv, comparison.md, timing.json, timing.md\n";
                   }
                   return status;
                 }});
}

}  // namespace ntrailer::cli
