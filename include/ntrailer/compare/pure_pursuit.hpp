// The pure-pursuit comparator for the last trailer (issue 15; regulated pure pursuit in the style
// of Nav2's controller): a look-ahead point on the reference gives the last trailer's velocity
// u_N = [omega_N, v_N], which the paper's inner loop (Eq. 20) and the wheel scaling (Eq. 37-40)
// carry to the tractor. What it lacks against the cascade is exactly the VFO outer loop
// (Eq. 23-32). docs/comparators.md has the law and what it does at cusps.
#pragma once

#include <ntrailer/compare/params.hpp>
#include <ntrailer/compare/timed_reference.hpp>
#include <ntrailer/core/cascade.hpp>
#include <ntrailer/core/check.hpp>
#include <ntrailer/core/loop_controller.hpp>
#include <ntrailer/core/vehicle.hpp>

#include <Eigen/Core>

#include <vector>

namespace ntrailer {

/// Checks PurePursuitParams (group "controller.pure_pursuit"): lookahead_time, min_lookahead
/// finite > 0, max_lookahead finite >= min_lookahead, regulated_min_radius and k_along finite
/// >= 0.
CheckResult check_pure_pursuit(const PurePursuitParams& p) noexcept;

/// The look-ahead law in one place (free function, for tests): the signed curvature [1/m] of
/// the arc from the last trailer's posture q_N through the point `target`, in the frame of
/// travel (theta_N for sigma = +1, theta_N + pi for sigma = -1), left turns > 0:
/// kappa = 2 sin(alpha) / d with alpha the target's bearing in that frame and d its distance
/// (0 when d = 0). noexcept.
double pursuit_curvature(const Posture<double>& q_N, double sigma,
                         const Vec2<double>& target) noexcept;

/// Regulated pure pursuit of the reference by the last trailer.
///
/// Tracking (the reference moves at t): the progress point s (the reference time of the point
/// nearest the last trailer, searched forward from the last one within the current segment),
/// the look-ahead distance L = clamp(lookahead_time |v_Nr(t)|, min_lookahead, max_lookahead), the
/// look-ahead point: the first reference point after s at distance L from the last trailer (the
/// segment's end if none); the speed |v_N| = max(0, |v_Nr(t)| + k_along e_along), e_along the
/// distance of the reference point at t ahead of the last trailer along the path's tangent at s;
/// below regulated_min_radius the speed is scaled by (1 / |kappa|) / regulated_min_radius. Then
/// u_N = [kappa |v_N|, sigma |v_N|]: the frame of travel turns with the body whichever way it
/// moves, so omega_N = kappa |v_N| (= kappa v_N with kappa signed in the body's own frame).
///
/// Standing (a path's dwell at a cusp or its goal, or after the reference's end): the reference
/// posture is the target; the last trailer approaches it at |v_N| = d / lookahead_time (d its
/// distance, at most max_lookahead / lookahead_time), forward or backward as the target lies
/// ahead or behind along the end's direction of travel, and stops by Eq. 43 (||W e|| <= delta:
/// goal_reached, u_0 = 0).
class PurePursuitController {
 public:
  /// Throws InvalidParameter on bad params (check_pure_pursuit), a control period, w or delta
  /// out of range, and for a set-point reference (the exact message is kSetPointRefusal).
  /// w, delta: the stop rule at the path's goal and cusps (Eq. 17, 43), as the VFO's.
  PurePursuitController(const Vehicle<double>& model, const PurePursuitParams& params,
                        const TimedReference& reference, double control_period,
                        double w = ControllerParams<double>{}.w,
                        double delta = ControllerParams<double>{}.delta);

  /// One control step at t [s] (t never going backwards; reset() to start over). beta: dim N.
  /// noexcept, no allocation. A non-finite input or a beta of the wrong size gives a zero
  /// command and invalid_input. The wheel speeds are within omega_w,max (Eq. 37-40); `phi` is
  /// the pursued u_N, `nominal` the u_0c of Eq. 20.
  LoopStep<double> step(double t, const Posture<double>& q_N,
                        const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept;

  /// Forgets the progress point (a new run).
  void reset() noexcept { started_ = false; }

  const Vehicle<double>& model() const noexcept { return model_; }
  const PurePursuitParams& params() const noexcept { return params_; }
  /// The reference time of the progress point s of the last tracking step [s].
  double progress_time() const noexcept { return s_; }

  static constexpr const char* kSetPointRefusal =
      "pure_pursuit cannot do the set-point task: it needs a path to look ahead on; give a path "
      "to the goal (controller.task: path)";

 private:
  Vec2<double> position(double t) const noexcept;

  Vehicle<double> model_;
  PurePursuitParams params_;
  TimedReference reference_;
  double period_;
  double w_, delta_;
  // Per segment (one for a trajectory): the start of its motion and its end [s].
  std::vector<double> start_, move_end_;
  bool started_{false};
  int s_segment_{0};
  double s_{0};
};

}  // namespace ntrailer
