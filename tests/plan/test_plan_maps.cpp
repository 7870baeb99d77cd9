// The shipped example maps (scenarios/maps/*-planned.yaml): each plans, and its run reaches the
// goal with every body's footprint free of the map and every joint within its limit at every
// logged instant (clearance 0: the plan's clearance is what the tracking error may use). Slow
// (label slow): each plans for seconds and simulates about 100 s.
#include <ntrailer/io/run.hpp>
#include <ntrailer/io/scenario.hpp>
#include <ntrailer/plan/planner.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace {
using namespace ntrailer;

class ShippedMap : public ::testing::TestWithParam<const char*> {};

TEST_P(ShippedMap, PlansAndDrivesToTheGoalWithoutCollision) {
  const std::string file = std::string(NTRAILER_SCENARIO_DIR) + "/maps/" + GetParam();
  const Scenario sc = load_scenario_file(file);
  ASSERT_TRUE(sc.path && sc.path->planned && sc.path->plan_spec);
  const RunResult r = run_scenario(sc);
  ASSERT_TRUE(r.summary.path);
  EXPECT_TRUE(r.summary.path->goal_reached);

  OccupancyGrid grid = read_ros_map(sc.path->plan_spec->map, "map");
  grid.compute_distance_field();
  const int n = sc.trailer_count();
  PlanRequest rq{sc.vehicle(), *sc.tractor_footprint, {}, grid, {}, {}};
  for (const auto& f : sc.trailer_footprints) rq.trailers.push_back(*f);
  const TrajectoryTable& t = r.trajectory;
  std::vector<int> cols;
  for (int i = 1; i <= n; ++i) cols.push_back(t.column("beta_" + std::to_string(i)));
  for (const char* c : {"theta_N", "x_N", "y_N"}) cols.push_back(t.column(c));
  Eigen::VectorXd q(n + 3);
  std::size_t collisions = 0, excess = 0;
  for (std::size_t row = 0; row < t.rows(); ++row) {
    for (int i = 0; i < n + 3; ++i) q[i] = t.at(row, cols[std::size_t(i)]);
    collisions += !configuration_free(rq, q, 0.0);
    for (int i = 0; i < n; ++i) excess += std::abs(q[i]) > sc.trailers[std::size_t(i)].joint_limit;
  }
  EXPECT_EQ(collisions, 0u);
  EXPECT_EQ(excess, 0u);
}

INSTANTIATE_TEST_SUITE_P(Maps, ShippedMap,
                         ::testing::Values("bays-planned.yaml", "l-corridor-planned.yaml",
                                           "yard-planned.yaml"));

}  // namespace
