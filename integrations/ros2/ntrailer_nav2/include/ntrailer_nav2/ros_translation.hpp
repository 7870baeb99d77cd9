// Translation between ROS 2 / Nav2 types and the ntrailer library's: parameters, poses, plans,
// frames, joint states and the exceptions of each Nav2 release. No control logic lives here: the
// library's PathFollower, update_plan, thin_plan, transform_plan, last_trailer_posture and
// check_last_trailer_goal do the work and are tested in the library (tests/path/).
#pragma once

#include <ntrailer/path/controller_interface.hpp>
#include <ntrailer/path/plan_frames.hpp>

#include <Eigen/Core>
#include <geometry_msgs/msg/pose.hpp>
#include <geometry_msgs/msg/transform_stamped.hpp>
#include <nav_msgs/msg/path.hpp>
#include <rclcpp/rclcpp.hpp>
#include <rclcpp_lifecycle/lifecycle_node.hpp>
#include <sensor_msgs/msg/joint_state.hpp>

#include <mutex>
#include <string>
#include <vector>

// The release switch (NTRAILER_NAV2_MINOR from nav2_core's version, CMakeLists.txt): Humble's
// controller server reacts to nav2_core::PlannerException (nav2_core/exceptions.hpp); Iron and
// Jazzy's to the classes of nav2_core/controller_exceptions.hpp.
#if NTRAILER_NAV2_MINOR >= 2
#include <nav2_core/controller_exceptions.hpp>
#else
#include <nav2_core/exceptions.hpp>
#endif

namespace ntrailer_nav2 {

#if NTRAILER_NAV2_MINOR >= 2
using ControllerError = nav2_core::ControllerException;
using InvalidPlan = nav2_core::InvalidPath;
using TransformError = nav2_core::ControllerTFError;
using NoCommand = nav2_core::NoValidControl;
#else
using ControllerError = nav2_core::PlannerException;
using InvalidPlan = nav2_core::PlannerException;
using TransformError = nav2_core::PlannerException;
using NoCommand = nav2_core::PlannerException;
#endif

/// The yaw of a planar rotation [rad], in (-pi, pi].
double yaw_of(const geometry_msgs::msg::Quaternion& q);
/// theta, x, y of a pose (z and the tilt dropped).
ntrailer::Posture<double> to_posture(const geometry_msgs::msg::Pose& pose);
/// tf2's target_from_source as a plane transform.
ntrailer::Transform2<double> to_transform2(const geometry_msgs::msg::TransformStamped& t);
/// A Nav2 path as the last trailer's plan: every pose's position, the yaw of the first and the
/// last (the library honours a heading only at a segment's ends and refuses it elsewhere).
ntrailer::Plan to_plan(const nav_msgs::msg::Path& path);

/// Declares every parameter the library's PathFollower reads, as `<prefix>.<name>`, typed and
/// without a default (the library's default applies to one that is not set), and returns those
/// that are set. Declaring twice is harmless (the goal checker reads the controller's).
ntrailer::Parameters declare_follower_parameters(
    const rclcpp_lifecycle::LifecycleNode::SharedPtr& node, const std::string& prefix);

double declare_number(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                      const std::string& name, double fallback);
std::string declare_string(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                           const std::string& name, const std::string& fallback);
std::vector<std::string> declare_strings(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                                         const std::string& name,
                                         const std::vector<std::string>& fallback);

/// The latest joint angles beta_1..beta_N, written by the joint-state subscription's callback
/// and read by computeVelocityCommands / isGoalReached, which run on other threads of the
/// controller server: both sides hold the mutex only to copy N numbers.
class JointStateCache {
 public:
  /// beta_i = sign * position of joint_names[i-1]. A URDF revolute joint from the segment ahead
  /// (parent) to trailer i (child) about +z measures theta_i - theta_(i-1) = -beta_i: sign -1.
  JointStateCache(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node, const std::string& topic,
                  std::vector<std::string> joint_names, double sign);

  /// Copies the latest angles into beta (dim N, preallocated) and their stamp; false before the
  /// first message that names every joint.
  bool snapshot(Eigen::VectorXd& beta, rclcpp::Time& stamp) const;

 private:
  void on_message(const sensor_msgs::msg::JointState& m);

  std::vector<std::string> names_;
  double sign_;
  std::vector<int> index_;  // position of names_[i] in the last message's names (callback only)
  std::vector<std::string> indexed_names_;
  mutable std::mutex mutex_;  // guards beta_, stamp_, has_
  Eigen::VectorXd beta_;
  rclcpp::Time stamp_;
  bool has_{false};
  rclcpp::Subscription<sensor_msgs::msg::JointState>::SharedPtr subscription_;
};

}  // namespace ntrailer_nav2
