// nav2_core::GoalChecker that judges the last trailer, not base_link: the controller server
// hands it base_link's pose and the goal (the plan's last pose, the last trailer's), both in the
// local costmap's frame; the last trailer's posture follows from base_link and the joint angles
// (ntrailer::last_trailer_posture) and ntrailer::check_last_trailer_goal decides. The vehicle
// and the joints are read from the controller plugin's parameters (`controller`), so they are
// written once.
#pragma once

#include "ntrailer_nav2/ros_translation.hpp"

#include <ntrailer/core/vehicle.hpp>
#include <ntrailer/path/goal_check.hpp>

#include <geometry_msgs/msg/pose.hpp>
#include <geometry_msgs/msg/twist.hpp>
#include <nav2_core/goal_checker.hpp>
#include <nav2_costmap_2d/costmap_2d_ros.hpp>
#include <rclcpp_lifecycle/lifecycle_node.hpp>

#include <memory>
#include <optional>
#include <string>

namespace ntrailer_nav2 {

class LastTrailerGoalChecker : public nav2_core::GoalChecker {
 public:
  LastTrailerGoalChecker() = default;
  ~LastTrailerGoalChecker() override = default;

  // Humble and Jazzy (nav2_core 1.1 to 1.3) share these signatures.
  void initialize(const rclcpp_lifecycle::LifecycleNode::WeakPtr& parent,
                  const std::string& plugin_name,
                  const std::shared_ptr<nav2_costmap_2d::Costmap2DROS> costmap_ros) override;
  void reset() override;
  bool isGoalReached(const geometry_msgs::msg::Pose& query_pose,
                     const geometry_msgs::msg::Pose& goal_pose,
                     const geometry_msgs::msg::Twist& velocity) override;
  bool getTolerances(geometry_msgs::msg::Pose& pose_tolerance,
                     geometry_msgs::msg::Twist& vel_tolerance) override;

 private:
  std::string name_;
  rclcpp::Logger logger_{rclcpp::get_logger("ntrailer_nav2")};
  rclcpp::Clock::SharedPtr clock_;
  ntrailer::GoalTolerance tolerance_;
  double joint_state_timeout_{0.5};
  std::optional<ntrailer::Vehicle<double>> model_;
  std::optional<JointStateCache> joints_;
  Eigen::VectorXd beta_;
};

}  // namespace ntrailer_nav2
