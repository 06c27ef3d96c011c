"""Null references of the claims, computed by the same measuring code on null systems.

``uniform``: the model's random placement of a run's N rods in its container (no dynamics),
``placements`` independent placements; its wall fraction (the reference of every wall claim)
and its Delta n slope (independent rods: 1/2 up to the finite size of the container).
"""
from __future__ import annotations

import numpy as np

from reduced2d.analysis import NumberFluctuations, WallFraction
from reduced2d.params import ModelParams
from reduced2d.state import random_placement

from .claims import CRITERIA, RULES


def uniform_placements(model: dict, placements=None, seed=0):
    """Positions (P, N, 2) and angles (P, N) of independent random placements of the rods of a
    stored model configuration (``placements`` None: the criteria file's number)."""
    params = ModelParams(**model)
    rng = np.random.default_rng(seed)
    drawn = [random_placement(params, rng) for _ in range(placements or RULES["uniform_placements"])]
    return np.array([p for p, _ in drawn]), np.array([t for _, t in drawn])


def uniform_reference(model: dict, placements=None, seed=0, fluctuations=False) -> dict:
    """{"wall_fraction": {"value", "error"}[, "fluctuation_slope": {"value", "error"}]} of
    uniformly placed rods: the wall fraction's mean over the placements and its standard error;
    the slope of Delta n against n over the placements as frames (its block jackknife error)."""
    pos, theta = uniform_placements(model, placements, seed)
    per = WallFraction().compute(pos, theta, model["radius"], model["aspect_ratio"]).per_frame
    out = {"wall_fraction": {"value": float(per.mean()), "error": float(per.std(ddof=1) / np.sqrt(per.size))}}
    if fluctuations:
        fl = NumberFluctuations().compute(pos, model["radius"])
        out["fluctuation_slope"] = {"value": float(fl.slope), "error": float(fl.slope_error)}
    return out


def needed() -> dict:
    """{run name: whether its Delta n reference is needed} for the runs whose claims compare
    with uniformly placed rods (``reference`` uniform or sqrt_n in the criteria file)."""
    out = {}
    for spec in CRITERIA["claim"]:
        if spec.get("reference") in ("uniform", "sqrt_n"):
            for run in spec["runs"]:
                out[run] = out.get(run, False) or spec["reference"] == "sqrt_n"
    return out


def references(results: dict, stored: dict | None = None) -> dict:
    """{run: uniform reference} for every run of :func:`needed`, from each run's stored model;
    entries of ``stored`` made for the same model and placements are reused."""
    stored = stored or {}
    out = {}
    for run, fluct in needed().items():
        model = results[run]["model"]
        key = {"model": model, "placements": RULES["uniform_placements"], "fluctuations": fluct}
        old = stored.get(run)
        out[run] = old if old and old.get("key") == key else {"key": key, **uniform_reference(model,
                                                                                            fluctuations=fluct)}
    return out
