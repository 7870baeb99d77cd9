// Reference kinds: derivatives against finite differences, C2 continuity at spline knots, the
// smoothing spline's limits, admissibility of the unicycle-driven kind, and sampling without
// allocation.
#include <ntrailer/path/path.hpp>
#include <ntrailer/reference/reference.hpp>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <cmath>
#include <random>
#include <vector>

namespace ntrailer {
namespace {

constexpr double kStep = 1e-4;  // central difference step [s]

// Central differences: (p(t+h) - p(t-h)) / 2h has error h^2/6 p''' ; with h = 1e-4 and the smooth
// curves below that is far under 1e-6 relative, while rounding adds about eps/h ~ 1e-12.
template <typename Curve>
void expect_derivatives_match(const Curve& c, double t0, double t1, const char* what) {
  for (int k = 0; k <= 40; ++k) {
    const double t = t0 + (t1 - t0) * k / 40.0;
    const CurvePoint<double> p = c.evaluate(t), a = c.evaluate(t - kStep),
                             b = c.evaluate(t + kStep);
    const Vec2<double> v_fd = (b.position - a.position) / (2 * kStep);
    const Vec2<double> a_fd = (b.velocity - a.velocity) / (2 * kStep);
    const double vs = std::max(1.0, p.velocity.norm()), as = std::max(1.0, p.acceleration.norm());
    EXPECT_LT((v_fd - p.velocity).norm(), 1e-6 * vs) << what << " velocity at t = " << t;
    EXPECT_LT((a_fd - p.acceleration).norm(), 1e-6 * as) << what << " acceleration at t = " << t;
  }
}

TEST(ReferenceDerivatives, LineMatchesFiniteDifferences) {
  const LineTrajectory<double> line{0.3, -0.2, 0.7, 0.08};
  expect_derivatives_match(line, 0.0, 20.0, "line");
  EXPECT_NEAR(line.evaluate(10).position.x(), 0.3 + 0.8 * std::cos(0.7), 1e-12);
}

TEST(ReferenceDerivatives, CircleMatchesFiniteDifferences) {
  const CircleTrajectory<double> circle{0.1, 0.2, 0.5, -0.15, 0.3};
  expect_derivatives_match(circle, 0.0, 50.0, "circle");
  // |p - c| = radius and |p''| = radius omega^2 everywhere.
  const CurvePoint<double> p = circle.evaluate(7.0);
  EXPECT_NEAR((p.position - Vec2<double>(0.1, 0.2)).norm(), 0.5, 1e-12);
  EXPECT_NEAR(p.acceleration.norm(), 0.5 * 0.15 * 0.15, 1e-12);
}

std::vector<UnicycleInputSample<double>> wavy_inputs(double sign) {
  std::vector<UnicycleInputSample<double>> s;
  for (int k = 0; k <= 20; ++k) {
    const double t = 1.5 * k;
    s.push_back({t, 0.2 * std::sin(0.3 * t), sign * (0.05 + 0.02 * std::cos(0.2 * t))});
  }
  return s;
}

TEST(ReferenceDerivatives, UnicycleDrivenMatchesFiniteDifferences) {
  const UnicycleTrajectory<double> u(wavy_inputs(1), {0.4, 1.0, -0.5});
  expect_derivatives_match(u, 0.0, 30.0, "unicycle");
}

TEST(ReferenceDerivatives, UnicycleDrivenIsAdmissible) {
  // A1: the sampler recovers the inputs, omega_Nr = omega_r(t) and v_Nr = v_r(t), and theta_Nr
  // equals the integrated heading, forward and backward (v_r < 0 with sigma = -1).
  for (const double sigma : {1.0, -1.0}) {
    const UnicycleTrajectory<double> u(wavy_inputs(sigma), {0.4, 1.0, -0.5});
    ReferenceSampler<double> sampler(Reference<double>(u), sigma);
    for (double t = 0; t <= 30.0; t += 0.37) {
      const ReferenceSample<double> s = sampler.sample(t);
      EXPECT_NEAR(s.unicycle[0], u.omega().evaluate(t).value, 1e-9) << "sigma " << sigma;
      EXPECT_NEAR(s.unicycle[1], u.v().evaluate(t).value, 1e-12) << "sigma " << sigma;
      EXPECT_NEAR(wrap_to_pi(s.posture.theta - u.theta(t)), 0.0, 1e-9) << "sigma " << sigma;
    }
  }
}

TEST(ReferenceDerivatives, PiecewiseInputsBlendSmoothly) {
  // Straight, a left arc, straight again: the inputs hold their values inside each segment and
  // the curve (integrated from them) matches its derivatives across the blends.
  const std::vector<UnicycleInputSegment<double>> segs{
      {10, 0.0, 0.05}, {8, 0.2, 0.05}, {10, 0.0, 0.04}};
  const UnicycleTrajectory<double> u(blend_input_segments(segs, 2.0), {0.0, 0.0, 0.0});
  EXPECT_NEAR(u.omega().evaluate(5.0).value, 0.0, 1e-12);
  EXPECT_NEAR(u.omega().evaluate(14.0).value, 0.2, 1e-12);
  EXPECT_NEAR(u.v().evaluate(24.0).value, 0.04, 1e-12);
  EXPECT_NEAR(u.end_time(), 28.0, 1e-12);
  // Halfway through a blend the input is halfway between its neighbours.
  EXPECT_NEAR(u.omega().evaluate(10.0).value, 0.1, 1e-9);
  expect_derivatives_match(u, 0.0, 28.0, "piecewise unicycle");
  // The heading turns by the arc's integral, 0.2 rad/s over 8 s (blends are symmetric).
  EXPECT_NEAR(u.theta(28.0), 1.6, 1e-6);
}

TEST(ReferenceDerivatives, SampledMatchesFiniteDifferences) {
  std::vector<double> t, x, y;
  for (int k = 0; k <= 30; ++k) {
    t.push_back(0.5 * k);
    x.push_back(0.1 * t.back() + 0.2 * std::sin(0.2 * t.back()));
    y.push_back(0.3 * std::cos(0.15 * t.back()));
  }
  for (const double lambda : {0.0, 0.5}) {
    const SampledTrajectory<double> s(t, x, y, lambda);
    // Between and across knots (the pieces' joints are C2, so a difference across one is fine).
    expect_derivatives_match(s, 0.01, 14.99, lambda == 0 ? "samples" : "smoothed samples");
  }
}

PathPlan<double> simple_plan() {
  const Vehicle<double> v({0.0293, 0.15, 10.0}, std::vector<TrailerParams<double>>{{0.229, 0.048}});
  std::vector<Waypoint<double>> w{
      {0, 0, Constants<double>::pi(), {}}, {1, 0.1, {}, {}}, {2, 0.5, {}, {}}, {3, 0.4, {}, {}}};
  return build_path(w, -1.0, PathLimits<double>{}, v);
}

TEST(ReferenceDerivatives, PathSegmentMatchesFiniteDifferences) {
  const PathPlan<double> plan = simple_plan();
  ASSERT_EQ(plan.segments.size(), 1u);
  const PathTrajectory<double>& p = plan.segments[0].trajectory;
  expect_derivatives_match(p, 0.01, p.duration() - 0.01, "path segment");
}

// C2: value, first and second derivative agree on both sides of every knot.
void expect_c2_at_knots(const CubicSpline<double>& s, const char* what) {
  const double eps = 1e-9;
  for (std::size_t i = 1; i + 1 < s.knot_count(); ++i) {
    const double x = s.knots()[i];
    const SplinePoint<double> a = s.evaluate(x - eps), b = s.evaluate(x + eps);
    EXPECT_NEAR(a.value, b.value, 1e-7) << what << " knot " << i;
    EXPECT_NEAR(a.d1, b.d1, 1e-6) << what << " knot " << i;
    EXPECT_NEAR(a.d2, b.d2, 1e-5) << what << " knot " << i;
  }
}

TEST(SplineContinuity, InterpolatingAndSmoothingSplinesAreC2AtKnots) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x, y;
  double t = 0;
  for (int k = 0; k < 25; ++k) {
    t += 0.2 + 0.5 * (u(rng) + 1);
    x.push_back(t);
    y.push_back(u(rng));
  }
  const auto interp = CubicSpline<double>::interpolate(x, y);
  expect_c2_at_knots(interp, "natural");
  expect_c2_at_knots(CubicSpline<double>::interpolate(x, y, {0.3}, {-2.0}), "clamped");
  expect_c2_at_knots(CubicSpline<double>::smooth(x, y, 0.1), "smoothing");
  // The third derivative jumps at knots (a cubic spline is C2, not C3): the pieces are real.
  EXPECT_GT(std::abs(interp.third_derivative(x[5] - 1e-9) - interp.third_derivative(x[5] + 1e-9)),
            1e-3);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(interp.evaluate(x[i]).value, y[i], 1e-12);
  const auto clamped = CubicSpline<double>::interpolate(x, y, {0.3}, {-2.0});
  EXPECT_NEAR(clamped.evaluate(x.front()).d1, 0.3, 1e-12);
  EXPECT_NEAR(clamped.evaluate(x.back()).d1, -2.0, 1e-12);
  EXPECT_NEAR(interp.evaluate(x.front()).d2, 0.0, 1e-12);  // natural end
}

TEST(SplineContinuity, PathSegmentIsC2AtGeometryAndTimeLawKnots) {
  const PathPlan<double> plan = simple_plan();
  const PathTrajectory<double>& p = plan.segments[0].trajectory;
  expect_c2_at_knots(p.geometry_x(), "geometry x");
  expect_c2_at_knots(p.geometry_y(), "geometry y");
  expect_c2_at_knots(p.time_law(), "time law");
  // And the composed reference is C2 in time at the instants where u(t) crosses a waypoint.
  for (std::size_t i = 1; i + 1 < p.geometry_x().knot_count(); ++i) {
    const double u_i = p.geometry_x().knots()[i];
    // Time at which u(t) = u_i, by bisection on the increasing time law.
    double lo = 0, hi = p.duration();
    for (int it = 0; it < 100; ++it) {
      const double mid = (lo + hi) / 2;
      (p.time_law().evaluate(mid).value < u_i ? lo : hi) = mid;
    }
    const CurvePoint<double> a = p.evaluate(lo - 1e-7), b = p.evaluate(lo + 1e-7);
    EXPECT_LT((a.acceleration - b.acceleration).norm(), 1e-6) << "waypoint " << i;
  }
}

TEST(SmoothingSpline, ZeroLambdaInterpolatesLargeLambdaTendsToTheLine) {
  std::vector<double> x, y;
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0, 0.05);
  for (int k = 0; k < 40; ++k) {
    x.push_back(0.25 * k);
    y.push_back(0.5 + 0.2 * x.back() + noise(rng));
  }
  const auto s0 = CubicSpline<double>::smooth(x, y, 0.0);
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_NEAR(s0.evaluate(x[i]).value, y[i], 1e-12);
  // lambda -> inf: g'' -> 0, the least-squares line (intercept and slope of the data).
  const auto big = CubicSpline<double>::smooth(x, y, 1e9);
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  const double n = double(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    sx += x[i], sy += y[i], sxx += x[i] * x[i], sxy += x[i] * y[i];
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), icpt = (sy - slope * sx) / n;
  for (const double xi : {0.0, 3.0, 9.75})
    EXPECT_NEAR(big.evaluate(xi).value, icpt + slope * xi, 1e-4);
  // In between, the fit is closer to the noise-free line than the data are.
  const auto mid = CubicSpline<double>::smooth(x, y, 1.0);
  double e_data = 0, e_fit = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double truth = 0.5 + 0.2 * x[i];
    e_data += (y[i] - truth) * (y[i] - truth);
    e_fit += (mid.evaluate(x[i]).value - truth) * (mid.evaluate(x[i]).value - truth);
  }
  EXPECT_LT(e_fit, 0.5 * e_data);
  EXPECT_THROW(CubicSpline<double>::smooth(x, y, -1.0), ntrailer::Error);
}

TEST(SplineIntegral, MatchesQuadrature) {
  const std::vector<double> x{0, 0.5, 1.7, 2.0, 3.1}, y{1, -0.5, 0.25, 2, 0};
  const auto s = CubicSpline<double>::interpolate(x, y);
  // Composite Simpson with 2000 panels: error ~ 1e-13 for a piecewise cubic aligned... not aligned
  // to knots, so about h^4 f'''' jumps; 1e-9 is ample.
  for (const double b : {0.3, 1.7, 2.9}) {
    const int m = 2000;
    const double h = b / m;
    double sum = s.evaluate(0).value + s.evaluate(b).value;
    for (int i = 1; i < m; ++i) sum += (i % 2 ? 4 : 2) * s.evaluate(i * h).value;
    EXPECT_NEAR(s.integral(b), sum * h / 3, 1e-9) << "b = " << b;
  }
}

TEST(ReferenceSampling, SplineKindsSampleWithoutAllocation) {
  const UnicycleTrajectory<double> u(wavy_inputs(1), {0.0, 0.0, 0.0});
  const PathPlan<double> plan = simple_plan();
  std::vector<double> t{0, 1, 2, 3}, x{0, 0.1, 0.3, 0.6}, y{0, 0.05, 0.05, 0.0};
  std::vector<ReferenceSampler<double>> samplers;
  samplers.emplace_back(Reference<double>(u), 1.0);
  samplers.emplace_back(Reference<double>(plan.segments[0].trajectory), -1.0);
  samplers.emplace_back(Reference<double>(SampledTrajectory<double>(t, x, y, 0.01)), 1.0);
  testing::start_counting_allocations();
  double sink = 0;
  for (auto& s : samplers)
    for (int k = 0; k < 1000; ++k) sink += s.sample(0.003 * k).posture.x;
  EXPECT_EQ(testing::stop_counting_allocations(), 0);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(ReferenceSampling, FloatInstantiationAgreesWithDouble) {
  const CircleTrajectory<float> cf{0.1f, 0.2f, 0.5f, 0.15f, 0.3f};
  const CircleTrajectory<double> cd{0.1, 0.2, 0.5, 0.15, 0.3};
  ReferenceSampler<float> sf(Reference<float>(cf), -1.0f);
  ReferenceSampler<double> sd(Reference<double>(cd), -1.0);
  for (int k = 0; k < 100; ++k) {
    const float t = 0.5f * float(k);
    EXPECT_NEAR(sf.sample(t).posture.theta, sd.sample(double(t)).posture.theta, 1e-4);
  }
}

}  // namespace
}  // namespace ntrailer
