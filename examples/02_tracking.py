"""02_tracking: the paper's E4, backward tracking of an eight, reproduced and plotted.
Usage: 02_tracking.py [FIGURE] (default 02_tracking.png). Exits 1 if tracking is not precise."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import ntrailer as nt  # noqa: E402

run = nt.simulate("e4")
s = run.summary
print(f"E4: position error <= 1 cm from t = {s['convergence_time']:.2f} s; after "
      f"{s['settling_time']:.0f} s RMS {s['rms_position_error'] * 1e3:.3f} mm, "
      f"max {s['max_position_error'] * 1e3:.3f} mm")

fig, (path, err) = plt.subplots(1, 2, figsize=(11, 4.5))
path.plot(run["x_r"], run["y_r"], "k--", lw=1, label="reference")
path.plot(run["x_N"], run["y_N"], lw=1.5, label="last trailer")
path.plot(run["x_0"], run["y_0"], lw=0.8, label="tractor")
# The whole vehicle every 10 s: axle midpoints P_0..P_N joined through the hitches.
vehicle = run.scenario.vehicle()
n = vehicle.trailer_count
states = np.column_stack([run[f"beta_{i}"] for i in range(1, n + 1)] +
                         [run["theta_N"], run["x_N"], run["y_N"]])
for k in range(0, len(run), 1000):
    poses = nt.segment_poses(vehicle, states[k])
    chain = [poses[0].hitch] + [p for i in range(1, n + 1)
                                for p in (poses[i].hitch, [poses[i].posture.x, poses[i].posture.y])]
    chain = np.array(chain)
    path.plot(chain[:, 0], chain[:, 1], "o-", ms=2.5, lw=1, color="tab:red")
path.set(xlabel="x [m]", ylabel="y [m]", title="E4: backward tracking of an eight", aspect="equal")
path.legend(loc="upper right", fontsize=8)
err.semilogy(run["t"], np.hypot(run["e_x"], run["e_y"]), label="||e*|| [m]")
err.semilogy(run["t"], np.abs(run["e_theta"]), lw=0.8, label="|e_theta| [rad]")
err.set(xlabel="t [s]", title="tracking errors")
err.legend()
fig.tight_layout()
figure = sys.argv[1] if len(sys.argv) > 1 else "02_tracking.png"
fig.savefig(figure, dpi=120)
print(f"wrote {figure}")

RMS_BOUND = 1e-3  # [m]: the paper's E4 tracks to a fraction of a mm
sys.exit(0 if s["converged"] and s["rms_position_error"] < RMS_BOUND else 1)
