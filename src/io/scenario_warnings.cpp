// The paper's tuning advice, checked on a scenario that is otherwise valid.
#include "scenario_schema.hpp"

#include <algorithm>
#include <cmath>

namespace ntrailer::detail {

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
  if (positive > 0 && negative > 0) {
    w.push_back("vehicle.trailers: hitch offsets of both signs (" + std::to_string(positive) +
                " positive, " + std::to_string(negative) +
                " negative): heterogeneous hitching, no sigma satisfies Eq. 36 for every joint and "
                "the vehicle may fold (Remark 3)");
  } else {
    const double wanted = positive > 0 ? -1 : 1;
    if (v.sigma != wanted)
      w.push_back(std::string("controller.sigma: ") + num(v.sigma) + " drives " +
                  (v.sigma > 0 ? "forward" : "backward") + " with " +
                  (positive > 0 ? "positive" : "negative") +
                  " hitch offsets; Eq. 36 asks sigma = " + num(wanted) +
                  " (-sgn(L_h)), otherwise the vehicle may fold");
  }

  // The controller's model against the vehicle: a different sign inverts that joint's inner loop.
  for (std::size_t i = 0; i < sc.model_hitch_offsets.size() && i < sc.trailers.size(); ++i)
    if ((sc.model_hitch_offsets[i] > 0) != (sc.trailers[i].hitch_offset > 0))
      w.push_back("controller.hitch_offsets[" + std::to_string(i) + "]: " +
                  num(sc.model_hitch_offsets[i]) + " has the opposite sign of vehicle.trailers[" +
                  std::to_string(i) + "].hitch_offset = " + num(sc.trailers[i].hitch_offset) +
                  "; the inner loop (Eq. 20) then turns that joint the wrong way");

  // Eq. 34: for tracking, 0 < epsilon < inf_t |v_Nr(t)|; A2: v_Nr(t) != 0. The minimum speed is
  // exact for an ellipse and sampled over the run for every other kind.
  if (v.task == Task::tracking && !sc.path) {
    double min_speed = 0, max_speed = 0, at = 0;
    if (const auto* e = std::get_if<EllipseTrajectory<double>>(&sc.reference)) {
      min_speed = std::abs(e->omega) * std::min(e->ax, e->ay);
      max_speed = std::abs(e->omega) * std::max(e->ax, e->ay);
    } else if (!std::holds_alternative<SetPoint<double>>(sc.reference)) {
      const double T = sc.simulation.duration;
      const long samples = std::min<long>(4096, std::max<long>(2, sc.simulation.periods() + 1));
      min_speed = HUGE_VAL;
      for (long k = 0; k < samples; ++k) {
        const double t = T * double(k) / double(samples - 1);
        const double speed = std::visit(
            [t](const auto& r) {
              if constexpr (std::is_same_v<std::decay_t<decltype(r)>, SetPoint<double>>)
                return 0.0;
              else
                return double(r.evaluate(t).velocity.norm());
            },
            sc.reference);
        if (speed < min_speed) min_speed = speed, at = t;
        max_speed = std::max(max_speed, speed);
      }
    }
    // A2 (v_Nr != 0) as far as sampling can tell: a speed dip below 1e-3 of the peak.
    if (min_speed <= 1e-3 * max_speed)
      w.push_back("reference.trajectory: its speed falls to " + num(min_speed) +
                  " m/s at t = " + num(at) + " s (peak " + num(max_speed) +
                  " m/s); A2 asks v_Nr != 0: theta_Nr turns abruptly where it nearly stops");
    else if (v.epsilon >= min_speed)
      w.push_back("controller.epsilon: " + num(v.epsilon) +
                  " is not below the reference's minimum speed " + num(min_speed) +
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

  // The guard's bound (joint_guard.hpp) is for the controller's model fed the true joints.
  if (sc.has_joint_limits() &&
      (sc.testbed.any_enabled() || !sc.model_lengths.empty() || !sc.model_hitch_offsets.empty()))
    w.push_back(
        "vehicle.trailers: joint limits with testbed models or a model that differs from the "
        "vehicle: the guard holds the limits for the model and the measured joints; estimation, "
        "encoder and drive errors can carry the true joints past them (see summary.json "
        "joint_limits.violations)");
  return w;
}

}  // namespace ntrailer::detail
