// Where a new plan meets the vehicle's progress on the old one. A planner that replans at about
// 1 Hz (Nav2's default behaviour tree) hands over a new plan each second; starting each from its
// first segment at rest would restart the speed profile every second. Instead the follower
// projects the point it is tracking onto the new plan and carries on from there, at the time of
// the new time law where it reaches that point (PathFollower::update_plan). These are the two
// pieces of math: the nearest point of a segment, and the time law inverted.
#pragma once

#include <ntrailer/core/types.hpp>
#include <ntrailer/path/path.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace ntrailer {

/// The nearest point of a segment's path to a point.
template <typename Scalar>
struct PathProjection {
  Scalar u{0};  ///< path parameter of the nearest point, in [0, u_end]
  Scalar distance{Constants<Scalar>::infinity()};  ///< to the point [m]
  Vec2<Scalar> point{Vec2<Scalar>::Zero()};        ///< the nearest point [m]
};

/// Nearest point of the segment's geometry P(u) to p: a scan of `samples` cells, then Newton on
/// (P(u) - p) . P'(u) = 0 inside the best cell (clamped to it). Exact to rounding for a point on
/// the path. noexcept, no allocation.
template <typename Scalar>
PathProjection<Scalar> project_onto_segment(const PathSegment<Scalar>& seg, const Vec2<Scalar>& p,
                                            int samples = 256) noexcept {
  const PathTrajectory<Scalar>& tr = seg.trajectory;
  const Scalar u0 = tr.geometry_x().front(), u1 = tr.geometry_x().back();
  auto dist2 = [&](Scalar u) { return (tr.at_parameter(u).position - p).squaredNorm(); };
  const int n = std::max(samples, 2);
  int best = 0;
  Scalar best_d2 = dist2(u0);
  for (int j = 1; j <= n; ++j) {
    const Scalar d2 = dist2(u0 + (u1 - u0) * Scalar(j) / Scalar(n));
    if (d2 < best_d2) best_d2 = d2, best = j;
  }
  const Scalar h = (u1 - u0) / Scalar(n);
  const Scalar lo = u0 + h * Scalar(std::max(best - 1, 0)),
               hi = u0 + h * Scalar(std::min(best + 1, n));
  Scalar u = u0 + h * Scalar(best);
  for (int it = 0; it < 20; ++it) {
    const CurvePoint<Scalar> c = tr.at_parameter(u);
    const Vec2<Scalar> e = c.position - p;
    const Scalar g = e.dot(c.velocity);
    const Scalar dg = c.velocity.squaredNorm() + e.dot(c.acceleration);
    if (!(dg > 0)) break;
    const Scalar next = std::clamp(u - g / dg, lo, hi);
    const bool done =
        std::abs(next - u) <= Constants<Scalar>::epsilon() * (Scalar(1) + std::abs(u));
    u = next;
    if (done) break;
  }
  PathProjection<Scalar> out;
  out.u = dist2(u) <= best_d2 ? u : u0 + h * Scalar(best);
  out.point = tr.at_parameter(out.u).position;
  out.distance = (out.point - p).norm();
  return out;
}

/// The time tau in [0, duration] at which the segment's time law reaches parameter u (the law is
/// increasing, so bisection; 80 halvings reach rounding). noexcept.
template <typename Scalar>
Scalar time_at_parameter(const PathTrajectory<Scalar>& tr, Scalar u) noexcept {
  Scalar lo = 0, hi = tr.duration();
  if (!(u > tr.time_law().evaluate(lo).value)) return lo;
  if (!(u < tr.time_law().evaluate(hi).value)) return hi;
  for (int it = 0; it < 80 && hi - lo > Scalar(0); ++it) {
    const Scalar mid = (lo + hi) / 2;
    if (mid <= lo || mid >= hi) break;
    (tr.time_law().evaluate(mid).value < u ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

/// A planner's dense plan (Nav2's: a pose every costmap cell) thinned for build_path, whose
/// spline through every cell would follow the grid's staircase: keeps the first and the last
/// waypoint, every cusp (the chord turns by more than cusp_angle between a waypoint's neighbours,
/// as build_path finds them), and otherwise a waypoint once it lies at least `spacing` [m] from
/// the last one kept; one kept closer than spacing / 2 before a cusp or the last waypoint gives
/// way to it. Throws PathError for a spacing that is not a finite number > 0.
template <typename Scalar>
std::vector<Waypoint<Scalar>> thin_plan(const std::vector<Waypoint<Scalar>>& plan, Scalar spacing,
                                        Scalar cusp_angle = Constants<Scalar>::pi() / 2) {
  if (!std::isfinite(double(spacing)) || !(spacing > 0))
    throw PathError("plan_spacing", "must be a finite number > 0", format_number(spacing));
  const std::size_t n = plan.size();
  if (n <= 2) return plan;
  auto gap = [](const Waypoint<Scalar>& a, const Waypoint<Scalar>& b) {
    return std::hypot(b.x - a.x, b.y - a.y);
  };
  const Scalar cos_cusp = std::cos(cusp_angle);
  std::vector<Waypoint<Scalar>> out{plan.front()};
  bool back_is_fixed = true;  // the first waypoint or a cusp: never given way
  for (std::size_t i = 1; i + 1 < n; ++i) {
    const Vec2<Scalar> a{plan[i].x - plan[i - 1].x, plan[i].y - plan[i - 1].y};
    const Vec2<Scalar> b{plan[i + 1].x - plan[i].x, plan[i + 1].y - plan[i].y};
    const bool cusp = a.norm() > 0 && b.norm() > 0 && a.dot(b) < cos_cusp * a.norm() * b.norm();
    const Scalar d = gap(out.back(), plan[i]);
    if (cusp) {
      if (d < spacing / 2 && !back_is_fixed) out.pop_back();
      out.push_back(plan[i]);
      back_is_fixed = true;
    } else if (d >= spacing) {
      out.push_back(plan[i]);
      back_is_fixed = false;
    }
  }
  if (gap(out.back(), plan.back()) < spacing / 2 && !back_is_fixed) out.pop_back();
  out.push_back(plan.back());
  return out;
}

}  // namespace ntrailer
