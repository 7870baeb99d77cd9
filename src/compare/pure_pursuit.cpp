#include <ntrailer/compare/pure_pursuit.hpp>

#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/core/scaling.hpp>
#include <ntrailer/core/vfo.hpp>

#include "constructor_checks.hpp"

#include <algorithm>
#include <cmath>

namespace ntrailer {
namespace {

using detail::finite_nonnegative;
using detail::finite_positive;

// Progress search: at most this many control periods forward per step (the nearest point moves
// about |v_N| T per step; the search stops at the first increase of the distance).
constexpr int kMaxProgressSteps = 400;
// Look-ahead search: the march covers L in about this many steps of time, at most
// kMaxMarchSteps of them, then bisects the bracket this many times.
constexpr double kMarchPerLookahead = 4;
constexpr int kMaxMarchSteps = 64;
constexpr int kBisections = 4;
// Segment boundaries: bisections of the time axis (far below any control period).
constexpr int kBoundaryBisections = 200;

// The smallest t in (lo, hi] with pred(t), given !pred(lo) and pred(hi).
template <typename Pred>
double first_true(double lo, double hi, const Pred& pred) {
  for (int i = 0; i < kBoundaryBisections && lo < hi; ++i) {
    const double mid = lo + (hi - lo) / 2;
    if (mid <= lo || mid >= hi) break;
    (pred(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace

CheckResult check_pure_pursuit(const PurePursuitParams& p) noexcept {
  constexpr const char* g = "controller.pure_pursuit";
  if (!finite_positive(p.lookahead_time))
    return CheckResult::fail(g, -1, "lookahead_time", p.lookahead_time,
                             "must be a finite number > 0");
  if (!finite_positive(p.min_lookahead))
    return CheckResult::fail(g, -1, "min_lookahead", p.min_lookahead,
                             "must be a finite number > 0");
  if (!(std::isfinite(p.max_lookahead) && p.max_lookahead >= p.min_lookahead))
    return CheckResult::fail(g, -1, "max_lookahead", p.max_lookahead,
                             "must be a finite number >= min_lookahead");
  if (!finite_nonnegative(p.regulated_min_radius))
    return CheckResult::fail(g, -1, "regulated_min_radius", p.regulated_min_radius,
                             "must be a finite number >= 0");
  if (!finite_nonnegative(p.k_along))
    return CheckResult::fail(g, -1, "k_along", p.k_along, "must be a finite number >= 0");
  return CheckResult::pass();
}

double pursuit_curvature(const Posture<double>& q_N, double sigma,
                         const Vec2<double>& target) noexcept {
  // The frame of travel: theta_N, turned by pi when backing (sigma = -1).
  const double heading = sigma < 0 ? q_N.theta + Constants<double>::pi() : q_N.theta;
  const double dx = target.x() - q_N.x, dy = target.y() - q_N.y;
  const double lateral = -std::sin(heading) * dx + std::cos(heading) * dy;
  const double d2 = dx * dx + dy * dy;
  // kappa = 2 sin(alpha) / d = 2 lateral / d^2 (the arc through the target tangent to travel).
  return d2 > 0 ? 2 * lateral / d2 : 0.0;
}

PurePursuitController::PurePursuitController(const Vehicle<double>& model,
                                             const PurePursuitParams& params,
                                             const TimedReference& reference, double control_period,
                                             double w, double delta)
    : model_(model),
      params_(params),
      reference_(reference),
      period_(control_period),
      w_(w),
      delta_(delta) {
  if (const CheckResult c = check_pure_pursuit(params); !c) detail::raise(c);
  detail::check_period_and_stop_rule(control_period, w, delta);
  if (reference.is_set_point()) throw InvalidParameter("", kSetPointRefusal, "");
  const double end = reference_.end_time();
  if (!reference_.is_path()) {
    start_ = {0.0};
    move_end_ = {end};
    return;
  }
  const int segments = reference_.segment_at(end) + 1;
  start_.assign(std::size_t(segments), 0.0);
  move_end_.assign(std::size_t(segments), end);
  for (int k = 1; k < segments; ++k)
    start_[k] =
        first_true(start_[k - 1], end, [&](double t) { return reference_.segment_at(t) >= k; });
  for (int k = 0; k + 1 < segments; ++k)
    move_end_[k] = first_true(start_[k], start_[k + 1], [&](double t) {
      return reference_.segment_at(t) > k || reference_.dwelling(t);
    });
}

Vec2<double> PurePursuitController::position(double t) const noexcept {
  const Posture<double> p = reference_.sample(t).posture;
  return {p.x, p.y};
}

LoopStep<double> PurePursuitController::step(
    double t, const Posture<double>& q_N, const Eigen::Ref<const Eigen::VectorXd>& beta) noexcept {
  LoopStep<double> out;
  ControlOutput<double>& c = out.control;
  const int n = model_.trailer_count();
  if (!std::isfinite(t) || beta.size() != n || !beta.allFinite() || !std::isfinite(q_N.theta) ||
      !std::isfinite(q_N.x) || !std::isfinite(q_N.y)) {
    c.status = ControlStatus::invalid_input;
    if (std::isfinite(t)) out.reference = reference_.sample(t);
    return out;
  }
  const ReferenceSample<double>& ref = out.reference = reference_.sample(t);
  c.error = posture_error(ref.posture, q_N);  // Eq. 16
  c.weighted_error_norm = weighted_error_norm(c.error, w_);
  const double sigma = reference_.sigma_at(t);
  const Vec2<double> p_N{q_N.x, q_N.y};
  const Vec2<double> p_r{ref.posture.x, ref.posture.y};
  const PurePursuitParams& pp = params_;

  double speed = 0, kappa = 0, direction = sigma;
  if (reference_.dwelling(t) || t >= reference_.end_time()) {
    // Standing: approach the reference posture, stop by Eq. 43.
    if (c.weighted_error_norm <= delta_) {
      c.status = ControlStatus::goal_reached;
      return out;
    }
    const Vec2<double> d = p_r - p_N;
    const Vec2<double> travel =
        sigma * Vec2<double>{std::cos(ref.posture.theta), std::sin(ref.posture.theta)};
    direction = d.dot(travel) >= 0 ? sigma : -sigma;
    speed = std::min(d.norm(), pp.max_lookahead) / pp.lookahead_time;
    kappa = pursuit_curvature(q_N, direction, p_r);
  } else {
    const int seg = std::max(0, reference_.segment_at(t));
    const double lo = start_[std::size_t(seg)], hi = move_end_[std::size_t(seg)];
    if (!started_ || seg != s_segment_) {
      s_ = std::max(lo, std::min(t, hi));
      if (!started_) s_ = lo;
      s_segment_ = seg;
      started_ = true;
    }
    // The progress point: forward from the last one while the distance decreases.
    double best = (position(s_) - p_N).squaredNorm();
    for (int j = 0; j < kMaxProgressSteps && s_ < hi; ++j) {
      const double tau = std::min(s_ + period_, hi);
      const double d2 = (position(tau) - p_N).squaredNorm();
      if (!(d2 < best)) break;
      best = d2;
      s_ = tau;
    }
    const ReferenceSample<double> at_s = reference_.sample(s_);
    const double speed_r = std::abs(ref.unicycle[1]);
    const double L = std::clamp(pp.lookahead_time * speed_r, pp.min_lookahead, pp.max_lookahead);
    // The look-ahead point: the first reference point after s at distance >= L from the trailer.
    const double march_speed = std::max(std::abs(at_s.unicycle[1]), speed_r);
    const double h =
        march_speed > 0 ? std::max(period_, L / (kMarchPerLookahead * march_speed)) : period_;
    double before = s_, tau = s_;
    Vec2<double> target = position(s_);
    bool found = (target - p_N).norm() >= L;
    for (int j = 0; j < kMaxMarchSteps && !found && tau < hi; ++j) {
      before = tau;
      tau = std::min(tau + h, hi);
      target = position(tau);
      found = (target - p_N).norm() >= L;
    }
    if (found && tau > before) {
      double a = before, b = tau;
      for (int j = 0; j < kBisections; ++j) {
        const double mid = (a + b) / 2;
        ((position(mid) - p_N).norm() >= L ? b : a) = mid;
      }
      target = position(b);
    }
    kappa = pursuit_curvature(q_N, sigma, target);
    // The along-track error: how far the reference at t is ahead along the tangent at s.
    Vec2<double> tangent = at_s.velocity;
    const double tn = tangent.norm();
    tangent = tn > 0 ? Vec2<double>(tangent / tn)
                     : Vec2<double>(sigma * std::cos(at_s.posture.theta),
                                    sigma * std::sin(at_s.posture.theta));
    const double e_along = (p_r - p_N).dot(tangent);
    speed = std::max(0.0, speed_r + pp.k_along * e_along);
  }
  // Regulation by curvature: below regulated_min_radius, |v_N| x r / regulated_min_radius.
  const double abs_kappa = std::abs(kappa);
  if (pp.regulated_min_radius > 0 && abs_kappa * pp.regulated_min_radius > 1)
    speed /= abs_kappa * pp.regulated_min_radius;
  const Velocity<double> u_N{kappa * speed, direction * speed};
  c.phi = u_N;
  // Eq. 20: u_0c = J_1^-1 ... J_N^-1 u_N, then Eq. 38-40.
  c.nominal = inner_loop(model_, beta, u_N);
  if (!c.nominal.allFinite()) {
    const NormalizedVelocity<double> nv = propagate_from_last_trailer_normalized(model_, beta, u_N);
    c.nominal = nv.direction;
    c.nominal_exponent = nv.exponent;
  }
  const ScaledCommand<double> scaled =
      scale_command(model_.tractor(), c.nominal, c.nominal_exponent);
  if (!scaled.bounded || !u_N.allFinite()) {
    c.status = ControlStatus::numerical_failure;
    c.nominal.setZero();
    c.nominal_exponent = 0;
    c.phi.setZero();
    return out;
  }
  c.command = scaled.command;
  c.wheels = scaled.wheels;
  c.scale = scaled.scale;
  c.saturated = scaled.saturated;
  return out;
}

}  // namespace ntrailer
