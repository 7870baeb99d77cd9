# Comparison study, N = 5: bay-parking's waypoint path (forward along the aisle, one cusp,
# backward into a perpendicular bay) with the paper's sensing.
# N = 5: the waypoints scaled by 2 about the origin and max_speed 0.1 m/s (the 1.6 m chain does
# not fit bay-parking's 1.8 m aisle run) and 0.1 m drawbars, as for the other N = 5 scenarios.
# The N = 1 and N = 3 vehicles have 0.048 m drawbars: this deviation favours the cascade, chosen
# so that it does not fold; measured with 0.048 m it folds on n5-parking and n5-eight (and not on
# n5-bay-path). docs/comparators.md, "The study's vehicles across N", gives the figures.
name: n5-bay-path
description: N = 5, waypoint path with one cusp into a bay, L_h = +0.1 m; paper's sensing
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
controller:
  pure_pursuit: {lookahead_time: 1.0, min_lookahead: 0.05, k_along: 1.0}
  lqr: {q_position: 40.0, q_orientation: 1.0, q_joint: 1.0, r_omega: 1.0, r_v: 1.0}
  nmpc: {horizon: 40, q_position: 60.0, q_joint: 0.0, r_omega: 0.03, r_v: 0.03}
  task: path
  k_a: 1.0
  k_p: 2.0
  eta: 0.8
  sigma: 1          # the first segment runs forward; the cusp flips it
  epsilon: 0.01
  w: 0.0316227766016838
  delta: 0.02
reference:
  path:
    waypoints:
      - [-1.6, 0.0, 0.0]     # x, y, theta_N: in the aisle, heading east
      - [0.0, 0.0]
      - [1.0, 0.2]
      - [1.8, 0.7, 0.6]     # the cusp: stop heading north-east, then reverse
      - [0.9, -0.1]
      - [0.6, -1.0]
      - [0.6, -1.8, 1.5707963267948966]  # in the bay, heading north (entered backward)
    limits: {max_speed: 0.1, min_speed: 0.01, max_acceleration: 0.02}
    settle_timeout: 20
initial: {beta: [0.0, 0.0, 0.0, 0.0, 0.0], theta: -0.1, x: -1.65, y: 0.04}   # a little off the path
simulation: {duration: 100.0, control_period: 0.01, substeps: 10}
seed: 1
sensors:
  vision: {period: 0.04, latency: 0.008, position_resolution: 0.0004,
           orientation_resolution: 0.0052359877559829887, position_noise: 0.0003,
           orientation_noise: 0.002}
  joint_encoders: {bits: 14}
estimation: {odometry: pbe, vision_weight: 0.02}
actuators: {time_constant: 0.02}
# The comparison table uses none of the feedback-error figures; without their twin the NMPC costs half.
summary: {feedback_error: false}
