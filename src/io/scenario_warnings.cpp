// The paper's tuning advice, checked on a scenario that is otherwise valid.
#include "scenario_schema.hpp"

#include <ntrailer/path/path_follower.hpp>

#include <algorithm>
#include <cmath>
#include <optional>

namespace ntrailer::detail {
namespace {

// The reference's speed ||p_r'|| over [0, duration]: its least value, where, and its peak.
struct SpeedRange {
  double min{0}, max{0}, at{0};
};

struct SpeedOf {
  double duration;
  long samples;

  std::optional<SpeedRange> operator()(const SetPoint<double>&) const { return std::nullopt; }
  std::optional<SpeedRange> operator()(const PathTrajectory<double>&) const { return std::nullopt; }
  std::optional<SpeedRange> operator()(const EllipseTrajectory<double>& e) const {
    // ||p'|| = |omega| sqrt(ax^2 sin^2 + ay^2 cos^2): between |omega| min(ax, ay) and max.
    return SpeedRange{std::abs(e.omega) * std::min(e.ax, e.ay),
                      std::abs(e.omega) * std::max(e.ax, e.ay), 0};
  }
  std::optional<SpeedRange> operator()(const LineTrajectory<double>& l) const {
    return SpeedRange{std::abs(l.speed), std::abs(l.speed), 0};
  }
  std::optional<SpeedRange> operator()(const CircleTrajectory<double>& c) const {
    const double speed = std::abs(c.omega) * c.radius;
    return SpeedRange{speed, speed, 0};
  }
  template <typename Curve>
  std::optional<SpeedRange> operator()(const Curve& curve) const {
    SpeedRange r{HUGE_VAL, 0, 0};
    for (long k = 0; k < samples; ++k) {
      const double t = duration * double(k) / double(samples - 1);
      const double speed = curve.evaluate(t).velocity.norm();
      if (speed < r.min) r.min = speed, r.at = t;
      r.max = std::max(r.max, speed);
    }
    return r;
  }
};

std::optional<SpeedRange> reference_speed_range(const Scenario& sc) {
  if (sc.controller.vfo.task != Task::tracking || sc.path) return std::nullopt;
  const long samples = std::min<long>(4096, std::max<long>(2, sc.simulation.periods() + 1));
  return std::visit(SpeedOf{sc.simulation.duration, samples}, sc.reference);
}

}  // namespace

// Never an error: a user may have reasons (folding admissible, footnote 3; a deliberate model
// mismatch).
std::vector<std::string> scenario_warnings(const Scenario& sc) {
  std::vector<std::string> w;
  const VfoParams<double>& v = sc.controller.vfo;
  const auto num = [](double x) { return format_number(x); };

  // Remark 2, 1: k_p in (0, 5) from experience; 2: k_a = 2 k_p.
  if (v.k_p >= 5)
    w.push_back("controller.k_p: " + num(v.k_p) +
                " is above the (0, 5) that Remark 2 suggests; expect a high control cost and "
                "sensitivity to measurement noise");
  if (v.k_a < v.k_p)
    w.push_back("controller.k_a: " + num(v.k_a) + " is below k_p = " + num(v.k_p) +
                "; Remark 2 takes k_a = 2 k_p = " + num(2 * v.k_p) +
                " since orienting is the crucial VFO subprocess; expect a slow, wide approach");

  // Remark 3: one sigma serves all joints only with hitch offsets of one sign; Eq. 36 then asks
  // sigma = -sgn(L_hi) to avoid folding.
  int positive = 0, negative = 0;
  for (const TrailerParams<double>& t : sc.trailers) (t.hitch_offset > 0 ? positive : negative)++;
  const auto against_eq36 = [&](double sigma) {
    const double wanted = positive > 0 ? -1 : 1;
    return std::string(sigma > 0 ? "forward" : "backward") + " with " +
           (positive > 0 ? "positive" : "negative") +
           " hitch offsets; Eq. 36 asks sigma = " + num(wanted) +
           " (-sgn(L_h)), otherwise the vehicle may fold";
  };
  if (positive > 0 && negative > 0) {
    w.push_back("vehicle.trailers: hitch offsets of both signs (" + std::to_string(positive) +
                " positive, " + std::to_string(negative) +
                " negative): heterogeneous hitching, no sigma satisfies Eq. 36 for every joint and "
                "the vehicle may fold (Remark 3)");
  } else if (sc.path) {
    // A path has segments of both strategies; the follower guides the tractor on the pulling
    // ones (PathFollower, Guidance): only a pulling segment left to the cascade runs against
    // Eq. 36.
    const Vehicle<double> model = sc.controller_model();
    const std::vector<PathSegment<double>>& segments = sc.path->plan.segments;
    for (std::size_t k = 0; k < segments.size(); ++k) {
      const PathSegment<double>& seg = segments[k];
      const bool pulling = seg.sigma * (positive > 0 ? 1 : -1) > 0;
      if (pulling && segment_guidance(seg.sigma, model, sc.path->follower.tractor_guidance) ==
                         Guidance::last_trailer)
        w.push_back("reference.path: segment " + std::to_string(k) + " (waypoints " +
                    std::to_string(seg.first_waypoint) + " to " +
                    std::to_string(seg.last_waypoint) +
                    ") is guided by the last trailer and drives " + against_eq36(seg.sigma));
    }
  } else if (v.sigma != (positive > 0 ? -1 : 1)) {
    w.push_back("controller.sigma: " + num(v.sigma) + " drives " + against_eq36(v.sigma));
  }

  // The controller's model against the vehicle: a different sign inverts that joint's inner loop.
  for (std::size_t i = 0; i < sc.model_hitch_offsets.size() && i < sc.trailers.size(); ++i)
    if ((sc.model_hitch_offsets[i] > 0) != (sc.trailers[i].hitch_offset > 0))
      w.push_back("controller.hitch_offsets[" + std::to_string(i) + "]: " +
                  num(sc.model_hitch_offsets[i]) + " has the opposite sign of vehicle.trailers[" +
                  std::to_string(i) + "].hitch_offset = " + num(sc.trailers[i].hitch_offset) +
                  "; the inner loop (Eq. 20) then turns that joint the wrong way");

  // Eq. 34: for tracking, 0 < epsilon < inf_t |v_Nr(t)|; A2: v_Nr(t) != 0. The speed range is
  // exact for the ellipse, line and circle, and sampled over the run for the kinds whose speed
  // varies without a closed form (Lissajous, unicycle-driven, sampled). A path's segments stop
  // at their cusps by design (the set-point task takes over there): no check.
  if (const std::optional<SpeedRange> r = reference_speed_range(sc)) {
    // A2 (v_Nr != 0) as far as sampling can tell: a speed dip below 1e-3 of the peak.
    if (r->min <= 1e-3 * r->max)
      w.push_back("reference.trajectory: its speed falls to " + num(r->min) +
                  " m/s at t = " + num(r->at) + " s (peak " + num(r->max) +
                  " m/s); A2 asks v_Nr != 0: theta_Nr turns abruptly where it nearly stops");
    else if (v.epsilon >= r->min)
      w.push_back("controller.epsilon: " + num(v.epsilon) +
                  " is not below the reference's minimum speed " + num(r->min) +
                  " m/s (Eq. 34); theta_a freezes on the reference and tracking may stall");
  }

  // Tiny offsets: the inner loop's gain L_i / |L_hi| per joint multiplies the command.
  for (std::size_t i = 0; i < sc.trailers.size(); ++i) {
    const double gain = sc.trailers[i].length / std::abs(sc.trailers[i].hitch_offset);
    if (gain > 1e3) {
      w.push_back("vehicle.trailers[" + std::to_string(i) +
                  "].hitch_offset: L / |L_h| = " + num(gain) +
                  " makes the inner loop (Eq. 9, 20) ill-conditioned; commands will saturate "
                  "the wheels");
      break;
    }
  }

  // The guard's bound (joint_guard.hpp), like NMPC's constraints, is for the controller's model
  // fed the measured joints.
  if (sc.has_joint_limits() &&
      (sc.testbed.any_enabled() || !sc.model_lengths.empty() || !sc.model_hitch_offsets.empty()))
    w.push_back(std::string("vehicle.trailers: joint limits with testbed models or a model that "
                            "differs from the vehicle: ") +
                (sc.has_joint_guard() ? "the guard holds" : "NMPC's constraints hold") +
                " the limits for the model and the measured joints; estimation, encoder and "
                "drive errors can carry the true joints past them (see summary.json "
                "joint_limits.violations)");
  // NMPC runs without the guard; its block stays in the file for the other controller types
  // (ntrailer compare runs one file with all of them).
  if (sc.has_joint_limits() && !sc.has_joint_guard())
    w.push_back(
        "controller.joint_guard: is not used with controller.type nmpc, which holds the joint "
        "limits as constraints of its problem (controller.nmpc.joint_limit_margin)");
  return w;
}

}  // namespace ntrailer::detail
