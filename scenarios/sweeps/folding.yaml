# Finding (Remark 3, Eq. 36): the vehicle folds with mixed-sign hitching or with
# sigma != -sgn(L_hi), and does not with homogeneous hitching and sigma = -sgn(L_hi).
# E2A-like parking (perfect sensing) from 50 random initial configurations, for four hitchings
# x two motion strategies. A joint counts as folded past 2.6 rad (149 deg, the trailers nearly
# on top of each other): far beyond the joint angles of a successful manoeuvre (E2: ~1.55 rad).
name: folding
base: e2a
draws: 50
seed: 11
grid:
  - paths: [vehicle.trailers]
    values:
      - [{length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: 0.048}]
      - [{length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: -0.032}]
      - [{length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: 0.048}]
      - [{length: 0.229, hitch_offset: -0.032}, {length: 0.229, hitch_offset: 0.048}, {length: 0.229, hitch_offset: -0.032}]
  - paths: [controller.sigma]
    values: [-1, 1]
  - paths: [summary.folding_angle]
    values: [2.6]
random:
  - {path: initial.theta, uniform: [-0.6, 0.6]}
  - {path: initial.x, uniform: [0.1, 0.6]}
  - {path: initial.y, uniform: [-0.5, 0.6]}
  - {path: "initial.beta[*]", uniform: [-0.15, 0.15]}
