"""A staged DEM scene written in Python: 200 discs settle under gravity in a box, their
contacts are bonded, and the bonds weather to 1 % of their cohesion; the series is read back from the run file and
plotted. Run: python3 examples/02_staged_scene.py  (writes out/py-bed/, staged_scene.png)"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

import demla

scene = {
    "name": "py-bed",
    "material": {"density_kg_per_m3": 2650.0, "stiffness_kN_per_m": 5.0e4, "tan_phi_mu": 0.3},
    "bonds": {"model": "DF", "c_mu_N_per_m": 200.0},
    "gravity": {"acceleration_m_per_s2": [0.0, -9.81]},
    "damping": {"alpha": 0.1},
    "particles": {"generate": {"box_m": [0.0, 0.0, 0.1, 0.1], "r_min_mm": 1.5, "r_max_mm": 4.5, "count": 200, "seed": 7}},
    "time_step": {"safety": 0.5},
    "walls": [{"name": "bottom", "p0_m": [0.0, 0.0], "p1_m": [0.1, 0.0]},
              {"name": "left", "p0_m": [0.0, 0.2], "p1_m": [0.0, 0.0]},
              {"name": "right", "p0_m": [0.1, 0.0], "p1_m": [0.1, 0.2]}],
    "output": {"series_every_steps": 200, "snapshot_every_steps": 2000,
               "snapshot_fields": ["x_m", "y_m", "radius_m", "id", "contact_ij", "contact_bond"]},
    "stages": [
        {"name": "settle", "until": {"equilibrium": "unbalanced_force_ratio", "equilibrium_value": 1.0e-3,
                                     "max_steps": 100000, "check_every_steps": 100}},
        {"name": "bond", "bond": True, "until": {"steps": 1000}},
        {"name": "weather", "scale_cohesion": 0.01, "until": {"steps": 1000}},
    ],
}


def progress(event):
    if event["kind"] == "stage_end":
        print(f"  stage {event['name']}: {event['status']} ({event['reason']})")


r = demla.run_scene(scene, "out/py-bed", force=True, progress=progress)
print(f"{r.outcome} at step {r.step}; run file {r.run_file}")
with demla.RunFile(r.run_file) as f:
    s = f.series
    st = f.stages
    discs = f.particles(-1)
print(st[["name", "start_step", "end_step", "status"]].to_string(index=False))
print(f"{len(discs)} discs, bed top at {(discs.y_m + discs.radius_m).max():.4f} m")

fig, ax = plt.subplots(2, 1, figsize=(6, 5), sharex=True)
ax[0].semilogy(s.step, s.kinetic_energy_J)
ax[0].set_ylabel("kinetic energy (J/m)")
ax[1].plot(s.step, s.bonds_intact)
ax[1].set_ylabel("intact bonds")
ax[1].set_xlabel("step")
for a in ax:
    for e in st.end_step:
        a.axvline(e, color="grey", lw=0.5)
fig.tight_layout()
fig.savefig("staged_scene.png", dpi=120)
print("wrote staged_scene.png")
