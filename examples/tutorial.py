# %% [markdown]
# # A calibrated collective run, measured
#
# Polar rods at Gamma = 2, driven as the shipped calibration gives it (every channel fitted to
# the 3D bouncing rod of the same aspect ratio), in the paper's container.  The run is written
# to an H5MD file, measured by the one measure of the paper's analyses, drawn (a snapshot and
# rho(r/R), as in Fig. 2) and exported to GSD.  Units: d (rod diameter), t0 = sqrt(d/g).
#
# Run it as a script (`python examples/tutorial.py`) or open it in Jupyter as a notebook.  Set
# `TUTORIAL_SMALL=1` for a small, fast system.

# %%
import os
import tempfile

import reduced2d

small = os.environ.get("TUTORIAL_SMALL") == "1"
folder = os.environ.get("TUTORIAL_OUT") or tempfile.mkdtemp(prefix="polarrods-tutorial-")
os.makedirs(folder, exist_ok=True)
n_rods, radius, t_end = (120, 12.0, 200.0) if small else (500, 34.2, 2000.0)

# %% [markdown]
# ## The run: 500 rods in R_S = 34.2 d at the calibrated drive of Gamma = 2

# %%
model, run, config = reduced2d.build({"model": {"n_rods": n_rods, "radius": radius, "aspect_ratio": 2.0},
                                      "run": {"t_end": t_end, "output_interval": 2.0, "seed": 1},
                                      "calibration": {"gamma": 2.0}})
print(f"F = {model.drive_mean:.3g} m g, V = {model.drive_variance:.3g} (m g)^2, friction {model.friction:.3g} m/t0")
path = os.path.join(folder, "run.h5")
summary = reduced2d.start(model, run, config, path, overwrite=True, progress=False)
print(f"{summary['frames']} frames to t = {summary['time']:g} t0 in {summary['elapsed_s']:.1f} s")

# %% [markdown]
# ## Every measure of the paper, with errors

# %%
m = reduced2d.measure_file(path)
for key in ("wall_fraction", "Q", "fluctuation_slope", "swirl_excess"):
    print(f"{key:>18}: {m[key]['value']:.3g} +- {m[key]['error'] or float('nan'):.2g}")

# %% [markdown]
# ## rho(r/R) and the last frame

# %%
data = reduced2d.read(path)
rho = m["curves"]["rho"]
reduced2d.radial_density_figure(rho["r_over_R"], rho["rho"], model.area_fraction,
                                "Gamma = 2").savefig(os.path.join(folder, "rho.png"))
reduced2d.snapshot_figure(data["position"][-1], data["angle"][-1], model.radius, model.aspect_ratio,
                          "Gamma = 2, last frame").savefig(os.path.join(folder, "snapshot.png"))

# %% [markdown]
# ## GSD for OVITO, freud, AMEP and HOOMD's tools

# %%
frames = reduced2d.write_gsd(path, os.path.join(folder, "run.gsd"), every=5, overwrite=True)
print(f"{frames} frames in {os.path.join(folder, 'run.gsd')}; figures in {folder}")
