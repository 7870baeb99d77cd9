# The paper's experiment E3 (Section 4.4): forward tracking of the ellipse
# x = 0.6 cos(0.1 t), y = 0.4 sin(0.1 t) with small negative offsets, L_h = -0.008 m, and the
# overestimated -0.032 m in the controller. The initial configuration is read from Fig. 12
# (chosen here; the paper gives it only in the figure).
name: e3
description: forward ellipse tracking, L_h = -0.008 m (controller -0.032 m)
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
  trailers:
    - {length: 0.229, hitch_offset: -0.008}
    - {length: 0.229, hitch_offset: -0.008}
    - {length: 0.229, hitch_offset: -0.008}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: 1
  epsilon: 0.02
  hitch_offsets: [-0.032, -0.032, -0.032]   # overestimated in the controller, as in the paper
reference:
  trajectory: {type: ellipse, ax: 0.6, ay: 0.4, omega: 0.1}
initial: {beta: [0.0, 0.0, 0.0], theta: 1.2, x: 0.3, y: -0.2}
simulation: {duration: 70.0, control_period: 0.01, substeps: 10}
