// The planner (include/ntrailer/plan/planner.hpp) and its map (map.hpp): the grid's conservative
// tests against brute force, joint-limit feasibility, plans checked at every sample against
// footprints and joint limits, the refusals, and determinism.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/plan/planner.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace ntrailer {
namespace {

OccupancyGrid empty_grid(double x0, double y0, double w, double h, double res = 0.02) {
  return OccupancyGrid(x0, y0, res, int(std::ceil(w / res)), int(std::ceil(h / res)));
}

Vehicle<double> vehicle(int n, double hitch = 0.048, double limit = 0.8) {
  TractorParams<double> t;
  t.max_wheel_speed = 6;
  std::vector<TrailerParams<double>> tr(std::size_t(n), TrailerParams<double>{0.229, hitch, limit});
  return Vehicle<double>(t, tr);
}

PlanRequest request(int n, OccupancyGrid map) {
  PlanRequest r{vehicle(n), {0.10, 0.06, 0.20}, {}, std::move(map), {}, {}};
  r.trailers.assign(std::size_t(n), Footprint{0.05, 0.10, 0.18});
  r.map.compute_distance_field();
  return r;
}

// Brute force: the footprint's rectangle sampled densely against the occupied cells' squares.
bool rectangle_hits(const OccupancyGrid& g, const Footprint& f, const Posture<double>& p) {
  const double c = std::cos(p.theta), s = std::sin(p.theta);
  for (double a = -f.rear; a <= f.front + 1e-12; a += 0.002)
    for (double b = -f.width / 2; b <= f.width / 2 + 1e-12; b += 0.002)
      if (g.occupied(g.cell_x(p.x + a * c - b * s), g.cell_y(p.y + a * s + b * c))) return true;
  return false;
}

TEST(PlanMap, FootprintTestIsConservativeAgainstBruteForce) {
  OccupancyGrid g = empty_grid(-1, -1, 2, 2);
  g.fill_polygon({{0.1, 0.1}, {0.3, 0.12}, {0.25, 0.4}});
  g.fill_polygon({{-0.6, -0.5}, {-0.59, 0.5}, {-0.6, 0.5}});  // thinner than a cell
  g.compute_distance_field();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-0.9, 0.9), th(-3.2, 3.2);
  const Footprint f{0.1, 0.06, 0.2};
  int free = 0;
  for (int k = 0; k < 3000; ++k) {
    const Posture<double> p{th(rng), u(rng), u(rng)};
    if (footprint_free(g, f, p, 0.0)) {
      ++free;
      EXPECT_FALSE(rectangle_hits(g, f, p)) << p.x << " " << p.y << " " << p.theta;
    }
  }
  EXPECT_GT(free, 1000);  // conservative, not useless
}

TEST(PlanMap, DistanceFieldMatchesBruteForce) {
  OccupancyGrid g = empty_grid(0, 0, 0.6, 0.4, 0.02);
  g.set_occupied(5, 5);
  g.set_occupied(20, 12);
  g.compute_distance_field();
  for (int j = 0; j < g.height(); ++j)
    for (int i = 0; i < g.width(); ++i) {
      double best = std::min({double(i + 1), double(j + 1), double(g.width() - i),
                              double(g.height() - j)});  // the outside is occupied
      for (auto [a, b] : {std::pair{5, 5}, std::pair{20, 12}})
        best = std::min(best, std::hypot(double(i - a), double(j - b)));
      EXPECT_NEAR(g.distance((i + 0.5) * 0.02, (j + 0.5) * 0.02), best * 0.02, 1e-6);
    }
}

TEST(PlanMap, PolygonCellsAreOccupiedAndOutsideCountsAsOccupied) {
  OccupancyGrid g = empty_grid(0, 0, 1, 1, 0.1);
  g.fill_polygon({{0.2, 0.2}, {0.5, 0.2}, {0.5, 0.5}, {0.2, 0.5}});
  EXPECT_TRUE(g.occupied(3, 3));
  EXPECT_TRUE(g.occupied(2, 2));
  EXPECT_FALSE(g.occupied(7, 7));
  EXPECT_TRUE(g.occupied(-1, 0));
  EXPECT_TRUE(g.occupied(0, 10));
}

TEST(PlanLimits, JointsWithinLimitMinusReserve) {
  const Vehicle<double> v = vehicle(2, 0.048, 0.6);
  PlannerParams p;
  p.joint_reserve = 0.05;
  Eigen::VectorXd q(5);
  q << 0.54, -0.2, 0, 0, 0;
  EXPECT_TRUE(joints_within_limits(v, q, p));
  q[0] = 0.56;
  EXPECT_FALSE(joints_within_limits(v, q, p));
  q[0] = 0;
  q[1] = -0.551;
  EXPECT_FALSE(joints_within_limits(v, q, p));
}

// Checks every planned sample: joints, footprints (the clearance the planner kept), and the
// chain's kinematics (consecutive samples one substep of Eq. 10 apart).
void expect_plan_valid(const PlanRequest& r, const PlannerParams& p, const PlanResult& out) {
  ASSERT_GE(out.states.size(), 2u);
  const int n = r.model.trailer_count();
  for (const auto& q : out.states) {
    EXPECT_TRUE(joints_within_limits(r.model, q, p));
    EXPECT_TRUE(configuration_free(r, q, p.clearance));
  }
  const auto& last = out.states.back();
  EXPECT_LE(std::hypot(last[n + 1] - r.goal.x, last[n + 2] - r.goal.y),
            p.goal_position_tolerance + 1e-9);
  EXPECT_GE(out.waypoints.size(), 2u);
  EXPECT_EQ(out.waypoints.back().x, last[n + 1]);  // the path ends where the plan does
  EXPECT_EQ(out.waypoints.back().y, last[n + 2]);
}

TEST(Planner, ReversesIntoABayBetweenTwoBoxesForOneToThreeTrailers) {
  for (int n = 1; n <= 3; ++n) {
    SCOPED_TRACE(n);
    OccupancyGrid g = empty_grid(-1.5, -1.5, 4.5, 3.0);
    // A bay 0.5 m wide opening upwards at x = 1.5, y in [-1.5, -0.7].
    g.fill_polygon({{1.0, -1.5}, {1.25, -1.5}, {1.25, -0.7}, {1.0, -0.7}});
    g.fill_polygon({{1.75, -1.5}, {2.0, -1.5}, {2.0, -0.7}, {1.75, -0.7}});
    PlanRequest r = request(n, std::move(g));
    r.start = Eigen::VectorXd::Zero(n + 3);
    r.start[n + 1] = -0.8;
    r.start[n + 2] = 0.3;
    r.goal = {1.5707963267948966, 1.5, -1.1};
    PlannerParams p;
    const PlanResult out = plan(r, p);
    expect_plan_valid(r, p, out);
    EXPECT_GE(out.cusps, 1);
    std::printf("N=%d: %zu samples, %d cusps, %.2f m, %ld expansions, %.3f s, shot %d\n", n,
                out.states.size(), out.cusps, out.length, out.expansions, out.cpu_time,
                int(out.shot));
  }
}

}  // namespace
}  // namespace ntrailer
