"""Run configurations: TOML files with ``[model]`` and ``[run]`` tables, plus overrides.

A configuration is a plain dict ``{"model": {...}, "run": {...}}`` whose keys are the fields
of :class:`~reduced2d.params.ModelParams` and :class:`~reduced2d.params.RunParams`. In
``[model]``, ``area_fraction`` may stand instead of ``n_rods``: N is then the nearest whole
number of rods giving that projected area fraction in the container.
"""
from __future__ import annotations

import dataclasses
import math
import tomllib

from .params import ModelParams, ParameterError, RunParams, rod_area

TABLES = {"model": ModelParams, "run": RunParams}


def _fields(cls):
    return {f.name for f in dataclasses.fields(cls)}


def load_toml(path, extra_tables=()):
    """Read a TOML configuration file; unknown tables (other than ``extra_tables``) are a
    ParameterError (unknown keys are refused by :func:`build`)."""
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ParameterError(f"config file {path} does not exist") from None
    except IsADirectoryError:
        raise ParameterError(f"config file {path} is a folder") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as err:
        raise ParameterError(f"config file {path} is not valid TOML: {err}") from None
    for table in data:
        if table not in TABLES and table not in extra_tables:
            allowed = ", ".join(f"[{t}]" for t in (*TABLES, *extra_tables))
            raise ParameterError(f"unknown table [{table}] in {path} (allowed: {allowed})")
        if not isinstance(data[table], dict):
            raise ParameterError(f"{table} in {path} must be a table")
    return data


def build(data: dict | None = None, **overrides):
    """Validated ``(ModelParams, RunParams, config dict)`` from a config and overrides.

    ``overrides`` are ``table__key=value`` (e.g. ``model__n_rods=500``); None values are
    ignored, so unset command-line flags leave the file's values alone.
    """
    merged = {t: dict((data or {}).get(t, {})) for t in TABLES}
    for name, value in overrides.items():
        if value is None:
            continue
        table, key = name.split("__", 1)
        merged[table][key] = value
        if key == "area_fraction":
            merged[table].pop("n_rods", None)
        elif key == "n_rods":
            merged[table].pop("area_fraction", None)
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
    for table, cls in TABLES.items():
        unknown = set(merged[table]) - _fields(cls)
        if unknown:
            raise ParameterError(f"unknown key {sorted(unknown)[0]!r} in [{table}] "
                                 f"(allowed: {', '.join(sorted(_fields(cls)))})")
    model = ModelParams(**merged["model"])
    run = RunParams(**merged["run"])
    config = {"model": model.to_dict(), "run": run.to_dict()}
    return model, run, config


def from_config(config: dict):
    """``(ModelParams, RunParams)`` back from a stored config dict."""
    return ModelParams(**config["model"]), RunParams(**config["run"])
