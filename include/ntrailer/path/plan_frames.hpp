// Rigid motions of the plane (SE(2)) for plans and postures that arrive in one frame and are
// used in another: a planner's path in `map`, the controller's postures in `odom`. Plain 2-D math
// with no ROS types, so that an adapter only reads a transform (x, y, yaw) from its transform tree
// and calls these. noexcept, no allocation, except transform_plan, which returns a new plan.
#pragma once

#include <ntrailer/core/types.hpp>
#include <ntrailer/path/path.hpp>

#include <cmath>
#include <vector>

namespace ntrailer {

/// The pose of a frame A in a frame B: a point p_A of A is p_B = R(yaw) p_A + [x, y] in B
/// (tf2's lookupTransform(B, A) read as translation x, y and the yaw of its rotation).
template <typename Scalar>
struct Transform2 {
  Scalar x{0};    ///< [m]
  Scalar y{0};    ///< [m]
  Scalar yaw{0};  ///< [rad], not wrapped
};

/// A posture given in A, expressed in B: position rotated and shifted, heading + yaw (not
/// wrapped, so a continuous heading stays continuous).
template <typename Scalar>
Posture<Scalar> apply(const Transform2<Scalar>& b_from_a, const Posture<Scalar>& p) noexcept {
  using std::cos;
  using std::sin;
  const Scalar c = cos(b_from_a.yaw), s = sin(b_from_a.yaw);
  return {p.theta + b_from_a.yaw, b_from_a.x + c * p.x - s * p.y, b_from_a.y + s * p.x + c * p.y};
}

/// c_from_a = c_from_b * b_from_a: apply(compose(c_from_b, b_from_a), p) ==
/// apply(c_from_b, apply(b_from_a, p)).
template <typename Scalar>
Transform2<Scalar> compose(const Transform2<Scalar>& c_from_b,
                           const Transform2<Scalar>& b_from_a) noexcept {
  const Posture<Scalar> origin =
      apply(c_from_b, Posture<Scalar>{b_from_a.yaw, b_from_a.x, b_from_a.y});
  return {origin.x, origin.y, origin.theta};
}

/// a_from_b, the inverse: yaw' = -yaw, t' = -R(yaw)^T t.
template <typename Scalar>
Transform2<Scalar> inverse(const Transform2<Scalar>& b_from_a) noexcept {
  using std::cos;
  using std::sin;
  const Scalar c = cos(b_from_a.yaw), s = sin(b_from_a.yaw);
  return {-(c * b_from_a.x + s * b_from_a.y), -(-s * b_from_a.x + c * b_from_a.y), -b_from_a.yaw};
}

/// A plan given in A, expressed in B: every waypoint moved by apply(); a theta that is given is
/// turned by yaw, an empty one stays empty, times are kept.
template <typename Scalar>
std::vector<Waypoint<Scalar>> transform_plan(const Transform2<Scalar>& b_from_a,
                                             const std::vector<Waypoint<Scalar>>& plan) {
  std::vector<Waypoint<Scalar>> out;
  out.reserve(plan.size());
  for (const Waypoint<Scalar>& w : plan) {
    const Posture<Scalar> p =
        apply(b_from_a, Posture<Scalar>{w.theta.value_or(Scalar(0)), w.x, w.y});
    Waypoint<Scalar> t{p.x, p.y, {}, w.time};
    if (w.theta) t.theta = p.theta;
    out.push_back(t);
  }
  return out;
}

}  // namespace ntrailer
