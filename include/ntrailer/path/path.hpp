// Paths from waypoints (a planner's output): cusp detection, a C2 spline per segment, and a speed
// profile that respects what the vehicle can do, turning each segment into a PathTrajectory that
// the cascaded VFO controller tracks with the segment's own sigma. Built once (allocating, may
// throw PathError); the result is sampled without allocation.
//
// The vehicle's limits enter through the steady turn: on a path of constant curvature kappa run at
// speed s' by the last trailer, all segments turn at omega = kappa s' with constant joint angles,
// and Eq. 9 solved for a constant beta_i gives, from the last trailer towards the tractor,
//   v_i sin beta_i - omega L_i cos beta_i = omega L_hi,   v_(i-1) = omega L_i sin beta_i + v_i cos
//   beta_i
// (the first row of Eq. 9 with omega_(i-1) = omega_i; the second row). The tractor's u_0 then gives
// the wheel speeds (Eq. 37) per unit s', hence the speed the wheel limit allows on that curvature;
// a curvature where no beta_i solves the equation or |beta_i| exceeds max_joint_angle is one the
// vehicle cannot follow.
#pragma once

#include <ntrailer/core/check.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/reference/path_trajectory.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace ntrailer {

/// A path that cannot be used. what() = "<field path>: <rule> (got <value>)", the field path
/// relative to the path (e.g. "waypoints[3]"); the scenario loader prefixes "reference.path.".
/// ErrorKind::invalid_input.
class PathError : public Error {
 public:
  explicit PathError(const std::string& what) : Error(ErrorKind::invalid_input, what) {}
  PathError(const std::string& key_path, const std::string& rule, const std::string& got)
      : Error(ErrorKind::invalid_input, key_path, rule, got) {}
};

/// A waypoint for the last trailer's axle midpoint.
template <typename Scalar>
struct Waypoint {
  Scalar x{0};  ///< [m]
  Scalar y{0};  ///< [m]
  /// theta_N [rad] the last trailer should have here (its heading, not the direction of travel:
  /// backward, it travels along theta + pi). Honoured at a segment's ends (the first and last
  /// waypoint and the cusps); empty: free.
  std::optional<Scalar> theta;
  /// [s] since the plan's start; either every waypoint has one (a timed plan) or none does.
  std::optional<Scalar> time;
};

/// What the speed profile may ask of the vehicle, and how the path is cut and sampled.
template <typename Scalar>
struct PathLimits {
  Scalar max_speed{Scalar(0.1)};          ///< |v_N| [m/s], > 0
  Scalar min_speed{Scalar(0.01)};         ///< |v_N| at the segments' ends [m/s], in (0, max_speed]
  Scalar max_acceleration{Scalar(0.05)};  ///< |dv_N/dt| along the path [m/s^2], > 0
  /// kappa v_N^2 [m/s^2], > 0; +infinity: no limit.
  Scalar max_lateral_acceleration{Constants<Scalar>::infinity()};
  /// |kappa| of the last trailer's path [1/m], > 0; +infinity: only the vehicle's own limit.
  Scalar max_curvature{Constants<Scalar>::infinity()};
  /// Share of omega_w,max the reference may use in a steady turn, in (0, 1]; the rest is left to
  /// the feedback (the scaling of Eq. 38-40 would otherwise act on every instant).
  Scalar wheel_speed_fraction{Scalar(0.6)};
  /// Largest |beta_i| [rad] a steady turn may need, in (0, pi/2]; beyond it the curvature counts
  /// as one the vehicle cannot follow.
  Scalar max_joint_angle{Scalar(1.0)};
  /// A turn of the chord direction by more than this [rad] at a waypoint is a cusp, in (0, pi).
  Scalar cusp_angle{Constants<Scalar>::pi() / 2};
  /// Grid step of the speed profile along the path [m], > 0.
  Scalar resolution{Scalar(0.005)};
  /// Waypoints closer than this are duplicates [m], > 0.
  Scalar min_spacing{Scalar(1e-3)};
};

/// Checks every PathLimits field against its rule.
template <typename Scalar>
CheckResult check_path_limits(const PathLimits<Scalar>& l) noexcept {
  using std::isfinite;
  const Scalar pi = Constants<Scalar>::pi();
  if (!isfinite(l.max_speed) || !(l.max_speed > 0))
    return CheckResult::fail("", -1, "max_speed", double(l.max_speed),
                             "must be a finite number > 0");
  if (!(l.min_speed > 0 && l.min_speed <= l.max_speed))
    return CheckResult::fail("", -1, "min_speed", double(l.min_speed),
                             "must lie in (0, max_speed] to keep v_r != 0 (A2)");
  if (!isfinite(l.max_acceleration) || !(l.max_acceleration > 0))
    return CheckResult::fail("", -1, "max_acceleration", double(l.max_acceleration),
                             "must be a finite number > 0");
  if (std::isnan(l.max_lateral_acceleration) || !(l.max_lateral_acceleration > 0))
    return CheckResult::fail("", -1, "max_lateral_acceleration", double(l.max_lateral_acceleration),
                             "must be > 0");
  if (std::isnan(l.max_curvature) || !(l.max_curvature > 0))
    return CheckResult::fail("", -1, "max_curvature", double(l.max_curvature), "must be > 0");
  if (!(l.wheel_speed_fraction > 0 && l.wheel_speed_fraction <= 1))
    return CheckResult::fail("", -1, "wheel_speed_fraction", double(l.wheel_speed_fraction),
                             "must lie in (0, 1]");
  if (!(l.max_joint_angle > 0 && l.max_joint_angle <= pi / 2))
    return CheckResult::fail("", -1, "max_joint_angle", double(l.max_joint_angle),
                             "must lie in (0, pi/2]");
  if (!(l.cusp_angle > 0 && l.cusp_angle < pi))
    return CheckResult::fail("", -1, "cusp_angle", double(l.cusp_angle), "must lie in (0, pi)");
  if (!isfinite(l.resolution) || !(l.resolution > 0))
    return CheckResult::fail("", -1, "resolution", double(l.resolution),
                             "must be a finite number > 0");
  if (!isfinite(l.min_spacing) || !(l.min_spacing > 0))
    return CheckResult::fail("", -1, "min_spacing", double(l.min_spacing),
                             "must be a finite number > 0");
  return CheckResult::pass();
}

/// One segment of a path: run with one motion strategy from a start posture to an end posture.
template <typename Scalar>
struct PathSegment {
  Scalar sigma{1};  ///< +1 forward, -1 backward (Eq. 27)
  PathTrajectory<Scalar> trajectory;
  int first_waypoint{0};    ///< index into the plan's waypoints
  int last_waypoint{0};     ///< the cusp or the goal
  Posture<Scalar> start;    ///< theta_N (heading), x, y at the segment's start
  Posture<Scalar> end;      ///< the set-point at the cusp or goal (Eq. 13)
  Scalar max_speed{0};      ///< largest |v_Nr| of the profile [m/s]
  Scalar max_curvature{0};  ///< largest |kappa| on the segment [1/m]
};

/// A whole path: its segments in order, joined by set-points at the cusps.
template <typename Scalar>
struct PathPlan {
  std::vector<Waypoint<Scalar>> waypoints;
  PathLimits<Scalar> limits;
  std::vector<PathSegment<Scalar>> segments;
  bool timed{false};  ///< the waypoints' own times set the time laws (no speed profile)

  Scalar length() const noexcept {
    Scalar s = 0;
    for (const auto& seg : segments) s += seg.trajectory.length();
    return s;
  }
  /// Sum of the segments' durations [s] (without the time spent settling at the cusps).
  Scalar duration() const noexcept {
    Scalar d = 0;
    for (const auto& seg : segments) d += seg.trajectory.duration();
    return d;
  }
};

namespace detail {

// Four significant digits, for limits and measured values in messages.
inline std::string rounded(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

inline std::string waypoint_path(int i) {
  return "waypoints[" + std::to_string(i) + "]";
}

template <typename Scalar>
[[noreturn]] void path_fail(const std::string& field, const std::string& rule,
                            const std::string& got) {
  throw PathError(field, rule, got);
}

}  // namespace detail

/// Builds a plan from waypoints for a vehicle (the controller's model) whose first segment runs
/// with motion strategy first_sigma (-1 backward, +1 forward); each cusp flips it. Throws PathError
/// on too few waypoints, non-finite values, duplicates, a theta against the direction of travel,
/// mixed timing, a curvature the vehicle cannot follow, or limits that leave no admissible speed.
/// start_speed: |v_N| [m/s] at the first segment's start when it is above min_speed (a plan
/// handed over while the vehicle moves, PathFollower::update_plan), capped by the limits there;
/// 0, the default, starts at min_speed. Ignored for a timed plan.
template <typename Scalar, int N>
PathPlan<Scalar> build_path(const std::vector<Waypoint<Scalar>>& waypoints, Scalar first_sigma,
                            const PathLimits<Scalar>& limits, const Vehicle<Scalar, N>& model,
                            Scalar start_speed = Scalar(0)) {
  using detail::path_fail;
  using detail::waypoint_path;
  using std::abs;
  using std::atan2;
  using std::cos;
  using std::sin;
  using std::sqrt;
  if (const CheckResult c = check_path_limits(limits); !c)
    throw PathError(check_message(c, "limits."));
  if (!(first_sigma == Scalar(1) || first_sigma == Scalar(-1)))
    path_fail<Scalar>("sigma", "must be -1 (backward) or +1 (forward)", format_number(first_sigma));
  if (!std::isfinite(double(start_speed)) || !(start_speed >= 0))
    path_fail<Scalar>("start_speed", "must be a finite number >= 0", format_number(start_speed));
  const int n = int(waypoints.size());
  if (n < 2) path_fail<Scalar>("waypoints", "must list at least 2 waypoints", std::to_string(n));

  const bool timed = bool(waypoints[0].time);
  for (int i = 0; i < n; ++i) {
    const Waypoint<Scalar>& w = waypoints[i];
    if (!std::isfinite(double(w.x)))
      path_fail<Scalar>(waypoint_path(i) + ".x", "must be a finite number", format_number(w.x));
    if (!std::isfinite(double(w.y)))
      path_fail<Scalar>(waypoint_path(i) + ".y", "must be a finite number", format_number(w.y));
    if (w.theta && !std::isfinite(double(*w.theta)))
      path_fail<Scalar>(waypoint_path(i) + ".theta", "must be a finite number",
                        format_number(*w.theta));
    if (bool(w.time) != timed)
      path_fail<Scalar>(waypoint_path(i) + ".time",
                        "must be given for every waypoint or for none (waypoints[0] " +
                            std::string(timed ? "has" : "has none") + ")",
                        w.time ? format_number(*w.time) : "nothing");
    if (timed && !std::isfinite(double(*w.time)))
      path_fail<Scalar>(waypoint_path(i) + ".time", "must be a finite number",
                        format_number(*w.time));
    if (timed && i > 0 && !(*w.time > *waypoints[i - 1].time))
      path_fail<Scalar>(waypoint_path(i) + ".time",
                        "must be later than waypoints[" + std::to_string(i - 1) + "].time (" +
                            format_number(*waypoints[i - 1].time) + ")",
                        format_number(*w.time));
    if (i > 0) {
      const Scalar d = std::hypot(w.x - waypoints[i - 1].x, w.y - waypoints[i - 1].y);
      if (!(d >= limits.min_spacing))
        path_fail<Scalar>(waypoint_path(i),
                          "must lie at least " + format_number(limits.min_spacing) +
                              " m from waypoints[" + std::to_string(i - 1) + "] (min_spacing)",
                          "a distance of " + format_number(d) + " m");
    }
  }

  // Cusps: the chord direction turns by more than cusp_angle.
  std::vector<int> ends;  // last waypoint of each segment
  const Scalar cos_cusp = cos(limits.cusp_angle);
  for (int i = 1; i + 1 < n; ++i) {
    const Vec2<Scalar> a{waypoints[i].x - waypoints[i - 1].x, waypoints[i].y - waypoints[i - 1].y};
    const Vec2<Scalar> b{waypoints[i + 1].x - waypoints[i].x, waypoints[i + 1].y - waypoints[i].y};
    if (a.dot(b) < cos_cusp * a.norm() * b.norm()) ends.push_back(i);
  }
  ends.push_back(n - 1);
  for (int i = 1; i + 1 < n; ++i)
    if (waypoints[i].theta && std::find(ends.begin(), ends.end(), i) == ends.end())
      path_fail<Scalar>(waypoint_path(i) + ".theta",
                        "is honoured only at a segment's ends (first waypoint, cusps, last "
                        "waypoint); remove it here",
                        format_number(*waypoints[i].theta));

  PathPlan<Scalar> plan;
  plan.waypoints = waypoints;
  plan.limits = limits;
  plan.timed = timed;
  const Scalar wheel_budget = limits.wheel_speed_fraction * model.tractor().max_wheel_speed;
  Scalar sigma = first_sigma;
  int first = 0;
  std::optional<Vec2<Scalar>> carried_tangent;  // start tangent after a cusp (heading kept)
  for (std::size_t k = 0; k < ends.size(); ++k) {
    const int last = ends[k];
    const std::string seg_name = "segments[" + std::to_string(k) + "]";
    const char* direction = sigma > 0 ? "forward" : "backward";
    // Chord-length parameter and the geometry splines.
    std::vector<Scalar> u{0}, xs{waypoints[first].x}, ys{waypoints[first].y};
    for (int i = first + 1; i <= last; ++i) {
      u.push_back(u.back() + std::hypot(waypoints[i].x - waypoints[i - 1].x,
                                        waypoints[i].y - waypoints[i - 1].y));
      xs.push_back(waypoints[i].x);
      ys.push_back(waypoints[i].y);
    }
    // End tangents (unit, along the direction of travel): theta where given, else the one carried
    // over the cusp (so theta_N stays put while the vehicle reverses), else natural.
    auto travel = [&](Scalar theta) {
      return Vec2<Scalar>(sigma * cos(theta), sigma * sin(theta));
    };
    auto check_along = [&](int i, const Vec2<Scalar>& tangent, const Vec2<Scalar>& chord) {
      if (!(tangent.dot(chord) > 0))
        path_fail<Scalar>(waypoint_path(i) + ".theta",
                          "must point along the direction of travel (" + std::string(direction) +
                              ") of " + seg_name + "; the heading is theta_N, backward travel is " +
                              "along theta + pi",
                          format_number(*waypoints[i].theta));
    };
    SplineEnd<Scalar> sx, sy, ex, ey;
    const Vec2<Scalar> first_chord{xs[1] - xs[0], ys[1] - ys[0]};
    const Vec2<Scalar> last_chord{xs.back() - xs[xs.size() - 2], ys.back() - ys[ys.size() - 2]};
    if (waypoints[first].theta) {
      const Vec2<Scalar> t = travel(*waypoints[first].theta);
      check_along(first, t, first_chord);
      sx.slope = t.x();
      sy.slope = t.y();
    } else if (carried_tangent) {
      sx.slope = carried_tangent->x();
      sy.slope = carried_tangent->y();
    }
    if (waypoints[last].theta) {
      const Vec2<Scalar> t = travel(*waypoints[last].theta);
      check_along(last, t, last_chord);
      ex.slope = t.x();
      ey.slope = t.y();
    }
    CubicSpline<Scalar> gx = CubicSpline<Scalar>::interpolate(u, xs, sx, ex);
    CubicSpline<Scalar> gy = CubicSpline<Scalar>::interpolate(u, ys, sy, ey);

    // Grid along u: arc length (3-point Gauss-Legendre per cell), curvature, speed limit.
    const Scalar u_end = u.back();
    const int cells = std::max(8, int(std::ceil(double(u_end / limits.resolution))));
    std::vector<Scalar> ug(cells + 1), sg(cells + 1, 0), vlim(cells + 1), kap(cells + 1);
    auto speed_at = [&](Scalar uu) { return std::hypot(gx.evaluate(uu).d1, gy.evaluate(uu).d1); };
    for (int j = 0; j <= cells; ++j) ug[j] = u_end * Scalar(j) / Scalar(cells);
    for (int j = 1; j <= cells; ++j) {
      const Scalar a = ug[j - 1], h = ug[j] - a, m = a + h / 2, r = h * Scalar(0.3872983346207417);
      sg[j] = sg[j - 1] + h / Scalar(18) *
                              (Scalar(5) * speed_at(m - r) + Scalar(8) * speed_at(m) +
                               Scalar(5) * speed_at(m + r));
    }
    const Scalar kappa_limit =
        std::min(limits.max_curvature, max_steady_curvature(model, sigma, limits.max_joint_angle));
    Scalar seg_max_kappa = 0;
    for (int j = 0; j <= cells; ++j) {
      const SplinePoint<Scalar> px = gx.evaluate(ug[j]), py = gy.evaluate(ug[j]);
      const Scalar sp = std::hypot(px.d1, py.d1);
      if (!(sp > 0))
        path_fail<Scalar>(seg_name, "the spline through its waypoints must not stop (P'(u) = 0)",
                          "u = " + format_number(ug[j]));
      // Curvature in the direction of travel (sigma = -1 runs the same geometry, the heading is
      // reversed but the turning sense along the path is unchanged).
      Scalar kappa = (px.d1 * py.d2 - py.d1 * px.d2) / (sp * sp * sp);
      kap[j] = kappa;
      seg_max_kappa = std::max(seg_max_kappa, abs(kappa));
      const SteadyTurn<Scalar, N> turn = steady_turn(model, kappa, sigma, limits.max_joint_angle);
      if (!(abs(kappa) <= kappa_limit) || !turn.feasible) {
        // Report the peak of this stretch of excess curvature, at the waypoint nearest to it.
        int peak = j;
        Scalar peak_kappa = abs(kappa);
        for (int jj = j + 1; jj <= cells; ++jj) {
          const SplinePoint<Scalar> qx = gx.evaluate(ug[jj]), qy = gy.evaluate(ug[jj]);
          const Scalar q_sp = std::hypot(qx.d1, qy.d1);
          const Scalar k2 = abs(qx.d1 * qy.d2 - qy.d1 * qx.d2) / (q_sp * q_sp * q_sp);
          if (!(k2 > kappa_limit)) break;
          if (k2 > peak_kappa) peak_kappa = k2, peak = jj;
        }
        kappa = peak_kappa;
        int near = first;
        for (int i = first; i <= last; ++i)
          if (abs(u[i - first] - ug[peak]) < abs(u[near - first] - ug[peak])) near = i;
        const bool vehicle_bound = kappa_limit < limits.max_curvature;
        path_fail<Scalar>(waypoint_path(near),
                          "the path's curvature near here must not exceed " +
                              detail::rounded(double((kappa_limit))) + " 1/m (" +
                              (vehicle_bound ? std::string("what the vehicle can follow ") +
                                                   direction + " with |beta_i| <= max_joint_angle"
                                             : std::string("max_curvature")) +
                              "); move the waypoints apart or smooth the turn",
                          detail::rounded(double((abs(kappa)))) + " 1/m");
      }
      Scalar v = limits.max_speed;
      if (turn.wheel_speed > 0 && std::isfinite(double(wheel_budget)))
        v = std::min(v, wheel_budget / turn.wheel_speed);
      if (abs(kappa) > 0 && std::isfinite(double(limits.max_lateral_acceleration)))
        v = std::min(v, sqrt(limits.max_lateral_acceleration / abs(kappa)));
      vlim[j] = v;
      if (!timed && v < limits.min_speed)
        path_fail<Scalar>(seg_name,
                          "the limits allow only " + detail::rounded(double((v))) +
                              " m/s at s = " + detail::rounded(double((sg[j]))) +
                              " m, below min_speed; lower min_speed or relax the limits",
                          format_number(limits.min_speed) + " m/s");
    }

    CubicSpline<Scalar> law;
    Scalar seg_max_speed = 0;
    if (!timed) {
      // Forward and backward passes of the acceleration limit, from min_speed to min_speed.
      std::vector<Scalar> v = vlim;
      v[0] = std::min(v[0], k == 0 ? std::max(limits.min_speed, start_speed) : limits.min_speed);
      for (int j = 1; j <= cells; ++j)
        v[j] = std::min(v[j], sqrt(v[j - 1] * v[j - 1] +
                                   Scalar(2) * limits.max_acceleration * (sg[j] - sg[j - 1])));
      v[cells] = std::min(v[cells], limits.min_speed);
      for (int j = cells; j-- > 0;)
        v[j] = std::min(v[j], sqrt(v[j + 1] * v[j + 1] +
                                   Scalar(2) * limits.max_acceleration * (sg[j + 1] - sg[j])));
      std::vector<Scalar> tg(cells + 1, 0);
      for (int j = 1; j <= cells; ++j)
        tg[j] = tg[j - 1] + Scalar(2) * (sg[j] - sg[j - 1]) / (v[j - 1] + v[j]);
      for (int j = 0; j <= cells; ++j) seg_max_speed = std::max(seg_max_speed, v[j]);
      SplineEnd<Scalar> ls, le;
      ls.slope = v[0] / speed_at(ug[0]);
      le.slope = v[cells] / speed_at(ug[cells]);
      law = CubicSpline<Scalar>::interpolate(tg, ug, ls, le);
    } else {
      // The plan's own timing: u(t) through the waypoints' times (natural ends); it must keep
      // moving forward (A2) and stay within the limits.
      std::vector<Scalar> tw;
      for (int i = first; i <= last; ++i) tw.push_back(*waypoints[i].time - *waypoints[first].time);
      law = CubicSpline<Scalar>::interpolate(tw, u);
      const int checks = 20 * (last - first) + 1;
      for (int j = 0; j < checks; ++j) {
        const Scalar t = tw.back() * Scalar(j) / Scalar(checks - 1);
        const SplinePoint<Scalar> p = law.evaluate(t);
        const Scalar speed = p.d1 * speed_at(p.value);
        int near = first;
        while (near < last && *waypoints[near + 1].time - *waypoints[first].time <= t) ++near;
        if (!(speed > 0))
          path_fail<Scalar>(waypoint_path(near) + ".time",
                            "the timing must keep the vehicle moving along the path (v_r != 0, A2)",
                            detail::rounded(double((speed))) + " m/s at t = " +
                                detail::rounded(double((t + *waypoints[first].time))) + " s");
        int cell = 0;
        while (cell < cells && ug[cell + 1] <= p.value) ++cell;
        const Scalar allowed = std::max(vlim[cell], vlim[std::min(cell + 1, cells)]);
        if (speed > allowed * Scalar(1.05))
          path_fail<Scalar>(waypoint_path(near) + ".time",
                            "the timing asks for more than the " +
                                detail::rounded(double((allowed))) + " m/s the limits allow there",
                            detail::rounded(double((speed))) + " m/s");
        seg_max_speed = std::max(seg_max_speed, speed);
      }
    }

    PathSegment<Scalar> seg;
    seg.sigma = sigma;
    seg.first_waypoint = first;
    seg.last_waypoint = last;
    seg.max_speed = seg_max_speed;
    seg.max_curvature = seg_max_kappa;
    const SplinePoint<Scalar> x0 = gx.evaluate(0), y0 = gy.evaluate(0);
    const SplinePoint<Scalar> x1 = gx.evaluate(u_end), y1 = gy.evaluate(u_end);
    seg.start = {
        waypoints[first].theta ? *waypoints[first].theta : atan2(sigma * y0.d1, sigma * x0.d1),
        x0.value, y0.value};
    seg.end = {waypoints[last].theta ? *waypoints[last].theta : atan2(sigma * y1.d1, sigma * x1.d1),
               x1.value, y1.value};
    seg.trajectory = PathTrajectory<Scalar>(std::move(gx), std::move(gy), std::move(law),
                                            CubicSpline<Scalar>::interpolate(ug, sg));
    // After the cusp the vehicle keeps its heading and travels the other way: the next start
    // tangent is the reverse of this end tangent.
    const Vec2<Scalar> end_tangent = Vec2<Scalar>(x1.d1, y1.d1).normalized();
    carried_tangent = -end_tangent;
    plan.segments.push_back(std::move(seg));
    first = last;
    sigma = -sigma;
  }
  return plan;
}

/// Non-throwing check of a path: the message build_path would throw, or empty when it is valid.
template <typename Scalar, int N>
std::string validate_path(const std::vector<Waypoint<Scalar>>& waypoints, Scalar first_sigma,
                          const PathLimits<Scalar>& limits, const Vehicle<Scalar, N>& model) {
  try {
    build_path(waypoints, first_sigma, limits, model);
  } catch (const PathError& e) {
    return e.what();
  }
  return {};
}

}  // namespace ntrailer
