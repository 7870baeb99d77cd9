// ntrailer sweep.
#include "commands.hpp"

#include <ntrailer/io/input.hpp>
#include <ntrailer/io/sweep.hpp>

#include <unistd.h>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <string>

namespace ntrailer::cli {

namespace {

/// Bounds of the numeric options: a value outside them is refused, never clamped.
constexpr int kMaxJobs = 1024;
constexpr double kMaxCheckpointSeconds = 86400;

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

void add_sweep_commands(CLI::App& app, std::vector<Command>& out) {
  struct Options {
    std::string file, dir;
    int jobs = 0;
    bool force = false, resume = false, quiet = false;
    double checkpoint = 10;
  };
  auto o = std::make_shared<Options>();
  CLI::App* sweep = app.add_subcommand("sweep", "Run a base scenario over a grid and random draws");
  sweep->add_option("sweep_file", o->file, "Sweep file (see the README's Testbed section)")
      ->required();
  sweep->add_option("-o,--output", o->dir, "Directory for runs.csv and aggregate.json")->required();
  sweep->add_option("-j,--jobs", o->jobs, "Threads (default: all cores)")
      ->check(finite_range(0, kMaxJobs, false, true));
  sweep->add_flag("-f,--force", o->force, "Replace the results of an earlier sweep");
  sweep->add_flag("-r,--resume", o->resume, "Continue an interrupted sweep in the same directory");
  sweep->add_flag("-q,--quiet", o->quiet, "No progress bar, nothing printed on success");
  sweep->add_option("--checkpoint", o->checkpoint, "Seconds between writes of the finished runs")
      ->check(finite_range(0, kMaxCheckpointSeconds, true, false));
  out.push_back({sweep, [o] {
                   return run_sweep_command(o->file, o->dir, o->jobs, o->force, o->resume, o->quiet,
                                            o->checkpoint);
                 }});
}

}  // namespace ntrailer::cli
