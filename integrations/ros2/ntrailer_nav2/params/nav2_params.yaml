# Nav2 parameters for a tractor with two off-axle trailers (the paper's 2-trailer testbed,
# hitching L_h = 0.048 m, L = 0.229 m), backing into its goal. Only the parts that differ from
# Nav2's defaults: merge them into your nav2_params.yaml. The library's rules apply to every value
# (docs/ros2.md, "Parameters"); a bad one fails the controller server's configure with one line
# naming it, e.g. "FollowPath.hitch_offsets[1]: must be non-zero ... (got 0)".
controller_server:
  ros__parameters:
    controller_frequency: 20.0
    controller_plugins: ["FollowPath"]
    # The only goal checker loaded is the one used; with several, name it in the behaviour
    # tree's FollowPath node (goal_checker_id="last_trailer_goal").
    goal_checker_plugins: ["last_trailer_goal"]
    # Nav2's progress checker watches base_link, which moves while the trailers are brought
    # about at a cusp; allow for the set-point phases (settle_timeout below).
    progress_checker_plugins: ["progress_checker"]
    progress_checker:
      plugin: "nav2_controller::SimpleProgressChecker"
      required_movement_radius: 0.05
      movement_time_allowance: 40.0
    last_trailer_goal:
      plugin: "ntrailer_nav2::LastTrailerGoalChecker"
      controller: "FollowPath"      # whose vehicle and joints to use
      xy_goal_tolerance: 0.05       # [m] last trailer's axle midpoint to the goal
      yaw_goal_tolerance: 0.25      # [rad]
      sigma: -1.0                   # arriving backward
      goal_yaw: "heading"           # the goal's yaw is theta_N ("travel": the direction of travel)
    FollowPath:
      plugin: "ntrailer_nav2::VfoTrailerController"
      # Joints: beta_i = joint_sign * position of joint_names[i-1] on joint_states_topic.
      joint_states_topic: "joint_states"
      joint_names: ["hitch_1_joint", "hitch_2_joint"]
      joint_sign: -1.0              # URDF joint parent = segment ahead, child = trailer, axis +z
      joint_state_timeout: 0.5      # [s]
      transform_tolerance: 0.1      # [s] map -> odom lookup for each plan
      plan_spacing: 0.05            # [m] thin_plan of the planner's dense path
      # Vehicle (required).
      wheel_radius: 0.0293          # [m]
      wheel_base: 0.15              # [m]
      max_wheel_speed: 6.0          # [rad/s]
      trailer_lengths: [0.229, 0.229]   # L_i [m]
      hitch_offsets: [0.048, 0.048]     # L_hi [m], > 0 behind the axle
      # VFO gains (k_a, k_p required).
      k_a: 2.0
      k_p: 1.0
      eta: 0.8
      epsilon: 0.01
      delta: 0.02                   # Eq. 43 precision at the set-points
      sigma: -1.0                   # first segment backward
      settle_timeout: 30.0          # [s] longest stay at a cusp's set-point
      # Speed profile.
      max_speed: 0.08               # [m/s] of the last trailer
      min_speed: 0.01
      max_acceleration: 0.04        # [m/s^2]
      wheel_speed_fraction: 0.6
      max_joint_angle: 1.0          # [rad]
      cusp_angle: 1.5707963         # [rad]

# The plan must be the last trailer's: plan from the last trailer's frame, which
# robot_state_publisher gives from the URDF and the joint states.
planner_server:
  ros__parameters:
    GridBased:
      plugin: "nav2_smac_planner/SmacPlannerHybrid"
      motion_model_for_search: "REEDS_SHEPP"   # cusps where reversing pays
global_costmap:
  global_costmap:
    ros__parameters:
      robot_base_frame: "trailer_2_link"
