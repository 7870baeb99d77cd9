// nav2_core::Controller over ntrailer::PathFollower (Humble and Jazzy). Translation only:
// parameters in, the plan from its frame into the controller's (odom) frame, thinned and handed
// over with update_plan (progress kept at every replan), the last trailer's posture from
// base_link and the joint angles, the library's command out, its errors as Nav2's exceptions.
#pragma once

#include "ntrailer_nav2/ros_translation.hpp"

#include <ntrailer/path/path_follower.hpp>

#include <tf2_ros/buffer.h>
#include <geometry_msgs/msg/pose_stamped.hpp>
#include <geometry_msgs/msg/twist.hpp>
#include <geometry_msgs/msg/twist_stamped.hpp>
#include <nav2_core/controller.hpp>
#include <nav2_core/goal_checker.hpp>
#include <nav2_costmap_2d/costmap_2d_ros.hpp>
#include <nav_msgs/msg/path.hpp>
#include <rclcpp_lifecycle/lifecycle_node.hpp>

#include <memory>
#include <mutex>
#include <optional>
#include <string>

namespace ntrailer_nav2 {

class VfoTrailerController : public nav2_core::Controller {
 public:
  VfoTrailerController() = default;
  ~VfoTrailerController() override = default;

  // The Humble and Jazzy signatures (nav2_core 1.1 to 1.3) are the same for these.
  void configure(const rclcpp_lifecycle::LifecycleNode::WeakPtr& parent, std::string name,
                 std::shared_ptr<tf2_ros::Buffer> tf,
                 std::shared_ptr<nav2_costmap_2d::Costmap2DROS> costmap_ros) override;
  void cleanup() override;
  void activate() override;
  void deactivate() override;
  void setPlan(const nav_msgs::msg::Path& path) override;
  geometry_msgs::msg::TwistStamped computeVelocityCommands(
      const geometry_msgs::msg::PoseStamped& pose, const geometry_msgs::msg::Twist& velocity,
      nav2_core::GoalChecker* goal_checker) override;
  void setSpeedLimit(const double& speed_limit, const bool& percentage) override;
  /// Jazzy calls this after a task; Humble has no such hook (no `override`, so that both build).
  void reset();

 private:
  ntrailer::Posture<double> last_trailer(const geometry_msgs::msg::PoseStamped& pose);

  rclcpp_lifecycle::LifecycleNode::WeakPtr node_;
  std::string name_;
  std::shared_ptr<tf2_ros::Buffer> tf_;
  std::string odom_frame_;
  rclcpp::Logger logger_{rclcpp::get_logger("ntrailer_nav2")};
  rclcpp::Clock::SharedPtr clock_;
  double transform_tolerance_{0.1};  // [s] for the plan's transform
  double joint_state_timeout_{0.5};  // [s] oldest joint angles accepted
  double plan_spacing_{0.05};        // [m] thin_plan
  std::optional<JointStateCache> joints_;
  // Guards follower_ and last_theta_: setPlan and computeVelocityCommands run on the controller
  // server's worker thread, setSpeedLimit on its speed-limit subscription's.
  std::mutex mutex_;
  ntrailer::PathFollower follower_;
  Eigen::VectorXd beta_;              // sized at configure
  std::optional<double> last_theta_;  // keeps theta_N continuous across +-pi
};

}  // namespace ntrailer_nav2
