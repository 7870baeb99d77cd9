// plan.csv and `ntrailer plan`'s directory (include/ntrailer/plan/plan_output.hpp).
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/io/output.hpp>
#include <ntrailer/plan/plan_output.hpp>

#include <nlohmann/json.hpp>

#include <charconv>
#include <filesystem>

namespace ntrailer {
namespace {

namespace fs = std::filesystem;

void append_number(std::string& out, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

nlohmann::json figures(const PlanResult& p) {
  return {{"planning_time", p.cpu_time},
          {"expansions", p.expansions},
          {"cusps", p.cusps},
          {"length", p.length},
          {"samples", p.states.size()},
          {"waypoints", p.waypoints.size()},
          {"shot", p.shot}};
}

}  // namespace

std::string plan_csv(const Vehicle<double>& model, const PlanResult& plan) {
  const int n = model.trailer_count();
  std::string out = "s,direction,segment";
  for (int i = 1; i <= n; ++i) out += ",beta_" + std::to_string(i);
  out += ",theta_N,x_N,y_N";
  for (int i = 0; i < n; ++i)
    for (const char* c : {"theta_", "x_", "y_"}) out += "," + std::string(c) + std::to_string(i);
  out += "\n";
  std::vector<SegmentPose<double>> poses(std::size_t(n) + 1);
  for (std::size_t k = 0; k < plan.states.size(); ++k) {
    append_number(out, plan.s[k]);
    out += ',' + std::to_string(plan.direction[k]) + ',' + std::to_string(plan.segment[k]);
    for (int i = 0; i < n + 3; ++i) out += ',', append_number(out, plan.states[k][i]);
    segment_poses(model, plan.states[k], poses);
    for (int i = 0; i < n; ++i) {
      const Posture<double>& p = poses[std::size_t(i)].posture;
      for (const double v : {p.theta, p.x, p.y}) out += ',', append_number(out, v);
    }
    out += '\n';
  }
  return out;
}

std::string plan_figures_json(const PlanResult& plan) {
  return figures(plan).dump();
}

void write_plan_csv(const std::string& dir, const Scenario& sc) {
  if (!sc.path || !sc.path->planned) return;
  write_file_atomically((fs::path(dir) / "plan.csv").string(),
                        plan_csv(sc.controller_model(), *sc.path->planned));
}

void write_plan(const std::string& dir, const Scenario& sc, bool overwrite) {
  if (!sc.path || !sc.path->planned)
    throw Error(ErrorKind::invalid_input, "reference.plan", "is required by `ntrailer plan`",
                sc.path ? "waypoints (reference.path)" : "no path");
  const fs::path d(dir);
  const fs::path targets[] = {d / "plan.csv", d / "scenario.yaml", d / "summary.json"};
  if (!overwrite)
    for (const fs::path& t : targets) {
      std::error_code ec;
      if (fs::exists(fs::symlink_status(t, ec)))
        throw Error(
            ErrorKind::refused,
            dir + ": holds the files of an earlier plan or run; pass --force to replace them");
    }
  const PathScenario& ps = *sc.path;
  nlohmann::json segs = nlohmann::json::array();
  for (const PathSegment<double>& s : ps.plan.segments)
    segs.push_back({{"sigma", s.sigma},
                    {"first_waypoint", s.first_waypoint},
                    {"last_waypoint", s.last_waypoint},
                    {"length", s.trajectory.length()},
                    {"duration", s.trajectory.duration()},
                    {"max_curvature", s.max_curvature},
                    {"end", {{"theta", s.end.theta}, {"x", s.end.x}, {"y", s.end.y}}}});
  nlohmann::json j = {{"name", sc.name}, {"trailers", sc.trailer_count()}};
  j["planner"] = figures(*ps.planned);
  j["path"] = {{"segments", segs}, {"planned_duration", ps.plan.duration()}};
  const std::string yaml = scenario_to_yaml(sc), json = j.dump(2) + "\n",
                    csv = plan_csv(sc.controller_model(), *ps.planned);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (ec) throw Error(ErrorKind::io, dir + ": cannot be created: " + ec.message());
  write_file_atomically(targets[0].string(), csv);
  write_file_atomically(targets[1].string(), yaml);
  write_file_atomically(targets[2].string(), json);  // last: a directory holding it is complete
}

}  // namespace ntrailer
