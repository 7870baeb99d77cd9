// The pure-pursuit comparator (compare/pure_pursuit.hpp): its look-ahead law, its closed loop
// on lines and circles, a path with a cusp, and its refusals.
#include "compare_test_support.hpp"

#include <ntrailer/compare/pure_pursuit.hpp>
#include <ntrailer/core/error.hpp>
#include <ntrailer/path/path.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <random>

namespace ntrailer {
namespace {

using test::e2a;

// kappa = 2 sin(alpha) / d: a target at distance d straight to the left of the direction of
// travel lies on the circle of diameter d (kappa = 2 / d); straight ahead kappa = 0. Backing
// (sigma = -1) the frame of travel is turned by pi, so the same world point to the body's left
// is to the right of travel.
TEST(PursuitCurvature, ArcThroughTheTarget) {
  const Posture<double> q{0.3, 1, 2};
  const Vec2<double> left{1 - 0.5 * std::sin(0.3), 2 + 0.5 * std::cos(0.3)};
  const Vec2<double> ahead{1 + 0.7 * std::cos(0.3), 2 + 0.7 * std::sin(0.3)};
  EXPECT_NEAR(pursuit_curvature(q, 1, left), 2 / 0.5, 1e-12);
  EXPECT_NEAR(pursuit_curvature(q, -1, left), -2 / 0.5, 1e-12);
  EXPECT_NEAR(pursuit_curvature(q, 1, ahead), 0, 1e-12);
  EXPECT_NEAR(pursuit_curvature(q, -1, ahead), 0, 1e-12);
  EXPECT_EQ(pursuit_curvature(q, 1, {1, 2}), 0);
  // Seeded: the arc of curvature kappa tangent to the travel direction at q passes through the
  // target: the centre c = p + n / kappa (n the travel frame's left normal) is 1 / |kappa| from it.
  const unsigned seed = 5;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-2, 2);
  for (int i = 0; i < 200; ++i) {
    const Posture<double> p{u(rng), u(rng), u(rng)};
    const double sigma = i % 2 ? 1 : -1;
    const Vec2<double> target{u(rng), u(rng)};
    const double kappa = pursuit_curvature(p, sigma, target);
    const double heading = sigma < 0 ? p.theta + Constants<double>::pi() : p.theta;
    const Vec2<double> normal{-std::sin(heading), std::cos(heading)};
    const Vec2<double> centre = Vec2<double>{p.x, p.y} + normal / kappa;
    EXPECT_NEAR((centre - target).norm() * std::abs(kappa), 1, 1e-9)
        << "seed " << seed << ", draw " << i;
  }
}

struct Case {
  const char* name;
  int n;
  double sigma;
  bool circle;
};

class PurePursuitClosedLoop : public ::testing::TestWithParam<Case> {};

constexpr double kDuration = 60, kSettle = 40;

// The last trailer driven by the look-ahead law through Eq. 20 is stable where the joints are
// pushed (sigma L_hi < 0, Eq. 36): backward with the hitches behind the axles, forward with them
// in front. From 5 cm beside and 0.1 rad off the reference: after 40 s it stays within 1 cm and
// 0.05 rad of it. (On a line and on a circle the law has no steady offset: the arc tangent to a
// circle through another of its points is the circle itself.)
TEST_P(PurePursuitClosedLoop, TracksFromAnOffsetStart) {
  const Case c = GetParam();
  const Vehicle<double> v = e2a(c.n, -c.sigma);
  const TimedReference ref = c.circle ? TimedReference(Reference<double>(test::circle()), c.sigma)
                                      : TimedReference(Reference<double>(test::line()), c.sigma);
  PurePursuitController pp(v, PurePursuitParams{}, ref, 0.01);
  const test::Tracking r =
      test::run(v, pp, test::offset_start(ref, c.n, 0.1, 0.0, 0.05), kDuration, kSettle);
  std::printf("%s: max position error %.3g m, heading %.3g rad, wheel %.3g rad/s, joint %.3g\n",
              c.name, r.max_position_error, r.max_heading_error, r.max_wheel_speed,
              r.max_joint_angle);
  EXPECT_TRUE(r.all_ok);
  EXPECT_LT(r.max_position_error, 0.01);
  EXPECT_LT(r.max_heading_error, 0.05);
  EXPECT_LE(r.max_wheel_speed, 6.0);
}

INSTANTIATE_TEST_SUITE_P(Cases, PurePursuitClosedLoop,
                         ::testing::Values(Case{"line_forward_n1", 1, 1, false},
                                           Case{"line_backward_n1", 1, -1, false},
                                           Case{"line_forward_n3", 3, 1, false},
                                           Case{"line_backward_n3", 3, -1, false},
                                           Case{"circle_forward_n1", 1, 1, true},
                                           Case{"circle_backward_n1", 1, -1, true},
                                           Case{"circle_forward_n3", 3, 1, true},
                                           Case{"circle_backward_n3", 3, -1, true}),
                         [](const auto& info) { return std::string(info.param.name); });

TEST(PurePursuitRefusal, SetPointTaskWithItsReason) {
  const TimedReference set_point(Reference<double>(SetPoint<double>{{0, 1, 2}}), -1);
  try {
    PurePursuitController pp(e2a(1), PurePursuitParams{}, set_point, 0.01);
    FAIL() << "accepted a set-point";
  } catch (const InvalidParameter& e) {
    EXPECT_STREQ(e.what(),
                 "pure_pursuit cannot do the set-point task: it needs a path to look ahead on; "
                 "give a path to the goal (controller.task: path)");
    EXPECT_EQ(e.kind(), ErrorKind::invalid_input);
  }
}

TEST(PurePursuitParamsCheck, EachRuleWithItsMessage) {
  const TimedReference ref(Reference<double>(test::line()), 1);
  auto message = [&](const PurePursuitParams& p, double T = 0.01, double w = 0.1,
                     double delta = 0.02) -> std::string {
    try {
      PurePursuitController pp(e2a(1), p, ref, T, w, delta);
    } catch (const InvalidParameter& e) {
      return e.what();
    }
    return "accepted";
  };
  PurePursuitParams p;
  p.lookahead_time = 0;
  EXPECT_EQ(message(p),
            "controller.pure_pursuit.lookahead_time: must be a finite number > 0 (got 0)");
  p = {};
  p.min_lookahead = -0.1;
  EXPECT_EQ(message(p),
            "controller.pure_pursuit.min_lookahead: must be a finite number > 0 (got -0.1)");
  p = {};
  p.max_lookahead = 0.05;
  EXPECT_EQ(message(p),
            "controller.pure_pursuit.max_lookahead: must be a finite number >= min_lookahead (got "
            "0.05)");
  p = {};
  p.max_lookahead = Constants<double>::infinity();
  EXPECT_EQ(message(p),
            "controller.pure_pursuit.max_lookahead: must be a finite number >= min_lookahead (got "
            "inf)");
  p = {};
  p.regulated_min_radius = -1;
  EXPECT_EQ(message(p),
            "controller.pure_pursuit.regulated_min_radius: must be a finite number >= 0 (got -1)");
  p = {};
  p.k_along = std::nan("");
  EXPECT_EQ(message(p), "controller.pure_pursuit.k_along: must be a finite number >= 0 (got nan)");
  EXPECT_EQ(message({}, -1), "simulation.control_period: must be a finite number > 0 (got -1)");
  EXPECT_EQ(message({}, 0.01, 0), "controller.w: must lie in (0, 1] (Eq. 17) (got 0)");
  EXPECT_EQ(message({}, 0.01, 0.1, -1), "controller.delta: must be a finite number >= 0 (got -1)");
  EXPECT_EQ(message({}), "accepted");
}

TEST(PurePursuitStep, NonFiniteInputGivesInvalidInputAndZeroCommand) {
  const TimedReference ref(Reference<double>(test::circle()), -1);
  PurePursuitController pp(e2a(2), PurePursuitParams{}, ref, 0.01);
  const double nan = std::nan(""), inf = Constants<double>::infinity();
  const Eigen::Vector2d beta(0.1, -0.1);
  const Posture<double> q{3, 0.5, 0.01};
  ASSERT_EQ(pp.step(0, q, beta).control.status, ControlStatus::ok);
  ASSERT_NE(pp.step(0.01, q, beta).control.command.norm(), 0);
  const auto expect_invalid = [](const LoopStep<double>& s) {
    EXPECT_EQ(s.control.status, ControlStatus::invalid_input);
    EXPECT_EQ(s.control.command, Velocity<double>::Zero());
    EXPECT_EQ(s.control.wheels.right, 0);
    EXPECT_EQ(s.control.wheels.left, 0);
  };
  expect_invalid(pp.step(inf, q, beta));
  expect_invalid(pp.step(0.02, {nan, 0.5, 0}, beta));
  expect_invalid(pp.step(0.02, {3, -inf, 0}, beta));
  expect_invalid(pp.step(0.02, {3, 0.5, nan}, beta));
  expect_invalid(pp.step(0.02, q, Eigen::Vector2d(0, inf)));
  expect_invalid(pp.step(0.02, q, Eigen::VectorXd::Zero(1)));
}

// Far off the path with folded joints the inner loop (Eq. 20) asks for large tractor speeds:
// the scaling keeps both wheels within omega_w,max, on a seeded campaign.
TEST(PurePursuitStep, WheelLimitHoldsFarFromTheReference) {
  const unsigned seed = 91;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> angle(-1.4, 1.4), pos(-3, 3);
  const Vehicle<double> v = e2a(3);
  const TimedReference ref(Reference<double>(test::circle()), -1);
  PurePursuitController pp(v, PurePursuitParams{}, ref, 0.01);
  int saturated = 0;
  for (int i = 0; i < 2000; ++i) {
    const Eigen::Vector3d beta(angle(rng), angle(rng), angle(rng));
    const LoopStep<double> s = pp.step(0.01 * i, {4 * angle(rng), pos(rng), pos(rng)}, beta);
    ASSERT_EQ(s.control.status, ControlStatus::ok) << "seed " << seed << ", draw " << i;
    ASSERT_LE(std::abs(s.control.wheels.right), 6.0) << "seed " << seed << ", draw " << i;
    ASSERT_LE(std::abs(s.control.wheels.left), 6.0) << "seed " << seed << ", draw " << i;
    saturated += s.control.saturated;
  }
  EXPECT_GT(saturated, 100);  // the campaign does reach the limit
}

}  // namespace
}  // namespace ntrailer
