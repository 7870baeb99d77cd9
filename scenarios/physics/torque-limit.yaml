# The paper's experiment E2A (Section 4.3): backward perpendicular parking, L_h = +0.048 m, reference (0, -0.7, 0).
# Vehicle and controller parameters are the paper's. The paper gives the initial configuration
# only in its figures (Fig. 10); this one is a plausible reading of it, chosen here.
name: torque-limit
description: E2A on the physics plant with drives of 0.005 N m, saturated in every acceleration
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
controller:
  task: set_point
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: -1
  epsilon: 0.01
  w: 0.0316227766016838    # sqrt(0.001)
  delta: 0.02
reference:
  set_point: {theta: 0.0, x: -0.7, y: 0.0}
initial: {beta: [0.0, 0.0, 0.0], theta: 0.5, x: 0.3, y: 0.4}
simulation: {duration: 40.0, control_period: 0.01, substeps: 10}
# Motors of 0.005 N m at the wheel (the default is 0.2 N m): the drives saturate (tau_R, tau_L
# at the limit) whenever the command asks for more than about 0.14 m/s^2 of the 2.4 kg vehicle
# (2 x 0.005 N m / 0.0293 m = 0.34 N), so the wheels lag the command and the parking takes
# longer than on the kinematic plant.
plant:
  model: mujoco
  motor_torque: 0.005
