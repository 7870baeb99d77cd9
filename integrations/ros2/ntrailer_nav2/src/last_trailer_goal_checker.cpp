#include "ntrailer_nav2/last_trailer_goal_checker.hpp"

#include <ntrailer/core/error.hpp>
#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/path/path_follower.hpp>

#include <pluginlib/class_list_macros.hpp>

#include <cmath>
#include <limits>

namespace ntrailer_nav2 {

void LastTrailerGoalChecker::initialize(const rclcpp_lifecycle::LifecycleNode::WeakPtr& parent,
                                        const std::string& plugin_name,
                                        const std::shared_ptr<nav2_costmap_2d::Costmap2DROS>) {
  const auto node = parent.lock();
  if (!node) throw std::runtime_error("ntrailer_nav2: the controller server's node is gone");
  name_ = plugin_name;
  logger_ = node->get_logger();
  clock_ = node->get_clock();
  const std::string controller = declare_string(node, plugin_name + ".controller", "FollowPath");
  tolerance_.xy = declare_number(node, plugin_name + ".xy_goal_tolerance", tolerance_.xy);
  tolerance_.yaw = declare_number(node, plugin_name + ".yaw_goal_tolerance", tolerance_.yaw);
  tolerance_.sigma = declare_number(node, plugin_name + ".sigma", tolerance_.sigma);
  const std::string yaw = declare_string(node, plugin_name + ".goal_yaw", "heading");
  if (yaw != "heading" && yaw != "travel")
    throw std::invalid_argument(plugin_name + ".goal_yaw: must be 'heading' or 'travel' (got '" +
                                yaw + "')");
  tolerance_.yaw_meaning = yaw == "travel" ? ntrailer::GoalYaw::travel : ntrailer::GoalYaw::heading;
  if (const ntrailer::CheckResult c = ntrailer::check_goal_tolerance(tolerance_); !c)
    throw std::invalid_argument(ntrailer::check_message(c, plugin_name + "."));
  // The vehicle and the joints as the controller plugin reads them (declared here first: the
  // controller server initialises the goal checkers before the controllers).
  ntrailer::PathFollower reader;
  try {
    reader.configure(declare_follower_parameters(node, controller));
  } catch (const ntrailer::Error& e) {
    throw std::invalid_argument(controller + "." + e.what());
  }
  model_ = *reader.model();
  joint_state_timeout_ = declare_number(node, controller + ".joint_state_timeout", 0.5);
  const std::string topic =
      declare_string(node, controller + ".joint_states_topic", "joint_states");
  const std::vector<std::string> names =
      declare_strings(node, controller + ".joint_names", std::vector<std::string>{});
  const double sign = declare_number(node, controller + ".joint_sign", -1.0);
  if (int(names.size()) != model_->trailer_count())
    throw std::invalid_argument(controller + ".joint_names: must name one joint per trailer (" +
                                std::to_string(model_->trailer_count()) + ") (got " +
                                std::to_string(names.size()) + ")");
  beta_ = Eigen::VectorXd::Zero(model_->trailer_count());
  joints_.emplace(node, topic, names, sign);
}

void LastTrailerGoalChecker::reset() {}

bool LastTrailerGoalChecker::isGoalReached(const geometry_msgs::msg::Pose& query_pose,
                                           const geometry_msgs::msg::Pose& goal_pose,
                                           const geometry_msgs::msg::Twist&) {
  rclcpp::Time stamp;
  if (!joints_ || !joints_->snapshot(beta_, stamp)) return false;
  if ((clock_->now() - stamp).seconds() > joint_state_timeout_) return false;  // not judged blind
  const ntrailer::Posture<double> q_N =
      ntrailer::last_trailer_posture(*model_, to_posture(query_pose), beta_);
  const ntrailer::GoalCheck g =
      ntrailer::check_last_trailer_goal(q_N, to_posture(goal_pose), tolerance_);
  RCLCPP_DEBUG(logger_,
               "%s: last trailer %.3f m from the goal (%.3f along, %.3f across), "
               "heading off by %.3f rad",
               name_.c_str(), g.distance, g.along_track, g.cross_track, g.heading_error);
  return g.reached;
}

bool LastTrailerGoalChecker::getTolerances(geometry_msgs::msg::Pose& pose_tolerance,
                                           geometry_msgs::msg::Twist& vel_tolerance) {
  const double unused = std::numeric_limits<double>::lowest();
  pose_tolerance.position.x = tolerance_.xy;
  pose_tolerance.position.y = tolerance_.xy;
  pose_tolerance.position.z = unused;
  pose_tolerance.orientation.x = 0;  // a rotation of yaw_goal_tolerance about z
  pose_tolerance.orientation.y = 0;
  pose_tolerance.orientation.z = std::sin(tolerance_.yaw / 2);
  pose_tolerance.orientation.w = std::cos(tolerance_.yaw / 2);
  vel_tolerance.linear.x = vel_tolerance.linear.y = vel_tolerance.linear.z = unused;
  vel_tolerance.angular.x = vel_tolerance.angular.y = vel_tolerance.angular.z = unused;
  return true;
}

}  // namespace ntrailer_nav2

PLUGINLIB_EXPORT_CLASS(ntrailer_nav2::LastTrailerGoalChecker, nav2_core::GoalChecker)
