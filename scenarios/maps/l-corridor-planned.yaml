# Planned docking: forward along the foot of an L of corridors (maps/l-corridor.yaml), past
# its corner, then backward around it and up the upright into the dock at its top, last
# trailer first. No waypoints: reference.plan plans a collision-free, joint-limit-feasible path
# for the bodies' footprints at load time; the path follower and the joint guard drive it.
name: l-corridor-planned
description: planned along an L corridor and backward into a dock (nS3T, L_h = +0.048 m, |beta| <= 0.8)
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
    map: l-corridor.yaml
    goal: {x: 4.275, y: 3.72, theta: -1.5707963267948966}
    clearance: 0.03
    limits: {max_speed: 0.08, min_speed: 0.01, max_acceleration: 0.03}
    time_limit: 20.0   # this corner takes about 10 s of CPU for N = 3 (docs/planning.md)
initial: {beta: [0.0, 0.0, 0.0], theta: 0.0, x: 0.6, y: 0.63}
simulation: {duration: 150.0, control_period: 0.01, substeps: 10}
