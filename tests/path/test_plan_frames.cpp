// Frames for an adapter: SE(2) transforms of postures and plans (a plan in `map`, the controller
// in `odom`), and the last trailer's posture from the tractor's and the joint angles.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/path/plan_frames.hpp>

#include <gtest/gtest.h>

#include <cstdio>
#include <random>
#include <vector>

namespace ntrailer {
namespace {

constexpr double kPi = Constants<double>::pi();
constexpr std::uint64_t kSeed = 20261218;

// A quarter turn and a shift: the point (1, 0) of A heading 0 is, in B, R(pi/2) [1, 0] + [1, 2] =
// [0, 1] + [1, 2] = (1, 3), heading pi/2.
TEST(PlanFrames, QuarterTurnByHand) {
  const Transform2<double> b_from_a{1, 2, kPi / 2};
  const Posture<double> p = apply(b_from_a, Posture<double>{0, 1, 0});
  EXPECT_NEAR(p.x, 1, 1e-15);
  EXPECT_NEAR(p.y, 3, 1e-15);
  EXPECT_NEAR(p.theta, kPi / 2, 1e-15);
  // The inverse takes it back: yaw -pi/2, t' = -R(pi/2)^T [1, 2] = -[2, -1] = [-2, 1].
  const Transform2<double> a_from_b = inverse(b_from_a);
  EXPECT_NEAR(a_from_b.x, -2, 1e-15);
  EXPECT_NEAR(a_from_b.y, 1, 1e-15);
  EXPECT_NEAR(a_from_b.yaw, -kPi / 2, 1e-15);
}

// Group laws on seeded random transforms: inverse(T) undoes T, compose(C, B) is C after B, and
// compose(T, inverse(T)) is the identity.
TEST(PlanFrames, InverseAndCompositionAgreeWithApplyingInTurn) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> pos(-50, 50), ang(-4 * kPi, 4 * kPi);
  for (int k = 0; k < 500; ++k) {
    const Transform2<double> t1{pos(rng), pos(rng), ang(rng)}, t2{pos(rng), pos(rng), ang(rng)};
    const Posture<double> p{ang(rng), pos(rng), pos(rng)};
    const Posture<double> back = apply(inverse(t1), apply(t1, p));
    ASSERT_NEAR(back.x, p.x, 1e-11) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(back.y, p.y, 1e-11) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(back.theta, p.theta, 1e-12) << "seed " << kSeed << ", case " << k;
    const Posture<double> twice = apply(t2, apply(t1, p)), once = apply(compose(t2, t1), p);
    ASSERT_NEAR(once.x, twice.x, 1e-10) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(once.y, twice.y, 1e-10) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(once.theta, twice.theta, 1e-12) << "seed " << kSeed << ", case " << k;
    const Transform2<double> id = compose(t1, inverse(t1));
    ASSERT_NEAR(id.x, 0, 1e-10) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(id.y, 0, 1e-10) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(id.yaw, 0, 1e-12) << "seed " << kSeed << ", case " << k;
  }
}

// A plan's waypoints move, a given theta turns by yaw, a free one stays free, times are kept.
TEST(PlanFrames, TransformPlanKeepsFreeHeadingsAndTimes) {
  const std::vector<Waypoint<double>> plan{{0, 0, 0.0, 0.0}, {1, 0, {}, 5.0}, {1, 1, kPi / 2, 9.0}};
  const std::vector<Waypoint<double>> out = transform_plan(Transform2<double>{10, 0, kPi}, plan);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_NEAR(out[0].x, 10, 1e-15);
  EXPECT_NEAR(*out[0].theta, kPi, 1e-15);
  EXPECT_NEAR(out[1].x, 9, 1e-15);  // R(pi) [1, 0] + [10, 0]
  EXPECT_NEAR(out[1].y, 0, 1e-15);
  EXPECT_FALSE(out[1].theta);
  EXPECT_EQ(*out[1].time, 5.0);
  EXPECT_NEAR(out[2].x, 9, 1e-15);
  EXPECT_NEAR(out[2].y, -1, 1e-15);
  EXPECT_NEAR(*out[2].theta, 1.5 * kPi, 1e-15);  // not wrapped
}

// One trailer, straight: the trailer's axle is L_h + L behind the tractor's. Turned tractor
// (theta_0 = pi/2 at the origin) with beta_1 = pi/2: the hitch H_1 = -L_h g(pi/2) = (0, -L_h),
// theta_1 = 0, P_1 = H_1 - L g(0) = (-L, -L_h).
TEST(PlanFrames, LastTrailerFromTractorByHand) {
  const Vehicle<double> v{{0.03, 0.15, 6.0}, std::vector<TrailerParams<double>>{{0.229, 0.048}}};
  Eigen::VectorXd beta = Eigen::VectorXd::Zero(1);
  Posture<double> q = last_trailer_posture(v, Posture<double>{0, 0, 0}, beta);
  EXPECT_NEAR(q.x, -(0.229 + 0.048), 1e-15);
  EXPECT_NEAR(q.y, 0, 1e-15);
  EXPECT_NEAR(q.theta, 0, 1e-15);
  beta[0] = kPi / 2;
  q = last_trailer_posture(v, Posture<double>{kPi / 2, 0, 0}, beta);
  EXPECT_NEAR(q.x, -0.229, 1e-15);
  EXPECT_NEAR(q.y, -0.048, 1e-15);
  EXPECT_NEAR(q.theta, 0, 1e-15);
}

// last_trailer_posture inverts segment_poses: from a seeded random q (vehicles of 1-4 trailers,
// offsets of either sign), the tractor's posture and beta give back q_N.
TEST(PlanFrames, LastTrailerFromTractorInvertsSegmentPoses) {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> len(0.1, 0.6), off(0.02, 0.2), b(-1.2, 1.2), pos(-5, 5),
      ang(-kPi, kPi);
  for (int k = 0; k < 200; ++k) {
    const int n = 1 + k % 4;
    std::vector<TrailerParams<double>> trailers;
    for (int i = 0; i < n; ++i) trailers.push_back({len(rng), (rng() % 2 ? 1.0 : -1.0) * off(rng)});
    const Vehicle<double> v{{0.03, 0.15, 6.0}, trailers};
    Eigen::VectorXd q(n + 3);
    for (int i = 0; i < n; ++i) q[i] = b(rng);
    q[n] = ang(rng);
    q[n + 1] = pos(rng);
    q[n + 2] = pos(rng);
    std::vector<SegmentPose<double>> poses(std::size_t(n + 1));
    segment_poses(v, q, poses);
    const Posture<double> back = last_trailer_posture(v, poses[0].posture, q.head(n));
    ASSERT_NEAR(back.theta, q[n], 1e-12) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(back.x, q[n + 1], 1e-12) << "seed " << kSeed << ", case " << k;
    ASSERT_NEAR(back.y, q[n + 2], 1e-12) << "seed " << kSeed << ", case " << k;
  }
}

}  // namespace
}  // namespace ntrailer
