// ntrailer sweep (whole, one shard of it, or one run's files) and ntrailer merge.
#include "commands.hpp"

#include <ntrailer/io/input.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/io/run.hpp>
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

struct SweepArgs {
  std::string file, dir, shard;
  long run = -1;  ///< --run I; -1: not given
  int jobs = 0;
  bool force = false, resume = false, quiet = false;
  double checkpoint = 10;
};

// `--run I`: the files `ntrailer simulate` writes for run I's scenario (the row's numbers).
int run_one(const ntrailer::SweepPlan& plan, const SweepArgs& a) {
  const long total = plan.total_runs();
  if (a.run >= total)
    throw ntrailer::SweepError(
        "--run", "must be a run index in [0, " + std::to_string(total - 1) + "] of " + plan.name,
        std::to_string(a.run));
  const ntrailer::Scenario sc = ntrailer::sweep_scenario(plan, a.run);
  print_warnings(sc);
  const ntrailer::RunResult result = ntrailer::run_scenario(sc);
  ntrailer::write_run(a.dir, sc, result, a.force);
  if (!a.quiet)
    std::cout << plan.name << ": run " << a.run << " of " << total << " (" << sc.name
              << ")\n  wrote " << a.dir << "/trajectory.csv, " << a.dir << "/summary.json, "
              << a.dir << "/scenario.yaml\n";
  return 0;
}

int run_sweep_command(const SweepArgs& a) {
  const std::string& file = a.file;
  const std::string& dir = a.dir;
  // Read once, bounded: the plan and the text it is fingerprinted by are the same bytes.
  std::string text;
  try {
    text = ntrailer::read_bounded_file(file, ntrailer::kMaxScenarioBytes, "");
  } catch (const ntrailer::ScenarioError& e) {
    throw ntrailer::SweepError(e.what());
  }
  if (a.run >= 0 && (!a.shard.empty() || a.resume))
    throw ntrailer::SweepError("--run: names one run and excludes --shard and --resume");
  std::optional<ntrailer::SweepShard> shard;
  if (!a.shard.empty()) shard = ntrailer::parse_shard(a.shard);
  const std::string parent = std::filesystem::path(file).parent_path().string();
  const ntrailer::SweepPlan plan = ntrailer::parse_sweep(text, file, parent.empty() ? "." : parent);
  if (a.run >= 0) return run_one(plan, a);
  const int jobs = a.jobs;
  const bool force = a.force, resume = a.resume, quiet = a.quiet;
  const double checkpoint = a.checkpoint;
  ntrailer::SweepOptions opt;
  opt.shard = shard;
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
  if (!quiet && shard)
    std::cout << plan.name << ": shard " << shard->index << "/" << shard->count << ": " << r.total
              << " of " << plan.total_runs() << " runs (" << r.resumed << " resumed) on " << r.jobs
              << (r.jobs == 1 ? " thread" : " threads") << " in " << fixed(r.seconds, 1)
              << " s\n  wrote " << dir << "/runs.csv, " << dir << "/shard.json\n";
  else if (!quiet)
    std::cout << plan.name << ": " << r.total << " runs (" << r.resumed << " resumed) on " << r.jobs
              << (r.jobs == 1 ? " thread" : " threads") << " in " << fixed(r.seconds, 1) << " s ("
              << fixed(r.seconds > 0 ? double(r.ran) / r.seconds : 0.0, 1) << " runs/s)\n  wrote "
              << dir << "/runs.csv, " << dir << "/aggregate.json\n";
  return 0;
}

}  // namespace

void add_sweep_commands(CLI::App& app, std::vector<Command>& out) {
  auto o = std::make_shared<SweepArgs>();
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
  sweep->add_option("--shard", o->shard,
                    "K/M: run only shard K of M (run i is in shard i mod M); merge the shards' "
                    "directories with `ntrailer merge`");
  sweep
      ->add_option("--run", o->run,
                   "I: write run I's trajectory.csv, summary.json and scenario.yaml, as "
                   "`ntrailer simulate` does, instead of the sweep")
      ->check(finite_range(0, 1e9, false, true));
  out.push_back({sweep, [o] { return run_sweep_command(*o); }});

  struct MergeArgs {
    std::string dir;
    std::vector<std::string> shards;
    bool force = false, quiet = false;
  };
  auto m = std::make_shared<MergeArgs>();
  CLI::App* merge = app.add_subcommand(
      "merge", "Join the directories of `ntrailer sweep --shard K/M` into the whole sweep's files");
  merge->add_option("shards", m->shards, "The shards' directories, every shard of the sweep once")
      ->required();
  merge->add_option("-o,--output", m->dir, "Directory for runs.csv and aggregate.json")->required();
  merge->add_flag("-f,--force", m->force, "Replace the results of an earlier sweep");
  merge->add_flag("-q,--quiet", m->quiet, "Nothing printed on success");
  out.push_back({merge, [m] {
                   const ntrailer::SweepMergeReport r =
                       ntrailer::merge_sweep_shards(m->shards, m->dir, m->force);
                   if (!m->quiet)
                     std::cout << r.name << ": merged " << r.shards << " shards, " << r.runs
                               << " runs\n  wrote " << m->dir << "/runs.csv, " << m->dir
                               << "/aggregate.json\n";
                   return 0;
                 }});
}

}  // namespace ntrailer::cli
