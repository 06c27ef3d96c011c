"""The 3D crowd against the calibrated 2D model (``rods-calibrate collective-compare``).

For every seed of a ``rods-bounce collective`` run the 2D model runs with the same N, R, A_r and
duration, at the drive the calibration gives at the same Gamma, from the same initial centres
and headings, with its frames at the 3D camera's interval (to a whole 2D step: 0.908 t0 for
0.908 t0 at 50 frames/s, off by 1e-4).  Both are measured by the one
measure of the 2D runs (:func:`reduced2d.analysis.measure`) on the same window (the second
half of the run unless ``from_fraction`` says otherwise), and each quantity is listed for both
with its error over seeds (the block error for one seed) and the z-score of the difference.
"""
from __future__ import annotations

import math
import os
import tempfile

import numpy as np

from rods_common.h5md import Trajectory

#: the compared scalars of the measure
COMPARED = ("wall_fraction", "centre_population", "Q", "Q_bulk", "mean_speed", "gather_time", "escape_rate",
            "flatness", "fluctuation_slope")
#: the wall fraction against time is compared in this many bins of the whole run
TIME_BINS = 12


def _start_and_config(path: str):
    with Trajectory(path) as traj:
        config = traj.config
        pos, angle, times = traj.values("position")[0], traj.values("angle")[0], traj.times
    if config.get("source") != "bouncing3d collective":
        raise ValueError(f"{path} is not a 3D crowd file (write one with rods-bounce collective)")
    return config, (np.asarray(pos), np.asarray(angle)), np.asarray(times)


def run_2d(path_3d: str, out: str, calibration=None, noise: str = "all", overrides=None) -> str:
    """The 2D twin of one 3D crowd file, written to ``out``; returns ``out``."""
    from reduced2d import config as run_config, runner
    from reduced2d.params import RunParams
    config, placement, times = _start_and_config(path_3d)
    model = config["model"]
    table = {"model": {"n_rods": model["n_rods"], "radius": model["radius"], "aspect_ratio": model["aspect_ratio"],
                       **(overrides or {})},
             "run": {"seed": int(config["run"]["seed"])},
             "calibration": {"gamma": config["crowd3d"]["gamma"], "file": calibration, "noise": noise}}
    dt = RunParams.dt
    interval = dt * max(1, round(float(times[1] - times[0]) / dt))      # the camera's, to a whole step
    table["run"].update(t_end=interval * (len(times) - 1), output_interval=interval, checkpoint_interval=interval * (len(times) - 1))
    m, r, conf = run_config.build(table)
    runner.start(m, r, conf, out, overwrite=True, progress=False, placement=placement)
    return out


def _measure(path: str, from_fraction: float) -> dict:
    from reduced2d.analysis import measure_file
    with Trajectory(path) as traj:
        times = traj.times
    return measure_file(path, from_time=float(times[0] + from_fraction * (times[-1] - times[0])))


def _combine(entries):
    """(value, error) over seeds: mean and standard error (one seed: its own error)."""
    values = [e["value"] for e in entries]
    if any(v is None for v in values):
        return None, None
    if len(values) == 1:
        return values[0], entries[0]["error"]
    return float(np.mean(values)), float(np.std(values, ddof=1) / math.sqrt(len(values)))


def _wall_series(paths, bins=TIME_BINS):
    """(bin centres [s] (B,), mean wall fraction per bin (B,), its error over seeds) of the runs."""
    from reduced2d.analysis import WallFraction
    curves, centres = [], None
    for path in paths:
        with Trajectory(path) as traj:
            pos, th, t = traj.values("position")[:], traj.values("angle")[:], traj.times
            model = traj.model
        per = WallFraction().compute(pos, th, model["radius"], model["aspect_ratio"]).per_frame
        edges = np.linspace(t[0], t[-1] + 1e-9, bins + 1)
        idx = np.digitize(t, edges) - 1
        curves.append([float(per[idx == k].mean()) for k in range(bins)])
        centres = 0.5 * (edges[1:] + edges[:-1])
    c = np.array(curves)
    err = c.std(axis=0, ddof=1) / math.sqrt(len(c)) if len(c) > 1 else np.full(bins, np.nan)
    return centres, c.mean(axis=0), err


def _pair(a, sa, b, sb):
    z = None
    if None not in (a, sa, b, sb) and math.isfinite(sa) and math.isfinite(sb) and math.hypot(sa, sb) > 0:
        z = (b - a) / math.hypot(sa, sb)
    return {"3d": a, "3d_err": sa, "2d": b, "2d_err": sb, "z": z}


def compare(paths_3d, calibration=None, noise: str = "all", overrides=None, from_fraction: float = 0.5,
            keep: str | None = None) -> dict:
    """The comparison of the 3D crowd files ``paths_3d`` (one per seed) with their 2D twins
    (kept in the folder ``keep`` if given), JSON-able (None for what is not a number): every
    compared scalar, the wall fraction in
    TIME_BINS bins of time, rho(r/R) of both, and the 3D rods standing or climbing."""
    from bouncing3d.experiments.crowd import summary
    from reduced2d.analysis.measure import jsonable
    if not 0.0 <= from_fraction < 1.0:
        raise ValueError(f"from_fraction must be in [0, 1), got {from_fraction}")
    with tempfile.TemporaryDirectory() as tmp:
        folder = keep or tmp
        paths_2d = [run_2d(p, os.path.join(folder, f"twin_{k}.h5"), calibration, noise, overrides)
                    for k, p in enumerate(paths_3d)]
        m3 = [_measure(p, from_fraction) for p in paths_3d]
        m2 = [_measure(p, from_fraction) for p in paths_2d]
        t3, w3, e3 = _wall_series(paths_3d)
        _, w2, e2 = _wall_series(paths_2d)
        with Trajectory(paths_3d[0]) as traj:
            stored = traj.config
    t0_s = stored["crowd3d"]["settings"]["time_step_s"] / stored["run"]["dt"]
    model = m3[0]["model"]
    out = {"n_rods": model["n_rods"], "radius_d": model["radius"], "aspect_ratio": model["aspect_ratio"],
           "seeds": len(paths_3d), "window": {"3d": m3[0]["window"], "2d": m2[0]["window"]},
           "t0_s": t0_s, "units": "d and t0 (gather_time, escape_rate, mean_speed)", "overrides": overrides or {},
           "noise": noise}
    for key in COMPARED:
        out[key] = _pair(*_combine([m[key] for m in m3]), *_combine([m[key] for m in m2]))
    out["wall_fraction_against_time"] = {"time_s": (t3 * t0_s).tolist(), "3d": w3.tolist(), "3d_err": e3.tolist(),
                                         "2d": w2.tolist(), "2d_err": e2.tolist()}
    out["rho"] = {"r_over_R": m3[0]["curves"]["rho"]["r_over_R"],
                  "3d": np.mean([m["curves"]["rho"]["rho"] for m in m3], axis=0).tolist(),
                  "2d": np.mean([m["curves"]["rho"]["rho"] for m in m2], axis=0).tolist()}
    tilted = [summary(p) for p in paths_3d]
    out["3d_rods"] = {k: float(np.mean([t[k] for t in tilted if t[k] is not None]))
                      for k in ("standing_fraction", "standing_fraction_wall_band", "climbed_fraction",
                                "climbed_fraction_wall_band") if any(t[k] is not None for t in tilted)}
    return jsonable(out)


def figures(path_3d: str, path_2d: str, outdir: str, time_s: float | None = None) -> dict:
    """Two PNGs in ``outdir``: the top views of the 3D crowd and its 2D twin side by side at
    ``time_s`` (default the last frame; heavy ends dark, 3D rods standing or resting on others
    ringed in red) and rho(r/R) of both over the second half; returns {name: path}."""
    import h5py
    from matplotlib.figure import Figure
    from bouncing3d.experiments.crowd import CLIMBED_D, STANDING_RAD
    from reduced2d.analysis import RadialDensity
    from reduced2d.figures import draw_rods
    frames = {}
    for name, path in (("3D", path_3d), ("2D", path_2d)):
        with Trajectory(path) as traj:
            t = np.asarray(traj.times)
            k = len(t) - 1 if time_s is None else int(np.argmin(np.abs(t - time_s / _t0_s(path_3d))))
            frames[name] = (traj.values("position")[k], traj.values("angle")[k], traj.model, t[k],
                            traj.values("position")[len(t) // 2:], traj.values("angle")[len(t) // 2:])
    k3 = int(np.argmin(np.abs(_times(path_3d) - frames["3D"][3])))
    with h5py.File(path_3d, "r") as f:
        tilt, lift = f["crowd3d/tilt_rad"][k3], f["crowd3d/lift_m"][k3]
    raised = (tilt > STANDING_RAD) | (lift > CLIMBED_D * _rod_diameter(path_3d))
    fig = Figure(figsize=(10, 5), layout="constrained")
    for ax, name in zip(fig.subplots(1, 2), ("3D", "2D")):
        pos, th, model, t, _, _ = frames[name]
        draw_rods(ax, pos, th, model["radius"], model["aspect_ratio"])
        if name == "3D" and raised.any():
            ax.scatter(pos[raised, 0], pos[raised, 1], s=40, facecolors="none", edgecolors="red", zorder=5)
        ax.set_title(f"{name}: N = {model['n_rods']}, t = {t * _t0_s(path_3d):.1f} s")
    os.makedirs(outdir, exist_ok=True)
    out = {"snapshots": os.path.join(outdir, "crowd_snapshots.png"), "rho": os.path.join(outdir, "crowd_rho.png")}
    fig.savefig(out["snapshots"], dpi=150)
    fig = Figure(figsize=(5, 3.5), layout="constrained")
    ax = fig.add_subplot()
    for name in ("3D", "2D"):
        _, _, model, _, pos, th = frames[name]
        rho = RadialDensity().compute(pos, th, model["radius"], model["aspect_ratio"])
        ax.plot(rho.centres, rho.rho, "o-" if name == "3D" else "s--", label=name, ms=3)
    ax.set_xlabel("r/R")
    ax.set_ylabel(r"area fraction $\rho$")
    ax.legend()
    fig.savefig(out["rho"], dpi=150)
    return out


def _t0_s(path_3d: str) -> float:
    with Trajectory(path_3d) as traj:
        conf = traj.config
    return conf["crowd3d"]["settings"]["time_step_s"] / conf["run"]["dt"]


def _times(path: str):
    with Trajectory(path) as traj:
        return np.asarray(traj.times)


def _rod_diameter(path_3d: str) -> float:
    with Trajectory(path_3d) as traj:
        return float(traj.config["crowd3d"]["rod"]["diameter_m"])
