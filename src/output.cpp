#include <ntrailer/output.hpp>

#include <ntrailer/version.hpp>

#include <nlohmann/json.hpp>

#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

namespace ntrailer {
namespace fs = std::filesystem;

namespace {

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
  }
  return j;
}

}  // namespace

namespace {

std::string csv_header(const TrajectoryTable& table) {
  std::string header;
  for (const std::string& c : table.columns) {
    header += c;
    header += ',';
  }
  header += "status\n";
  return header;
}

// Upper bound of one CSV row: a shortest round-trip double has at most 24 characters, a status
// name fewer than 24; each field is followed by its separator.
std::size_t csv_row_bound(const TrajectoryTable& table) {
  constexpr std::size_t kMaxNumber = 24, kMaxStatus = 24;
  return (kMaxNumber + 1) * table.columns.size() + kMaxStatus + 1;
}

// Rows [first, last) formatted with to_chars straight into p, which has room for
// (last - first) * csv_row_bound(table) characters; returns the end of what was written.
char* format_csv_rows(const TrajectoryTable& table, std::size_t first, std::size_t last, char* p,
                      char* const end) {
  const std::size_t cols = table.columns.size();
  for (std::size_t r = first; r < last; ++r) {
    const double* row = table.values.data() + r * cols;
    for (std::size_t c = 0; c < cols; ++c) {
      p = std::to_chars(p, end, row[c]).ptr;
      *p++ = ',';
    }
    for (const char* name = to_string(table.status[r]); *name; ++name) *p++ = *name;
    *p++ = '\n';
  }
  return p;
}

// Writes `path` through a temporary file in the same directory and a rename; produce(FILE*)
// writes the content and returns false on a write error.
template <typename Produce>
void write_atomically(const std::string& path, Produce&& produce) {
  const fs::path target(path);
  const fs::path tmp = target.parent_path() /
                       ("." + target.filename().string() + ".partial-" + std::to_string(getpid()));
  {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw OutputError(tmp.string() + ": cannot be created: " + std::strerror(errno));
    const bool ok = produce(f) && std::fflush(f) == 0 && fsync(fileno(f)) == 0;
    const int err = errno;
    if (std::fclose(f) != 0 || !ok) {
      std::remove(tmp.c_str());
      throw OutputError(tmp.string() + ": cannot be written: " + std::strerror(err));
    }
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw OutputError(path + ": cannot be written: " + std::strerror(err));
  }
}

}  // namespace

std::string trajectory_csv(const TrajectoryTable& table) {
  const std::string header = csv_header(table);
  std::string text(header.size() + table.rows() * csv_row_bound(table), '\0');
  char* p = std::copy(header.begin(), header.end(), text.data());
  p = format_csv_rows(table, 0, table.rows(), p, text.data() + text.size());
  text.resize(std::size_t(p - text.data()));
  return text;
}

void write_trajectory_csv(std::ostream& out, const TrajectoryTable& table) {
  const std::string text = trajectory_csv(table);
  out.write(text.data(), std::streamsize(text.size()));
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
  if (tracking) {
    j["settling_time"] = optional_json(s.settling_time);
    j["rms_position_error"] = optional_json(s.rms_position_error);
    j["rms_orientation_error"] = optional_json(s.rms_orientation_error);
    j["max_position_error"] = optional_json(s.max_position_error);
  }
  j["status_counts"] = {{"ok", s.status_counts[0]},
                        {"goal_reached", s.status_counts[1]},
                        {"invalid_input", s.status_counts[2]},
                        {"numerical_failure", s.status_counts[3]}};
  j["final_state"] = s.final_state;

  json trailers = json::array();
  for (int i = 0; i < sc.trailer_count(); ++i)
    trailers.push_back(
        {{"length", sc.trailers[i].length}, {"hitch_offset", sc.trailers[i].hitch_offset}});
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
  j["controller"] = ctl;
  j["reference"] = reference_json(sc.reference);
  return j.dump(2) + "\n";
}

void write_file_atomically(const std::string& path, const std::string& text) {
  write_atomically(path, [&](std::FILE* f) {
    return std::fwrite(text.data(), 1, text.size(), f) == text.size();
  });
}

void write_run(const std::string& dir, const Scenario& sc, const RunResult& result,
               bool overwrite) {
  const fs::path d(dir);
  const fs::path csv = d / "trajectory.csv", json = d / "summary.json";
  std::error_code ec;
  if (!overwrite && (fs::exists(csv, ec) || fs::exists(json, ec)))
    throw OutputError(dir + ": holds the files of an earlier run; pass --force to replace them");
  fs::create_directories(d, ec);
  if (ec) throw OutputError(dir + ": cannot be created: " + ec.message());

  // summary.json's text is complete before either file is touched; trajectory.csv (megabytes
  // for a long run) is formatted in chunks straight into its temporary file, which is renamed
  // only when complete, so a reader still never sees half a file.
  const std::string json_text = summary_json(sc, result.summary);
  const TrajectoryTable& table = result.trajectory;
  write_atomically(csv.string(), [&](std::FILE* f) {
    const std::string header = csv_header(table);
    if (std::fwrite(header.data(), 1, header.size(), f) != header.size()) return false;
    constexpr std::size_t kChunkBytes = 64 * 1024;
    const std::size_t row_bound = csv_row_bound(table);
    const std::size_t rows_per_chunk = std::max<std::size_t>(1, kChunkBytes / row_bound);
    std::vector<char> chunk(rows_per_chunk * row_bound);
    for (std::size_t first = 0; first < table.rows(); first += rows_per_chunk) {
      const std::size_t last = std::min(table.rows(), first + rows_per_chunk);
      const char* end =
          format_csv_rows(table, first, last, chunk.data(), chunk.data() + chunk.size());
      const std::size_t n = std::size_t(end - chunk.data());
      if (std::fwrite(chunk.data(), 1, n, f) != n) return false;
    }
    return true;
  });
  write_file_atomically(json.string(), json_text);
}

}  // namespace ntrailer
