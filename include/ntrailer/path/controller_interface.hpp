// A plugin-shaped controller interface, modelled on Nav2's controller plugins
// (nav2_core::Controller): configure once from named parameters, activate, receive a plan, compute
// a velocity command for each pose estimate, report progress and goal reached, reset. No ROS types:
// a ROS 2 node or a Nav2 plugin translates its messages and parameters into these and back
// (docs/ros2.md).
//
// Life cycle (Nav2's managed nodes): unconfigured --configure--> inactive --activate--> active
// --deactivate--> inactive --cleanup--> unconfigured. Commands are computed only while active
// with a plan; otherwise compute_velocity_command returns a zero command.
#pragma once

#include <ntrailer/core/error.hpp>
#include <ntrailer/core/status.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/path/path.hpp>

#include <Eigen/Core>

#include <map>
#include <string>
#include <variant>
#include <vector>

namespace ntrailer {

/// A parameter value: a number or a list of numbers (ROS 2's double and double[] parameters).
using ParameterValue = std::variant<double, std::vector<double>>;
/// Named parameters, as a ROS 2 node declares them (names without the plugin's prefix).
using Parameters = std::map<std::string, ParameterValue>;

/// A parameter set that configure() refuses (ErrorKind::invalid_input). what() = "<name>: <rule>
/// (got <value>)".
class ConfigurationError : public Error {
 public:
  explicit ConfigurationError(const std::string& what) : Error(ErrorKind::invalid_input, what) {}
  ConfigurationError(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::invalid_input, key_path, rule, got) {}
};

/// A call that the life cycle does not allow in the current state (e.g. set_plan before
/// configure; ErrorKind::logic). what() names the call and the state.
class LifecycleError : public Error {
 public:
  explicit LifecycleError(const std::string& what) : Error(ErrorKind::logic, what) {}
};

/// A plan as a planner hands it over: poses of the last trailer, optionally timed.
using Plan = std::vector<Waypoint<double>>;

/// Where a controller is in its life cycle and along its plan.
enum class FollowerMode : unsigned char {
  unconfigured = 0,  ///< configure() not called (or cleanup() since)
  inactive,          ///< configured, not active: zero commands
  idle,              ///< active without a plan: zero commands
  tracking,          ///< following a segment's trajectory (tracking task, Eq. 31)
  settling,          ///< at a cusp or the goal: set-point task on the segment's end (Eq. 32, 43)
  goal_reached,      ///< the goal's set-point reached within delta: zero commands
};

constexpr const char* to_string(FollowerMode m) noexcept {
  switch (m) {
    case FollowerMode::unconfigured:
      return "unconfigured";
    case FollowerMode::inactive:
      return "inactive";
    case FollowerMode::idle:
      return "idle";
    case FollowerMode::tracking:
      return "tracking";
    case FollowerMode::settling:
      return "settling";
    case FollowerMode::goal_reached:
      return "goal_reached";
  }
  return "unknown";
}

/// The command for the tractor (a Twist's angular.z and linear.x) and what produced it.
struct VelocityCommand {
  ControlStatus status{ControlStatus::ok};
  double omega{0};  ///< omega_0 [rad/s]
  double v{0};      ///< v_0 [m/s]
  FollowerMode mode{FollowerMode::unconfigured};
  int segment{-1};  ///< index of the plan's segment, -1 without a plan
};

/// Progress along the plan (what a behaviour tree or an action server reports as feedback).
struct Progress {
  FollowerMode mode{FollowerMode::unconfigured};
  int segment{-1};  ///< current segment, -1 without a plan
  int segment_count{0};
  int cusps_passed{0};         ///< cusps whose set-point was left for the next segment
  int cusp_timeouts{0};        ///< of those, left after settle_timeout without reaching delta
  double distance_done{0};     ///< reference arc length behind [m]
  double length{0};            ///< the plan's total length [m]
  double distance_to_goal{0};  ///< straight-line distance of the last trailer to the goal [m]
  double position_error{0};    ///< ||e*|| at the last command [m]
  bool goal_reached{false};
};

/// The interface. A ROS 2 adapter holds one behind a pointer; the real-time work happens in the
/// implementation's own non-virtual, noexcept step (PathFollower::step), which this calls.
class ControllerInterface {
 public:
  virtual ~ControllerInterface() = default;

  /// Reads and validates every parameter; unknown names are refused. Throws ConfigurationError.
  /// Allowed from unconfigured or inactive (reconfiguration drops the plan).
  virtual void configure(const Parameters& parameters) = 0;
  virtual void activate() = 0;    ///< inactive -> active; throws LifecycleError otherwise
  virtual void deactivate() = 0;  ///< active -> inactive (keeps the plan)
  virtual void cleanup() = 0;     ///< inactive -> unconfigured (drops everything)

  /// Replaces the plan and starts it from its first segment at the next command. Builds the
  /// segments and speed profiles here (allocates). Throws PathError for a bad plan (the previous
  /// plan is kept) and LifecycleError when unconfigured.
  virtual void set_plan(const Plan& plan) = 0;

  /// One command from the last trailer's posture estimate, the joint angles beta_1..beta_N [rad]
  /// and the time [s] (any clock, never going backwards; the plan's time starts at the first call
  /// after set_plan). noexcept; no allocation in the implementation given here.
  virtual VelocityCommand compute_velocity_command(const Posture<double>& estimate,
                                                   const Eigen::Ref<const Eigen::VectorXd>& beta,
                                                   double time) noexcept = 0;

  virtual Progress progress() const noexcept = 0;
  virtual bool is_goal_reached() const noexcept = 0;
  /// Restarts the current plan from its first segment (e.g. after a recovery behaviour).
  virtual void reset() noexcept = 0;
  /// Nav2's setSpeedLimit: a share of max_speed in (0, 1], used by the next set_plan (the profile
  /// is built per plan). Throws ConfigurationError outside (0, 1].
  virtual void set_speed_limit(double fraction) = 0;
};

}  // namespace ntrailer
