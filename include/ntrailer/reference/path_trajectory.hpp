// One segment of a waypoint path as a trajectory: a C2 planar spline P(u) in a chord-length
// parameter u, run by a C2 time law u(t). Then p(t) = P(u(t)), p' = P' u', p'' = P'' u'^2 + P' u''
// (chain rule), C2 since both factors are. Built by build_path (path.hpp); u' > 0 on the whole
// segment, so v_Nr != 0 (A2) holds from its start to its end.
#pragma once

#include <ntrailer/reference/curve.hpp>
#include <ntrailer/reference/spline.hpp>

#include <cmath>

namespace ntrailer {

template <typename Scalar>
class PathTrajectory {
 public:
  PathTrajectory() = default;

  /// geometry_x(u), geometry_y(u): the path; time_law: u(t) on [0, duration], increasing;
  /// arc_length: s(u) [m] (for progress only).
  PathTrajectory(CubicSpline<Scalar> geometry_x, CubicSpline<Scalar> geometry_y,
                 CubicSpline<Scalar> time_law, CubicSpline<Scalar> arc_length)
      : x_(std::move(geometry_x)),
        y_(std::move(geometry_y)),
        u_(std::move(time_law)),
        s_(std::move(arc_length)) {}

  CurvePoint<Scalar> evaluate(Scalar t) const noexcept {
    const SplinePoint<Scalar> u = u_.evaluate(t);
    const SplinePoint<Scalar> px = x_.evaluate(u.value), py = y_.evaluate(u.value);
    CurvePoint<Scalar> p;
    p.position = {px.value, py.value};
    p.velocity = {px.d1 * u.d1, py.d1 * u.d1};
    p.acceleration = {px.d2 * u.d1 * u.d1 + px.d1 * u.d2, py.d2 * u.d1 * u.d1 + py.d1 * u.d2};
    return p;
  }

  /// The point of the path at parameter u (no timing).
  CurvePoint<Scalar> at_parameter(Scalar u) const noexcept {
    const SplinePoint<Scalar> px = x_.evaluate(u), py = y_.evaluate(u);
    CurvePoint<Scalar> p;
    p.position = {px.value, py.value};
    p.velocity = {px.d1, py.d1};
    p.acceleration = {px.d2, py.d2};
    return p;
  }

  /// Arc length travelled by the reference at time t [m], clamped to [0, length()].
  Scalar distance(Scalar t) const noexcept {
    using std::max;
    using std::min;
    const Scalar u = min(max(u_.evaluate(t).value, x_.front()), x_.back());
    return s_.evaluate(u).value;
  }

  Scalar duration() const noexcept { return u_.back(); }         ///< [s]
  Scalar length() const noexcept { return s_.values().back(); }  ///< [m]
  const CubicSpline<Scalar>& geometry_x() const noexcept { return x_; }
  const CubicSpline<Scalar>& geometry_y() const noexcept { return y_; }
  const CubicSpline<Scalar>& time_law() const noexcept { return u_; }

 private:
  CubicSpline<Scalar> x_, y_, u_, s_;
};

}  // namespace ntrailer
