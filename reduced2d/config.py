"""Run configurations: TOML files with ``[model]`` and ``[run]`` tables, plus overrides.

A configuration is a plain dict ``{"model": {...}, "run": {...}}`` whose keys are the fields
of :class:`~reduced2d.params.ModelParams` and :class:`~reduced2d.params.RunParams`. In
``[model]``, ``area_fraction`` may stand instead of ``n_rods``: N is then the nearest whole
number of rods giving that projected area fraction in the container.
"""
from __future__ import annotations

import dataclasses
import math

from rods_common.toml import load_tables

from .params import ModelParams, ParameterError, RunParams, declared, rod_area

TABLES = {"model": ModelParams, "run": RunParams}


def _fields(cls):
    return {f.name for f in dataclasses.fields(cls)}


def load_toml(path, extra_tables=()):
    """Read a TOML configuration file; unknown tables (other than ``extra_tables``) are a
    ParameterError (unknown keys are refused by :func:`build`)."""
    try:
        return load_tables(path, (*TABLES, *extra_tables))
    except ValueError as err:
        raise ParameterError(str(err)) from None


#: Keys of a [calibration] table: the drive of a calibrated rod at Gamma.
CALIBRATION_KEYS = {"gamma", "file", "noise", "extrapolate", "label"}


def build(data: dict | None = None, table=None, **overrides):
    """Validated ``(ModelParams, RunParams, config dict)`` from a config and overrides.

    ``overrides`` are ``table__key=value`` (e.g. ``model__n_rods=500``); None values are
    ignored, so unset command-line flags leave the file's values alone. A ``calibration``
    table in ``data`` ({"gamma": G} and optionally "file" (None: the shipped calibration),
    "noise" ("all" or "axial"), "extrapolate", "label" (how the record names the file)) gives
    the drive of the calibrated rod of the run's aspect ratio at G: it replaces the drive
    values of ``data``'s [model] table but not those of ``overrides`` (flags win);
    ``table`` (a DriveTable) stands for the file. The config dict then records it under
    "calibration" (Gamma, aspect ratio, file, noise, extrapolate and the channels taken).
    """
    merged = {t: dict((data or {}).get(t, {})) for t in TABLES}
    overrides = {name: value for name, value in overrides.items() if value is not None}
    calibration = (data or {}).get("calibration")
    record = None
    if calibration:
        aspect = overrides.get("model__aspect_ratio",
                               merged["model"].get("aspect_ratio", ModelParams.aspect_ratio))
        drive, record = _calibrated_drive(calibration, aspect, table)
        merged["model"].update({k: v for k, v in drive.items() if f"model__{k}" not in overrides})
    for name, value in overrides.items():
        table_name, key = name.split("__", 1)
        merged[table_name][key] = value
        if key == "area_fraction":
            merged[table_name].pop("n_rods", None)
        elif key == "n_rods":
            merged[table_name].pop("area_fraction", None)
    model_kw = merged["model"]
    if "area_fraction" in model_kw:
        if "n_rods" in model_kw:
            raise ParameterError("give n_rods or area_fraction, not both")
        phi = model_kw.pop("area_fraction")
        if isinstance(phi, bool) or not isinstance(phi, (int, float)) or not 0.0 < phi < 1.0:
            raise ParameterError(f"area_fraction must be in (0, 1) (got {phi!r})")
        radius = model_kw.get("radius", ModelParams.radius)
        aspect = model_kw.get("aspect_ratio", ModelParams.aspect_ratio)
        model_kw["n_rods"] = max(1, round(phi * math.pi * radius ** 2 / rod_area(aspect)))
    for table_name, cls in TABLES.items():
        unknown = set(merged[table_name]) - _fields(cls)
        if unknown:
            raise ParameterError(f"unknown key {sorted(unknown)[0]!r} in [{table_name}] "
                                 f"(allowed: {', '.join(sorted(_fields(cls)))})")
    model = ModelParams(**merged["model"])
    run = RunParams(**merged["run"])
    config = {"model": model.to_dict(), "run": run.to_dict()}
    if record is not None:
        config["calibration"] = record
    return model, run, config


def _calibrated_drive(calibration: dict, aspect: float, table=None):
    """(model values, record) of a [calibration] table for rods of this aspect ratio."""
    from . import drive_table
    unknown = set(calibration) - CALIBRATION_KEYS
    if unknown or "gamma" not in calibration:
        raise ParameterError(f"a [calibration] table needs gamma and may hold "
                             f"{', '.join(sorted(CALIBRATION_KEYS - {'gamma'}))} (got {sorted(calibration)})")
    noise = calibration.get("noise") or "all"
    extrapolate = bool(calibration.get("extrapolate", False))
    table = table or drive_table.load(calibration.get("file"))
    drive = table.at(calibration["gamma"], aspect, extrapolate=extrapolate, noise=noise)
    return drive, {"gamma": calibration["gamma"], "aspect_ratio": aspect,
                   "file": calibration.get("label") or calibration.get("file") or "default",
                   "extrapolate": extrapolate, "noise": noise, "channels": sorted(drive)}


#: model parameters added after files were first written, with the value those files ran with
STORED_BEFORE = {f.name: f.metadata["stored_before"] for _, f in declared(ModelParams)
                 if "stored_before" in f.metadata}     # e.g. the wall was frictionless at first


def from_config(config: dict):
    """``(ModelParams, RunParams)`` back from a stored config dict (a file written before a
    parameter existed gets the value it ran with, STORED_BEFORE, so a resume continues it)."""
    return ModelParams(**{**STORED_BEFORE, **config["model"]}), RunParams(**config["run"])
