<library path="ntrailer_nav2">
  <class type="ntrailer_nav2::VfoTrailerController" base_class_type="nav2_core::Controller">
    <description>
      Cascaded VFO path follower of the ntrailer library for a tractor with N off-axle trailers:
      the plan is the last trailer's path, cusps are set-points, pulling segments guide the tractor.
    </description>
  </class>
  <class type="ntrailer_nav2::LastTrailerGoalChecker" base_class_type="nav2_core::GoalChecker">
    <description>
      Goal reached when the last trailer (not base_link) is within xy_goal_tolerance and
      yaw_goal_tolerance of the goal, its posture computed from base_link and the joint angles.
    </description>
  </class>
</library>
