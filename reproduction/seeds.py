"""The measures of one collective run combined over its seeds.

Each seed is measured on its own window (:func:`reduced2d.analysis.measure`, errors from blocks
of time). Over seeds, a scalar's value is the mean of the seeds' values, and its error the
larger of the block errors propagated to that mean (sqrt(sum e_s^2) / n) and the scatter of
the seeds (their standard deviation over sqrt(n)): blocks of one seed are correlated when
their time is shorter than the slowest relaxation, the seeds never are, so the scatter catches
what the blocks miss. With one seed the error is its block error; a value missing in any seed
is missing. Curves are averaged over the seeds, and the peak of the angle PDF is that of the
averaged PDF; the box field and the last frame are the first seed's.
"""
from __future__ import annotations

import math

import numpy as np

from reduced2d.analysis.measure import HALVES, halves_differ


def combine_scalar(entries) -> dict:
    """{"value", "error"} over seeds from the seeds' {"value", "error"} entries."""
    values = [e["value"] for e in entries]
    if any(v is None for v in values):
        return {"value": None, "error": None}
    n = len(values)
    mean = float(np.mean(values))
    candidates = []
    errors = [e["error"] for e in entries]
    if all(e is not None for e in errors):
        candidates.append(math.sqrt(sum(e * e for e in errors)) / n)
    if n > 1:
        candidates.append(float(np.std(values, ddof=1) / math.sqrt(n)))
    error = max(candidates) if candidates and all(math.isfinite(c) for c in candidates) else None
    return {"value": mean, "error": error}


def _mean_curve(curves):
    """Elementwise mean of 1-D lists of numbers (None as missing), or the first if their lengths
    differ."""
    arrays = [np.array([np.nan if v is None else v for v in c], float) for c in curves]
    if any(a.shape != arrays[0].shape for a in arrays):
        return curves[0]
    stack = np.stack(arrays)
    count = np.isfinite(stack).sum(axis=0)
    mean = np.where(count > 0, np.nansum(stack, axis=0) / np.maximum(count, 1), np.nan)
    return [float(x) if math.isfinite(x) else None for x in mean]


def _combine_curves(curves):
    out = {}
    for name, first in curves[0].items():
        if first is None or any(c[name] is None for c in curves) or name in ("field", "wall_fraction", "Q_series"):
            out[name] = first
            continue
        out[name] = {key: _mean_curve([c[name][key] for c in curves]) if isinstance(value, list) else value
                     for key, value in first.items()}
    return out


def _peak(angle: dict, one_seed: dict) -> dict:
    """The most populated bin of the seed-averaged angle PDF (a peak is not averaged over
    seeds); its error half a bin, as for one seed."""
    pdf = np.array([np.nan if v is None else v for v in angle["pdf"]], float)
    if not np.any(np.isfinite(pdf)):
        return {"value": None, "error": one_seed["error"]}
    return {"value": float(angle["phi"][int(np.nanargmax(pdf))]), "error": one_seed["error"]}


def combine(measures: list) -> dict:
    """One measure dict (the schema of :func:`reduced2d.analysis.measure`) from one per seed,
    with ``seeds`` (how many), ``windows`` (each seed's), ``stationary`` ({quantity: bool or
    None} from the combined halves) and ``model`` and the last frame of the first seed."""
    first = measures[0]
    scalars = [k for k, v in first.items() if isinstance(v, dict) and set(v) == {"value", "error"}]
    out = {key: combine_scalar([m[key] for m in measures]) for key in scalars}
    out["halves"] = {q: [combine_scalar([m["halves"][q][h] for m in measures]) for h in (0, 1)]
                     for q in first["halves"]}
    differs = {q: halves_differ(out["halves"][q]) for q in HALVES}
    out["stationary"] = {q: None if d is None else not d for q, d in differs.items()}
    out["seeds"] = len(measures)
    out["windows"] = [m["window"] for m in measures]
    out["window"] = {**first["window"], "from_time": min(w["from_time"] for w in out["windows"]),
                     "to_time": max(w["to_time"] for w in out["windows"]),
                     "frames": sum(w["frames"] for w in out["windows"])}
    out["curves"] = _combine_curves([m["curves"] for m in measures])
    out["velocity_orientation_peak"] = _peak(out["curves"]["angle"], first["velocity_orientation_peak"])
    for key in ("model", "configuration", "last_positions", "last_angles"):
        if key in first:
            out[key] = first[key]
    return out
