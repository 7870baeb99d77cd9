"""04_parameter_study: how the directing gain eta (Eq. 32) trades parking time against joint
angles in the paper's E2A, with a plot.
Usage: 04_parameter_study.py [FIGURE] (default 04_parameter_study.png).
Exits 1 if a gain that parks in E2A (eta <= 0.8) fails to."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import ntrailer as nt  # noqa: E402

base = nt.load_scenario("e2a").to_dict()
etas = [0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]
summaries = []
print("  eta  parked at [s]  max |beta| [rad]")
for eta in etas:
    scenario = {**base, "controller": {**base["controller"], "eta": eta}}
    s = nt.simulate(scenario).summary
    summaries.append(s)
    parked = f"{s['convergence_time']:13.2f}" if s["converged"] else f"{'no':>13}"
    print(f"  {eta:.1f}  {parked}  {max(s['max_abs_beta']):16.3f}")

fig, (time_ax, beta_ax) = plt.subplots(1, 2, figsize=(10, 4))
parked = [(eta, s["convergence_time"]) for eta, s in zip(etas, summaries) if s["converged"]]
time_ax.plot(*zip(*parked), "o-")
for eta, s in zip(etas, summaries):
    if not s["converged"]:
        time_ax.axvline(eta, color="crimson", ls=":", label="not parked in 40 s")
time_ax.set(xlabel="eta [1/s]", ylabel="parked at [s]", title="E2A: parking time")
time_ax.legend(loc="upper left")
beta_ax.plot(etas, [max(s["max_abs_beta"]) for s in summaries], "o-", color="tab:orange")
beta_ax.axhline(summaries[0]["folding_angle"], color="gray", ls="--", label="folding angle")
beta_ax.set(xlabel="eta [1/s]", ylabel="max |beta_i| [rad]", title="E2A: largest joint angle")
beta_ax.legend(loc="upper left")
fig.tight_layout()
figure = sys.argv[1] if len(sys.argv) > 1 else "04_parameter_study.png"
fig.savefig(figure, dpi=120)
print(f"wrote {figure}")

PARKING_ETA = 0.8
sys.exit(1 if any(eta <= PARKING_ETA and not s["converged"] for eta, s in zip(etas, summaries)) else 0)
