"""01_parking: backward parking of a tractor with three off-axle trailers (the set-point task,
as the paper's E2A), from a scenario written as a dict. Exits 1 if the vehicle does not park."""
import sys

import ntrailer as nt

scenario = {
    "name": "01_parking",
    "vehicle": {
        "tractor": {"wheel_radius": 0.0293, "wheel_base": 0.15, "max_wheel_speed": 6.0},
        "trailers": [{"length": 0.229, "hitch_offset": 0.048}] * 3,
    },
    "controller": {"task": "set_point", "k_a": 2.0, "k_p": 1.0, "eta": 0.6, "sigma": -1,
                   "epsilon": 0.01, "w": 0.0316227766016838, "delta": 0.02},
    # the bay: last trailer at (-0.7, 0), facing +x
    "reference": {"set_point": {"theta": 0.0, "x": -0.7, "y": 0.0}},
    "initial": {"beta": [0.0, 0.0, 0.0], "theta": 0.5, "x": 0.3, "y": 0.4},
    "simulation": {"duration": 40.0},
}

run = nt.simulate(scenario)
s = run.summary
if not s["converged"]:
    sys.exit(f"did not park: final ||We|| = {s['final_error_norm']:.4f}")
print(f"parked at t = {s['convergence_time']:.2f} s, ||We|| = {s['final_error_norm']:.4f} <= delta, "
      f"max |beta| = {max(s['max_abs_beta']):.3f} rad, {s['tractor_reversals']} tractor reversals")
