"""The paper's figure 24 from a comparison: the cohesion at each failure against the crest
retreat it leaves, the DEM cliff (with its calibration band) against the limit analysis, on
the small cliff (lambda = 400, about a minute). Run: python3 examples/03_figure24.py
(writes out/py-compare/ and figure24.png)"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import demla

report = demla.compare.run("cliff-uniform-small", "out/py-compare", threads=2, figures=False,
                           progress=lambda line: print(" ", line))
# An existing report reads the same: demla.compare.load("out/py-compare")
# The DEM's events: failures (paired with an LA failure by mechanism), slips and remnants.
la, events = report.la.failures, report.dem.failures
dem = [f for f in events if f.kind == "failure"]
others = [f for f in events if f.kind != "failure"]
for p in report.pairs:
    if p.kind != "failure" or p.la_index is None:
        print(f"event {p.index}: a {p.kind}, not paired")
        continue
    e = p.errors
    print(f"failure {p.failure} (event {p.index}) against LA failure {p.la_index}: "
          f"c error {100 * e.c_over_gammaH_vs_la:+.1f} %, L/H error {100 * e.L_over_H_vs_la:+.1f} %")

fig, ax = plt.subplots(figsize=(6, 4.5))
ax.plot([f.L_over_H for f in la], [f.c_over_gammaH for f in la], "o-", label="limit analysis")
lo = [f.c_over_gammaH - f.c_over_gammaH_calibration_ci[0] for f in dem]
hi = [f.c_over_gammaH_calibration_ci[1] - f.c_over_gammaH for f in dem]
ax.errorbar([f.L_over_H for f in dem], [f.c_over_gammaH for f in dem], yerr=[lo, hi], fmt="s-", capsize=3,
            label=f"DEM, lambda = {report.scene['lambda']:g} (calibration 95 % band)")
if others:
    ax.plot([f.L_over_H for f in others], [f.c_over_gammaH for f in others], "x", color="gray",
            label="DEM slips and remnants (not paired)")
ax.set_xlabel("crest retreat L/H")
ax.set_ylabel("c / (gamma H) at failure")
ax.legend()
fig.tight_layout()
fig.savefig("figure24.png", dpi=120)
print("wrote figure24.png")
