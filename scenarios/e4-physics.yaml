# The paper's experiment E4 (Section 4.4): backward tracking of the eight
# x = 0.6 sin(0.2 t), y = 0.6 sin(0.1 t) with positive offsets L_h = 0.048, 0.048, 0.032 m (true
# values in the controller). The initial configuration is read from Fig. 13 (chosen here; the
# paper gives it only in the figure).
name: e4-physics
description: E4 (backward eight, N = 3) on the MuJoCo physics plant, masses, wheel contact and motor limits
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
# The physics plant (docs/physics.md): the paper's laboratory robot as rigid bodies in MuJoCo,
# every key at its default (about 1.2 kg tractor, 0.35 kg trailers, rubber on a floor).
plant:
  model: mujoco
