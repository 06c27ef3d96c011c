"""Calibration files: the 2D drive (F, V, friction, noise time, ...) against Gamma.

Written by the ``calibration`` package, read here so that ``rods-collective`` can take its
drive from one (reduced2d never imports calibration). JSON, schema
``polarrods.calibration`` version 1::

    {"schema": "polarrods.calibration", "schema_version": 1,
     "units": {"system": "reduced", "length_m": d, "mass_kg": m, "g_m_s2": g, "time_s": t0, ...},
     "fitted": [...], "fixed": {...}, "distance": "...", "taus_s": [...],
     "gammas": [{"gamma", "F", "F_err", "V", "V_err", "gamma_friction", "tau_noise",
                 "perpendicular_variance", "torque_variance", "misfit", ...}, ...],
     "excluded": [{"gamma", "excluded"}, ...], "provenance": {...}}

Values in reduced units: F (m g), V ((m g)^2), gamma_friction (m/t0), tau_noise (t0),
perpendicular_variance ((m g)^2), torque_variance ((m g d)^2).
"""
from __future__ import annotations

import json
import math
import os
from pathlib import Path

import numpy as np

SCHEMA, SCHEMA_VERSION = "polarrods.calibration", 1
DEFAULT_PATH = Path(__file__).with_name("default_calibration.json")
REQUIRED = {"F": 0.0, "V": 0.0, "gamma_friction": None, "tau_noise": None}   # name: lower bound (None: > 0)
OPTIONAL = ("perpendicular_variance", "torque_variance")
TO_MODEL = {"F": "drive_mean", "V": "drive_variance", "gamma_friction": "friction",
            "tau_noise": "noise_time"}


class CalibrationError(ValueError):
    """A calibration file that cannot be used, or a Gamma it does not cover."""


def _number(v):
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def validate(data, source: str = "calibration") -> None:
    """Raise CalibrationError (one line naming the problem) unless ``data`` is a usable table."""
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        got = data.get("schema") if isinstance(data, dict) else type(data).__name__
        raise CalibrationError(f"{source} is not a calibration file (schema {got!r}, expected {SCHEMA!r})")
    if data.get("schema_version") != SCHEMA_VERSION:
        raise CalibrationError(f"{source}: schema_version must be {SCHEMA_VERSION} "
                               f"(got {data.get('schema_version')!r})")
    units = data.get("units")
    if not isinstance(units, dict) or units.get("system") != "reduced":
        raise CalibrationError(f"{source}: units must be a mapping with system 'reduced'")
    for k in ("length_m", "mass_kg", "g_m_s2", "time_s"):
        if not _number(units.get(k)) or units[k] <= 0:
            raise CalibrationError(f"{source}: units.{k} must be a positive number (got {units.get(k)!r})")
    t0 = math.sqrt(units["length_m"] / units["g_m_s2"])
    if not math.isclose(units["time_s"], t0, rel_tol=1e-6):
        raise CalibrationError(f"{source}: units.time_s={units['time_s']} is inconsistent with "
                               f"sqrt(length_m / g_m_s2) = {t0:.6g} s")
    rows = data.get("gammas")
    if not isinstance(rows, list) or not rows:
        raise CalibrationError(f"{source}: the table is empty (no calibrated Gamma)")
    seen = []
    for i, r in enumerate(rows):
        if not isinstance(r, dict) or not _number(r.get("gamma")):
            raise CalibrationError(f"{source}: gammas[{i}] has no numeric 'gamma'")
        for k, lo in REQUIRED.items():
            v = r.get(k)
            if not _number(v) or (v < lo if lo is not None else v <= 0):
                rng = f">= {lo}" if lo is not None else "> 0"
                raise CalibrationError(f"{source}: {k} at Gamma={r['gamma']} must be a number {rng} (got {v!r})")
        for k in OPTIONAL:
            if k in r and r[k] is not None and (not _number(r[k]) or r[k] < 0):
                raise CalibrationError(f"{source}: {k} at Gamma={r['gamma']} must be >= 0 (got {r[k]!r})")
        seen.append(r["gamma"])
    if len(set(seen)) != len(seen):
        raise CalibrationError(f"{source}: a Gamma appears twice ({sorted(seen)})")


def read(path=None) -> dict:
    """The validated contents of a calibration file (None: the shipped default)."""
    path = DEFAULT_PATH if path is None else Path(path)
    try:
        with open(path) as f:
            data = json.load(f)
    except FileNotFoundError:
        raise CalibrationError(f"calibration file {path} does not exist") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise CalibrationError(f"{path} is not a calibration file (not JSON: {e.__class__.__name__})") from None
    validate(data, str(path))
    return data


def write(path, data: dict, overwrite: bool = False) -> None:
    """Validate and write ``data`` atomically; refuses to replace a file unless ``overwrite``."""
    path = Path(path)
    if path.exists() and not overwrite:
        raise FileExistsError(f"output {path} exists; pass --overwrite to replace it")
    validate(data, str(path))
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "w") as f:
        json.dump(data, f, separators=(",", ":"), allow_nan=False)
        f.write("\n")
    os.replace(tmp, path)


class DriveTable:
    """The calibrated rows of one file, sorted by Gamma."""

    def __init__(self, data: dict, source: str = "calibration"):
        validate(data, source)
        self.data, self.source = data, source
        self.rows = sorted(data["gammas"], key=lambda r: r["gamma"])
        self.gammas = np.array([r["gamma"] for r in self.rows], float)

    @property
    def range(self) -> tuple:
        """(smallest, largest) calibrated Gamma."""
        return float(self.gammas[0]), float(self.gammas[-1])

    def row(self, gamma: float) -> dict:
        """The row of a calibrated Gamma (to 1e-9), or CalibrationError listing them."""
        hit = np.flatnonzero(np.abs(self.gammas - gamma) < 1e-9)
        if hit.size == 0:
            raise CalibrationError(f"gamma={gamma:g} is not in {self.source} (calibrated: "
                                   f"{', '.join(f'{g:g}' for g in self.gammas)})")
        return self.rows[int(hit[0])]

    def at(self, gamma: float, extrapolate: bool = False, noise_terms: bool = False) -> dict:
        """ModelParams keyword arguments (drive_mean, drive_variance, friction, noise_time and,
        with ``noise_terms``, perpendicular_variance and torque_variance) at ``gamma``: each
        value linear in Gamma between the neighbouring calibrated rows. Outside the calibrated
        range CalibrationError unless ``extrapolate`` (then linear from the two end rows,
        clipped at 0 for F and the variances)."""
        if not _number(gamma):
            raise CalibrationError(f"gamma must be a number (got {gamma!r})")
        lo, hi = self.range
        outside = gamma < lo - 1e-9 or gamma > hi + 1e-9
        if outside and not extrapolate:
            raise CalibrationError(f"gamma={gamma:g} is outside the calibrated range [{lo:g}, {hi:g}] "
                                   f"of {self.source}; pass --extrapolate to use it anyway")
        names = list(REQUIRED) + (list(OPTIONAL) if noise_terms else [])
        out = {}
        for k in names:
            y = np.array([float(r.get(k) or 0.0) for r in self.rows])
            if outside and len(y) > 1:
                j = [0, 1] if gamma < lo else [-2, -1]
                x0, x1, y0, y1 = self.gammas[j[0]], self.gammas[j[1]], y[j[0]], y[j[1]]
                v = y0 + (y1 - y0) * (gamma - x0) / (x1 - x0)
            else:
                v = float(np.interp(gamma, self.gammas, y))
            floor = 0.0 if REQUIRED.get(k, 0.0) is not None else 1e-3 * float(np.min(y))
            out[TO_MODEL.get(k, k)] = float(max(v, floor))
        return out


def load(path=None) -> DriveTable:
    """DriveTable of a file (None: the shipped default, reduced2d/default_calibration.json)."""
    p = DEFAULT_PATH if path is None else Path(path)
    return DriveTable(read(p), str(p))


def model_overrides(gamma: float, path=None, extrapolate: bool = False,
                    noise_terms: bool = False) -> dict:
    """What ``rods-collective run --gamma G [--calibration FILE] [--extrapolate]`` applies."""
    return load(path).at(gamma, extrapolate=extrapolate, noise_terms=noise_terms)
