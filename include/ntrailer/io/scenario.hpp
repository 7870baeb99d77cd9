// Scenario files: a vehicle, a controller, a reference, an initial configuration and the timing
// of a closed-loop run (YAML; JSON files read too). Loading validates everything: a bad file
// throws ScenarioError whose what() is one line "key.path: rule (got value)".
#pragma once

#include <ntrailer/compare/params.hpp>
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/guard/joint_guard.hpp>
#include <ntrailer/io/input.hpp>
#include <ntrailer/path/path_follower.hpp>
#include <ntrailer/plan/footprint.hpp>
#include <ntrailer/plant/plant.hpp>
#include <ntrailer/reference/reference.hpp>
#include <ntrailer/testbed/testbed.hpp>

#include <memory>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace ntrailer {

/// A scenario that cannot be used (ErrorKind::invalid_input). what() = "<key path>: <rule> (got
/// <value>)", or "<file>: <reason>" for a file that cannot be read or parsed; always one line,
/// whatever the scenario quotes (the constructors pass the message, or each part, through
/// one_line).
class ScenarioError : public Error {
 public:
  explicit ScenarioError(const std::string& what)
      : Error(ErrorKind::invalid_input, one_line(what)) {}
  ScenarioError(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::invalid_input, one_line(key_path), one_line(rule), one_line(got)) {}
};

/// Options of the run's summary (section `summary:`, all optional).
struct SummaryOptions {
  /// A joint is folded when |beta_i| exceeds this [rad] (default pi/2).
  double folding_angle{Constants<double>::pi() / 2};
  /// Tracking: RMS errors are taken over t >= settling_time [s] (default: half the duration).
  std::optional<double> settling_time;
  /// Tracking: converged once the position error stays <= this [m] (default 0.01); success
  /// asks the largest position error over the evaluation window to be within it.
  double tracking_tolerance{0.01};
  /// Tracking: the length of the window at the run's end that success is judged over [s]
  /// (default: the reference's last full period when it is periodic and fits after
  /// settling_time, else the run after settling_time; at most simulation.duration).
  std::optional<double> evaluation_window;
  /// Tracking: w of W in final_error_norm (default sqrt(0.001), the paper's set-point value).
  double w{0.0316227766016838};
  /// Testbed runs: the rms_omega_0(c)_feedback_error figures, for which a second copy of the
  /// controller is stepped on the true posture at every instant (default true). Off, the run
  /// costs one controller instead of two (NMPC: half the CPU) and the figures are absent.
  bool feedback_error{true};
};

/// Limits that keep loading and running a scenario within bounded time and memory.
inline constexpr std::size_t kMaxScenarioBytes = 1u << 20;  ///< file size [bytes]
inline constexpr int kMaxScenarioDepth = 32;                ///< nesting of mappings and lists
inline constexpr int kMaxScenarioTrailers = 1000;           ///< N
/// Logged values (instants x columns) that run_scenario may hold in memory (~400 MB).
inline constexpr double kMaxTrajectoryValues = 5e7;
/// RK4 steps of a run (control periods x substeps).
inline constexpr double kMaxIntegrationSteps = 1e9;
/// A data file a scenario names (trajectory inputs or samples, waypoints) [bytes].
inline constexpr std::size_t kMaxDataFileBytes = 64u << 20;
/// Grid points of a path's speed profile (its length over limits.resolution).
inline constexpr double kMaxPathGridPoints = 1e7;
/// Positions (initial, set-points, centres, waypoints) lie within this of the origin [m]: far
/// enough for any site, near enough that no product of them overflows.
inline constexpr double kMaxCoordinate = 1e6;
class OccupancyGrid;  // ntrailer/plan/map.hpp
struct PlanResult;    // ntrailer/plan/planner.hpp

/// A path to plan (reference.plan): the map, the obstacles and the goal as the scenario gave them
/// (the map read at load time), and what the planner keeps. The planner's start is `initial`.
struct PlanSpec {
  /// The map_server YAML file, resolved against the scenario's folder; empty: no map.
  std::string map;
  std::shared_ptr<const OccupancyGrid> map_grid;     ///< read from `map`
  std::vector<std::vector<Vec2<double>>> obstacles;  ///< polygons [m]
  Posture<double> goal;                              ///< of the last trailer
  double clearance{0.03};                            ///< [m] around every footprint
  double time_limit{5.0};                            ///< [s] of planning CPU
  double resolution{0.02};                           ///< [m] of the grid when there is no map
};

/// A waypoint path to follow (controller.task: path, reference.path): the follower's parameters
/// and the plan, built and checked at load time with the controller's model.
struct PathScenario {
  /// Set for reference.plan: the waypoints are the planner's (planned at load time).
  std::optional<PlanSpec> plan_spec;
  std::shared_ptr<const PlanResult> planned;  ///< the planner's result, with plan_spec
  PathFollowerParams follower;
  /// The waypoints as the scenario gave them (inline or read from reference.path.file).
  std::vector<Waypoint<double>> waypoints;
  PathPlan<double> plan;  ///< built from the waypoints with the controller's model
};

/// A unicycle-driven reference as the scenario gave it (reference.trajectory, type unicycle):
/// `inputs` (inline or read from a file) or `segments` joined by quintic blends of `blend` s.
struct UnicycleSpec {
  Posture<double> start;
  std::vector<UnicycleInputSample<double>> inputs;     ///< [t, omega, v]; empty with segments
  std::vector<UnicycleInputSegment<double>> segments;  ///< [duration, omega, v]
  double blend{1};                                     ///< [s], segments only
  /// The CSV file `inputs` were read from (messages name it), empty when inline. The written
  /// scenario holds the data inline, so that it reproduces the run without the file.
  std::string file;
};

/// A sampled reference as the scenario gave it (reference.trajectory, type samples): its samples
/// (inline or read from a file) and the smoothing of the spline through them.
struct SamplesSpec {
  std::vector<double> t, x, y;  ///< [s], [m], [m]
  std::vector<double> theta;    ///< [rad]; empty when not given
  double smoothing{0};
  std::string file;  ///< the CSV file the samples were read from, empty when inline
};

/// The reference as the scenario describes it; Scenario::reference is built from it.
using ReferenceSpec =
    std::variant<SetPoint<double>, EllipseTrajectory<double>, LissajousTrajectory<double>,
                 LineTrajectory<double>, CircleTrajectory<double>, UnicycleSpec, SamplesSpec>;

/// A complete, validated scenario (double precision, N given at run time).
struct Scenario {
  std::string name;
  std::string description;
  TractorParams<double> tractor;
  std::vector<TrailerParams<double>> trailers;  ///< trailer 1 first
  /// The bodies' shapes (vehicle.tractor.footprint, vehicle.trailers[i].footprint); a planned
  /// path (reference.plan) needs all of them.
  std::optional<Footprint> tractor_footprint;
  std::vector<std::optional<Footprint>> trailer_footprints;  ///< one per trailer
  ControllerParams<double> controller;
  /// Which controller runs (controller.type) and every comparator's block (controller.nmpc,
  /// controller.lqr, controller.pure_pursuit), kept whichever type is chosen.
  ComparatorParams comparator;
  /// The controller's model; empty means "the true value". Sizes N when given.
  std::vector<double> model_lengths;
  std::vector<double> model_hitch_offsets;
  /// The controller's r and b (keys controller.wheel_radius, controller.wheel_base) [m]; empty
  /// means the true value.
  std::optional<double> model_wheel_radius, model_wheel_base;
  /// The reference as given (not for the path task), and the object built from it that the
  /// run samples. For the path task, `reference` holds the goal as a set-point.
  ReferenceSpec reference_spec;
  Reference<double> reference;
  /// Set for controller.task: path; then `reference` holds the goal as a set-point.
  std::optional<PathScenario> path;
  std::vector<double> initial_beta;  ///< beta_1..beta_N at t = 0 [rad]
  Posture<double> initial_posture;   ///< theta_N, x_N, y_N at t = 0
  SimulationParams<double> simulation;
  SummaryOptions summary;
  /// The joint-limit guard and pull-up (`controller.joint_guard`); used when any trailer has a
  /// `joint_limit`.
  JointGuardParams<double> joint_guard;
  /// What the file asks for that the paper advises against, without being wrong: tuning outside
  /// Remark 2, sigma != -sgn(L_hi) (Eq. 36), heterogeneous hitching (Remark 3), epsilon not
  /// below the reference speed (Eq. 34). Each is "<key path>: <what it means>", one line.
  std::vector<std::string> warnings;
  /// Sensors, estimator, actuators and the noise seed (sections sensors:, estimation:,
  /// actuators:, key seed:); all off by default.
  TestbedParams<double> testbed;
  /// sensors.vision.period or .rate as given (at most one); testbed.vision.period_steps is derived
  /// from it and simulation.control_period. Neither: 4 control periods.
  std::optional<double> vision_period, vision_rate;
  /// The plant the run integrates (section `plant:`): kinematic (Eq. 10) unless it says mujoco.
  PlantParams plant;

  int trailer_count() const noexcept { return int(trailers.size()); }
  /// Whether any trailer has a joint limit (the run then reports violations against it).
  bool has_joint_limits() const noexcept;
  /// Whether the run's controller works inside the joint guard: joint limits and a controller
  /// other than NMPC, which holds them as constraints of its own problem. Only such runs have
  /// trajectory.csv's k_g and mode columns and the guard's figures in summary.json.
  bool has_joint_guard() const noexcept;
  /// The true vehicle.
  Vehicle<double> vehicle() const;
  /// The controller's model: the true vehicle with the model's lengths, offsets, r and b.
  Vehicle<double> controller_model() const;
  /// The initial configuration q(0) = [beta, theta_N, x_N, y_N].
  StateVector<double, kDynamic> initial_state() const;
};

/// Parses and validates a scenario from YAML text; `source` names it in messages that are not
/// about a key (e.g. a YAML syntax error); `default_name` (else `source`) is its name when the
/// file gives none.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source = "scenario",
                        const std::string& default_name = "");

/// Loads a scenario file (see parse_scenario).
Scenario load_scenario_file(const std::string& path);

/// A scenario compiled into the library (the paper's experiments).
struct BuiltinScenario {
  const char* name;         ///< e.g. "e4"
  const char* description;  ///< one line
  const char* yaml;         ///< the file's text, as under scenarios/
};

/// All built-in scenarios, in a stable order.
const std::vector<BuiltinScenario>& builtin_scenarios();

/// The built-in scenario of that name, or nullptr.
const BuiltinScenario* find_builtin_scenario(const std::string& name);

/// A copy of a built-in scenario's file as the start of a new one (`ntrailer new FILE --from
/// NAME`): the same text, comments included, with `name:` set to `name` and `description:` set
/// to "derived from <built-in>: <its description>", under a first comment line that says so. The
/// result parses to the built-in's scenario with only those two keys changed. Throws Error
/// (invalid_input) for an unknown built-in (key path "--from") or an empty name.
std::string derived_scenario_yaml(const std::string& builtin, const std::string& name);

/// A built-in name ("e4") or else a file path.
Scenario load_scenario(const std::string& name_or_path);

/// The complete, resolved scenario as YAML: every key the schema knows, defaults written out,
/// data read from files written inline. parse_scenario(scenario_to_yaml(s)) gives a scenario
/// equal to `s` (same text again, the same bytes when run). What `ntrailer simulate` saves as
/// DIR/scenario.yaml.
std::string scenario_to_yaml(const Scenario& scenario);

/// The same tree as scenario_to_yaml, as JSON text (Python's Scenario.to_dict(), summary.json's
/// echo). Non-finite values (an absent limit) are left out, as in the YAML.
std::string scenario_to_json(const Scenario& scenario);

}  // namespace ntrailer
