# Planned through a yard of boxes (maps/yard.yaml) from its lower left to its upper right,
# backed up to its north wall. No waypoints: reference.plan plans a collision-free,
# joint-limit-feasible path for the bodies' footprints at load time; the path follower and the
# joint guard drive it.
name: yard-planned
description: planned across a yard of boxes (nS3T, L_h = +0.048 m, |beta| <= 0.8)
vehicle:
  tractor: {wheel_radius: 0.0293, wheel_base: 0.15, max_wheel_speed: 6.0,
            footprint: {front: 0.10, rear: 0.06, width: 0.20}}
  trailers:
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.8,
       footprint: {front: 0.05, rear: 0.10, width: 0.18}}
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.8,
       footprint: {front: 0.05, rear: 0.10, width: 0.18}}
    - {length: 0.229, hitch_offset: 0.048, joint_limit: 0.8,
       footprint: {front: 0.05, rear: 0.10, width: 0.18}}
controller:
  task: path        # sigma is the plan's: each segment gets its own direction
  k_a: 2.0
  k_p: 1.0
  eta: 0.8
  epsilon: 0.01
  w: 0.0316227766016838
  delta: 0.02
  joint_guard: {recovery: false}
reference:
  plan:
    map: yard.yaml
    goal: {x: 4.6, y: 4.2, theta: -1.5707963267948966}   # backed up to the north wall
    clearance: 0.03
    limits: {max_speed: 0.08, min_speed: 0.01, max_acceleration: 0.03}
    time_limit: 5.0
initial: {beta: [0.0, 0.0, 0.0], theta: 0.0, x: 0.8, y: 0.8}
simulation: {duration: 150.0, control_period: 0.01, substeps: 10}
