"""The calculator: Chen's stability chart (gamma H / c against the face angle, one curve per
friction angle) by the log-spiral upper bound, and the successive failures of the paper's
cliff. Run: python3 examples/01_stability_chart.py  (writes stability_chart.png)"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import demla

# The paper's cliff: phi = 34 deg, vertical; three failures under uniform weathering.
seq = demla.bound(phi_deg=34, beta_deg=90, failures=3, height_m=40, unit_weight_kN_m3=20)
for f in seq.failures:
    print(f"failure {f.index}: c/(gamma H) = {f.c_over_gammaH:.4f} (c = {f.cohesion_kPa:.1f} kPa), L/H = {f.L_over_H:.3f}")

# A chart over phi 0-40 deg and beta 45-90 deg (every core; about a second).
c = demla.chart(np.arange(0, 41, 10), np.arange(45, 91, 5))
fig, ax = plt.subplots(figsize=(6, 4.5))
for i, phi in enumerate(c.phi_deg):
    ax.plot(c.beta_deg, c.gammaH_over_c[i], marker="o", ms=3, label=f"phi = {phi:g} deg")
ax.set_xlabel("face angle beta (deg)")
ax.set_ylabel("stability number gamma H / c")
ax.set_yscale("log")
ax.legend()
ax.set_title("log-spiral upper bound (demla.chart)")
fig.tight_layout()
fig.savefig("stability_chart.png", dpi=120)
print("wrote stability_chart.png")
