// The evidence for the joint-limit guard and the pull-up recovery: random E2-like (backward
// parking) and E4-like (backward eight tracking: the paper's eight and a taller one that the
// limited joints can follow) starts, each run with the plain controller, the guard alone and
// guard + pull-up, for beta_max = 1.0 and 0.6 rad. Prints a Markdown table.
//
//   build/release/bin/ntrailer_joint_limit_study [--runs 200] [--seed 1] [--jobs 2]
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/path/path.hpp>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <random>
#include <thread>
#include <variant>
#include <vector>

namespace {
using namespace ntrailer;

struct Outcome {
  bool success{false};
  bool violated{false};
  bool deadlock{false};
  double time{0};  // convergence time [s]
  double path{0};  // guidance point's path length [m]
};

enum class Config { plain, guard, guard_pull_up };
const char* name(Config c) {
  return c == Config::plain ? "plain controller" : c == Config::guard ? "guard" : "guard + pull-up";
}

Scenario configure(Scenario sc, double limit, Config c) {
  for (auto& t : sc.trailers) t.joint_limit = limit;
  sc.joint_guard.guard = c != Config::plain;
  sc.joint_guard.recovery = c == Config::guard_pull_up;
  return sc;
}

// Success: converged, i.e. within the bound from some instant to the end; for tracking, from an
// instant at least `window` (one period of the eight, both sharp turns) before the end.
Outcome run(const Scenario& sc, double window) {
  const RunSummary s = run_scenario(sc).summary;
  Outcome o;
  o.success = s.converged && *s.convergence_time <= s.duration - window + 1e-9;
  o.violated = s.joint_limit_violations > 0;
  o.deadlock =
      !o.success && sc.joint_guard.guard && (s.pull_up_timeouts > 0 || !sc.joint_guard.recovery);
  o.time = s.convergence_time.value_or(s.duration);
  o.path = s.path_length;
  return o;
}

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Joint-limit guard study"};
  int runs = 200, jobs = int(std::max(1u, std::thread::hardware_concurrency()));
  unsigned long long seed = 1;
  app.add_option("--runs", runs, "Random starts per task");
  app.add_option("--seed", seed, "Seed of the random starts");
  app.add_option("--jobs", jobs, "Threads");
  JointGuardParams<double> guard;
  app.add_option("--pull-up-speed", guard.pull_up_speed, "Pull-up speed [m/s]");
  app.add_option("--pull-up-gain", guard.pull_up_gain, "Pull-up steering gain");
  app.add_option("--alignment", guard.pull_up_alignment, "Pull-up alignment [rad]");
  app.add_option("--release", guard.release_fraction, "Pull-up release fraction");
  app.add_option("--max-pull-up-time", guard.max_pull_up_time, "Pull-up time limit [s]");
  app.add_option("--block-time", guard.block_time, "Blocked time before a pull-up [s]");
  app.add_option("--block-factor", guard.block_factor, "Guard factor counted as blocked");
  app.add_option("--turn-fraction", guard.pull_up_turn_fraction, "Pull-up turn fraction");
  app.add_option("--approach-distance", guard.approach_distance, "Approach distance [chains]");
  app.add_option("--approach-offset", guard.approach_offset, "Approach offset [chains]");
  app.add_option("--predictive", guard.predictive_release, "Predictive release (set-point)");
  app.add_option("--horizon", guard.release_horizon, "Release rollout horizon [s]");
  app.add_option("--check-interval", guard.release_check_interval, "Release check interval [s]");
  std::string only;
  app.add_option("--task", only, "Only this task: parking or tracking");
  CLI11_PARSE(app, argc, argv);

  struct Study {
    const char* label;
    Scenario base;
    double window{0};  // [s] tracked within tolerance at least this long before the end
  };
  std::vector<Study> tasks{{"E2-like parking", load_scenario("e2a")},
                           {"E4 eight (paper)", load_scenario("e4")},
                           {"E4-like tall eight", load_scenario("e4")}};
  // The tall eight: E4's eight stretched to a_y = 2.0 m, so that its sharpest turn (at the x
  // extremes, kappa = 8 a_x / a_y^2) needs joint angles within the limits.
  std::get<LissajousTrajectory<double>>(tasks[2].base.reference).ay = 2.0;
  for (Study& t : tasks) {
    t.base.simulation.duration = 100;
    if (t.base.controller.vfo.task == ntrailer::Task::tracking) {
      t.window = 2 * 3.14159265358979 / std::get<LissajousTrajectory<double>>(t.base.reference).wy;
      t.base.simulation.duration = 100 + std::ceil(t.window);
    }
    t.base.joint_guard = guard;
    t.base.joint_guard.control_period = t.base.simulation.control_period;
  }
  if (only == "parking") tasks.erase(tasks.begin() + 1, tasks.end());
  if (only == "tracking") tasks.erase(tasks.begin());

  // What the reference itself needs: the largest steady-turn |beta_i| along it (tracking).
  for (const Study& t : tasks) {
    if (t.base.controller.vfo.task != ntrailer::Task::tracking) continue;
    const Vehicle<double> v = t.base.vehicle();
    ReferenceSampler<double> ref(t.base.reference, t.base.controller.vfo.sigma);
    double need = 0;
    for (double time = 0; time <= t.base.simulation.duration; time += 0.01) {
      const ReferenceSample<double> r = ref.sample(time);
      const double speed = r.velocity.norm();
      const double kappa =
          (r.velocity.x() * r.acceleration.y() - r.velocity.y() * r.acceleration.x()) /
          (speed * speed * speed);
      const SteadyTurn<double, kDynamic> turn =
          steady_turn(v, kappa, t.base.controller.vfo.sigma, 3.0);
      need = std::max(need, turn.feasible ? turn.beta.cwiseAbs().maxCoeff() : INFINITY);
    }
    std::printf("%s: its steady turns need |beta_i| up to %.2f rad\n", t.label, need);
  }
  std::printf("\n");

  std::printf(
      "| task | beta_max | controller | success | runs with violations | deadlocks | "
      "extra time (median) | extra path (median) |\n|---|---|---|---|---|---|---|---|\n");
  for (const Study& task : tasks) {
    // Random starts: the same for every configuration and limit.
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> U(-1, 1);
    std::vector<Scenario> starts;
    for (int k = 0; k < runs; ++k) {
      Scenario sc = task.base;
      const bool parking = sc.controller.vfo.task == ntrailer::Task::set_point;
      // Parking: anywhere around the goal, any heading. Tracking: near the reference's start,
      // heading within 0.8 rad of E4's initial 3.3 rad.
      sc.initial_posture = parking
                               ? Posture<double>{3.14159 * U(rng), 0.3 + 0.6 * U(rng), 0.6 * U(rng)}
                               : Posture<double>{3.3 + 0.8 * U(rng), 0.3 * U(rng), 0.3 * U(rng)};
      for (double& b : sc.initial_beta) b = 0.15 * U(rng);
      starts.push_back(sc);
    }
    for (double limit : {1.0, 0.6}) {
      std::vector<Outcome> plain;
      for (Config c : {Config::plain, Config::guard, Config::guard_pull_up}) {
        std::vector<Outcome> out(starts.size());
        std::atomic<int> next{0};
        std::vector<std::thread> pool;
        for (int j = 0; j < jobs; ++j)
          pool.emplace_back([&] {
            for (int k; (k = next++) < int(starts.size());)
              out[k] = run(configure(starts[k], limit, c), task.window);
          });
        for (auto& th : pool) th.join();
        if (c == Config::plain) plain = out;
        int ok = 0, viol = 0, dead = 0;
        std::vector<double> dt, dp;
        for (std::size_t k = 0; k < out.size(); ++k) {
          ok += out[k].success, viol += out[k].violated, dead += out[k].deadlock;
          if (out[k].success && plain[k].success) {
            dt.push_back(out[k].time - plain[k].time);
            dp.push_back(out[k].path - plain[k].path);
          }
        }
        char extra[64] = "n/a | n/a";
        if (!dt.empty())
          std::snprintf(extra, sizeof extra, "%+.1f s | %+.2f m", median(dt), median(dp));
        std::printf("| %s | %.1f | %s | %.1f %% | %d | %d | %s |\n", task.label, limit, name(c),
                    100.0 * ok / runs, viol, dead, extra);
        std::fflush(stdout);
      }
    }
  }
  return 0;
}
