#include <ntrailer/io/metrics.hpp>

#include <ntrailer/core/error.hpp>
#include <ntrailer/io/input.hpp>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace ntrailer {

namespace {

const char* const kFailureNames[kFailureCount] = {"",
                                                  "folded",
                                                  "limit_violated",
                                                  "solver_failure",
                                                  "budget_exceeded",
                                                  "goal_not_reached",
                                                  "not_converged",
                                                  "tracking_error"};

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

using S = RunSummary;
using M = RunMetrics;

std::optional<double> max_beta(const S& s) {
  double b = 0;
  for (double v : s.max_abs_beta) b = std::max(b, v);
  return b;
}

// The rows, in the order of the tables' columns. `applies` names the runs that have the figure;
// the others leave its cell empty (JSON null). Adding a figure: a member of RunMetrics and a
// row here; every table then has it (docs/outputs.md lists them from the same words).
const std::vector<MetricInfo> kMetrics{
    {"success", "1", "1 when the run meets the success rule of its task kind (success_rule)", "all",
     &M::success, [](const S& s, M& m) { m.success = succeeded(s); }},
    {"failure", "",
     "the first reason the run is not a success: folded, limit_violated, solver_failure, "
     "budget_exceeded, goal_not_reached, not_converged, tracking_error; empty for a success",
     "all", &M::failure, [](const S& s, M& m) { m.failure = failure_of(s); }},
    {"converged", "1",
     "set-point: ||W e|| <= delta from some instant to the end; tracking: the position error "
     "<= summary.tracking_tolerance from some instant to the end; path: the goal reached "
     "(the controller's report)",
     "all", &M::converged, [](const S& s, M& m) { m.converged = s.converged; }},
    {"convergence_time", "s", "the first instant from which `converged` holds (path: the goal's)",
     "converged runs", &M::convergence_time,
     [](const S& s, M& m) { m.convergence_time = s.convergence_time; }},
    {"final_error_norm", "1", "||W e|| at the last instant (Eq. 17)", "all", &M::final_error_norm,
     [](const S& s, M& m) { m.final_error_norm = s.final_error_norm; }},
    {"final_e_theta", "rad", "e_theta at the last instant", "all", &M::final_e_theta,
     [](const S& s, M& m) { m.final_e_theta = s.final_error[0]; }},
    {"final_e_x", "m", "e_x at the last instant", "all", &M::final_e_x,
     [](const S& s, M& m) { m.final_e_x = s.final_error[1]; }},
    {"final_e_y", "m", "e_y at the last instant", "all", &M::final_e_y,
     [](const S& s, M& m) { m.final_e_y = s.final_error[2]; }},
    {"max_abs_beta", "rad", "the largest |beta_i| over time and joints", "all", &M::max_abs_beta,
     [](const S& s, M& m) { m.max_abs_beta = *max_beta(s); }},
    {"folded", "1", "1 when some joint went beyond summary.folding_angle", "all", &M::folded,
     [](const S& s, M& m) { m.folded = s.folded; }},
    {"saturation_fraction", "1", "share of instants whose command was scaled (k_s < 1, Eq. 38)",
     "all", &M::saturation_fraction,
     [](const S& s, M& m) { m.saturation_fraction = s.saturation_fraction; }},
    {"max_abs_omega_0", "rad/s", "the largest |omega_0| of the applied command", "all",
     &M::max_abs_omega_0, [](const S& s, M& m) { m.max_abs_omega_0 = s.max_abs_omega_0; }},
    {"omega_0_variation", "rad/s^2", "total variation of omega_0 per second", "all",
     &M::omega_0_variation, [](const S& s, M& m) { m.omega_0_variation = s.omega_0_variation; }},
    {"tractor_reversals", "1", "sign changes of v_0 (instants with |v_0| > 1e-4 m/s)", "all",
     &M::tractor_reversals, [](const S& s, M& m) { m.tractor_reversals = s.tractor_reversals; }},
    {"failed_steps", "1", "instants with status invalid_input or numerical_failure", "all",
     &M::failed_steps, [](const S& s, M& m) { m.failed_steps = long(failed_steps(s)); }},
    {"rms_position_error", "m",
     "RMS position error ||e*|| after the settling time (tracking: t >= summary.settling_time; "
     "path: over the tracking instants)",
     "tracking, path", &M::rms_position_error,
     [](const S& s, M& m) { m.rms_position_error = s.rms_position_error; }},
    {"rms_estimation_position_error", "m",
     "RMS over all instants of the outer loop's position feedback error (estimate - truth)",
     "testbed", &M::rms_estimation_position_error,
     [](const S& s, M& m) { m.rms_estimation_position_error = s.rms_estimation_position_error; }},
    {"rms_estimation_orientation_error", "rad",
     "RMS over all instants of the outer loop's orientation feedback error", "testbed",
     &M::rms_estimation_orientation_error,
     [](const S& s, M& m) {
       m.rms_estimation_orientation_error = s.rms_estimation_orientation_error;
     }},
    {"rms_omega_0_feedback_error", "rad/s",
     "RMS of omega_0 minus what the controller commands from the true posture", "testbed",
     &M::rms_omega_0_feedback_error,
     [](const S& s, M& m) { m.rms_omega_0_feedback_error = s.rms_omega_0_feedback_error; }},
    {"rms_omega_0c_feedback_error", "rad/s", "the same before scaling (u_0c, Eq. 20)", "testbed",
     &M::rms_omega_0c_feedback_error,
     [](const S& s, M& m) { m.rms_omega_0c_feedback_error = s.rms_omega_0c_feedback_error; }},
    {"max_position_error", "m",
     "the largest position error ||e*|| over the instants rms_position_error is taken over",
     "tracking, path", &M::max_position_error,
     [](const S& s, M& m) { m.max_position_error = s.max_position_error; }},
    {"window_max_position_error", "m",
     "the largest position error ||e*|| over the evaluation window (the reference's last full "
     "period, or summary.evaluation_window): what tracking success is judged by",
     "tracking", &M::window_max_position_error,
     [](const S& s, M& m) { m.window_max_position_error = s.window_max_position_error; }},
    {"goal_error_norm", "1",
     "||W e|| against the path's goal at the last instant: what path success is judged by", "path",
     &M::goal_error_norm, [](const S& s, M& m) { m.goal_error_norm = s.goal_error_norm; }},
    {"joint_limit_violations", "1", "instants with some |beta_i| above its joint limit",
     "all (0 without joint limits)", &M::joint_limit_violations,
     [](const S& s, M& m) { m.joint_limit_violations = long(s.joint_limit_violations); }},
    {"solver_failures", "1",
     "NMPC instants whose solve failed and fell back (shifted plan or zero)",
     "all (0 but for controller.type nmpc)", &M::solver_failures,
     [](const S& s, M& m) { m.solver_failures = s.solver ? long(s.solver->failures()) : 0; }},
};

[[noreturn]] void bad_cell(const MetricInfo& m, const char* rule, const std::string& cell) {
  throw Error(ErrorKind::invalid_input, m.name, rule, "'" + one_line(shorten(cell)) + "'");
}

// The whole cell, finite (parse_number_cell: no "nan", "inf" or "1.01garbage").
double read_double(const MetricInfo& m, const std::string& cell) {
  const std::optional<double> v = parse_number_cell(cell);
  if (!v) bad_cell(m, "must be a finite number", cell);
  return *v;
}

}  // namespace

const char* to_string(RunKind kind) noexcept {
  switch (kind) {
    case RunKind::set_point:
      return "set_point";
    case RunKind::tracking:
      return "tracking";
    case RunKind::path:
      return "path";
  }
  return "?";
}

RunKind run_kind(const RunSummary& s) noexcept {
  if (s.path) return RunKind::path;
  return s.task == Task::tracking ? RunKind::tracking : RunKind::set_point;
}

const char* to_string(Failure f) noexcept {
  const int i = int(f);
  return i >= 0 && i < kFailureCount ? kFailureNames[i] : "?";
}

std::optional<Failure> parse_failure(const std::string& name) noexcept {
  for (int i = 0; i < kFailureCount; ++i)
    if (name == kFailureNames[i]) return Failure(i);
  return std::nullopt;
}

std::size_t failed_steps(const RunSummary& s) noexcept {
  return s.status_counts[int(ControlStatus::invalid_input)] +
         s.status_counts[int(ControlStatus::numerical_failure)];
}

Failure failure_of(const RunSummary& s) noexcept {
  if (s.folded) return Failure::folded;
  if (s.joint_limit_violations > 0) return Failure::limit_violated;
  if (failed_steps(s) > 0 || (s.solver && s.solver->failures() > 0)) return Failure::solver_failure;
  if (s.solver && s.solver->status_counts[int(SolverStatus::time_cap)] > 0)
    return Failure::budget_exceeded;
  switch (run_kind(s)) {
    case RunKind::set_point:
      return s.converged ? Failure::none : Failure::not_converged;
    case RunKind::tracking:
      // A NaN error fails too: the comparison is written so that only a number within holds.
      return s.window_max_position_error && *s.window_max_position_error <= s.tolerance
                 ? Failure::none
                 : Failure::tracking_error;
    case RunKind::path:
      return s.goal_error_norm && *s.goal_error_norm <= s.tolerance ? Failure::none
                                                                    : Failure::goal_not_reached;
  }
  return Failure::none;
}

const char* success_rule() noexcept {
  return "no fold, no joint-limit violation, no failed step or solve, no exceeded CPU budget; "
         "set-point: ||W e|| <= delta from some instant to the end; tracking: the largest "
         "position error over the evaluation window (the reference's last full period, or "
         "summary.evaluation_window) <= summary.tracking_tolerance; path: ||W e|| against the "
         "goal <= delta at the end";
}

const std::vector<MetricInfo>& metric_table() {
  return kMetrics;
}

RunMetrics run_metrics(const RunSummary& s) {
  RunMetrics m;
  for (const MetricInfo& info : kMetrics) info.compute(s, m);
  return m;
}

std::string metric_cell(const MetricInfo& info, const RunMetrics& m) {
  return std::visit(Overloaded{[&](bool M::*p) { return std::string(m.*p ? "1" : "0"); },
                               [&](long M::*p) { return std::to_string(m.*p); },
                               [&](double M::*p) { return format_number(m.*p); },
                               [&](std::optional<double> M::*p) {
                                 return (m.*p) ? format_number(*(m.*p)) : std::string();
                               },
                               [&](Failure M::*p) { return std::string(to_string(m.*p)); }},
                    info.member);
}

void read_metric_cell(const MetricInfo& info, const std::string& cell, RunMetrics& m) {
  std::visit(Overloaded{[&](bool M::*p) {
                          if (cell != "0" && cell != "1") bad_cell(info, "must be 0 or 1", cell);
                          m.*p = cell == "1";
                        },
                        [&](long M::*p) {
                          const std::optional<long long> v =
                              parse_integer_cell(cell, 0, std::numeric_limits<long>::max());
                          if (!v) bad_cell(info, "must be an integer", cell);
                          m.*p = long(*v);
                        },
                        [&](double M::*p) { m.*p = read_double(info, cell); },
                        [&](std::optional<double> M::*p) {
                          if (cell.empty()) {
                            m.*p = std::nullopt;
                          } else {
                            const std::optional<double> v = parse_number_cell(cell);
                            if (!v) bad_cell(info, "must be a finite number or empty", cell);
                            m.*p = v;
                          }
                        },
                        [&](Failure M::*p) {
                          const std::optional<Failure> f = parse_failure(cell);
                          if (!f) bad_cell(info, "must name a failure reason or be empty", cell);
                          m.*p = *f;
                        }},
             info.member);
}

std::optional<double> metric_number(const MetricInfo& info, const RunMetrics& m) {
  return std::visit(Overloaded{[&](bool M::*p) { return std::optional<double>(m.*p ? 1.0 : 0.0); },
                               [&](long M::*p) { return std::optional<double>(double(m.*p)); },
                               [&](double M::*p) { return std::optional<double>(m.*p); },
                               [&](std::optional<double> M::*p) { return m.*p; },
                               [&](Failure M::*) { return std::optional<double>(); }},
                    info.member);
}

std::string metric_json(const MetricInfo& info, const RunMetrics& m) {
  const auto number = [](double v) {
    return std::isfinite(v) ? format_number(v) : std::string("null");
  };
  return std::visit(Overloaded{[&](bool M::*p) { return std::string(m.*p ? "true" : "false"); },
                               [&](long M::*p) { return std::to_string(m.*p); },
                               [&](double M::*p) { return number(m.*p); },
                               [&](std::optional<double> M::*p) {
                                 return (m.*p) ? number(*(m.*p)) : std::string("null");
                               },
                               [&](Failure M::*p) {
                                 return m.*p == Failure::none
                                            ? std::string("null")
                                            : "\"" + std::string(to_string(m.*p)) + "\"";
                               }},
                    info.member);
}

std::vector<std::string> metric_names() {
  std::vector<std::string> names;
  for (const MetricInfo& m : kMetrics) names.emplace_back(m.name);
  return names;
}

RunMetrics read_metric_cells(const std::vector<std::string>& header,
                             const std::vector<std::string>& cells) {
  RunMetrics m;
  for (const MetricInfo& info : kMetrics) {
    const auto at = std::find(header.begin(), header.end(), info.name);
    if (at == header.end() || std::size_t(at - header.begin()) >= cells.size())
      throw Error(ErrorKind::invalid_input, std::string(info.name) + ": column missing");
    read_metric_cell(info, cells[std::size_t(at - header.begin())], m);
  }
  return m;
}

std::optional<double> reference_period(const Scenario& sc) {
  constexpr double two_pi = 2 * Constants<double>::pi();
  if (sc.path) return std::nullopt;
  if (const auto* e = std::get_if<EllipseTrajectory<double>>(&sc.reference_spec))
    return two_pi / std::abs(e->omega);
  if (const auto* c = std::get_if<CircleTrajectory<double>>(&sc.reference_spec))
    return two_pi / std::abs(c->omega);
  if (const auto* l = std::get_if<LissajousTrajectory<double>>(&sc.reference_spec)) {
    // w_x / w_y = p / q with the least q <= 1000: x repeats after p turns, y after q.
    constexpr int kMaxDenominator = 1000;
    const double ratio = std::abs(l->wx / l->wy);
    for (int q = 1; q <= kMaxDenominator; ++q) {
      const double p = std::round(ratio * q);
      if (p >= 1 && std::abs(ratio * q - p) <= 1e-9 * q * std::max(1.0, ratio))
        return two_pi * p / std::abs(l->wx);
    }
  }
  return std::nullopt;
}

std::optional<double> evaluation_window(const Scenario& sc) {
  if (sc.path || sc.controller.vfo.task != Task::tracking) return std::nullopt;
  const double duration = sc.simulation.duration;
  if (sc.summary.evaluation_window) return std::min(*sc.summary.evaluation_window, duration);
  // The last full period only when it lies after the settling time: a window reaching into the
  // approach would judge the transient, not the tracking.
  const double settled = std::max(0.0, duration - sc.summary.settling_time.value_or(duration / 2));
  if (const std::optional<double> period = reference_period(sc); period && *period <= settled)
    return *period;
  return settled;
}

}  // namespace ntrailer
