"""Closure: free 2D rods with a calibration row's parameters against the 3D rod it was fitted to.

For each channel (displacement parallel and perpendicular to the axis, heading change) at
each stored tau, the Wasserstein-1 distance between the 2D rods' distribution and the 3D
rod's (from the quantiles the calibration stores, ``quantiles_3d``), relative to the 3D
spread: W1 = int_0^1 |Q_2D(p) - Q_3D(p)| dp by the midpoint rule on the stored
probabilities; spread = (Q_3D(0.8375) - Q_3D(0.1625)) / (2 x 0.984), the standard
deviation for a Gaussian, robust to tumbles.
"""
from __future__ import annotations

import numpy as np
from scipy.special import ndtri

from reduced2d.params import RunParams
from reduced2d.experiments.single import free_rod_tracks

from . import fit, targets
from .table import QUANTILES

MAX_RELATIVE_W1 = 0.25          # the stated closure bound, every channel and tau
SPREAD_P = (6, 33)              # indices into QUANTILES of p = 0.1625 and 0.8375
SAMPLE_STEPS = 10               # 2D steps between samples (0.02 t0 at dt = 2e-3: 0.1 % of 0.05 s)


#: the row entries the closure depends on (the drive and noise channels, and the 3D quantiles)
CLOSURE_KEYS = ("aspect_ratio", "gamma", "drive_mean", "drive_variance", "friction", "noise_time", "perpendicular_variance",
                "friction_perpendicular", "torque_variance", "friction_rotational", "heading_jump_rate",
                "quantiles_3d")


def fingerprint(rows) -> str:
    """sha256 of the closure-relevant entries (CLOSURE_KEYS) of calibration rows: a stored
    closure belongs to a table whose rows have this fingerprint."""
    import hashlib
    import json
    chosen = sorted(({k: r.get(k) for k in CLOSURE_KEYS} for r in rows),
                    key=lambda r: (r["aspect_ratio"], r["gamma"]))
    return hashlib.sha256(json.dumps(chosen, sort_keys=True).encode()).hexdigest()


def spread(q) -> float:
    """Robust standard deviation of a distribution from its QUANTILES (see module doc)."""
    lo, hi = SPREAD_P
    return float((q[hi] - q[lo]) / (ndtri(QUANTILES[hi]) - ndtri(QUANTILES[lo])))


def closure(row: dict, n_rods: int = 200, duration: float = 1000.0, discard: float = 20.0,
            dt: float = 2e-3, seed: int = 0) -> list[dict]:
    """Free 2D rods (reduced2d.experiments.single.free_rod_tracks, ``n_rods`` for ``duration`` t0 after
    ``discard`` t0 of transient, time step ``dt``, sampled every SAMPLE_STEPS steps; each
    tau is taken as the nearest whole number of samples) with every calibrated channel of ``row``
    against its ``quantiles_3d``.  Returns one dict per (tau, channel): tau [t0], channel,
    w1 (d or rad), spread_3d, relative (w1 / spread_3d)."""
    longest = max(q["tau"] for q in row["quantiles_3d"])
    if not duration >= 2 * longest:
        raise ValueError(f"duration must be at least twice the longest tau, {2 * longest:.4g} t0 "
                         f"(got {duration:g})")
    p = fit.row_params(row, row.get("aspect_ratio", 2.0))
    sample = SAMPLE_STEPS * dt
    n_samples = int(np.ceil((duration + discard) / sample))
    t, pos, ang = free_rod_tracks(p, RunParams(dt=dt), n_rods, sample, n_samples, seed=seed)
    k = int(np.ceil(discard / sample))
    tracks = targets.from_free_rods(t[k:] - t[k], pos[k:], ang[k:])
    out = []
    for q in row["quantiles_3d"]:
        lag = int(round(q["tau"] / tracks.dt))
        changes = targets.pooled_channels(tracks, lag)
        for ch in targets.CHANNELS:
            q3 = np.asarray(q[ch], float)
            q2 = np.quantile(changes[ch], QUANTILES)
            w1 = float(np.mean(np.abs(q2 - q3)))
            s = spread(q3)
            out.append({"tau": float(q["tau"]), "channel": ch, "w1": w1, "spread_3d": s,
                        "relative": w1 / s if s > 0 else float("nan")})
    return out
