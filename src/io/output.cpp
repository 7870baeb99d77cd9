#include <ntrailer/io/output.hpp>

#include <ntrailer/version.hpp>

#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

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

nlohmann::json reference_json(const Reference<double>& ref) {
  nlohmann::json j;
  if (const auto* sp = std::get_if<SetPoint<double>>(&ref)) {
    j["set_point"] = {{"theta", sp->posture.theta}, {"x", sp->posture.x}, {"y", sp->posture.y}};
  } else if (const auto* e = std::get_if<EllipseTrajectory<double>>(&ref)) {
    j["trajectory"] = {{"type", "ellipse"}, {"ax", e->ax}, {"ay", e->ay}, {"omega", e->omega},
                       {"phase", e->phase}, {"cx", e->cx}, {"cy", e->cy}};
  } else if (const auto* l = std::get_if<LissajousTrajectory<double>>(&ref)) {
    j["trajectory"] = {{"type", "lissajous"}, {"ax", l->ax}, {"ay", l->ay},
                       {"wx", l->wx},         {"wy", l->wy}, {"px", l->px},
                       {"py", l->py},         {"cx", l->cx}, {"cy", l->cy}};
  } else if (const auto* ln = std::get_if<LineTrajectory<double>>(&ref)) {
    j["trajectory"] = {{"type", "line"},
                       {"x0", ln->x0},
                       {"y0", ln->y0},
                       {"heading", ln->heading},
                       {"speed", ln->speed}};
  } else if (const auto* c = std::get_if<CircleTrajectory<double>>(&ref)) {
    j["trajectory"] = {{"type", "circle"},    {"cx", c->cx},       {"cy", c->cy},
                       {"radius", c->radius}, {"omega", c->omega}, {"phase", c->phase}};
  } else if (const auto* u = std::get_if<UnicycleTrajectory<double>>(&ref)) {
    nlohmann::json inputs = nlohmann::json::array();
    for (std::size_t i = 0; i < u->omega().knot_count(); ++i)
      inputs.push_back({u->omega().knots()[i], u->omega().values()[i], u->v().values()[i]});
    j["trajectory"] = {
        {"type", "unicycle"},
        {"start", {{"theta", u->start().theta}, {"x", u->start().x}, {"y", u->start().y}}},
        {"inputs", inputs}};
  } else if (const auto* m = std::get_if<SampledTrajectory<double>>(&ref)) {
    j["trajectory"] = {{"type", "samples"},
                       {"samples", m->sample_count()},
                       {"start_time", m->start_time()},
                       {"end_time", m->end_time()},
                       {"smoothing", m->smoothing()}};
  } else if (const auto* p = std::get_if<PathTrajectory<double>>(&ref)) {
    j["trajectory"] = {
        {"type", "path_segment"}, {"length", p->length()}, {"duration", p->duration()}};
  }
  return j;
}

nlohmann::json path_json(const PathScenario& path, const Vehicle<double>& model) {
  using nlohmann::json;
  json wps = json::array();
  for (const Waypoint<double>& w : path.plan.waypoints) {
    json x = {{"x", w.x}, {"y", w.y}};
    if (w.theta) x["theta"] = *w.theta;
    if (w.time) x["time"] = *w.time;
    wps.push_back(x);
  }
  const PathLimits<double>& l = path.follower.limits;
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
  return {{"waypoints", wps},
          {"timed", path.plan.timed},
          {"limits",
           {{"max_speed", l.max_speed},
            {"min_speed", l.min_speed},
            {"max_acceleration", l.max_acceleration},
            {"max_lateral_acceleration", number_or_null(l.max_lateral_acceleration)},
            {"max_curvature", number_or_null(l.max_curvature)},
            {"wheel_speed_fraction", l.wheel_speed_fraction},
            {"max_joint_angle", l.max_joint_angle},
            {"cusp_angle", l.cusp_angle},
            {"resolution", l.resolution},
            {"min_spacing", l.min_spacing}}},
          {"settle_timeout", path.follower.settle_timeout},
          {"segments", segs}};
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

namespace {
nlohmann::json guard_json(const JointGuardParams<double>& g) {
  return {{"guard", g.guard},
          {"recovery", g.recovery},
          {"block_factor", g.block_factor},
          {"block_time", g.block_time},
          {"release_fraction", g.release_fraction},
          {"pull_up_speed", g.pull_up_speed},
          {"max_pull_up_time", g.max_pull_up_time},
          {"pull_up_alignment", g.pull_up_alignment},
          {"pull_up_gain", g.pull_up_gain},
          {"pull_up_turn_fraction", g.pull_up_turn_fraction},
          {"reserve", g.reserve},
          {"approach_distance", g.approach_distance},
          {"approach_offset", g.approach_offset},
          {"predictive_release", g.predictive_release},
          {"release_horizon", g.release_horizon},
          {"release_check_interval", g.release_check_interval}};
}
}  // namespace

std::string joint_guard_json(const JointGuardParams<double>& guard) {
  return guard_json(guard).dump();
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

  json trailers = json::array();
  for (int i = 0; i < sc.trailer_count(); ++i)
    trailers.push_back({{"length", sc.trailers[i].length},
                        {"hitch_offset", sc.trailers[i].hitch_offset},
                        {"joint_limit", number_or_null(sc.trailers[i].joint_limit)}});
  j["vehicle"] = {{"tractor",
                   {{"wheel_radius", sc.tractor.wheel_radius},
                    {"wheel_base", sc.tractor.wheel_base},
                    {"max_wheel_speed", number_or_null(sc.tractor.max_wheel_speed)}}},
                  {"trailers", trailers}};
  const ControllerParams<double>& c = sc.controller;
  json ctl = {{"task", j["task"]},
              {"k_a", c.vfo.k_a},
              {"k_p", c.vfo.k_p},
              {"sigma", c.vfo.sigma},
              {"epsilon", c.vfo.epsilon}};
  if (!tracking) {
    ctl["eta"] = c.vfo.eta;
    ctl["w"] = c.w;
    ctl["delta"] = c.delta;
  }
  if (!sc.model_lengths.empty()) ctl["lengths"] = sc.model_lengths;
  if (!sc.model_hitch_offsets.empty()) ctl["hitch_offsets"] = sc.model_hitch_offsets;
  if (sc.has_joint_limits()) ctl["joint_guard"] = guard_json(sc.joint_guard);
  j["controller"] = ctl;
  j["reference"] = reference_json(sc.reference);
  if (sc.path && s.path) {
    const PathRunSummary& p = *s.path;
    j["task"] = "path";
    ctl["task"] = "path";
    ctl["eta"] = c.vfo.eta;
    ctl["w"] = c.w;
    ctl["delta"] = c.delta;
    j["controller"] = ctl;
    j["reference"] = {{"path", path_json(*sc.path, sc.controller_model())}};
    j["path"] = {{"segments", p.segments},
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

// The lock file of an output directory: held while a run's files are committed.
constexpr const char* kLockFile = ".ntrailer.lock";
// Paths longer than this are shortened in messages (PATH_MAX is 4096).
constexpr std::size_t kMaxQuotedPath = 240;

std::string shown(const fs::path& p) {
  return shorten(p.string(), kMaxQuotedPath);
}

std::string error_text(int err) {
  return std::strerror(err);
}

// Distinguishes the temporary files of two writers in one process (two threads, one directory).
std::atomic<unsigned long> g_temporary_serial{0};

// Writes `text` to a new temporary file next to `target`, synced; returns its path. A write
// error (EFBIG under a file-size limit, ENOSPC, EIO) removes the temporary file again.
fs::path write_temporary(const fs::path& target, const std::string& text) {
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".partial-" + std::to_string(getpid()) +
                        "-" + std::to_string(g_temporary_serial.fetch_add(1)));
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw OutputError(shown(target) + ": cannot be created: " + error_text(errno));
  int err = 0;
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      err = n < 0 ? errno : EIO;
      break;
    }
    done += std::size_t(n);
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw OutputError(shown(target) + ": cannot be written: " + error_text(err));
  }
  return tmp;
}

// Removes the temporary files still under their temporary names, on every way out.
struct Temporaries {
  std::vector<fs::path> paths;
  ~Temporaries() {
    for (const fs::path& p : paths) ::unlink(p.c_str());
  }
};

// flock(2) on DIR/.ntrailer.lock, released by the destructor (closing the descriptor). Two
// writers, in two processes or two threads, commit into one directory one after the other.
class DirectoryLock {
 public:
  explicit DirectoryLock(const fs::path& dir) {
    const fs::path path = dir / kLockFile;
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0666);
    if (fd_ < 0) throw OutputError(shown(dir) + ": cannot be written: " + error_text(errno));
    while (::flock(fd_, LOCK_EX) != 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd_);
      throw OutputError(shown(path) + ": cannot be locked: " + error_text(err));
    }
  }
  ~DirectoryLock() { ::close(fd_); }
  DirectoryLock(const DirectoryLock&) = delete;
  DirectoryLock& operator=(const DirectoryLock&) = delete;

 private:
  int fd_{-1};
};

// Makes the renames themselves durable.
void sync_directory(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  ::fsync(fd);
  ::close(fd);
}

// Takes away a directory that write_run made and then could not fill, unless another writer
// uses it meanwhile (its temporary files are there, or its run). Holds the lock meanwhile, so
// that the lock file is never removed under a writer that waits for it.
void remove_if_unused(const fs::path& dir) noexcept {
  try {
    const DirectoryLock lock(dir);
    for (const fs::directory_entry& e : fs::directory_iterator(dir))
      if (e.path().filename() != kLockFile) return;
    ::unlink((dir / kLockFile).c_str());
    ::rmdir(dir.c_str());
  } catch (...) {  // best effort: the failure being reported matters more
  }
}

OutputError earlier_run(const std::string& dir) {
  return OutputError(
      shown(dir) + ": holds the files of an earlier run; pass --force to replace them",
      OutputError::Kind::earlier_run);
}

bool exists_no_follow(const fs::path& p) {
  struct stat st {};
  return ::lstat(p.c_str(), &st) == 0;
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  const fs::path target(path);
  Temporaries tmp;
  tmp.paths.push_back(write_temporary(target, text));
  if (std::rename(tmp.paths[0].c_str(), target.c_str()) != 0)
    throw OutputError(shown(path) + ": cannot be written: " + error_text(errno));
}

void write_run(const std::string& dir, const Scenario& sc, const RunResult& result,
               bool overwrite) {
  const fs::path d(dir);
  // summary.json last: a directory holding it holds the rest of the same run.
  const fs::path targets[] = {d / "trajectory.csv", d / "scenario.yaml", d / "summary.json"};
  const auto holds_a_run = [&] {
    for (const fs::path& t : targets)
      if (exists_no_follow(t)) return true;
    return false;
  };
  if (!overwrite && holds_a_run()) throw earlier_run(dir);

  // Every text is complete in memory before anything is created on disk, so a failure to
  // build one leaves no directory behind.
  const std::string texts[] = {trajectory_csv(result.trajectory), scenario_to_yaml(sc),
                               summary_json(sc, result.summary)};
  std::error_code ec;
  const bool created = fs::create_directories(d, ec);
  if (ec) throw OutputError(shown(d) + ": cannot be created: " + ec.message());
  try {
    // All three files are complete on disk under temporary names before any final name is
    // touched: a write error leaves the earlier run as it was.
    Temporaries tmp;
    for (std::size_t i = 0; i < std::size(targets); ++i)
      tmp.paths.push_back(write_temporary(targets[i], texts[i]));

    const DirectoryLock lock(d);
    for (const fs::path& t : targets) {
      const fs::file_status st = fs::symlink_status(t, ec);
      if (fs::exists(st) && fs::is_directory(st))
        throw OutputError(shown(t) + ": is a directory; cannot be replaced");
    }
    if (overwrite) {
      // The earlier summary.json goes first: a crash between the renames leaves an incomplete
      // run (no summary.json), never one run's trajectory beside the other's summary.
      if (::unlink(targets[2].c_str()) != 0 && errno != ENOENT)
        throw OutputError(shown(targets[2]) + ": cannot be replaced: " + error_text(errno));
      for (std::size_t i = 0; i < std::size(targets); ++i)
        if (std::rename(tmp.paths[i].c_str(), targets[i].c_str()) != 0)
          throw OutputError(shown(targets[i]) + ": cannot be written: " + error_text(errno));
    } else {
      // Checked again under the lock; link(2) still refuses a file made by a writer that does
      // not take the lock, and what was linked before such a refusal is taken back.
      if (holds_a_run()) throw earlier_run(dir);
      for (std::size_t i = 0; i < std::size(targets); ++i) {
        if (::link(tmp.paths[i].c_str(), targets[i].c_str()) == 0) continue;
        const int err = errno;
        for (std::size_t k = 0; k < i; ++k) ::unlink(targets[k].c_str());
        if (err == EEXIST) throw earlier_run(dir);
        throw OutputError(shown(targets[i]) + ": cannot be written: " + error_text(err));
      }
    }
    sync_directory(d);
  } catch (...) {
    if (created) remove_if_unused(d);
    throw;
  }
}

}  // namespace ntrailer
