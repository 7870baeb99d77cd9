# Nav2 plugins over the ntrailer library. Built in a ROS 2 workspace (colcon) against Humble
# (nav2_core 1.1) or Jazzy (nav2_core 1.3); the library is found where it was installed
# (CMAKE_PREFIX_PATH). Not built by the library's own CMake project.
cmake_minimum_required(VERSION 3.16)
project(ntrailer_nav2 VERSION 0.2.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  add_compile_options(-Wall -Wextra -Wpedantic)
endif()

find_package(ament_cmake REQUIRED)
find_package(geometry_msgs REQUIRED)
find_package(nav2_core REQUIRED)
find_package(nav2_costmap_2d REQUIRED)
find_package(nav2_util REQUIRED)
find_package(nav_msgs REQUIRED)
find_package(pluginlib REQUIRED)
find_package(rclcpp REQUIRED)
find_package(rclcpp_lifecycle REQUIRED)
find_package(sensor_msgs REQUIRED)
find_package(tf2 REQUIRED)
find_package(tf2_ros REQUIRED)
find_package(ntrailer 0.2 REQUIRED)

# The plugin interfaces differ by release: Humble (1.1) has nav2_core/exceptions.hpp with
# PlannerException only; Iron and Jazzy (1.2, 1.3) have nav2_core/controller_exceptions.hpp and
# Controller::cancel()/reset(). 1.4 and later (Kilted, Rolling) changed the plugins' node type and
# later computeVelocityCommands' arguments: not supported here yet.
if(nav2_core_VERSION VERSION_LESS 1.1 OR NOT nav2_core_VERSION VERSION_LESS 1.4)
  message(FATAL_ERROR "ntrailer_nav2 supports nav2_core 1.1 (Humble) to 1.3 (Jazzy); found "
                      "${nav2_core_VERSION}")
endif()
string(REPLACE "." ";" _nav2_version "${nav2_core_VERSION}")
list(GET _nav2_version 1 NTRAILER_NAV2_MINOR)

add_library(ntrailer_nav2 SHARED
  src/vfo_trailer_controller.cpp
  src/last_trailer_goal_checker.cpp
  src/ros_translation.cpp)
target_include_directories(ntrailer_nav2 PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:include>)
target_compile_definitions(ntrailer_nav2 PUBLIC NTRAILER_NAV2_MINOR=${NTRAILER_NAV2_MINOR})
target_link_libraries(ntrailer_nav2 ntrailer::ntrailer)
ament_target_dependencies(ntrailer_nav2
  geometry_msgs nav2_core nav2_costmap_2d nav2_util nav_msgs pluginlib rclcpp rclcpp_lifecycle
  sensor_msgs tf2 tf2_ros)

pluginlib_export_plugin_description_file(nav2_core ntrailer_nav2_plugins.xml)

install(TARGETS ntrailer_nav2
  ARCHIVE DESTINATION lib
  LIBRARY DESTINATION lib
  RUNTIME DESTINATION bin)
install(DIRECTORY include/ DESTINATION include)
install(DIRECTORY params DESTINATION share/${PROJECT_NAME})

if(BUILD_TESTING)
  find_package(ament_lint_auto REQUIRED)
  ament_lint_auto_find_test_dependencies()
endif()

ament_export_include_directories(include)
ament_export_libraries(ntrailer_nav2)
ament_export_dependencies(nav2_core pluginlib rclcpp rclcpp_lifecycle ntrailer)
ament_package()
