# Joint limits at full speed (docs/joint-guard.md, "The filter"), N = 2: E2A-like backward
# parking (perfect sensing) from 20 seeded starts, without limits and with |beta_i| <= 0.35 and
# <= 0.6 rad, the guard's two laws (scale: k_g u_0; filter: the barrier filter). The unlimited
# rows are the reference each limited run's convergence time is compared with (paired: every
# grid point sees the same starts). L_h = 0.048 m.
name: joint-filter-n2
base: e2a
draws: 20
seed: 30
grid:
  - paths: [initial.beta]
    values: [[0.0, 0.0]]
  - paths: [vehicle.trailers]
    values:
      - [{length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: 0.048}]
      - [{length: 0.229, hitch_offset: 0.048, joint_limit: 0.35}, {length: 0.229, hitch_offset: 0.048, joint_limit: 0.35}]
      - [{length: 0.229, hitch_offset: 0.048, joint_limit: 0.6}, {length: 0.229, hitch_offset: 0.048, joint_limit: 0.6}]
  - paths: [controller.joint_guard.mode]
    values: [scale, filter]
  - paths: [simulation.duration]
    values: [60.0]
random:
  - {path: initial.theta, uniform: [-0.6, 1.2]}
  - {path: initial.x, uniform: [0.0, 0.6]}
  - {path: initial.y, uniform: [0.1, 0.7]}
