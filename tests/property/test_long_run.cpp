// A 24-hour simulated E4 (the paper's backward figure-eight, repeated ~1375 times) through the
// library, with a streaming observer: 8.64 million control instants, nothing stored per instant.
// After the first 70 s the tracking errors stay bounded and do not drift, nothing is NaN, every
// status is ok, no joint folds, and the continuous angles (theta_N, theta_a, beta_i) never jump.
#include <ntrailer/core/simulation.hpp>
#include <ntrailer/io/scenario.hpp>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

namespace {

using namespace ntrailer;

constexpr double kDay = 86400;           // [s]
constexpr double kSettled = 70;          // [s] the paper's E4 duration: converged by then
constexpr double kHour = 3600;           // [s]
constexpr double kMaxJump = 0.05;        // [rad] per 10 ms: 5 rad/s, far above this motion's rates
constexpr double kPositionBound = 0.02;  // [m] after settling
constexpr double kOrientationBound = 0.2;  // [rad] after settling

TEST(LongRun, TwentyFourHoursOfE4StayBoundedWithoutDrift) {
  Scenario sc = load_scenario("e4");
  sc.simulation.duration = kDay;
  // One RK4 step per 10 ms period instead of E4's ten: the long-run behaviour is the point here,
  // and RK4 at h = 10 ms on this motion is accurate to far below the error bounds.
  sc.simulation.substeps = 1;
  const int n = sc.trailer_count();
  const Vehicle<double> plant = sc.vehicle();
  CascadedVfoController<double> controller(sc.controller_model(), sc.controller);
  ReferenceSampler<double> reference(sc.reference, sc.controller.vfo.sigma);
  StateVector<double, kDynamic> q = sc.initial_state();

  long instants = 0, not_ok = 0, non_finite = 0, jumps = 0;
  double max_pos_settled = 0, max_theta_settled = 0, max_beta = 0, max_beta_settled = 0;
  double max_pos_first_hour = 0, max_pos_last_hour = 0, max_wheel = 0;
  std::vector<double> prev(std::size_t(n) + 2, 0.0);  // beta_1..N, theta_N, theta_a
  bool first = true;
  simulate_closed_loop(
      plant, controller, reference, sc.simulation, q,
      [&](const SimulationSample<double, kDynamic>& s) {
        ++instants;
        const ControlOutput<double>& c = s.control;
        if (c.status != ControlStatus::ok) ++not_ok;
        if (!s.q.allFinite() || !c.command.allFinite() || !c.error.allFinite() ||
            !std::isfinite(c.theta_a))
          ++non_finite;
        max_wheel = std::max({max_wheel, std::abs(c.wheels.right), std::abs(c.wheels.left)});
        for (int i = 0; i < n; ++i) max_beta = std::max(max_beta, std::abs(s.q[i]));
        // Continuity of the unwrapped angles.
        for (int i = 0; i < n + 2; ++i) {
          const double v = i < n ? s.q[i] : i == n ? s.q[n] : c.theta_a;
          if (!first && !(std::abs(v - prev[std::size_t(i)]) <= kMaxJump)) ++jumps;
          prev[std::size_t(i)] = v;
        }
        first = false;
        if (s.t < kSettled) return;
        const double pos = std::hypot(c.error[1], c.error[2]);
        max_pos_settled = std::max(max_pos_settled, pos);
        max_theta_settled = std::max(max_theta_settled, std::abs(c.error[0]));
        for (int i = 0; i < n; ++i) max_beta_settled = std::max(max_beta_settled, std::abs(s.q[i]));
        if (s.t < kSettled + kHour) max_pos_first_hour = std::max(max_pos_first_hour, pos);
        if (s.t >= kDay - kHour) max_pos_last_hour = std::max(max_pos_last_hour, pos);
      });

  EXPECT_EQ(instants, 8640001);
  EXPECT_EQ(non_finite, 0);
  EXPECT_EQ(not_ok, 0);
  EXPECT_EQ(jumps, 0);
  // E4's initial transient bends joint 1 beyond pi/2 (as in the 70 s run); never beyond pi, and
  // never again once settled.
  EXPECT_LT(max_beta, Constants<double>::pi());
  EXPECT_LT(max_beta_settled, Constants<double>::pi() / 2) << "a joint folded";
  EXPECT_LE(max_wheel, sc.tractor.max_wheel_speed);
  EXPECT_LT(max_pos_settled, kPositionBound);
  EXPECT_LT(max_theta_settled, kOrientationBound);
  // No drift: the last hour is no worse than the first settled hour (to 10 % and 0.1 mm).
  EXPECT_LE(max_pos_last_hour, 1.1 * max_pos_first_hour + 1e-4);
  EXPECT_TRUE(q.allFinite());
  RecordProperty("max_position_error_settled", std::to_string(max_pos_settled));
  RecordProperty("max_position_error_last_hour", std::to_string(max_pos_last_hour));
  std::printf(
      "24 h E4: %ld instants; after %g s max position error %.3g m (first hour %.3g m, "
      "last hour %.3g m), max |e_theta| %.3g rad, max |beta| %.3f rad (settled %.3f)\n",
      instants, kSettled, max_pos_settled, max_pos_first_hour, max_pos_last_hour, max_theta_settled,
      max_beta, max_beta_settled);
}

}  // namespace
