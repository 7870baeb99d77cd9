// Loading a scenario: text -> YAML -> the field tables (scenario_schema.cpp) -> the rules that
// join sections and the objects the run uses (resolve_scenario).
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plan/planner.hpp>

#include <ntrailer/compare/lqr.hpp>
#include <ntrailer/compare/nmpc.hpp>
#include <ntrailer/compare/pure_pursuit.hpp>

#include <ntrailer/io/recorder.hpp>

#include "csv_input.hpp"
#include "scenario_schema.hpp"
#include "yaml_reader.hpp"

#include <ntrailer/io/input.hpp>

#include <sys/stat.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>

namespace ntrailer {
namespace detail {
namespace {

// Times must increase strictly; names the first offender.
void require_increasing(const std::vector<double>& t, const std::string& where) {
  for (std::size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1]))
      fail(where + "[" + std::to_string(i) + "].t",
           "must be later than the sample before (" + format_number(t[i - 1]) + ")",
           format_number(t[i]));
}

const char* const kTrajectoryPath = "reference.trajectory";

Reference<double> build_unicycle(const UnicycleSpec& spec, double sigma) {
  const std::string path = kTrajectoryPath;
  std::vector<UnicycleInputSample<double>> samples = spec.inputs;
  std::string where = path + (spec.file.empty() ? ".inputs" : ".file");
  if (!spec.segments.empty()) {
    where = path + ".segments";
    for (std::size_t i = 0; i < spec.segments.size(); ++i) {
      const std::string item = where + "[" + std::to_string(i) + "]";
      const UnicycleInputSegment<double>& s = spec.segments[i];
      if (!(s.duration > spec.blend))
        fail(item + ".duration", "must be longer than blend (" + format_number(spec.blend) + " s)",
             got_number(s.duration));
      if (!(s.v * sigma > 0))
        fail(item + ".v",
             "must be non-zero with the sign of controller.sigma (" + format_number(sigma) +
                 ") for a persistently exciting reference (A2, Eq. 35)",
             got_number(s.v));
    }
    samples = blend_input_segments(spec.segments, spec.blend);
  }
  if (samples.size() < 2)
    fail(where, "must list at least 2 samples", std::to_string(samples.size()));
  std::vector<double> t;
  for (const auto& x : samples) t.push_back(x.t);
  require_increasing(t, where);
  for (std::size_t i = 0; i < samples.size(); ++i)
    if (!(samples[i].v * sigma > 0))
      fail(where + "[" + std::to_string(i) + "].v",
           "must be non-zero with the sign of controller.sigma (" + format_number(sigma) +
               ") for a persistently exciting reference (A2, Eq. 35)",
           format_number(samples[i].v));
  UnicycleTrajectory<double> u(samples, spec.start);
  // The spline between samples must keep the sign too.
  for (std::size_t i = 0; i + 1 < t.size(); ++i)
    for (int j = 1; j < 16; ++j) {
      const double tau = t[i] + (t[i + 1] - t[i]) * j / 16.0;
      if (!(u.v().evaluate(tau).value * sigma > 0))
        fail(where, "must not let the interpolated v_r reach 0 between samples (A2)",
             "v_r = " + format_number(u.v().evaluate(tau).value) + " at t = " + format_number(tau));
    }
  return u;
}

Reference<double> build_samples(const SamplesSpec& spec, double sigma) {
  const std::string where =
      std::string(kTrajectoryPath) + (spec.file.empty() ? ".samples" : ".file");
  require_increasing(spec.t, where);
  SampledTrajectory<double> traj(spec.t, spec.x, spec.y, spec.smoothing);
  for (std::size_t i = 0; i < spec.t.size(); ++i) {
    const CurvePoint<double> p = traj.evaluate(spec.t[i]);
    if (!(p.velocity.norm() > 1e-9))
      fail(where + "[" + std::to_string(i) + "]",
           "the smoothed trajectory must keep moving (v_r != 0, A2)",
           "a speed of " + format_number(p.velocity.norm()) +
               " m/s at t = " + format_number(spec.t[i]));
    if (!spec.theta.empty()) {
      // theta is the last trailer's heading: along the velocity forward, against it backward.
      const double heading = std::atan2(sigma * p.velocity.y(), sigma * p.velocity.x());
      if (std::cos(spec.theta[i] - heading) < 0)
        fail(where + "[" + std::to_string(i) + "].theta",
             "must agree with the direction of travel for controller.sigma (" +
                 format_number(sigma) + "): the heading from the samples is " +
                 format_number(heading),
             format_number(spec.theta[i]));
    }
  }
  return traj;
}

// A plan depends on the waypoints, the limits, the first strategy and the controller's model.
std::string plan_key(const Scenario& sc) {
  Tree t = scenario_tree(sc);
  Tree key = {t["reference"]["path"], t["vehicle"], sc.controller.vfo.sigma, sc.model_lengths,
              sc.model_hitch_offsets};
  if (sc.model_wheel_radius) key.push_back(*sc.model_wheel_radius);
  if (sc.model_wheel_base) key.push_back(*sc.model_wheel_base);
  if (sc.path && sc.path->plan_spec) {
    // A planned path: its waypoints (the plan of this start and goal) and its limits.
    Tree wps = Tree::array();
    for (const Waypoint<double>& w : sc.path->waypoints)
      wps.push_back({w.x, w.y, w.theta.value_or(std::nan(""))});
    key.push_back(wps);
    key.push_back(t["reference"]["plan"]);
  }
  return key.dump();
}

void build_path_plan(Scenario& sc, PlanCache* cache) {
  PathScenario& ps = *sc.path;
  // The speed profile samples the path every limits.resolution: bound its grid before building.
  double length = 0;
  for (std::size_t i = 1; i < ps.waypoints.size(); ++i)
    length += std::hypot(ps.waypoints[i].x - ps.waypoints[i - 1].x,
                         ps.waypoints[i].y - ps.waypoints[i - 1].y);
  if (length / ps.follower.limits.resolution > kMaxPathGridPoints)
    fail("reference.path.limits.resolution",
         "must keep the speed profile within " + got_number(kMaxPathGridPoints) +
             " grid points along the path's " + got_number(std::round(length)) + " m",
         got_number(ps.follower.limits.resolution));
  ps.follower.controller = sc.controller;
  ps.follower.first_sigma = sc.controller.vfo.sigma;
  require(check_path_follower(ps.follower));  // its messages name controller.*
  const std::string key = cache ? plan_key(sc) : std::string();
  if (cache)
    if (auto plan = cache->find(key)) {
      ps.plan = *plan;
      return;
    }
  try {
    ps.plan = build_path(ps.waypoints, ps.follower.first_sigma, ps.follower.limits,
                         sc.controller_model());
  } catch (const PathError& e) {
    // A message about a key (waypoints[3].theta, limits.min_speed) gets its full path; one about a
    // segment the planner cut is about the path as a whole.
    const std::string what = e.what();
    throw ScenarioError(what.rfind("segments[", 0) == 0 ? "reference.path: " + what
                                                        : "reference.path." + what);
  }
  // What the run does first with the plan: the follower builds its references (the tractor's,
  // on pulling segments) from it. A chain whose references overflow is refused here.
  try {
    PathFollower follower(sc.controller_model(), ps.follower);
    follower.set_plan(ps.plan);
  } catch (const Error& e) {
    fail("vehicle.trailers",
         std::string("must form a chain the path follower can guide along reference.path (") +
             e.what() + ")",
         std::to_string(sc.trailer_count()) + " trailers");
  }
  if (cache) cache->insert(key, std::make_shared<const PathPlan<double>>(ps.plan));
}

// reference.plan: the planner's problem from the scenario (the controller's model, the bodies'
// footprints, the map with the obstacles rasterised, initial as the start), solved at load time;
// its waypoints become the path the follower drives, its first direction controller.sigma.
void plan_path(Scenario& sc) {
  PathScenario& ps = *sc.path;
  const PlanSpec& spec = *ps.plan_spec;
  const int n = sc.trailer_count();
  const std::string why = "is required with reference.plan (the planner checks every body)";
  if (!sc.tractor_footprint) fail("vehicle.tractor.footprint", why, "nothing");
  std::vector<Footprint> trailers;
  for (int i = 0; i < n; ++i) {
    if (std::size_t(i) >= sc.trailer_footprints.size() || !sc.trailer_footprints[i])
      fail("vehicle.trailers[" + std::to_string(i) + "].footprint", why, "nothing");
    trailers.push_back(*sc.trailer_footprints[i]);
  }
  const Vehicle<double> model = sc.controller_model();
  const StateVector<double, kDynamic> q0 = sc.initial_state();
  OccupancyGrid grid;
  if (spec.map_grid) {
    grid = *spec.map_grid;
  } else {
    // Around the obstacles, the start's bodies and the goal, with room for the whole train.
    double reach = 0;
    for (const TrailerParams<double>& t : sc.trailers) reach += t.length + std::abs(t.hitch_offset);
    std::vector<SegmentPose<double>> poses(std::size_t(n) + 1);
    segment_poses(model, q0, poses);
    double lo_x = spec.goal.x, hi_x = lo_x, lo_y = spec.goal.y, hi_y = lo_y;
    auto add = [&](double x, double y) {
      lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x), lo_y = std::min(lo_y, y),
      hi_y = std::max(hi_y, y);
    };
    for (const auto& poly : spec.obstacles)
      for (const Vec2<double>& v : poly) add(v.x(), v.y());
    for (const SegmentPose<double>& p : poses) add(p.posture.x, p.posture.y);
    const double pad = reach + 1.0, res = spec.resolution;
    const double cells =
        std::ceil((hi_x - lo_x + 2 * pad) / res) * std::ceil((hi_y - lo_y + 2 * pad) / res);
    constexpr double kMaxCells = 1e7;  // about 160 MB while the field is computed
    if (!(cells <= kMaxCells))
      fail("reference.plan.resolution",
           "must keep the planning grid within " + got_number(kMaxCells) + " cells (" +
               got_number(cells) + " here)",
           got_number(res));
    grid = OccupancyGrid(lo_x - pad, lo_y - pad, res, int(std::ceil((hi_x - lo_x + 2 * pad) / res)),
                         int(std::ceil((hi_y - lo_y + 2 * pad) / res)));
  }
  for (const auto& poly : spec.obstacles) grid.fill_polygon(poly);
  grid.compute_distance_field();
  PlanRequest rq{model, *sc.tractor_footprint, trailers, std::move(grid), q0, spec.goal};
  PlannerParams pp;
  pp.clearance = spec.clearance;
  pp.time_limit = spec.time_limit;
  pp.joint_reserve = sc.has_joint_limits() ? sc.joint_guard.reserve : 0.0;
  pp.max_joint_angle = ps.follower.limits.max_joint_angle;
  try {
    ps.planned = std::make_shared<const PlanResult>(plan(rq, pp));
  } catch (const PlanError& e) {
    // The planner's keys are the request's: its start is initial, the rest reference.plan's.
    const std::string key = e.key();
    const std::string named = key == "start" ? "initial" : "reference.plan." + key;
    throw ScenarioError(named + std::string(e.what()).substr(key.size()));
  }
  ps.waypoints = ps.planned->waypoints;
  sc.controller.vfo.sigma = ps.planned->first_direction();
}

void resolve_vision(Scenario& sc) {
  VisionParams<double>& v = sc.testbed.vision;
  const double T = sc.simulation.control_period;
  const bool given = sc.vision_period || sc.vision_rate;
  const double period = sc.vision_rate ? 1.0 / *sc.vision_rate : sc.vision_period.value_or(4 * T);
  const double m = period / T;
  const bool multiple = std::fabs(m - std::round(m)) <= 1e-6 && std::round(m) >= 1 && m <= 1e6;
  if (!(v.enabled || given)) {
    if (multiple) v.period_steps = int(std::round(m));
    return;
  }
  if (!multiple)
    fail(sc.vision_rate ? "sensors.vision.rate" : "sensors.vision.period",
         "must give a period that is a positive integer multiple of simulation.control_period",
         got_number(sc.vision_rate ? *sc.vision_rate : period));
  v.period_steps = int(std::round(m));
  if (!(v.latency < period))
    fail("sensors.vision.latency", "must be less than the vision period", got_number(v.latency));
  if (!(v.dropout_probability < 1))
    fail("sensors.vision.dropout", "must lie in [0, 1)", got_number(v.dropout_probability));
}

// Magnitudes a scenario may give, by key, so that no product in the run overflows: positions
// (initial, set-points, centres, amplitudes, waypoints) [m], the reference's rates [rad/s, m/s]
// and the controller's gains [1/s].
struct Bound {
  const char* keys[9];
  double max;
  const char* unit;
};
constexpr double kMaxRate = 1e3, kMaxGain = 1e6;
const Bound kBounds[] = {
    {{"x", "y", "cx", "cy", "x0", "y0", "ax", "ay", "radius"}, kMaxCoordinate, " m"},
    {{"omega", "wx", "wy", "speed"}, kMaxRate, ""},
    {{"k_a", "k_p", "eta", "epsilon"}, kMaxGain, ""},
};

void check_positions(const Tree& t, const std::string& path) {
  if (t.is_array()) {
    for (std::size_t i = 0; i < t.size(); ++i)
      check_positions(t[i], path + "[" + std::to_string(i) + "]");
    return;
  }
  if (!t.is_object()) return;
  for (const auto& item : t.items()) {
    const std::string at = child_path(path, item.key());
    if (item.value().is_number())
      for (const Bound& b : kBounds)
        for (const char* k : b.keys)
          if (k && item.key() == k && !(std::abs(item.value().get<double>()) <= b.max))
            fail(at, "must be at most " + got_number(b.max) + b.unit + " in magnitude",
                 got_number(item.value().get<double>()));
    check_positions(item.value(), at);
  }
}

// Accepted input must not drive the run to non-finite numbers: positions stay within
// kMaxCoordinate of the origin, and the drives' speed factors within a physical range.
void check_plausible(const Scenario& sc) {
  const Tree tree = scenario_tree(sc);
  check_positions(tree, "");
  // The vehicle's lengths: a chain of 100 m links is not a trailer.
  constexpr double kMaxLength = 100;
  const Tree& vehicle = tree["vehicle"];
  for (const auto& item : vehicle["tractor"].items())
    if (item.key() != "max_wheel_speed" && item.key() != "footprint" &&
        !(item.value().get<double>() <= kMaxLength))
      fail("vehicle.tractor." + item.key(), "must be at most " + got_number(kMaxLength) + " m",
           got_number(item.value().get<double>()));
  // ... and a link shorter than a micrometre is none: the kinematics divide by L_i and L_hi
  // (Eq. 8-10), and a subnormal length makes that quotient infinite.
  constexpr double kMinLength = 1e-6;
  for (const auto& [key, v] :
       {std::pair<const char*, double>{"wheel_radius", sc.tractor.wheel_radius},
        std::pair<const char*, double>{"wheel_base", sc.tractor.wheel_base}})
    if (!(v >= kMinLength))
      fail(std::string("vehicle.tractor.") + key,
           "must be at least " + got_number(kMinLength) + " m", got_number(v));
  for (std::size_t i = 0; i < vehicle["trailers"].size(); ++i)
    for (const char* key : {"length", "hitch_offset"}) {
      const double v = vehicle["trailers"][i][key].get<double>();
      if (!(std::abs(v) <= kMaxLength))
        fail("vehicle.trailers[" + std::to_string(i) + "]." + key,
             "must be at most " + got_number(kMaxLength) + " m in magnitude", got_number(v));
      if (!(std::abs(v) >= kMinLength))
        fail("vehicle.trailers[" + std::to_string(i) + "]." + key,
             "must be at least " + got_number(kMinLength) + " m in magnitude", got_number(v));
    }
  // Eq. 41: v_0,max = r omega_w,max and omega_0,max = 2 r omega_w,max / b, both > 0; a
  // subnormal wheel limit makes them underflow to 0.
  const TractorParams<double>& tr = sc.tractor;
  if (tr.max_wheel_speed < Constants<double>::infinity() &&
      !(tr.wheel_radius * tr.max_wheel_speed > 0 &&
        2 * tr.wheel_radius / tr.wheel_base * tr.max_wheel_speed > 0))
    fail("vehicle.tractor.max_wheel_speed",
         "must keep the Eq. 41 limits r omega_max and 2 r omega_max / b above 0",
         got_number(tr.max_wheel_speed));
  for (std::size_t i = 0; i < sc.initial_beta.size(); ++i)
    if (!(std::abs(sc.initial_beta[i]) <= Constants<double>::pi()))
      fail("initial.beta[" + std::to_string(i) + "]", "must lie in [-pi, pi]",
           got_number(sc.initial_beta[i]));
  constexpr double kMaxSpeedFactor = 10;
  const ActuatorParams<double>& a = sc.testbed.actuators;
  for (const auto& [key, k] : {std::pair<const char*, double>{"right", a.right_speed_factor},
                               std::pair<const char*, double>{"left", a.left_speed_factor}})
    if (!(k <= kMaxSpeedFactor))
      fail(std::string("actuators.speed_factor.") + key,
           "must be at most " + got_number(kMaxSpeedFactor) +
               " (a drive far faster than its command is a fault, not a model)",
           got_number(k));
}

// controller.type against the task, and the comparator blocks' rules across fields.
void resolve_comparator(const Scenario& sc) {
  const ComparatorParams& cp = sc.comparator;
  const bool set_point = !sc.path && sc.controller.vfo.task == Task::set_point;
  if (set_point && cp.type == ControllerType::lqr)
    fail("controller.type", LqrController::kSetPointRefusal, "'lqr'");
  if (set_point && cp.type == ControllerType::pure_pursuit)
    fail("controller.type", PurePursuitController::kSetPointRefusal, "'pure_pursuit'");
  // The pull-up resumes the cascade's task; LQR and pure pursuit run inside k_g only.
  if ((cp.type == ControllerType::lqr || cp.type == ControllerType::pure_pursuit) &&
      sc.has_joint_limits() && sc.joint_guard.recovery && !sc.path)
    fail("controller.joint_guard.recovery",
         std::string("must be false with controller.type ") + to_string(cp.type) +
             ": the pull-up resumes the cascade's task only; the guard's factor k_g holds the "
             "joint limits",
         "true");
  const PurePursuitParams& pp = cp.pure_pursuit;
  if (!(pp.max_lookahead >= pp.min_lookahead))
    fail("controller.pure_pursuit.max_lookahead",
         "must be >= controller.pure_pursuit.min_lookahead (" + got_number(pp.min_lookahead) + ")",
         got_number(pp.max_lookahead));
  if (cp.type == ControllerType::nmpc)
    if (const std::optional<NmpcRefusal> r = check_nmpc_budget(cp.nmpc, sc.trailer_count()))
      fail(r->key, r->rule, r->got);
  for (std::size_t i = 0; i < sc.trailers.size(); ++i)
    if (sc.trailers[i].joint_limit < Constants<double>::infinity() &&
        !(cp.nmpc.joint_limit_margin < sc.trailers[i].joint_limit))
      fail("controller.nmpc.joint_limit_margin",
           "must be below every joint limit (vehicle.trailers[" + std::to_string(i) +
               "].joint_limit = " + got_number(sc.trailers[i].joint_limit) + ")",
           got_number(cp.nmpc.joint_limit_margin));
}

}  // namespace

void resolve_scenario(Scenario& sc, PlanCache* cache) {
  // vehicle
  require(check_tractor(sc.tractor), "vehicle.");
  for (std::size_t i = 0; i < sc.trailers.size(); ++i)
    require(check_trailer(sc.trailers[i], int(i)), "vehicle.");
  const int n = sc.trailer_count();
  check_plausible(sc);

  // controller and its model; a planned path sets sigma (its first segment's direction), a path
  // of waypoints needs it
  if (sc.path && sc.controller.vfo.sigma == 0) {
    if (!sc.path->plan_spec) fail("controller.sigma", "is required", "nothing");
    sc.controller.vfo.sigma = 1;  // until the plan says
  }
  require(check_controller(sc.controller));
  for (const char* key : {"lengths", "hitch_offsets"}) {
    const bool lengths = std::string(key) == "lengths";
    const std::vector<double>& v = lengths ? sc.model_lengths : sc.model_hitch_offsets;
    if (v.empty()) continue;
    const std::string at = std::string("controller.") + key;
    if (int(v.size()) != n)
      fail(at, "must list one value per trailer (" + std::to_string(n) + ")",
           std::to_string(v.size()) + " values");
    for (int i = 0; i < n; ++i) {
      const std::string path = at + "[" + std::to_string(i) + "]";
      if (lengths && !(v[i] > 0)) fail(path, "must be > 0", got_number(v[i]));
      if (!lengths && v[i] == 0)
        fail(path, "must be non-zero for a non-standard N-trailer", got_number(v[i]));
      if (!(std::abs(v[i]) >= 1e-6))  // as the vehicle's own links (check_plausible)
        fail(path, "must be at least 1e-06 m in magnitude", got_number(v[i]));
    }
  }

  resolve_comparator(sc);

  // reference
  const double sigma = sc.controller.vfo.sigma;
  if (sc.path) {
    if (sc.path->plan_spec) plan_path(sc);
    build_path_plan(sc, cache);
    sc.reference = SetPoint<double>{sc.path->plan.segments.back().end};
  } else if (const auto* u = std::get_if<UnicycleSpec>(&sc.reference_spec)) {
    sc.reference = build_unicycle(*u, sigma);
  } else if (const auto* m = std::get_if<SamplesSpec>(&sc.reference_spec)) {
    sc.reference = build_samples(*m, sigma);
  } else {
    std::visit(
        [&sc](const auto& r) {
          using R = std::decay_t<decltype(r)>;
          if constexpr (!std::is_same_v<R, UnicycleSpec> && !std::is_same_v<R, SamplesSpec>)
            sc.reference = r;
        },
        sc.reference_spec);
  }

  // initial configuration
  if (int(sc.initial_beta.size()) != n)
    fail("initial.beta", "must list one joint angle per trailer (" + std::to_string(n) + ")",
         std::to_string(sc.initial_beta.size()) + " values");
  for (int i = 0; i < n; ++i)
    if (!(std::abs(sc.initial_beta[i]) <= sc.trailers[i].joint_limit))
      fail("initial.beta[" + std::to_string(i) + "]",
           "must lie within vehicle.trailers[" + std::to_string(i) + "].joint_limit (" +
               got_number(sc.trailers[i].joint_limit) + ")",
           got_number(sc.initial_beta[i]));

  // simulation, and the guard that runs at its period
  require(check_simulation(sc.simulation));
  // K = duration / T_p periods, in floating point: lround() of a huge quotient is undefined.
  const double periods = std::round(sc.simulation.duration / sc.simulation.control_period);
  if (!(periods >= 1))
    fail("simulation.duration",
         "must be at least one simulation.control_period (" +
             got_number(sc.simulation.control_period) + " s)",
         got_number(sc.simulation.duration));
  sc.joint_guard.control_period = sc.simulation.control_period;
  require(check_joint_guard(sc.joint_guard), "controller.");
  for (std::size_t i = 0; i < sc.trailers.size(); ++i)
    if (!(sc.joint_guard.reserve < sc.trailers[i].joint_limit))
      fail("controller.joint_guard.reserve",
           "must be below every joint limit (vehicle.trailers[" + std::to_string(i) +
               "].joint_limit = " + got_number(sc.trailers[i].joint_limit) + ")",
           got_number(sc.joint_guard.reserve));
  // A path is several tasks in a row; the guard's pull-up resumes one task only.
  if (sc.path && sc.has_joint_limits() && sc.joint_guard.recovery)
    fail("controller.joint_guard.recovery",
         "must be false with the path task (controller.task: path): the pull-up resumes a single "
         "task, a path has several",
         "true");
  // Bounded memory and time: run_scenario logs every instant, and integrates every substep.
  const double instants = periods + 1;
  // trajectory.csv's numeric columns, plus status (and mode with joint limits)
  const bool limited = sc.has_joint_limits();
  const double columns = double(trajectory_columns(sc).size()) + 1 + (limited ? 1 : 0);
  if (instants * columns > kMaxTrajectoryValues)
    fail("simulation.duration",
         "must keep the log within " + got_number(kMaxTrajectoryValues) +
             " values (instants x columns); this run would log " + got_number(instants) +
             " instants x " + got_number(columns) + " columns",
         got_number(sc.simulation.duration));
  if (periods * sc.simulation.substeps > kMaxIntegrationSteps)
    fail("simulation.substeps",
         "must keep control periods x substeps within " + got_number(kMaxIntegrationSteps) +
             " integration steps",
         got_number(sc.simulation.substeps));

  // Sampled kinds are defined on their samples' time span only.
  {
    std::optional<std::pair<double, double>> span;
    if (const auto* u = std::get_if<UnicycleTrajectory<double>>(&sc.reference))
      span = std::make_pair(u->start_time(), u->end_time());
    if (const auto* m = std::get_if<SampledTrajectory<double>>(&sc.reference))
      span = std::make_pair(m->start_time(), m->end_time());
    if (span && (span->first > 0 || span->second < sc.simulation.duration))
      fail("simulation.duration",
           "must lie within the reference's samples, t in [" + format_number(span->first) + ", " +
               format_number(span->second) + "] s, from t = 0",
           got_number(sc.simulation.duration));
  }

  // the physics plant: a mass per trailer, whole physics steps per substep
  if (sc.plant.model == PlantModel::mujoco) {
    const std::vector<double>& m = sc.plant.trailer_masses;
    if (!m.empty() && int(m.size()) != n)
      fail("plant.trailer_masses", "must list one mass per trailer (" + std::to_string(n) + ")",
           std::to_string(m.size()) + " values");
    for (std::size_t i = 0; i < m.size(); ++i)
      if (!(m[i] > 0))
        fail("plant.trailer_masses[" + std::to_string(i) + "]", "must be > 0", got_number(m[i]));
    const double h = sc.simulation.control_period / sc.simulation.substeps;
    const double steps = h / sc.plant.timestep;
    if (!(std::round(steps) >= 1) || std::abs(steps - std::round(steps)) > 1e-6 * steps)
      fail("plant.timestep",
           "must divide simulation.control_period / simulation.substeps (" + got_number(h) +
               " s) into whole steps",
           got_number(sc.plant.timestep));
  }

  // summary options
  if (const auto& st = sc.summary.settling_time)
    if (!(*st >= 0 && *st <= sc.simulation.duration))
      fail("summary.settling_time", "must lie in [0, simulation.duration]", got_number(*st));
  if (const auto& ew = sc.summary.evaluation_window)
    if (!(*ew <= sc.simulation.duration))
      fail("summary.evaluation_window", "must lie in (0, simulation.duration]", got_number(*ew));

  // testbed
  TestbedParams<double>& tb = sc.testbed;
  resolve_vision(sc);
  if (tb.joint_offsets.size() > 0 && int(tb.joint_offsets.size()) != n)
    fail("sensors.joint_encoders.offsets",
         "must list one value per trailer (" + std::to_string(n) + ")",
         std::to_string(tb.joint_offsets.size()) + " values");
  if (tb.estimator.enabled && tb.estimator.source == OdometrySource::measurement &&
      !tb.wheel_encoders.enabled)
    fail("estimation.odometry", "mbe needs sensors.wheel_encoders", "'mbe'");
  require(check_testbed(tb, sc.simulation.control_period));
  sc.warnings = scenario_warnings(sc);
}

}  // namespace detail

bool Scenario::has_joint_limits() const noexcept {
  for (const TrailerParams<double>& t : trailers)
    if (t.joint_limit < Constants<double>::infinity()) return true;
  return false;
}

bool Scenario::has_joint_guard() const noexcept {
  return has_joint_limits() && comparator.type != ControllerType::nmpc;
}

Vehicle<double> Scenario::vehicle() const {
  return Vehicle<double>(tractor, trailers);
}

Vehicle<double> Scenario::controller_model() const {
  std::vector<TrailerParams<double>> model = trailers;
  for (std::size_t i = 0; i < model.size(); ++i) {
    if (!model_lengths.empty()) model[i].length = model_lengths[i];
    if (!model_hitch_offsets.empty()) model[i].hitch_offset = model_hitch_offsets[i];
  }
  TractorParams<double> t = tractor;
  if (model_wheel_radius) t.wheel_radius = *model_wheel_radius;
  if (model_wheel_base) t.wheel_base = *model_wheel_base;
  return Vehicle<double>(t, model);
}

StateVector<double, kDynamic> Scenario::initial_state() const {
  const int n = trailer_count();
  StateVector<double, kDynamic> q(n + 3);
  for (int i = 0; i < n; ++i) q[i] = initial_beta[i];
  q[n] = initial_posture.theta;
  q[n + 1] = initial_posture.x;
  q[n + 2] = initial_posture.y;
  return q;
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source,
                        const std::string& default_name) {
  if (yaml_text.size() > kMaxScenarioBytes)
    throw ScenarioError(source + ": is " + std::to_string(yaml_text.size()) +
                        " bytes; a scenario file may have at most " +
                        std::to_string(kMaxScenarioBytes) + " bytes");
  detail::check_scenario_text(yaml_text, source);
  const YAML::Node root = detail::load_yaml(yaml_text, source);
  if (!root || root.IsNull())
    throw ScenarioError(source + ": is empty; expected a scenario mapping");
  if (!root.IsMap())
    throw ScenarioError(source + ": must be a mapping of scenario sections (got " +
                        detail::shown(root) + ")");
  Scenario sc;
  sc.name = default_name.empty() ? source : default_name;
  detail::ReadContext context;
  context.base_dir = source.find('/') == std::string::npos
                         ? std::string()
                         : source.substr(0, source.find_last_of('/'));
  detail::read_scenario_tree(root, sc, context);
  detail::resolve_scenario(sc);
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw ScenarioError(shorten(path, 200) + ": cannot be opened");
  if (S_ISREG(st.st_mode) && std::uintmax_t(st.st_size) > kMaxScenarioBytes)
    throw ScenarioError(path + ": is " + std::to_string(std::uintmax_t(st.st_size)) +
                        " bytes; a scenario file may have at most " +
                        std::to_string(kMaxScenarioBytes) + " bytes");
  // Regular files only: a directory, FIFO or device is refused, never read or waited on.
  const std::string text = read_bounded_file(path, kMaxScenarioBytes, "");
  std::string stem = path.substr(path.find_last_of('/') + 1);
  stem = stem.substr(0, stem.find_last_of('.'));
  return parse_scenario(text, path, stem);
}

const BuiltinScenario* find_builtin_scenario(const std::string& name) {
  for (const BuiltinScenario& b : builtin_scenarios())
    if (name == b.name) return &b;
  return nullptr;
}

Scenario load_scenario(const std::string& name_or_path) {
  if (const BuiltinScenario* b = find_builtin_scenario(name_or_path))
    return parse_scenario(b->yaml, b->name);
  return load_scenario_file(name_or_path);
}

}  // namespace ntrailer
