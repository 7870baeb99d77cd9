# Comparison study, N = 5: n5-parking with every joint limited to |beta_i| <= 0.3 rad; VFO runs inside
# the joint guard with its pull-up recovery (as e2a-joint-limits), NMPC with the limits as
# constraints. The limit binds: the unguarded parking reaches more (docs/comparison.md).
# N = 5 uses 0.1 m drawbars (0.067 m on the last hitch of the eight, E4's 2:3 ratio): with the
# testbed's 0.048 m the cascade folds the five-trailer chain in parking and on the eight.
# The N = 1 and N = 3 vehicles have 0.048 m drawbars: this deviation favours the cascade, chosen
# so that it does not fold; measured with 0.048 m it folds on n5-parking and n5-eight (and not on
# n5-bay-path). docs/comparators.md, "The study's vehicles across N", gives the figures.
name: n5-parking-joint-limits
description: N = 5, backward parking with |beta_i| <= 0.3 rad; paper's sensing
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.1, joint_limit: 0.3}
    - {length: 0.229, hitch_offset: 0.1, joint_limit: 0.3}
    - {length: 0.229, hitch_offset: 0.1, joint_limit: 0.3}
    - {length: 0.229, hitch_offset: 0.1, joint_limit: 0.3}
    - {length: 0.229, hitch_offset: 0.1, joint_limit: 0.3}
controller:
  pure_pursuit: {lookahead_time: 1.0, min_lookahead: 0.05, k_along: 1.0}
  lqr: {q_position: 40.0, q_orientation: 1.0, q_joint: 1.0, r_omega: 1.0, r_v: 1.0}
  nmpc: {horizon: 40, q_position: 60.0, q_joint: 0.0, r_omega: 0.03, r_v: 0.03}
  task: set_point
  k_a: 1.0
  k_p: 2.0
  eta: 0.8
  sigma: -1
  epsilon: 0.01
  w: 0.0316227766016838    # sqrt(0.001)
  delta: 0.02
  joint_guard: {guard: true, recovery: true, reserve: 0.04}
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}
initial: {beta: [0.0, 0.0, 0.0, 0.0, 0.0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 120.0, control_period: 0.01, substeps: 10}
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
