// The plugin-shaped interface: its life cycle (configure, activate, set_plan, commands, progress,
// goal, reset, deactivate, cleanup), its parameter errors with exact messages, its safe answers
// to bad inputs, and a real-time step that allocates nothing.
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/path/controller_interface.hpp>
#include <ntrailer/path/path_follower.hpp>

#include <gtest/gtest.h>

#include "allocation_counter.hpp"

#include <cmath>
#include <memory>
#include <string>

namespace ntrailer {
namespace {

Parameters nav2_like_parameters() {
  return {{"wheel_radius", 0.0293},
          {"wheel_base", 0.15},
          {"max_wheel_speed", 6.0},
          {"trailer_lengths", std::vector<double>{0.229, 0.229}},
          {"hitch_offsets", std::vector<double>{0.048, 0.048}},
          {"k_a", 2.0},
          {"k_p", 1.0},
          {"eta", 0.8},
          {"epsilon", 0.01},
          {"sigma", -1.0},
          {"max_speed", 0.08},
          {"max_acceleration", 0.04}};
}

// A straight backward run of 1 m along -x (heading 0, the last trailer first).
Plan straight_plan() {
  return {{0, 0, 0.0, {}}, {-0.5, 0, {}, {}}, {-1.0, 0, 0.0, {}}};
}

// The closed loop a ROS node would run: estimate = truth, 100 Hz, RK4 plant.
struct Loop {
  Vehicle<double> plant{{0.0293, 0.15, 6.0},
                        std::vector<TrailerParams<double>>(2, TrailerParams<double>{0.229, 0.048})};
  Eigen::VectorXd q = Eigen::VectorXd::Zero(5);
  Rk4Workspace<double, kDynamic> work{2};
  double t = 0;

  VelocityCommand tick(ControllerInterface& c) {
    const VelocityCommand cmd = c.compute_velocity_command({q[2], q[3], q[4]}, q.head(2), t);
    for (int i = 0; i < 10; ++i)
      rk4_step(plant, q, Velocity<double>(cmd.omega, cmd.v), 0.001, work);
    t += 0.01;
    return cmd;
  }
};

TEST(ControllerInterface, LifeCycleFromConfigureToCleanup) {
  std::unique_ptr<ControllerInterface> c = std::make_unique<PathFollower>();
  Loop loop;
  // Unconfigured: zero command, calls that need a model refused.
  VelocityCommand cmd = loop.tick(*c);
  EXPECT_EQ(cmd.mode, FollowerMode::unconfigured);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_EQ(c->progress().segment, -1);
  try {
    c->set_plan(straight_plan());
    FAIL() << "set_plan before configure";
  } catch (const LifecycleError& e) {
    EXPECT_STREQ(e.what(), "set_plan: not allowed before configure()");
  }
  EXPECT_THROW(c->activate(), LifecycleError);

  c->configure(nav2_like_parameters());
  EXPECT_EQ(c->progress().mode, FollowerMode::inactive);
  c->set_plan(straight_plan());
  cmd = loop.tick(*c);
  EXPECT_EQ(cmd.mode, FollowerMode::inactive);  // configured but not active: no motion
  EXPECT_EQ(cmd.v, 0.0);

  c->activate();
  EXPECT_THROW(c->activate(), LifecycleError);
  EXPECT_THROW(c->configure(nav2_like_parameters()), LifecycleError);  // not while active
  cmd = loop.tick(*c);
  EXPECT_EQ(cmd.mode, FollowerMode::tracking);
  EXPECT_EQ(cmd.segment, 0);
  EXPECT_LT(cmd.v, 0.0);  // backward
  double last_done = 0;
  for (int k = 0; k < 6000 && !c->is_goal_reached(); ++k) {
    loop.tick(*c);
    const Progress p = c->progress();
    EXPECT_GE(p.distance_done, last_done - 1e-12);  // progress never goes back
    last_done = p.distance_done;
  }
  ASSERT_TRUE(c->is_goal_reached());
  const Progress done = c->progress();
  EXPECT_EQ(done.mode, FollowerMode::goal_reached);
  EXPECT_NEAR(done.distance_done, done.length, 1e-9);
  EXPECT_NEAR(done.length, 1.0, 1e-6);
  EXPECT_LT(done.distance_to_goal, 0.02);
  cmd = loop.tick(*c);
  EXPECT_EQ(cmd.status, ControlStatus::goal_reached);
  EXPECT_EQ(cmd.v, 0.0);

  // reset(): the same plan from its start (the vehicle is now at the goal, 1 m away).
  c->reset();
  EXPECT_FALSE(c->is_goal_reached());
  EXPECT_EQ(loop.tick(*c).mode, FollowerMode::tracking);

  c->deactivate();
  EXPECT_EQ(loop.tick(*c).v, 0.0);
  EXPECT_THROW(c->deactivate(), LifecycleError);
  c->cleanup();
  EXPECT_EQ(c->progress().mode, FollowerMode::unconfigured);
  EXPECT_THROW(c->set_plan(straight_plan()), LifecycleError);
}

TEST(ControllerInterface, ActiveWithoutPlanIsIdle) {
  PathFollower c;
  c.configure(nav2_like_parameters());
  c.activate();
  Loop loop;
  const VelocityCommand cmd = loop.tick(c);
  EXPECT_EQ(cmd.mode, FollowerMode::idle);
  EXPECT_EQ(cmd.omega, 0.0);
  EXPECT_EQ(cmd.v, 0.0);
  EXPECT_FALSE(c.is_goal_reached());
}

TEST(ControllerInterface, BadPlanKeepsThePreviousOne) {
  PathFollower c;
  c.configure(nav2_like_parameters());
  c.set_plan(straight_plan());
  try {
    c.set_plan({{0, 0, {}, {}}});
    FAIL() << "a one-waypoint plan";
  } catch (const PathError& e) {
    EXPECT_STREQ(e.what(), "waypoints: must list at least 2 waypoints (got 1)");
  }
  EXPECT_EQ(c.plan().segments.size(), 1u);
  EXPECT_NEAR(c.plan().length(), 1.0, 1e-6);
}

std::string configure_error(Parameters p) {
  PathFollower c;
  try {
    c.configure(p);
  } catch (const ConfigurationError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ControllerInterface, ParameterErrorsNameTheParameter) {
  Parameters p = nav2_like_parameters();
  p["max_sped"] = 1.0;
  EXPECT_EQ(configure_error(p),
            "max_sped: is not a known parameter; did you mean 'max_speed'? (got 'max_sped')");
  p = nav2_like_parameters();
  p.erase("k_a");
  EXPECT_EQ(configure_error(p), "k_a: is required (got nothing)");
  p = nav2_like_parameters();
  p["hitch_offsets"] = std::vector<double>{0.048, 0.0};
  EXPECT_EQ(configure_error(p),
            "hitch_offsets[1]: must be non-zero for a non-standard N-trailer (got 0)");
  p = nav2_like_parameters();
  p["hitch_offsets"] = std::vector<double>{0.048};
  EXPECT_EQ(configure_error(p),
            "hitch_offsets: must list one value per trailer (2) (got 1 values)");
  p = nav2_like_parameters();
  p["wheel_base"] = std::vector<double>{0.15};
  EXPECT_EQ(configure_error(p), "wheel_base: must be a number (got a list)");
  p = nav2_like_parameters();
  p["eta"] = 1.5;
  EXPECT_EQ(configure_error(p), "eta: must lie in (0, k_p) (Eq. 32) (got 1.5)");
  p = nav2_like_parameters();
  p["wheel_speed_fraction"] = 0.0;
  EXPECT_EQ(configure_error(p), "wheel_speed_fraction: must lie in (0, 1] (got 0)");
  p = nav2_like_parameters();
  p["settle_timeout"] = -1.0;
  EXPECT_EQ(configure_error(p), "settle_timeout: must be a finite number > 0 (got -1)");
  PathFollower c;
  EXPECT_THROW(c.set_speed_limit(0.0), ConfigurationError);
}

TEST(ControllerInterface, SpeedLimitAppliesToTheNextPlan) {
  PathFollower c;
  c.configure(nav2_like_parameters());
  c.set_plan(straight_plan());
  const double full = c.plan().duration();
  c.set_speed_limit(0.5);
  c.set_plan(straight_plan());
  // Half the top speed: the cruise part of the 1 m run takes about twice as long.
  EXPECT_GT(c.plan().duration(), 1.6 * full);
  EXPECT_LE(c.plan().segments[0].max_speed, 0.04 + 1e-12);
}

TEST(ControllerInterface, NonFiniteInputsGiveAZeroCommand) {
  PathFollower c;
  c.configure(nav2_like_parameters());
  c.start(straight_plan());
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(2);
  VelocityCommand cmd = c.compute_velocity_command({NAN, 0, 0}, beta, 0.0);
  EXPECT_EQ(cmd.status, ControlStatus::invalid_input);
  EXPECT_EQ(cmd.v, 0.0);
  cmd = c.compute_velocity_command({0, 0, 0}, beta, NAN);
  EXPECT_EQ(cmd.status, ControlStatus::invalid_input);
  cmd = c.compute_velocity_command({0, 0, 0}, Eigen::VectorXd::Zero(3), 0.1);  // wrong N
  EXPECT_EQ(cmd.status, ControlStatus::invalid_input);
  cmd = c.compute_velocity_command({0, 0, 0}, beta, 0.2);
  EXPECT_EQ(cmd.status, ControlStatus::ok);
  EXPECT_TRUE(std::isfinite(cmd.v) && std::isfinite(cmd.omega));
}

TEST(ControllerInterface, DeactivationPausesThePlansClock) {
  PathFollower c;
  c.configure(nav2_like_parameters());
  c.start(straight_plan());
  const Eigen::VectorXd beta = Eigen::VectorXd::Zero(2);
  c.step(10.0, {0, 0, 0}, beta);
  const PathStep before = c.step(12.0, {0, 0, 0}, beta);
  c.deactivate();
  c.activate();
  const PathStep after = c.step(100.0, {0, 0, 0}, beta);  // 88 s later on the caller's clock
  EXPECT_NEAR(before.segment_time, 2.0, 1e-12);
  EXPECT_NEAR(after.segment_time, 2.0, 1e-12);
}

TEST(ControllerInterface, StepAllocatesNothing) {
  PathFollower c;
  c.configure(nav2_like_parameters());
  // Two segments (a cusp) to cross a segment change, tractor guidance on the forward one.
  c.start({{0, 0, 0.0, {}}, {-0.6, 0, {}, {}}, {-0.2, 0.1, {}, {}}, {0.3, 0.15, {}, {}}});
  ASSERT_EQ(c.plan().segments.size(), 2u);
  Loop loop;
  testing::start_counting_allocations();
  int segments_seen = 0;
  for (int k = 0; k < 8000; ++k) segments_seen = std::max(segments_seen, loop.tick(c).segment + 1);
  EXPECT_EQ(testing::stop_counting_allocations(), 0);
  EXPECT_EQ(segments_seen, 2);
}

}  // namespace
}  // namespace ntrailer
