// Following a waypoint path with cusps: each segment is tracked with the cascaded VFO controller
// in its own motion strategy sigma (Eq. 27, 31), and at a cusp (and the goal) the set-point task
// (Eq. 13, 32, 43) brings the vehicle to the segment's end posture before the next segment
// starts, the paper's unified treatment of both tasks. Implements ControllerInterface; step() is
// the real-time call (noexcept, no allocation, no virtual dispatch).
//
// Guidance. With homogeneous hitching a path with a cusp always has segments that run against
// Eq. 36 (sigma = sgn(L_hi): forward with positive offsets, backward with negative ones). There
// the cascade's joint dynamics, driven by the last trailer's velocity, are unstable and the
// vehicle folds within a few hitch offsets of travel. On such "pulling" segments the follower
// guides the tractor instead (a cascade of length 0: Phi = u_0, Eq. 23), along the tractor
// reference that makes the last trailer follow the segment: beta_r(t) solves the joint dynamics
// beta_i' = omega_(i-1) - omega_i under u_Nr(t) (Eq. 9, 12), integrated backward in time, where
// they are stable, from the steady turn at the segment's end; the tractor's posture follows from
// q_Nr(t) and beta_r(t) by the chain's geometry (Fig. 1). The trailers, stable when pulled, then
// converge to beta_r and the last trailer to its reference.
#pragma once

#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/path/controller_interface.hpp>
#include <ntrailer/path/path.hpp>
#include <ntrailer/path/plan_update.hpp>
#include <ntrailer/reference/reference.hpp>

#include <optional>
#include <vector>

namespace ntrailer {

/// The segment the VFO outer loop guides.
enum class Guidance : unsigned char {
  last_trailer,  ///< the paper's cascade (Eq. 18-23): sigma = -sgn(L_hi) (Eq. 36), or mixed offsets
  tractor,       ///< pulling segments (sigma = sgn(L_hi) for every i): see the header comment
};

/// Everything a PathFollower is tuned with, besides its vehicle model.
struct PathFollowerParams {
  /// Guide the tractor on segments that run against Eq. 36 (recommended); false runs the
  /// cascade there too (the vehicle folds on all but very short segments).
  bool tractor_guidance{true};
  /// Gains: vfo.k_a, k_p, epsilon for the segments; vfo.eta, w, delta for the set-points at the
  /// cusps and the goal (vfo.task and vfo.sigma are set per phase and ignored here).
  ControllerParams<double> controller;
  double first_sigma{-1};     ///< motion strategy of the first segment: -1 or +1
  PathLimits<double> limits;  ///< the speed profile's limits and the path's cutting rules
  /// Longest stay at a cusp's set-point [s], > 0; then the next segment starts anyway (counted
  /// in Progress::cusp_timeouts). The goal's set-point has no timeout.
  double settle_timeout{30};
};

/// Checks the gains for both tasks, sigma, the limits and the timeout.
CheckResult check_path_follower(const PathFollowerParams& p) noexcept;

/// The guidance of a segment of strategy sigma for the controller's model: the tractor's when
/// tractor guidance is on and the segment pulls (sigma L_hi > 0 for every i, against Eq. 36),
/// else the last trailer's. noexcept, no allocation.
inline Guidance segment_guidance(double sigma, const Vehicle<double>& model,
                                 bool tractor_guidance) noexcept {
  bool pulling = tractor_guidance;
  for (int i = 0; i < model.trailer_count(); ++i)
    pulling = pulling && sigma * model.hitch_offsets()[i] > 0;
  return pulling ? Guidance::tractor : Guidance::last_trailer;
}

/// What one step produced: the cascade's output and the phase it came from.
struct PathStep {
  ControlOutput<double> control;      ///< command and diagnostics (zero command unless ok)
  ReferenceSample<double> reference;  ///< the reference used at this instant
  FollowerMode mode{FollowerMode::unconfigured};
  int segment{-1};
  double sigma{0};         ///< the strategy in use (0 without a plan)
  double segment_time{0};  ///< time since the segment (tracking) or its set-point began [s]
  double distance{0};      ///< reference arc length behind [m]
  Guidance guidance{Guidance::last_trailer};
};

/// A parameter configure() reads: its name (as a node declares it, without the plugin's prefix)
/// and its type, a list of numbers (ROS 2's double[]) or a number (double).
struct ParameterName {
  const char* name;
  bool list;
};

/// Every parameter PathFollower::configure reads, in the order of the docs (docs/ros2.md); an
/// adapter declares these and passes on the ones that are set.
const std::vector<ParameterName>& path_follower_parameters();

/// What PathFollower::update_plan did with a new plan.
struct PlanUpdate {
  bool kept_progress{false};  ///< carried on where the tracked point meets the new plan
  int segment{0};             ///< the new plan's segment the follower is on
  double offset{0};           ///< distance from the tracked point to the new plan [m]
  double segment_time{0};     ///< time on that segment's time law where the follower resumes [s]
  bool settling{false};       ///< still holding the cusp's (or goal's) set-point
  double start_speed{0};      ///< |v_N| the first segment was rebuilt to start at [m/s], 0 if not
};

class PathFollower final : public ControllerInterface {
 public:
  /// Unconfigured; configure() before use.
  PathFollower() = default;
  /// Configured (inactive) with a model and parameters; throws InvalidParameter on bad ones.
  PathFollower(const Vehicle<double>& model, const PathFollowerParams& params);

  // ControllerInterface
  void configure(const Parameters& parameters) override;
  void activate() override;
  void deactivate() override;
  void cleanup() override;
  void set_plan(const Plan& plan) override;
  VelocityCommand compute_velocity_command(const Posture<double>& estimate,
                                           const Eigen::Ref<const Eigen::VectorXd>& beta,
                                           double time) noexcept override;
  Progress progress() const noexcept override;
  bool is_goal_reached() const noexcept override;
  void reset() noexcept override;
  void set_speed_limit(double fraction) override;

  /// The real-time step: command from the last trailer's posture q_N, the joint angles (dim N)
  /// and time t [s]. noexcept, no allocation. Outside the active state, or without a plan, a zero
  /// command. A non-finite input gives a zero command with status invalid_input (Eq. 43 aside,
  /// the cascade's own rules, see CascadedVfoController::step).
  PathStep step(double t, const Posture<double>& q_N,
                const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;

  /// Hands over a new plan without restarting it (a planner's replan, e.g. Nav2's at about 1 Hz).
  /// The point being tracked (the reference of the last step) is projected onto the segments of
  /// the new plan that run in the current direction, the plan built with the configured first
  /// sigma or with the current one, whichever fits nearer (a replan from the vehicle's place
  /// starts in the current direction); the follower resumes on the nearest at the time its time
  /// law reaches that point, so the speed profile goes on instead of starting again from
  /// min_speed. A plan that starts where the vehicle is (its first segment) is built to start at
  /// the current reference speed. Holding a cusp's set-point, it keeps holding it if the new plan
  /// has its cusp there; at the goal, it stays there if the new plan ends there (within
  /// min_spacing). Before the first step, for another goal once the goal is reached, or when no
  /// segment of the new plan runs in the current direction, it is set_plan(). The same plan handed
  /// over again changes the
  /// commands only by rounding. Allocates; throws PathError (the old plan is kept) and
  /// LifecycleError like set_plan.
  PlanUpdate update_plan(const Plan& plan);

  /// Activates, sets the plan and returns; for callers that skip the life cycle (the simulator).
  void start(const Plan& plan);
  /// Installs an already built plan (e.g. from a scenario), same as set_plan otherwise.
  void set_plan(PathPlan<double> plan);

  FollowerMode mode() const noexcept;
  const PathPlan<double>& plan() const noexcept { return plan_; }
  const PathFollowerParams& params() const noexcept { return params_; }
  const std::optional<Vehicle<double>>& model() const noexcept { return model_; }

 private:
  // Per segment: the guidance and, for the tractor's, its reference and end posture.
  struct TractorReference {
    Guidance guidance{Guidance::last_trailer};
    std::optional<ReferenceSampler<double>> sampler;
    double sigma{1};      // the tractor's motion strategy on the segment
    Posture<double> end;  // the tractor's posture at the segment's end
  };

  void install(const Vehicle<double>& model, const PathFollowerParams& params);
  TractorReference tractor_reference(const PathSegment<double>& segment) const;
  ControlOutput<double> guide_tractor(const TractorReference& tr,
                                      const ReferenceSample<double>& ref0, Task task,
                                      const ReferenceSample<double>& ref_N,
                                      const Posture<double>& q_N,
                                      const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;
  void require_configured(const char* call) const;
  PathLimits<double> plan_limits() const;
  void adopt(PathPlan<double> plan);
  void restart() noexcept;
  double completed_length() const noexcept;

  std::optional<Vehicle<double>> model_;
  PathFollowerParams params_;
  double speed_fraction_{1};
  // index 0: sigma = -1, index 1: sigma = +1
  std::optional<CascadedVfoController<double>> tracker_[2], settler_[2];
  PathPlan<double> plan_;
  std::vector<ReferenceSampler<double>> samplers_;
  std::vector<TractorReference> tractor_refs_;
  VfoMemory<double> tractor_memory_;
  Eigen::VectorXd q_work_;                  // [beta, theta_N, x_N, y_N], sized by install()
  std::vector<SegmentPose<double>> poses_;  // N + 1, sized by install()
  bool active_{false};
  bool has_plan_{false};
  FollowerMode phase_{FollowerMode::tracking};  // tracking, settling or goal_reached
  int segment_{0};
  bool started_{false};
  bool resume_{false};  // skip the time spent inactive at the next step
  double phase_start_{0};
  double last_time_{0};
  int cusps_passed_{0}, cusp_timeouts_{0};
  double last_distance_{0};
  double last_position_error_{0};
  double last_distance_to_goal_{0};
  // The references of the last step, where update_plan() resumes.
  ReferenceSample<double> last_reference_;
  double last_tractor_theta_{0};
  bool has_tractor_theta_{false};
};

}  // namespace ntrailer
