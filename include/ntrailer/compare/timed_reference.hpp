// The reference a comparator controller (NMPC, LQR, pure pursuit) samples: at any instant, in any
// order (a prediction horizon looks ahead, a Riccati sweep runs backward), without state. A
// set-point, a trajectory with its motion strategy sigma, or a waypoint path laid out in time:
// its segments end to end, each followed by a dwell at its end posture (the cusp's set-point, as
// the path follower settles there), the last one held for ever. Built once (copies the reference,
// allocating); sample() is noexcept and allocates nothing.
#pragma once

#include <ntrailer/core/reference_sample.hpp>
#include <ntrailer/core/types.hpp>
#include <ntrailer/path/path.hpp>
#include <ntrailer/reference/reference.hpp>

#include <algorithm>
#include <cmath>
#include <optional>
#include <type_traits>
#include <variant>
#include <vector>

namespace ntrailer {

class TimedReference {
 public:
  /// A set-point (sigma unused) or a trajectory followed with motion strategy sigma (Eq. 27).
  TimedReference(const Reference<double>& reference, double sigma)
      : reference_(reference), sigma_(sigma) {}

  /// A path plan: segment k runs over [T_k, T_k + d_k] (d_k its trajectory's duration), then its
  /// end posture is held over [T_k + d_k, T_k + d_k + dwell] (dwell >= 0 [s]); T_0 = 0.
  TimedReference(const PathPlan<double>& plan, double dwell) : reference_(SetPoint<double>{}) {
    double t = 0;
    for (const PathSegment<double>& s : plan.segments) {
      starts_.push_back(t);
      t += s.trajectory.duration() + dwell;
    }
    segments_ = plan.segments;
    dwell_ = dwell;
    if (!segments_.empty()) reference_ = SetPoint<double>{segments_.back().end};
  }

  bool is_path() const noexcept { return !segments_.empty(); }
  /// Whether the task is the set-point task (a set-point reference, not a path).
  bool is_set_point() const noexcept {
    return segments_.empty() && std::holds_alternative<SetPoint<double>>(reference_);
  }
  /// When the reference stops moving for good [s]: a path's last segment end, 0 for a set-point,
  /// the trajectory's duration for a path trajectory, +infinity for the periodic and unbounded
  /// kinds.
  double end_time() const noexcept {
    if (is_path()) return starts_.back() + segments_.back().trajectory.duration();
    if (is_set_point()) return 0;
    if (const auto* p = std::get_if<PathTrajectory<double>>(&reference_)) return p->duration();
    return Constants<double>::infinity();
  }
  /// The segment in progress at t (0-based; the dwell after a segment belongs to it), -1 when
  /// the reference is not a path.
  int segment_at(double t) const noexcept {
    if (!is_path()) return -1;
    int k = 0;
    while (k + 1 < int(starts_.size()) && t >= starts_[k + 1]) ++k;
    return k;
  }
  /// The motion strategy at t: the segment's for a path, else the constructor's sigma.
  double sigma_at(double t) const noexcept {
    const int k = segment_at(t);
    return k < 0 ? sigma_ : segments_[k].sigma;
  }
  /// Whether t falls in a dwell (or after the path's end): the reference stands still there.
  bool dwelling(double t) const noexcept {
    const int k = segment_at(t);
    return k >= 0 && t - starts_[k] >= segments_[k].trajectory.duration();
  }

  /// The reference at t: posture (theta_Nr = atan2(sigma y', sigma x') on the principal branch
  /// while moving, the set-point's or the segment end's theta while standing), velocity,
  /// acceleration and u_Nr (Eq. 15). Stateless: callers compare angles wrapped.
  ReferenceSample<double> sample(double t) const noexcept {
    const int k = segment_at(t);
    if (k >= 0) {
      const PathSegment<double>& s = segments_[k];
      const double local = t - starts_[k];
      if (local >= s.trajectory.duration())
        return ReferenceSample<double>::set_point(s.end.theta, s.end.x, s.end.y);
      return moving(s.trajectory.evaluate(std::max(local, 0.0)), s.sigma, s.start.theta);
    }
    if (const auto* sp = std::get_if<SetPoint<double>>(&reference_))
      return ReferenceSample<double>::set_point(sp->posture.theta, sp->posture.x, sp->posture.y);
    const CurvePoint<double> p = std::visit(
        [t](const auto& r) -> CurvePoint<double> {
          if constexpr (std::is_same_v<std::decay_t<decltype(r)>, SetPoint<double>>) {
            return CurvePoint<double>{};
          } else {
            return r.evaluate(t);
          }
        },
        reference_);
    return moving(p, sigma_, 0.0);
  }

 private:
  static ReferenceSample<double> moving(const CurvePoint<double>& p, double sigma,
                                        double still_theta) noexcept {
    ReferenceSample<double> s;
    s.velocity = p.velocity;
    s.acceleration = p.acceleration;
    s.unicycle = unicycle_velocity(p, sigma);
    const double theta = p.velocity.squaredNorm() > 0
                             ? std::atan2(sigma * p.velocity.y(), sigma * p.velocity.x())
                             : still_theta;
    s.posture = {theta, p.position.x(), p.position.y()};
    return s;
  }

  Reference<double> reference_;
  double sigma_{1};
  std::vector<PathSegment<double>> segments_;
  std::vector<double> starts_;
  double dwell_{0};
};

}  // namespace ntrailer
