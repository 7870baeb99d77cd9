<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>ntrailer_nav2</name>
  <version>0.2.0</version>
  <description>
    Nav2 plugins for non-standard N-trailer robots: a controller (nav2_core::Controller) that runs
    the ntrailer library's cascaded VFO path follower, and a goal checker
    (nav2_core::GoalChecker) that judges the last trailer. A thin translation layer over the
    library, which holds and tests all the logic.
  </description>
  <maintainer email="ntrailer@example.org">ntrailer maintainers</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>ament_cmake</buildtool_depend>

  <depend>geometry_msgs</depend>
  <depend>nav2_core</depend>
  <depend>nav2_costmap_2d</depend>
  <depend>nav2_util</depend>
  <depend>nav_msgs</depend>
  <depend>pluginlib</depend>
  <depend>rclcpp</depend>
  <depend>rclcpp_lifecycle</depend>
  <depend>sensor_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <!-- The ntrailer library itself is found with find_package(ntrailer): install it first
       (cmake install step), it is not a rosdep key. Eigen comes with it. -->
  <depend>eigen</depend>

  <test_depend>ament_lint_auto</test_depend>

  <export>
    <build_type>ament_cmake</build_type>
    <nav2_core plugin="${prefix}/ntrailer_nav2_plugins.xml" />
  </export>
</package>
