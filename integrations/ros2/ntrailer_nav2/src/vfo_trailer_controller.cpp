#include "ntrailer_nav2/vfo_trailer_controller.hpp"

#include <ntrailer/core/kinematics.hpp>
#include <ntrailer/path/plan_frames.hpp>
#include <ntrailer/path/plan_update.hpp>

#include <tf2/exceptions.h>
#include <tf2/time.h>
#include <pluginlib/class_list_macros.hpp>

namespace ntrailer_nav2 {

void VfoTrailerController::configure(const rclcpp_lifecycle::LifecycleNode::WeakPtr& parent,
                                     std::string name, std::shared_ptr<tf2_ros::Buffer> tf,
                                     std::shared_ptr<nav2_costmap_2d::Costmap2DROS> costmap_ros) {
  const auto node = parent.lock();
  if (!node) throw ControllerError("ntrailer_nav2: the controller server's node is gone");
  node_ = parent;
  name_ = name;
  tf_ = std::move(tf);
  logger_ = node->get_logger();
  clock_ = node->get_clock();
  odom_frame_ = costmap_ros->getGlobalFrameID();
  transform_tolerance_ = declare_number(node, name + ".transform_tolerance", 0.1);
  joint_state_timeout_ = declare_number(node, name + ".joint_state_timeout", 0.5);
  plan_spacing_ = declare_number(node, name + ".plan_spacing", 0.05);
  const std::string topic = declare_string(node, name + ".joint_states_topic", "joint_states");
  const std::vector<std::string> joint_names =
      declare_strings(node, name + ".joint_names", std::vector<std::string>{});
  const double sign = declare_number(node, name + ".joint_sign", -1.0);
  const ntrailer::Parameters p = declare_follower_parameters(node, name);
  const std::lock_guard<std::mutex> lock(mutex_);
  try {
    follower_.configure(p);  // every rule, with the parameter's name
  } catch (const ntrailer::Error& e) {
    throw ControllerError(name + "." + e.what());
  }
  const int n = follower_.model()->trailer_count();
  if (int(joint_names.size()) != n)
    throw ControllerError(name + ".joint_names: must name one joint per trailer (" +
                          std::to_string(n) + ") (got " + std::to_string(joint_names.size()) + ")");
  if (!(sign == 1.0 || sign == -1.0))
    throw ControllerError(name + ".joint_sign: must be -1 or +1 (got " + std::to_string(sign) +
                          ")");
  beta_ = Eigen::VectorXd::Zero(n);
  joints_.emplace(node, topic, joint_names, sign);
  RCLCPP_INFO(logger_, "%s: ntrailer path follower for %d trailers, commands in %s", name.c_str(),
              n, odom_frame_.c_str());
}

void VfoTrailerController::cleanup() {
  const std::lock_guard<std::mutex> lock(mutex_);
  joints_.reset();
  follower_.cleanup();
}

void VfoTrailerController::activate() {
  const std::lock_guard<std::mutex> lock(mutex_);
  follower_.activate();
}

void VfoTrailerController::deactivate() {
  const std::lock_guard<std::mutex> lock(mutex_);
  follower_.deactivate();
}

void VfoTrailerController::reset() {
  const std::lock_guard<std::mutex> lock(mutex_);
  follower_.reset();
  last_theta_.reset();
}

void VfoTrailerController::setPlan(const nav_msgs::msg::Path& path) {
  ntrailer::Plan plan = to_plan(path);
  // The plan arrives in the planner's frame (map); postures and commands are in the local
  // costmap's (odom). The plan is moved once per plan (a replan picks up map -> odom drift).
  if (!path.header.frame_id.empty() && path.header.frame_id != odom_frame_) {
    try {
      const geometry_msgs::msg::TransformStamped t =
          tf_->lookupTransform(odom_frame_, path.header.frame_id, tf2::TimePointZero,
                               tf2::durationFromSec(transform_tolerance_));
      plan = ntrailer::transform_plan(to_transform2(t), plan);
    } catch (const tf2::TransformException& e) {
      throw TransformError(name_ + ": cannot move the plan from " + path.header.frame_id + " to " +
                           odom_frame_ + ": " + e.what());
    }
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  try {
    plan = ntrailer::thin_plan(plan, plan_spacing_, follower_.params().limits.cusp_angle);
    const ntrailer::PlanUpdate u = follower_.update_plan(plan);
    RCLCPP_DEBUG(logger_, "%s: plan of %zu waypoints, %s on segment %d (offset %.3f m)",
                 name_.c_str(), plan.size(), u.kept_progress ? "resumed" : "started", u.segment,
                 u.offset);
  } catch (const ntrailer::Error& e) {
    throw InvalidPlan(name_ + ": plan refused: " + e.what());  // the previous plan is kept
  }
}

ntrailer::Posture<double> VfoTrailerController::last_trailer(
    const geometry_msgs::msg::PoseStamped& pose) {
  ntrailer::Posture<double> tractor = to_posture(pose.pose);
  if (!pose.header.frame_id.empty() && pose.header.frame_id != odom_frame_) {
    try {
      tractor = ntrailer::apply(
          to_transform2(tf_->lookupTransform(odom_frame_, pose.header.frame_id, tf2::TimePointZero,
                                             tf2::durationFromSec(transform_tolerance_))),
          tractor);
    } catch (const tf2::TransformException& e) {
      throw TransformError(name_ + ": cannot move the robot pose to " + odom_frame_ + ": " +
                           e.what());
    }
  }
  rclcpp::Time stamp;
  if (!joints_ || !joints_->snapshot(beta_, stamp))
    throw NoCommand(name_ + ": no joint states yet on the joint_states_topic");
  const double age = (clock_->now() - stamp).seconds();
  if (age > joint_state_timeout_)
    throw NoCommand(name_ + ": the joint states are " + std::to_string(age) +
                    " s old (joint_state_timeout " + std::to_string(joint_state_timeout_) + ")");
  ntrailer::Posture<double> q_N =
      ntrailer::last_trailer_posture(*follower_.model(), tractor, beta_);
  if (last_theta_) q_N.theta = *last_theta_ + ntrailer::wrap_to_pi(q_N.theta - *last_theta_);
  last_theta_ = q_N.theta;
  return q_N;
}

geometry_msgs::msg::TwistStamped VfoTrailerController::computeVelocityCommands(
    const geometry_msgs::msg::PoseStamped& pose, const geometry_msgs::msg::Twist&,
    nav2_core::GoalChecker*) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const ntrailer::Posture<double> q_N = last_trailer(pose);
  const ntrailer::VelocityCommand c =
      follower_.compute_velocity_command(q_N, beta_, clock_->now().seconds());
  if (c.status == ntrailer::ControlStatus::invalid_input ||
      c.status == ntrailer::ControlStatus::numerical_failure)
    throw NoCommand(name_ + ": no command (" + ntrailer::to_string(c.status) + ") in mode " +
                    ntrailer::to_string(c.mode));
  geometry_msgs::msg::TwistStamped cmd;
  cmd.header.frame_id = pose.header.frame_id;
  cmd.header.stamp = clock_->now();
  cmd.twist.linear.x = c.v;
  cmd.twist.angular.z = c.omega;
  return cmd;
}

void VfoTrailerController::setSpeedLimit(const double& speed_limit, const bool& percentage) {
  const std::lock_guard<std::mutex> lock(mutex_);
  const double max_speed = follower_.params().limits.max_speed;
  // Nav2's "no limit" is 0 % / 0 m/s (nav2_costmap_2d::NO_SPEED_LIMIT): the full speed again.
  double fraction = percentage ? speed_limit / 100.0 : speed_limit / max_speed;
  if (!(fraction > 0) || fraction > 1) fraction = 1.0;
  follower_.set_speed_limit(fraction);  // used from the next plan on
}

}  // namespace ntrailer_nav2

PLUGINLIB_EXPORT_CLASS(ntrailer_nav2::VfoTrailerController, nav2_core::Controller)
