// Reference motions for the last trailer (Eq. 13-15): a set-point, or a trajectory that is
// admissible for the unicycle (A1) and C2 (A2), given with its position, velocity and
// acceleration in closed form. The controller sees only a ReferenceSample, so new kinds are new
// structs with an evaluate(t) and an entry in the Reference variant; the controller is untouched.
#pragma once

#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/reference/curve.hpp>
#include <ntrailer/reference/path_trajectory.hpp>
#include <ntrailer/reference/sampled_trajectory.hpp>
#include <ntrailer/reference/unicycle_trajectory.hpp>

#include <cmath>
#include <variant>

namespace ntrailer {

/// x = cx + ax cos(omega t + phase), y = cy + ay sin(omega t + phase) (the paper's E3).
template <typename Scalar>
struct EllipseTrajectory {
  Scalar ax{Scalar(0.6)};     ///< semi-axis along x [m]
  Scalar ay{Scalar(0.4)};     ///< semi-axis along y [m]
  Scalar omega{Scalar(0.1)};  ///< angular rate of the parameter [rad/s], != 0
  Scalar phase{0};            ///< [rad]
  Scalar cx{0};               ///< centre [m]
  Scalar cy{0};               ///< centre [m]

  CurvePoint<Scalar> evaluate(Scalar t) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar a = omega * t + phase, c = cos(a), s = sin(a);
    CurvePoint<Scalar> p;
    p.position = {cx + ax * c, cy + ay * s};
    p.velocity = {-ax * omega * s, ay * omega * c};
    p.acceleration = {-ax * omega * omega * c, -ay * omega * omega * s};
    return p;
  }
};

/// x = cx + ax sin(wx t + px), y = cy + ay sin(wy t + py) (the paper's E4 eight with wx = 2 wy).
template <typename Scalar>
struct LissajousTrajectory {
  Scalar ax{Scalar(0.6)};  ///< amplitude along x [m]
  Scalar ay{Scalar(0.6)};  ///< amplitude along y [m]
  Scalar wx{Scalar(0.2)};  ///< [rad/s]
  Scalar wy{Scalar(0.1)};  ///< [rad/s]
  Scalar px{0};            ///< phase along x [rad]
  Scalar py{0};            ///< phase along y [rad]
  Scalar cx{0};            ///< centre [m]
  Scalar cy{0};            ///< centre [m]

  CurvePoint<Scalar> evaluate(Scalar t) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar a = wx * t + px, b = wy * t + py;
    CurvePoint<Scalar> p;
    p.position = {cx + ax * sin(a), cy + ay * sin(b)};
    p.velocity = {ax * wx * cos(a), ay * wy * cos(b)};
    p.acceleration = {-ax * wx * wx * sin(a), -ay * wy * wy * sin(b)};
    return p;
  }
};

/// A straight line at constant speed: p = p_0 + speed t [cos heading, sin heading].
/// The heading is the direction the curve runs in; the vehicle's theta_Nr follows from sigma
/// (heading for sigma = +1, heading + pi for sigma = -1).
template <typename Scalar>
struct LineTrajectory {
  Scalar x0{0};                ///< p(0) [m]
  Scalar y0{0};                ///< p(0) [m]
  Scalar heading{0};           ///< direction of p' [rad]
  Scalar speed{Scalar(0.05)};  ///< ||p'|| [m/s], > 0 (A2)

  CurvePoint<Scalar> evaluate(Scalar t) const noexcept {
    using std::cos;
    using std::sin;
    const Vec2<Scalar> d{cos(heading), sin(heading)};
    CurvePoint<Scalar> p;
    p.position = Vec2<Scalar>{x0, y0} + speed * t * d;
    p.velocity = speed * d;
    return p;
  }
};

/// A circle run at a constant rate: p = c + radius [cos(omega t + phase), sin(omega t + phase)];
/// omega > 0 runs it counter-clockwise, omega < 0 clockwise.
template <typename Scalar>
struct CircleTrajectory {
  Scalar cx{0};                ///< centre [m]
  Scalar cy{0};                ///< centre [m]
  Scalar radius{Scalar(0.5)};  ///< [m], > 0
  Scalar omega{Scalar(0.1)};   ///< [rad/s], != 0 (A2)
  Scalar phase{0};             ///< [rad]

  CurvePoint<Scalar> evaluate(Scalar t) const noexcept {
    using std::cos;
    using std::sin;
    const Scalar a = omega * t + phase, c = cos(a), s = sin(a);
    CurvePoint<Scalar> p;
    p.position = {cx + radius * c, cy + radius * s};
    p.velocity = {-radius * omega * s, radius * omega * c};
    p.acceleration = {-radius * omega * omega * c, -radius * omega * omega * s};
    return p;
  }
};

/// Every reference kind the library knows. Dispatch is static (std::visit), no allocation.
/// The spline-based kinds (unicycle-driven, sampled, path) own their coefficient storage: copying
/// a Reference of those kinds allocates, sampling it does not.
template <typename Scalar>
using Reference =
    std::variant<SetPoint<Scalar>, EllipseTrajectory<Scalar>, LissajousTrajectory<Scalar>,
                 LineTrajectory<Scalar>, CircleTrajectory<Scalar>, UnicycleTrajectory<Scalar>,
                 SampledTrajectory<Scalar>, PathTrajectory<Scalar>>;

/// Eq. 15 inverted: the unicycle input u_Nr = [omega_Nr, v_Nr] that follows the curve with
/// motion strategy sigma: v_Nr = sigma ||p'||, omega_Nr = (x' y'' - y' x'') / ||p'||^2
/// (0 where the curve stops, p' = 0).
template <typename Scalar>
Velocity<Scalar> unicycle_velocity(const CurvePoint<Scalar>& p, Scalar sigma) noexcept {
  const Scalar speed2 = p.velocity.squaredNorm();
  if (!(speed2 > 0)) return Velocity<Scalar>::Zero();
  using std::sqrt;
  const Scalar cross = p.velocity.x() * p.acceleration.y() - p.velocity.y() * p.acceleration.x();
  return {cross / speed2, sigma * sqrt(speed2)};
}

/// Samples a Reference over time, keeping theta_Nr continuous:
/// theta_Nr = Atan2c(sigma y_r', sigma x_r') on the branch nearest its previous value (the first
/// value on the principal branch). A set-point keeps its theta as given. Sample times must not
/// go backwards for theta_Nr to stay continuous; reset() starts over.
template <typename Scalar>
class ReferenceSampler {
 public:
  ReferenceSampler(const Reference<Scalar>& reference, Scalar sigma) noexcept
      : reference_(reference), sigma_(sigma) {}

  ReferenceSample<Scalar> sample(Scalar t) noexcept {
    using std::atan2;
    ReferenceSample<Scalar> s;
    if (const auto* sp = std::get_if<SetPoint<Scalar>>(&reference_)) {
      s.posture = sp->posture;
      return s;
    }
    const CurvePoint<Scalar> p =
        std::visit([t](const auto& r) { return evaluate_curve(r, t); }, reference_);
    s.velocity = p.velocity;
    s.acceleration = p.acceleration;
    s.unicycle = unicycle_velocity(p, sigma_);
    Scalar theta = theta_;
    if (p.velocity.squaredNorm() > 0) {
      const Scalar raw = atan2(sigma_ * p.velocity.y(), sigma_ * p.velocity.x());
      theta = has_theta_ ? nearest_branch(raw, theta_) : raw;
      theta_ = theta;
      has_theta_ = true;
    }
    s.posture = {theta, p.position.x(), p.position.y()};
    return s;
  }

  void reset() noexcept { has_theta_ = false; }
  /// Continues the heading's branch from theta [rad] (a plan handed over mid-run keeps theta_r
  /// continuous instead of starting on atan2's principal branch).
  void continue_from(Scalar theta) noexcept {
    theta_ = theta;
    has_theta_ = true;
  }
  const Reference<Scalar>& reference() const noexcept { return reference_; }
  Scalar sigma() const noexcept { return sigma_; }

 private:
  static CurvePoint<Scalar> evaluate_curve(const SetPoint<Scalar>& sp, Scalar) noexcept {
    CurvePoint<Scalar> p;
    p.position = {sp.posture.x, sp.posture.y};
    return p;
  }
  template <typename Curve>
  static CurvePoint<Scalar> evaluate_curve(const Curve& c, Scalar t) noexcept {
    return c.evaluate(t);
  }

  Reference<Scalar> reference_;
  Scalar sigma_;
  Scalar theta_{0};
  bool has_theta_{false};
};

}  // namespace ntrailer
