# The paper's experiment E4 (Section 4.4): backward tracking of the eight
# x = 0.6 sin(0.2 t), y = 0.6 sin(0.1 t) with positive offsets L_h = 0.048, 0.048, 0.032 m (true
# values in the controller). The initial configuration is read from Fig. 13 (chosen here; the
# paper gives it only in the figure).
name: heavy-last-trailer
description: E4 on the physics plant with a last trailer of 6 kg (the others 0.35 kg) on a smooth floor
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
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
  trajectory: {type: lissajous, ax: 0.6, ay: 0.6, wx: 0.2, wy: 0.1}
initial: {beta: [0.0, 0.0, 0.0], theta: 3.3, x: -0.2, y: 0.0}
simulation: {duration: 70.0, control_period: 0.01, substeps: 10}
# The last trailer carries a 6 kg load (its yaw inertia scales with it) on a smooth floor
# (mu = 0.3): pushed backward, its inertia resists each change of heading, the driven wheels slip
# more at the start and the chain converges onto the eight later than a light one on the same
# floor (docs/physics.md gives the figures).
plant:
  model: mujoco
  trailer_masses: [0.35, 0.35, 6.0]
  friction: 0.3
