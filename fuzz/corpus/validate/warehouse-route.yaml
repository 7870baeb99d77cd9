# A long warehouse route: out of a loading bay, along three aisles with four 90-degree corners
# (radius about 0.6 m) to a drop-off point, about 15 m in all, forward. The hitches sit in front of
# the axles (L_h = -0.05 m), so forward motion satisfies Eq. 36 and the cascade guides the last
# trailer all the way. The speed profile slows down in the corners (wheel limit through the
# chain) and accelerates on the straights.
name: warehouse-route
description: 15 m forward route through three aisles with four corners (L_h = -0.05 m)
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 10.0}
  trailers:
    - {length: 0.229, hitch_offset: -0.05}
    - {length: 0.229, hitch_offset: -0.05}
    - {length: 0.229, hitch_offset: -0.05}
controller:
  task: path
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  sigma: 1
  epsilon: 0.01
  w: 0.0316227766016838
  delta: 0.02
reference:
  path:
    waypoints:
      - [0.0, 0.0, 0.0]      # leaving the loading bay, heading east
      - [1.5, 0.0]
      - [3.0, 0.0]
      - [3.42, 0.18]         # corner 1: left, to the north
      - [3.6, 0.6]
      - [3.6, 2.0]
      - [3.42, 2.42]         # corner 2: left, to the west
      - [3.0, 2.6]
      - [1.5, 2.6]
      - [0.6, 2.6]
      - [0.18, 2.78]         # corner 3: right, to the north
      - [0.0, 3.2]
      - [0.0, 4.4]
      - [0.18, 4.82]         # corner 4: right, to the east
      - [0.6, 5.0]
      - [2.0, 5.0]
      - [3.5, 5.0, 0.0]      # drop-off, heading east
    limits: {max_speed: 0.15, min_speed: 0.01, max_acceleration: 0.03, max_lateral_acceleration: 0.05}
initial: {beta: [0.0, 0.0, 0.0], theta: 0.15, x: -0.1, y: -0.08}   # off the path: the follower catches up
simulation: {duration: 180.0, control_period: 0.01, substeps: 10}
