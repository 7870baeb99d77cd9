#include <ntrailer/io/output.hpp>
#include <ntrailer/plan/plan_output.hpp>

#include <ntrailer/io/dir_writer.hpp>
#include <ntrailer/io/metrics.hpp>
#include <ntrailer/io/recorder.hpp>

#include <ntrailer/version.hpp>

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

namespace ntrailer {
namespace fs = std::filesystem;

namespace {

// The longest shortest-round-trip double, "-2.2250738585072014e-308"; to_chars gets this much room.
constexpr std::size_t kMaxNumberChars = 24;
// trajectory.csv goes out in pieces of at least this size from one reused buffer: the text is
// never whole in memory, so its pages are neither faulted in nor copied twice (64 KiB stays in
// the L2 cache; write(2) is called about 75 times for E4's 4.7 MB).
constexpr std::size_t kCsvChunk = std::size_t{64} * 1024;

char* put_name(char* p, const char* name) noexcept {
  const std::size_t n = std::strlen(name);
  std::memcpy(p, name, n);
  return p + n;
}

// A table whose values, statuses and modes do not make whole rows of its columns is a defect of
// whoever filled it (a column declared and not recorded): refused, never written shifted.
void require_whole_rows(const TrajectoryTable& t) {
  const std::size_t rows = t.rows(), cols = t.columns.size();
  if (t.values.size() != rows * cols || (!t.mode.empty() && t.mode.size() != rows))
    throw Error(ErrorKind::logic, "trajectory table: " + std::to_string(t.values.size()) +
                                      " values and " + std::to_string(t.mode.size()) +
                                      " modes for " + std::to_string(rows) + " rows of " +
                                      std::to_string(cols) + " columns");
}

// Formats `table` as trajectory.csv and hands the text to emit(const char* data, std::size_t
// size) in order, in pieces of at least kCsvChunk bytes except the header and the last piece.
template <typename Emit>
void format_trajectory_csv(const TrajectoryTable& table, Emit&& emit) {
  require_whole_rows(table);
  const std::size_t cols = table.columns.size();
  const bool with_mode = !table.mode.empty();
  std::string header;
  for (const std::string& c : table.columns) {
    header += c;
    header += ',';
  }
  header += with_mode ? "status,mode\n" : "status\n";
  emit(header.data(), header.size());

  // Room for one more row after the chunk is full: every number and its comma, the longest
  // status and mode names of the table and their separators.
  std::size_t names = 0;
  for (const ControlStatus s : table.status) names = std::max(names, std::strlen(to_string(s)));
  std::size_t modes = 0;
  for (const GuardMode m : table.mode) modes = std::max(modes, std::strlen(to_string(m)));
  const std::size_t row_room = cols * (kMaxNumberChars + 1) + names + modes + 2;
  std::vector<char> buf(kCsvChunk + row_room);
  char* const begin = buf.data();
  char* const full = begin + kCsvChunk;
  char* p = begin;
  const double* v = table.values.data();
  for (std::size_t r = 0; r < table.rows(); ++r) {
    for (std::size_t c = 0; c < cols; ++c, ++v) {
      p = std::to_chars(p, p + kMaxNumberChars, *v).ptr;  // never short of room: see above
      *p++ = ',';
    }
    p = put_name(p, to_string(table.status[r]));
    if (with_mode) {
      *p++ = ',';
      p = put_name(p, to_string(table.mode[r]));
    }
    *p++ = '\n';
    if (p >= full) {
      emit(begin, std::size_t(p - begin));
      p = begin;
    }
  }
  if (p != begin) emit(begin, std::size_t(p - begin));
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}
template <typename T>
nlohmann::json optional_json(const std::optional<T>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

// What a path plan is made of (derived at load time, not part of the scenario): its segments
// and the guidance of each.
nlohmann::json plan_json(const PathScenario& path, const Vehicle<double>& model) {
  using nlohmann::json;
  json segs = json::array();
  for (const PathSegment<double>& s : path.plan.segments) {
    // PathFollower's rule: pulling segments (sigma = sgn(L_hi) for all i) guide the tractor.
    const bool pulling =
        segment_guidance(s.sigma, model, path.follower.tractor_guidance) == Guidance::tractor;
    segs.push_back({{"sigma", s.sigma},
                    {"guidance", pulling ? "tractor" : "last_trailer"},
                    {"first_waypoint", s.first_waypoint},
                    {"last_waypoint", s.last_waypoint},
                    {"length", s.trajectory.length()},
                    {"duration", s.trajectory.duration()},
                    {"max_speed", s.max_speed},
                    {"max_curvature", s.max_curvature},
                    {"end", {{"theta", s.end.theta}, {"x", s.end.x}, {"y", s.end.y}}}});
  }
  return {{"timed", path.plan.timed}, {"segments", segs}};
}

}  // namespace

std::string trajectory_csv(const TrajectoryTable& table) {
  std::string text;
  // Shortest round-trip doubles rarely exceed 24 characters with their separator.
  constexpr std::size_t kTypicalFieldWidth = 24;
  text.reserve((table.rows() + 1) * (table.columns.size() + 1) * kTypicalFieldWidth);
  format_trajectory_csv(table, [&](const char* data, std::size_t n) { text.append(data, n); });
  return text;
}

void write_trajectory_csv(std::ostream& out, const TrajectoryTable& table) {
  format_trajectory_csv(
      table, [&](const char* data, std::size_t n) { out.write(data, std::streamsize(n)); });
}

std::string joint_guard_json(const JointGuardParams<double>& guard) {
  Scenario sc;
  sc.joint_guard = guard;
  return nlohmann::json::parse(scenario_to_json(sc))["controller"]["joint_guard"].dump();
}

std::string summary_json(const Scenario& sc, const RunSummary& s) {
  using nlohmann::json;
  const bool tracking = s.task == Task::tracking;
  json j;
  j["ntrailer_version"] = kVersion;
  j["name"] = s.name;
  j["controller_type"] = to_string(s.controller);
  j["description"] = sc.description;
  j["task"] = tracking ? "tracking" : "set_point";
  j["sigma"] = s.sigma;
  j["trailers"] = s.trailers;
  j["duration"] = s.duration;
  j["control_period"] = sc.simulation.control_period;
  j["substeps"] = sc.simulation.substeps;
  j["samples"] = s.samples;
  j["converged"] = s.converged;
  j["convergence_time"] = optional_json(s.convergence_time);
  j["convergence_bound"] = tracking ? sc.summary.tracking_tolerance : sc.controller.delta;
  j["final_error_norm"] = s.final_error_norm;
  j["final_error"] = {
      {"e_theta", s.final_error[0]}, {"e_x", s.final_error[1]}, {"e_y", s.final_error[2]}};
  j["max_abs_beta"] = s.max_abs_beta;
  j["folding_angle"] = s.folding_angle;
  j["folded"] = s.folded;
  j["folded_joints"] = s.folded_joints;
  j["max_abs_omega_0"] = s.max_abs_omega_0;
  j["max_abs_v_0"] = s.max_abs_v_0;
  j["max_abs_wheel_speed"] = s.max_abs_wheel_speed;
  j["omega_0_max"] = number_or_null(s.omega_0_max);
  j["v_0_max"] = number_or_null(s.v_0_max);
  j["max_wheel_speed"] = number_or_null(s.max_wheel_speed);
  j["saturation_fraction"] = s.saturation_fraction;
  j["tractor_reversals"] = s.tractor_reversals;
  j["omega_0_variation"] = s.omega_0_variation;
  if (s.rms_estimation_position_error) {
    j["rms_estimation_position_error"] = *s.rms_estimation_position_error;
    j["rms_estimation_orientation_error"] = optional_json(s.rms_estimation_orientation_error);
    j["max_estimation_position_error"] = optional_json(s.max_estimation_position_error);
    j["rms_omega_0_feedback_error"] = optional_json(s.rms_omega_0_feedback_error);
    j["rms_omega_0c_feedback_error"] = optional_json(s.rms_omega_0c_feedback_error);
    j["seed"] = sc.testbed.seed;
  }
  if (tracking) {
    j["settling_time"] = optional_json(s.settling_time);
    j["rms_position_error"] = optional_json(s.rms_position_error);
    j["rms_orientation_error"] = optional_json(s.rms_orientation_error);
    j["max_position_error"] = optional_json(s.max_position_error);
  }
  if (s.evaluation_window) {
    j["evaluation_window"] = *s.evaluation_window;
    j["window_max_position_error"] = optional_json(s.window_max_position_error);
  }
  if (s.goal_error_norm) j["goal_error_norm"] = *s.goal_error_norm;
  // Every figure of the metrics table under the name runs.csv and comparison.csv give it.
  json metrics = json::object();
  const RunMetrics m = run_metrics(s);
  for (const MetricInfo& info : metric_table())
    metrics[info.name] = json::parse(metric_json(info, m));
  j["metrics"] = metrics;
  j["path_length"] = s.path_length;
  if (s.joint_limited) {
    json limits = json::array();
    for (const auto& t : sc.trailers) limits.push_back(t.joint_limit);
    j["joint_limits"] = {{"limits", limits},
                         {"violations", s.joint_limit_violations},
                         {"max_ratio", s.max_joint_limit_ratio}};
    if (sc.has_joint_guard()) {  // else NMPC: its guard figures were never recorded
      json& b = j["joint_limits"];
      b["guard"] = sc.joint_guard.guard;
      b["recovery"] = sc.joint_guard.recovery;
      b["guard_active_fraction"] = s.guard_active_fraction;
      b["pull_ups"] = s.pull_ups;
      b["pull_up_timeouts"] = s.pull_up_timeouts;
    } else {
      j["joint_limits"]["held_by"] = "nmpc_constraints";
    }
  }
  j["status_counts"] = {{"ok", s.status_counts[0]},
                        {"goal_reached", s.status_counts[1]},
                        {"invalid_input", s.status_counts[2]},
                        {"numerical_failure", s.status_counts[3]}};
  if (s.solver) {
    json counts = json::object();
    for (int k = 0; k < kSolverStatusCount; ++k)
      counts[to_string(SolverStatus(k))] = s.solver->status_counts[k];
    j["solver"] = {{"status_counts", counts},
                   {"max_iterations", s.solver->max_iterations},
                   {"mean_iterations", s.solver->mean_iterations},
                   {"fallbacks", s.solver->failures()},
                   {"budget_fallbacks", s.solver->budget_fallbacks},
                   {"all_fell_back", s.solver->all_fell_back()},
                   {"failure", s.solver->failure() ? json(s.solver->failure()) : json(nullptr)}};
  }
  j["final_state"] = s.final_state;
  j["warnings"] = sc.warnings;
  // trajectory.csv's header, each column with its unit and meaning, in the file's order.
  json columns = json::array();
  for (const ColumnInfo& c : trajectory_column_info(sc))
    columns.push_back({{"name", c.name}, {"unit", c.unit}, {"meaning", c.meaning}});
  j["columns"] = columns;

  // The whole resolved scenario, as scenario.yaml holds it: the run directory describes itself.
  const json scenario = json::parse(scenario_to_json(sc));
  j["scenario"] = scenario;
  if (sc.path && s.path) {
    const PathRunSummary& p = *s.path;
    j["task"] = "path";
    j["path"] = {{"plan", plan_json(*sc.path, sc.controller_model())},
                 {"segments", p.segments},
                 {"cusps_passed", p.cusps_passed},
                 {"cusp_timeouts", p.cusp_timeouts},
                 {"goal_reached", p.goal_reached},
                 {"goal_time", optional_json(p.goal_time)},
                 {"length", p.length},
                 {"planned_duration", p.planned_duration},
                 {"max_reference_speed", p.max_reference_speed},
                 {"max_abs_v_N", p.max_abs_v_N},
                 {"tracking_samples", p.tracking_samples},
                 {"rms_tracking_error", p.rms_tracking_error},
                 {"max_tracking_error", p.max_tracking_error},
                 {"rms_tracking_orientation_error", p.rms_tracking_orientation_error},
                 {"end_errors", p.end_errors}};
    // A planned path (reference.plan): the planner's figures, planning_time among them.
    if (sc.path->planned) j["path"]["planner"] = json::parse(plan_figures_json(*sc.path->planned));
  }
  return j.dump(2) + "\n";
}

const std::vector<std::string>& run_files() {
  // model.xml (the physics plant's MJCF) and plan.csv (a planned path) only where the run has
  // them, but owned by every run: a run replacing a physics or planned run takes them away.
  static const std::vector<std::string> files{"trajectory.csv", "scenario.yaml", "summary.json",
                                              "model.xml", "plan.csv"};
  return files;
}

void stage_run(DirectoryWriter& w, const std::string& relative, const Scenario& sc,
               const RunResult& result) {
  // The texts that can fail to build are complete in memory before anything is staged;
  // trajectory.csv is formatted straight into its staged file in chunks (formatting numbers
  // cannot fail, and the 4.7 MB of E4 never have to be whole in memory).
  const std::string yaml = scenario_to_yaml(sc), json = summary_json(sc, result.summary);
  require_whole_rows(result.trajectory);
  const fs::path rel(relative);
  StagedFile csv(w.stage_path((rel / "trajectory.csv").string()),
                 (fs::path(w.dir()) / rel / "trajectory.csv").string());
  format_trajectory_csv(result.trajectory,
                        [&](const char* data, std::size_t n) { csv.write(data, n); });
  csv.close();
  w.write((rel / "scenario.yaml").string(), yaml);
  if (sc.plant.model == PlantModel::mujoco)
    w.write((rel / "model.xml").string(), plant_model_xml(sc.vehicle(), sc.plant));
  if (sc.path && sc.path->planned)
    w.write((rel / "plan.csv").string(), plan_csv(sc.controller_model(), *sc.path->planned));
  w.write((rel / "summary.json").string(), json);
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_file(path, text, true);
}

void write_run(const std::string& dir, const Scenario& sc, const RunResult& result,
               bool overwrite) {
  // A failure before the commit leaves the earlier contents, and no directory the writer made.
  DirectoryWriter w(dir, run_writer_options(overwrite));
  stage_run(w, "", sc, result);
  w.commit();
}

DirectoryWriterOptions run_writer_options(bool overwrite) {
  DirectoryWriterOptions o;
  o.owned = run_files();
  o.earlier = overwrite ? EarlierResults::replace : EarlierResults::refuse;
  o.earlier_message = "holds the files of an earlier run; pass --force to replace them";
  return o;
}

}  // namespace ntrailer
