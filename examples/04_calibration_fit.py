"""A calibration fit: biaxial tests of bonded specimens at two confining pressures for each
contact cohesion c_mu give the macro cohesion c and friction angle phi (Mohr-Coulomb through
the peaks: t = c cos(phi) + s sin(phi)); c grows linearly with c_mu, the law demla's
calibration fits. Small specimens (0.06 m), about half a minute.
Run: python3 examples/04_calibration_fit.py  (writes calibration_fit.png)"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

import demla

rows = []
for c_mu in [250.0, 500.0, 1000.0]:
    for p_kPa in [50.0, 150.0]:
        r = demla.biaxial(tan_phi_mu=0.3, c_mu_N_per_m=c_mu, p_kPa=p_kPa, side_m=0.06)
        rows.append({"c_mu_N_per_m": c_mu, "p_kPa": p_kPa, "s_kPa": r.failure.s_kPa, "t_kPa": r.failure.t_kPa})
tests = pd.DataFrame(rows)
print(tests.to_string(index=False))

fits = []
for c_mu, g in tests.groupby("c_mu_N_per_m"):
    sin_phi, intercept = np.polyfit(g.s_kPa, g.t_kPa, 1)
    phi = np.degrees(np.arcsin(sin_phi))
    fits.append({"c_mu_N_per_m": c_mu, "phi_deg": phi, "c_kPa": intercept / np.cos(np.radians(phi))})
fits = pd.DataFrame(fits)
slope, c0 = np.polyfit(fits.c_mu_N_per_m, fits.c_kPa, 1)
print(fits.to_string(index=False))
print(f"c = {c0:.2f} kPa + {slope * 1e3:.3f} kPa per kN/m of c_mu")

fig, ax = plt.subplots(figsize=(5.5, 4))
ax.plot(fits.c_mu_N_per_m, fits.c_kPa, "o", label="biaxial tests (Mohr-Coulomb fit)")
x = np.linspace(0, fits.c_mu_N_per_m.max(), 10)
ax.plot(x, c0 + slope * x, "-", label="linear law")
ax.set_xlabel("contact cohesion c_mu (N/m)")
ax.set_ylabel("macro cohesion c (kPa)")
ax.legend()
fig.tight_layout()
fig.savefig("calibration_fit.png", dpi=120)
print("wrote calibration_fit.png")
