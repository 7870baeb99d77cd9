# E2A with drawbar stops: every joint limited to |beta_i| <= 0.6 rad. The paper's controller alone
# drives beta_1 to 1.54 rad here; the joint guard stops it at the limit, the pull-up drives onto
# the goal's approach axis until a rollout of the resumed parking finds no block, and the parking
# then completes within precision without ever passing a limit (README, Joint limits).
name: e2a-joint-limits
description: E2A with |beta_i| <= 0.6 rad, joint guard and pull-up recovery
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.6}
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.6}
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.6}
controller:
  task: set_point
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: -1
  epsilon: 0.01
  w: 0.0316227766016838    # sqrt(0.001)
  delta: 0.02
  joint_guard: {guard: true, recovery: true}
reference:
  set_point: {theta: 0.0, x: -0.7, y: -1e300}
initial: {beta: [0.0, 0.0, 0.0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 80.0, control_period: 0.01, substeps: 10}
