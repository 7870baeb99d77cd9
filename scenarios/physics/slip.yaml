# Wheel slip: backward tracking of a tight circle (R = 0.4 m at 0.32 m/s) on a slippery floor
# (mu = 0.1, polished stone with dust). The start asks for fast turns from rest (wheel speeds up
# to 20 rad/s): the driven wheels spin (slip_R, slip_L up to ~0.9 m/s) and the segments skid
# sideways (skid_i up to ~0.2 m/s), so the vehicle reaches the circle after about 20 s instead of
# the 6.5 s of the kinematic plant; once on it, the turn's v^2 / R = 0.26 m/s^2 is within what
# friction gives (mu g = 0.98 m/s^2) and it tracks.
name: slip
description: backward circle on a slippery floor (mu = 0.1), physics plant, wheels spinning and skidding
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 20.0}
  trailers:
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.048}
    - {length: 0.229, hitch_offset: 0.032}
controller:
  task: tracking
  k_a: 2.0
  k_p: 1.0
  sigma: -1
  epsilon: 0.02
reference:
  trajectory: {type: circle, cx: 0.0, cy: 0.0, radius: 0.4, omega: 0.8}
initial: {beta: [0.0, 0.0, 0.0], theta: -1.5707963267948966, x: 0.4, y: 0.0}
simulation: {duration: 40.0, control_period: 0.01, substeps: 10}
plant:
  model: mujoco
  friction: 0.1
