// ntrailer: the command-line shell over the library. It parses, calls and prints; nothing else.
//
// Exit codes (the README's): 0 success; 2 bad input: a scenario, a sweep, a path, the command line,
// a run directory's contents (an earlier run without --force, a run to plot that lacks its
// files): every ntrailer::Error of kind invalid_input or refused; 1 anything else: I/O (a
// directory that cannot be created, a file that cannot be written: ErrorKind::io), a misuse
// (ErrorKind::logic), any other std::exception. An error is one line on stderr: the library's
// message as it is for invalid_input (it begins with the key path or the input file), after
// "ntrailer: " otherwise.
// `plot` passes on the renderer's exit status; a stopped sweep exits 128 + the signal.
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/plotting.hpp>
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/io/sweep.hpp>
#include <ntrailer/version.hpp>

#include <CLI/CLI.hpp>

#include <unistd.h>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <string>
#include <vector>

namespace {

constexpr int kExitBadInput = 2;
constexpr int kExitFailure = 1;
/// Bounds of the numeric options: a value outside them is refused, never clamped.
constexpr int kMaxJobs = 1024;
constexpr double kMaxCheckpointSeconds = 86400;

// "%g" of v, for ranges in messages.
std::string shortest(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// A CLI11 check that the option is a finite number within [lo, hi] ((lo, hi] with open_below),
// and a whole number with `integer`: NaN, inf, out-of-range values and non-numbers are refused
// with one line naming the option, never clamped.
CLI::Validator finite_range(double lo, double hi, bool open_below, bool integer) {
  const std::string range =
      std::string(open_below ? "(" : "[") + shortest(lo) + ", " + shortest(hi) + "]";
  const std::string what = integer ? "a whole number" : "a finite number";
  return CLI::Validator(
      [=](std::string& text) -> std::string {
        double v = 0;
        const bool ok = CLI::detail::lexical_cast(text, v) && std::isfinite(v) && v <= hi &&
                        (open_below ? v > lo : v >= lo) && (!integer || v == std::trunc(v));
        if (ok) return "";
        return "must be " + what + " in " + range + " (got '" + ntrailer::shorten(text) + "')";
      },
      "NUMBER in " + range);
}

int exit_code(ntrailer::ErrorKind kind) {
  switch (kind) {
    case ntrailer::ErrorKind::invalid_input:
    case ntrailer::ErrorKind::refused:
      return kExitBadInput;
    case ntrailer::ErrorKind::io:
    case ntrailer::ErrorKind::logic:
      return kExitFailure;
  }
  return kExitFailure;
}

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
    std::cout << "  after " << fixed(*s.settling_time, 1) << " s: RMS position error "
              << fixed(*s.rms_position_error * 1000, 2) << " mm, RMS orientation error "
              << fixed(*s.rms_orientation_error, 4) << " rad\n";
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

// Warnings go to stderr, one line each, before anything else is printed.
void print_warnings(const ntrailer::Scenario& sc) {
  for (const std::string& w : sc.warnings) std::cerr << "warning: " << w << "\n";
}

// Set by SIGINT/SIGTERM: the sweep stops taking new runs, keeps the finished ones.
std::atomic<bool> g_stop{false};
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_stop_signal(int sig) {
  g_signal = sig;
  g_stop.store(true);
}

// A one-line progress bar on stderr: [=====>    ] 4123/10000  41%  12 s, 17 s left
void draw_progress(long done, long total, double elapsed) {
  constexpr int kWidth = 30;
  const double f = total > 0 ? double(done) / double(total) : 1.0;
  const int fill = int(f * kWidth);
  std::string bar(std::size_t(fill), '=');
  if (fill < kWidth) bar += '>' + std::string(std::size_t(kWidth - fill - 1), ' ');
  const double left = done > 0 ? elapsed * double(total - done) / double(done) : 0.0;
  std::fprintf(stderr, "\r[%s] %ld/%ld %3d%%  %.0f s, %.0f s left ", bar.c_str(), done, total,
               int(100 * f), elapsed, left);
  std::fflush(stderr);
}

int run_sweep_command(const std::string& file, const std::string& dir, int jobs, bool force,
                      bool resume, bool quiet, double checkpoint) {
  // Read once, bounded: the plan and the text it is fingerprinted by are the same bytes.
  std::string text;
  try {
    text = ntrailer::read_bounded_file(file, ntrailer::kMaxScenarioBytes, "");
  } catch (const ntrailer::ScenarioError& e) {
    throw ntrailer::SweepError(e.what());
  }
  const std::string parent = std::filesystem::path(file).parent_path().string();
  const ntrailer::SweepPlan plan = ntrailer::parse_sweep(text, file, parent.empty() ? "." : parent);
  ntrailer::SweepOptions opt;
  opt.jobs = jobs;
  opt.force = force;
  opt.resume = resume;
  opt.checkpoint_seconds = checkpoint;
  opt.stop = &g_stop;
  const bool tty = !quiet && isatty(STDERR_FILENO);
  if (tty) opt.progress = draw_progress;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sa.sa_flags = SA_RESETHAND;  // a second Ctrl-C ends the process at once
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  const ntrailer::SweepReport r = ntrailer::run_sweep(plan, text, dir, opt);
  if (tty) std::fprintf(stderr, "\n");
  if (!r.complete) {
    std::cerr << "ntrailer: sweep stopped: " << r.finished << " of " << r.total << " runs kept in "
              << dir << "; continue with --resume\n";
    return 128 + (g_signal ? int(g_signal) : SIGINT);
  }
  if (!quiet)
    std::cout << plan.name << ": " << r.total << " runs (" << r.resumed << " resumed) on " << r.jobs
              << (r.jobs == 1 ? " thread" : " threads") << " in " << fixed(r.seconds, 1) << " s ("
              << fixed(r.seconds > 0 ? double(r.ran) / r.seconds : 0.0, 1) << " runs/s)\n  wrote "
              << dir << "/runs.csv, " << dir << "/aggregate.json\n";
  return 0;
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
  simulate
      ->add_option("-o,--output", out_dir,
                   "Directory for trajectory.csv, summary.json and scenario.yaml")
      ->required();
  simulate->add_flag("-f,--force", force, "Replace the files of an earlier run in the directory");
  simulate->add_flag("-q,--quiet", quiet, "Print nothing on success");
  bool plot_after = false;
  simulate->add_flag("--plot", plot_after,
                     "Then render the figures and animation.html into the directory");

  std::string plot_dir;
  std::vector<std::string> plot_formats{"png", "svg"};
  bool no_animation = false, plot_quiet = false;
  CLI::App* plot =
      app.add_subcommand("plot", "Render a run directory's figures (PNG, SVG) and animation.html");
  plot->add_option("run_dir", plot_dir, "Directory of a run (trajectory.csv, summary.json)")
      ->required();
  plot->add_flag("--no-animation", no_animation, "Skip animation.html");
  plot->add_option("--format", plot_formats, "Figure formats, comma-separated (default png,svg)")
      ->delimiter(',')
      ->check(CLI::IsMember(ntrailer::plot_formats()));
  plot->add_flag("-q,--quiet", plot_quiet, "Print nothing on success");

  CLI::App* list = app.add_subcommand("scenarios", "List the built-in scenarios");
  std::string show_name;
  CLI::App* show = app.add_subcommand("show", "Print a built-in scenario's file");
  show->add_option("name", show_name, "Built-in scenario name")->required();
  std::string validate_arg;
  CLI::App* validate = app.add_subcommand("validate", "Check a scenario without running it");
  validate->add_option("scenario", validate_arg, "Built-in scenario name or file")->required();

  std::string sweep_file, sweep_dir;
  int jobs = 0;
  bool sweep_force = false, resume = false, sweep_quiet = false;
  double checkpoint = 10;
  CLI::App* sweep = app.add_subcommand("sweep", "Run a base scenario over a grid and random draws");
  sweep->add_option("sweep_file", sweep_file, "Sweep file (see the README's Testbed section)")
      ->required();
  sweep->add_option("-o,--output", sweep_dir, "Directory for runs.csv and aggregate.json")
      ->required();
  sweep->add_option("-j,--jobs", jobs, "Threads (default: all cores)")
      ->check(finite_range(0, kMaxJobs, false, true));
  sweep->add_flag("-f,--force", sweep_force, "Replace the results of an earlier sweep");
  sweep->add_flag("-r,--resume", resume, "Continue an interrupted sweep in the same directory");
  sweep->add_flag("-q,--quiet", sweep_quiet, "No progress bar, nothing printed on success");
  sweep->add_option("--checkpoint", checkpoint, "Seconds between writes of the finished runs")
      ->check(finite_range(0, kMaxCheckpointSeconds, true, false));

  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, whatever the argument held.
    std::cerr << "ntrailer: " << ntrailer::one_line(ntrailer::shorten(e.what(), 300)) << "\n";
    return kExitBadInput;
  }
  // A file-size limit (ulimit -f) makes write(2) fail with EFBIG, reported like any write
  // error, instead of killing the process and leaving a temporary file behind.
  std::signal(SIGXFSZ, SIG_IGN);

  try {
    if (*list) {
      for (const auto& b : ntrailer::builtin_scenarios())
        std::cout << b.name
                  << std::string(6 - std::min<std::size_t>(5, std::string(b.name).size()), ' ')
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
    if (*plot) {
      ntrailer::PlotOptions opt;
      opt.formats = plot_formats;
      opt.animation = !no_animation;
      opt.quiet = plot_quiet;
      return ntrailer::render_run(plot_dir, opt);
    }
    if (*sweep)
      return run_sweep_command(sweep_file, sweep_dir, jobs, sweep_force, resume, sweep_quiet,
                               checkpoint);
    if (*validate) {
      const ntrailer::Scenario sc = ntrailer::load_scenario(validate_arg);
      print_warnings(sc);
      std::cout << sc.name << ": valid (" << sc.trailer_count() << " trailers)\n";
      return 0;
    }
    const ntrailer::Scenario sc = ntrailer::load_scenario(scenario_arg);
    print_warnings(sc);
    const ntrailer::RunResult result = ntrailer::run_scenario(sc);
    ntrailer::write_run(out_dir, sc, result, force);
    if (!quiet) {
      print_summary(sc, result.summary);
      std::cout << "  wrote " << out_dir << "/trajectory.csv (" << result.trajectory.rows()
                << " rows), " << out_dir << "/summary.json, " << out_dir << "/scenario.yaml\n";
    }
    if (plot_after) {
      ntrailer::PlotOptions opt;
      opt.quiet = quiet;
      std::cout << std::flush;
      return ntrailer::render_run(out_dir, opt);
    }
    return 0;
  } catch (const ntrailer::Error& e) {
    std::cerr << (e.kind() == ntrailer::ErrorKind::invalid_input ? "" : "ntrailer: ") << e.what()
              << "\n";
    return exit_code(e.kind());
  } catch (const std::exception& e) {
    std::cerr << "ntrailer: " << e.what() << "\n";
    return kExitFailure;
  }
}
