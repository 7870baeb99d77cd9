# The waypoint path with a cusp on the testbed (camera noise and latency, the Eq. 42 estimator,
# 14-bit encoders, 20 ms drive lag) inside the joint guard, over noise seeds: each draw index gets
# its own seed, so every run sees other camera noise. `ntrailer sweep` and `ntrailer.sweep` write
# the same bytes (tests/bindings/test_sweep.py). Every run keeps |beta_i| below 0.45 rad; with
# seeds other than the base's, the final set-point stalls 2-7 cm from the goal (the guard, whose
# pull-up is off on paths, holds the chain near its limits there): a finding, not a failure.
name: bay-parking-testbed-seeds
base: ../testbed/bay-parking-testbed.yaml
draws: 8
seed: 7
