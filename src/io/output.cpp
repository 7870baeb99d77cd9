#include <ntrailer/io/output.hpp>

#include <ntrailer/version.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ntrailer {
namespace fs = std::filesystem;

namespace {

void append_number(std::string& out, double v) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, res.ptr);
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
    // The same rule as PathFollower: pulling segments (sigma = sgn(L_hi) for all i) guide the
    // tractor.
    bool pulling = path.follower.tractor_guidance;
    for (int i = 0; i < model.trailer_count(); ++i)
      pulling = pulling && s.sigma * model.hitch_offsets()[i] > 0;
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
  const std::size_t cols = table.columns.size();
  std::string text;
  // Shortest round-trip doubles rarely exceed 24 characters with their separator.
  constexpr std::size_t kTypicalFieldWidth = 24;
  text.reserve((table.rows() + 1) * (cols + 1) * kTypicalFieldWidth);
  for (const std::string& c : table.columns) {
    text += c;
    text += ',';
  }
  text += table.mode.empty() ? "status\n" : "status,mode\n";
  for (std::size_t r = 0; r < table.rows(); ++r) {
    const double* row = table.values.data() + r * cols;
    for (std::size_t c = 0; c < cols; ++c) {
      append_number(text, row[c]);
      text += ',';
    }
    text += to_string(table.status[r]);
    if (!table.mode.empty()) {
      text += ',';
      text += to_string(table.mode[r]);
    }
    text += '\n';
  }
  return text;
}

void write_trajectory_csv(std::ostream& out, const TrajectoryTable& table) {
  const std::string text = trajectory_csv(table);
  out.write(text.data(), std::streamsize(text.size()));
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
  j["path_length"] = s.path_length;
  if (s.joint_limited) {
    json limits = json::array();
    for (const auto& t : sc.trailers) limits.push_back(t.joint_limit);
    j["joint_limits"] = {{"limits", limits},
                         {"violations", s.joint_limit_violations},
                         {"max_ratio", s.max_joint_limit_ratio},
                         {"guard", sc.joint_guard.guard},
                         {"recovery", sc.joint_guard.recovery},
                         {"guard_active_fraction", s.guard_active_fraction},
                         {"pull_ups", s.pull_ups},
                         {"pull_up_timeouts", s.pull_up_timeouts}};
  }
  j["status_counts"] = {{"ok", s.status_counts[0]},
                        {"goal_reached", s.status_counts[1]},
                        {"invalid_input", s.status_counts[2]},
                        {"numerical_failure", s.status_counts[3]}};
  j["final_state"] = s.final_state;
  j["warnings"] = sc.warnings;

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
  }
  return j.dump(2) + "\n";
}

namespace {

// Writes `text` to a temporary file next to `target`, flushed and synced; returns its path.
fs::path write_temporary(const fs::path& target, const std::string& text) {
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".partial-" + std::to_string(getpid()));
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw OutputError(tmp.string() + ": cannot be created: " + std::strerror(errno));
  const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size() &&
                  std::fflush(f) == 0 && fsync(fileno(f)) == 0;
  const int err = errno;
  if (std::fclose(f) != 0 || !ok) {
    std::remove(tmp.c_str());
    throw OutputError(tmp.string() + ": cannot be written: " + std::strerror(err));
  }
  return tmp;
}

// Gives the temporary file its final name. Without `overwrite` this is link(2), which fails
// atomically if the target appeared meanwhile (another run into the same directory).
void commit(const fs::path& tmp, const fs::path& target, bool overwrite, const std::string& dir) {
  const bool done = overwrite ? std::rename(tmp.c_str(), target.c_str()) == 0
                              : ::link(tmp.c_str(), target.c_str()) == 0;
  const int err = errno;
  std::remove(tmp.c_str());  // after a link, the temporary name; after a failure, the file
  if (done) return;
  if (!overwrite && err == EEXIST)
    throw OutputError(ErrorKind::refused,
                      dir + ": holds the files of an earlier run; pass --force to replace them");
  throw OutputError(target.string() + ": cannot be written: " + std::strerror(err));
}

// Makes the renames themselves durable.
void sync_directory(const fs::path& dir) {
  std::FILE* d = std::fopen(dir.c_str(), "r");
  if (!d) return;
  fsync(fileno(d));
  std::fclose(d);
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  const fs::path target(path);
  commit(write_temporary(target, text), target, true, target.parent_path().string());
}

void write_run(const std::string& dir, const Scenario& sc, const RunResult& result,
               bool overwrite) {
  const fs::path d(dir);
  const fs::path csv = d / "trajectory.csv", json = d / "summary.json";
  std::error_code ec;
  if (!overwrite && (fs::exists(csv, ec) || fs::exists(json, ec)))
    throw OutputError(ErrorKind::refused,
                      dir + ": holds the files of an earlier run; pass --force to replace them");
  fs::create_directories(d, ec);
  if (ec) throw OutputError(dir + ": cannot be created: " + ec.message());

  // Both texts are complete in memory, then both files are complete on disk under temporary
  // names, before either final name is touched: a failure leaves the earlier run as it was.
  const std::string csv_text = trajectory_csv(result.trajectory);
  const std::string json_text = summary_json(sc, result.summary);
  const fs::path csv_tmp = write_temporary(csv, csv_text);
  fs::path json_tmp;
  try {
    json_tmp = write_temporary(json, json_text);
  } catch (...) {
    std::remove(csv_tmp.c_str());
    throw;
  }
  try {
    commit(csv_tmp, csv, overwrite, dir);
  } catch (...) {
    std::remove(json_tmp.c_str());
    throw;
  }
  commit(json_tmp, json, overwrite, dir);
  sync_directory(d);
}

}  // namespace ntrailer
