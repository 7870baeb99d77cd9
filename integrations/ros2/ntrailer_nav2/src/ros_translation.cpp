#include "ntrailer_nav2/ros_translation.hpp"

#include <ntrailer/path/path_follower.hpp>

#include <nav2_util/node_utils.hpp>

#include <algorithm>
#include <cmath>

namespace ntrailer_nav2 {

double yaw_of(const geometry_msgs::msg::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

ntrailer::Posture<double> to_posture(const geometry_msgs::msg::Pose& pose) {
  return {yaw_of(pose.orientation), pose.position.x, pose.position.y};
}

ntrailer::Transform2<double> to_transform2(const geometry_msgs::msg::TransformStamped& t) {
  return {t.transform.translation.x, t.transform.translation.y, yaw_of(t.transform.rotation)};
}

ntrailer::Plan to_plan(const nav_msgs::msg::Path& path) {
  ntrailer::Plan plan;
  plan.reserve(path.poses.size());
  for (std::size_t i = 0; i < path.poses.size(); ++i) {
    const geometry_msgs::msg::Pose& p = path.poses[i].pose;
    ntrailer::Waypoint<double> w{p.position.x, p.position.y, {}, {}};
    if (i == 0 || i + 1 == path.poses.size()) w.theta = yaw_of(p.orientation);
    plan.push_back(w);
  }
  return plan;
}

ntrailer::Parameters declare_follower_parameters(
    const rclcpp_lifecycle::LifecycleNode::SharedPtr& node, const std::string& prefix) {
  ntrailer::Parameters out;
  for (const ntrailer::ParameterName& p : ntrailer::path_follower_parameters()) {
    const std::string name = prefix + "." + p.name;
    nav2_util::declare_parameter_if_not_declared(node, name,
                                                 p.list
                                                     ? rclcpp::ParameterType::PARAMETER_DOUBLE_ARRAY
                                                     : rclcpp::ParameterType::PARAMETER_DOUBLE);
    rclcpp::Parameter value;
    try {
      if (!node->get_parameter(name, value)) continue;
    } catch (const rclcpp::exceptions::ParameterUninitializedException&) {
      continue;  // not set: the library's default, or its "is required" message
    }
    if (value.get_type() == rclcpp::ParameterType::PARAMETER_DOUBLE_ARRAY)
      out[p.name] = value.as_double_array();
    else if (value.get_type() == rclcpp::ParameterType::PARAMETER_DOUBLE)
      out[p.name] = value.as_double();
  }
  return out;
}

double declare_number(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                      const std::string& name, double fallback) {
  nav2_util::declare_parameter_if_not_declared(node, name, rclcpp::ParameterValue(fallback));
  return node->get_parameter(name).as_double();
}

std::string declare_string(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                           const std::string& name, const std::string& fallback) {
  nav2_util::declare_parameter_if_not_declared(node, name, rclcpp::ParameterValue(fallback));
  return node->get_parameter(name).as_string();
}

std::vector<std::string> declare_strings(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                                         const std::string& name,
                                         const std::vector<std::string>& fallback) {
  nav2_util::declare_parameter_if_not_declared(node, name, rclcpp::ParameterValue(fallback));
  return node->get_parameter(name).as_string_array();
}

JointStateCache::JointStateCache(const rclcpp_lifecycle::LifecycleNode::SharedPtr& node,
                                 const std::string& topic, std::vector<std::string> joint_names,
                                 double sign)
    : names_(std::move(joint_names)),
      sign_(sign),
      index_(names_.size(), -1),
      beta_(Eigen::VectorXd::Zero(Eigen::Index(names_.size()))),
      stamp_(0, 0, node->get_clock()->get_clock_type()) {
  subscription_ = node->create_subscription<sensor_msgs::msg::JointState>(
      topic, rclcpp::SensorDataQoS(),
      [this](const sensor_msgs::msg::JointState::SharedPtr m) { on_message(*m); });
}

void JointStateCache::on_message(const sensor_msgs::msg::JointState& m) {
  if (m.name != indexed_names_) {  // a publisher with another set of joints: index again
    indexed_names_ = m.name;
    for (std::size_t i = 0; i < names_.size(); ++i) {
      const auto it = std::find(m.name.begin(), m.name.end(), names_[i]);
      index_[i] = it == m.name.end() ? -1 : int(it - m.name.begin());
    }
  }
  for (const int k : index_)
    if (k < 0 || std::size_t(k) >= m.position.size()) return;  // not all of ours: skip it
  const std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < names_.size(); ++i)
    beta_[Eigen::Index(i)] = sign_ * m.position[std::size_t(index_[i])];
  stamp_ = rclcpp::Time(m.header.stamp, stamp_.get_clock_type());
  has_ = true;
}

bool JointStateCache::snapshot(Eigen::VectorXd& beta, rclcpp::Time& stamp) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!has_) return false;
  beta = beta_;  // same size: no allocation
  stamp = stamp_;
  return true;
}

}  // namespace ntrailer_nav2
