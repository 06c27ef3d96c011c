"""Grids of collective runs on any ``concurrent.futures.Executor``, resumable, with one index.

A sweep configuration is a run configuration (``[model]``, ``[run]`` and optionally
``[calibration]``, see :func:`.config.build`) plus a ``[sweep]`` table whose keys are fields of ``[model]`` (or ``area_fraction``) or ``seed``, each
with a list of values; the grid is their Cartesian product. Point k writes its trajectory
``point_<k>.h5`` (with its checkpoint) and, once analysed, ``point_<k>.json`` (saved
atomically). A point with its JSON is done and never recomputed; a point with a checkpoint
but no JSON is resumed; the index ``index.h5`` (one row per finished point) is rewritten after
every point.
"""
from __future__ import annotations

import itertools
import json
import os
from concurrent.futures import Executor, as_completed

import h5py
import numpy as np
from tqdm import tqdm

from rods_common.executors import local_processes
from rods_common.files import atomic_path, write_json

from . import config, runner
from .params import ModelParams, ParameterError

#: The scalars of :func:`reduced2d.analysis.measure` kept in the index, each with ``<name>_error``.
RESULTS = ("wall_aggregation", "wall_fraction", "Q", "fluctuation_slope", "decay_length", "contact_decay_length",
           "contact_decay_length_short", "velocity_orientation_mean_cos", "swirl_coherence", "swirl_enstrophy",
           "mean_speed")


def points(data: dict):
    """The grid of a sweep configuration: a list of override dicts ``{"model__x": v, ...}``."""
    axes = data.get("sweep")
    if not isinstance(axes, dict) or not axes:
        raise ParameterError("a sweep configuration needs a [sweep] table with lists of values")
    allowed = {f for f in ModelParams.__dataclass_fields__} | {"area_fraction", "seed"}
    names, values = [], []
    for key, vals in axes.items():
        if key not in allowed:
            raise ParameterError(f"unknown sweep key {key!r} (allowed: seed, area_fraction or a "
                                 f"[model] field)")
        if not isinstance(vals, list) or not vals:
            raise ParameterError(f"sweep key {key!r} must be a non-empty list")
        names.append(("run__" if key == "seed" else "model__") + key)
        values.append(vals)
    base = {t: data.get(t, {}) for t in config.TABLES}
    if "calibration" in data:
        base["calibration"] = data["calibration"]
    grid = [dict(zip(names, combo)) for combo in itertools.product(*values)]
    for overrides in grid:          # validate every point before anything runs
        config.build(base, **overrides)
    return base, grid


def _point_paths(outdir, k):
    stem = os.path.join(outdir, f"point_{k:04d}")
    return stem + ".h5", stem + ".json"


def analyse_point(path):
    """Scalar results of one finished point (see RESULTS) and their errors, from its trajectory;
    the window starts where the wall population stops changing."""
    from .analysis import measure_file
    res = measure_file(path)
    row = {"from_time": res["window"]["from_time"]}
    for key in RESULTS:
        row[key], row[f"{key}_error"] = res[key]["value"], res[key]["error"]
    return row


def run_point(base, overrides, outdir, k, threads=1):
    """Run (or resume) and analyse point k; writes and returns its row."""
    from .simulation import use_threads
    use_threads(threads, clamp=True)
    traj, row_path = _point_paths(outdir, k)
    model, run, conf = config.build(base, **overrides)
    runner.start_or_resume(model, run, conf, traj)
    row = {"point": k, **{key.split("__", 1)[1]: value for key, value in overrides.items()},
           "n_rods": model.n_rods, "area_fraction": model.area_fraction,
           "file": os.path.basename(traj), **analyse_point(traj)}
    write_json(row_path, row)
    return row


def write_index(outdir, rows):
    """The index table ``index.h5`` (dataset ``index``, one row per finished point), saved
    atomically; load it into pandas with ``pandas.DataFrame(load_index(outdir))``."""
    rows = sorted(rows, key=lambda r: r["point"])
    columns = list(rows[0]) if rows else ["point"]
    path = os.path.join(outdir, "index.h5")
    with atomic_path(path) as tmp, h5py.File(tmp, "w") as f:
        g = f.create_group("index")
        for col in columns:
            vals = [r.get(col) for r in rows]
            if all(isinstance(v, str) for v in vals):
                g[col] = np.array(vals, dtype=h5py.string_dtype())
            else:
                g[col] = np.array([np.nan if v is None else v for v in vals], dtype=float)
        g.attrs["columns"] = json.dumps(columns)
    return path


def load_index(outdir):
    """The index as a dict of columns (numpy arrays), in point order."""
    with h5py.File(os.path.join(outdir, "index.h5"), "r") as f:
        g = f["index"]
        return {c: (g[c].asstr()[()] if h5py.check_string_dtype(g[c].dtype) else g[c][()])
                for c in json.loads(g.attrs["columns"])}


def run_sweep(data: dict, outdir, executor: Executor | None = None, threads_per_point=1, progress=True):
    """Run every point of a sweep not yet done; returns the rows of all finished points."""
    base, grid = points(data)
    os.makedirs(outdir, exist_ok=True)
    spec = os.path.join(outdir, "sweep.json")
    if os.path.exists(spec):
        with open(spec) as fh:
            if json.load(fh) != data:
                raise ParameterError(f"{outdir} holds another sweep; choose another --out")
    else:
        with open(spec, "w") as fh:
            json.dump(data, fh, indent=1)
    rows, todo = [], []
    for k, overrides in enumerate(grid):
        row_path = _point_paths(outdir, k)[1]
        if os.path.exists(row_path):
            with open(row_path) as fh:
                rows.append(json.load(fh))
        else:
            todo.append((k, overrides))
    own = executor is None
    executor = executor or local_processes()     # processes: each its own numba threads
    try:
        futures = [executor.submit(run_point, base, ov, os.path.abspath(outdir), k, threads_per_point)
                   for k, ov in todo]
        for fut in tqdm(as_completed(futures), total=len(futures), disable=None if progress else True,
                        desc="sweep points"):
            rows.append(fut.result())
            write_index(outdir, rows)
    finally:
        if own:
            executor.shutdown()
    write_index(outdir, rows)
    return sorted(rows, key=lambda r: r["point"])
