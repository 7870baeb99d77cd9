# Comparison study, N = 5: E4's eight (Lissajous 0.6 x 0.6 m, 0.2 / 0.1 rad/s) followed backward
# from E4's start, with the paper's sensing (e4-paper's testbed blocks); one lap is 63 s.
# N = 5 uses 0.1 m drawbars (0.067 m on the last hitch of the eight, E4's 2:3 ratio): with the
# testbed's 0.048 m the cascade folds the five-trailer chain in parking and on the eight.
# The N = 1 and N = 3 vehicles have 0.048 m drawbars: this deviation favours the cascade, chosen
# so that it does not fold; measured with 0.048 m it folds on n5-parking and n5-eight (and not on
# n5-bay-path). docs/comparators.md, "The study's vehicles across N", gives the figures.
name: n5-eight
description: N = 5, backward eight-shaped tracking, last L_h = 0.067 m; paper's sensing
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.1}
    - {length: 0.229, hitch_offset: 0.067}
controller:
  pure_pursuit: {lookahead_time: 1.0, min_lookahead: 0.05, k_along: 1.0}
  lqr: {q_position: 40.0, q_orientation: 1.0, q_joint: 1.0, r_omega: 1.0, r_v: 1.0}
  nmpc: {horizon: 40, q_position: 60.0, q_joint: 0.0, r_omega: 0.03, r_v: 0.03}
  task: tracking
  k_a: 1.0
  k_p: 2.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: {type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.1}
initial: {beta: [0.0, 0.0, 0.0, 0.0, 0.0], theta: 3.3, x: -0.2, y: 0.0}
simulation: {duration: 65.0, control_period: 0.01, substeps: 10}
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
