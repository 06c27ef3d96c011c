"""Calibration files: the 2D drive (drive_mean F, drive_variance V, friction, noise_time, ...)
against aspect ratio and Gamma.

Written by the ``calibration`` package, read here so that ``rods-collective`` can take its
drive from one (reduced2d never imports calibration). JSON, schema
``polarrods.calibration`` version 3::

    {"schema": "polarrods.calibration", "schema_version": 3,
     "units": {"system": "reduced", "length_m": d, "mass_kg": m, "g_m_s2": g, "time_s": t0, ...},
     "fitted": [...], "fixed": {...}, "distance": "...", "taus_s": [...],
     "aspect_ratios": [1.1, 1.5, 2.0, ...],
     "gammas": [{"aspect_ratio", "gamma", "drive_mean", "drive_mean_err", "drive_variance",
                 "drive_variance_err", "friction", "noise_time", "perpendicular_variance",
                 "friction_perpendicular", "torque_variance", "friction_rotational",
                 "heading_jump_rate", "misfit", ...}, ...],
     "excluded": [{"aspect_ratio", "gamma", "excluded"}, ...], "provenance": {...}}

A row names the calibrated parameters as the model does (reduced2d.params.ModelParams, the
fields declared ``calibrated``), in reduced units of each row's own rod: drive_mean (m g),
drive_variance ((m g)^2), friction (m/t0), noise_time (t0), perpendicular_variance ((m g)^2),
friction_perpendicular (m/t0; absent: equal to friction), torque_variance ((m g d)^2),
friction_rotational (m d^2/t0), heading_jump_rate (1/t0).  Older files are read through
:func:`migrate`: version 2 named them F, V, gamma_friction, tau_noise, perpendicular_friction,
rotational_friction (``V2_NAMES``); version 1 (one rod, no aspect_ratio) is read as the table
of the aspect ratio of its provenance rod (2 if it is not recorded).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from rods_common.files import refuse_existing, write_text

from .params import calibrated
from .shape import PAPER_T0_S

SCHEMA, SCHEMA_VERSION = "polarrods.calibration", 3
#: version-2 names of the calibrated parameters -> their names (the model's) from version 3
V2_NAMES = {"F": "drive_mean", "V": "drive_variance", "gamma_friction": "friction",
            "tau_noise": "noise_time", "perpendicular_friction": "friction_perpendicular",
            "rotational_friction": "friction_rotational"}
#: version-2 names of their SI values -> version 3
V2_SI_NAMES = {"F_N": "drive_mean_N", "V_N2": "drive_variance_N2", "gamma_friction_kg_s": "friction_kg_s",
               "tau_noise_s": "noise_time_s", "perpendicular_friction_kg_s": "friction_perpendicular_kg_s",
               "rotational_friction_kg_m2_s": "friction_rotational_kg_m2_s"}
DEFAULT_PATH = Path(__file__).with_name("default_calibration.json")


def vocabulary(model_class=None) -> tuple:
    """(required, optional, frictions) of a calibration row, from the declarations of the
    calibrated parameters (reduced2d.params.parameter): {name: lower bound (None: > 0)} of the
    required ones, the names of the optional ones, and the optional ones kept above 0 when
    extrapolated."""
    fields = calibrated(model_class)
    required = {k: None if f.metadata["positive"] else 0.0 for k, f in fields.items() if f.metadata["required"]}
    optional = tuple(k for k, f in fields.items() if not f.metadata["required"])
    frictions = tuple(k for k in optional if fields[k].metadata["positive"])
    return required, optional, frictions


REQUIRED, OPTIONAL, FRICTIONS = vocabulary()
NOISE_CHOICES = ("all", "axial")    # every calibrated channel / the paper's F and V only


class CalibrationError(ValueError):
    """A calibration file that cannot be used, or a Gamma it does not cover."""


def _number(v):
    return not isinstance(v, bool) and isinstance(v, (int, float)) and math.isfinite(v)


def validate(data, source: str = "calibration") -> dict:
    """``data`` as a table of the current version (:func:`migrate`); raises CalibrationError
    (one line naming the problem) unless it is a usable table."""
    if not isinstance(data, dict) or data.get("schema") != SCHEMA:
        got = data.get("schema") if isinstance(data, dict) else type(data).__name__
        raise CalibrationError(f"{source} is not a calibration file (schema {got!r}, expected {SCHEMA!r})")
    data = migrate(data)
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
        if not _number(r.get("aspect_ratio")) or r["aspect_ratio"] < 1:
            raise CalibrationError(f"{source}: gammas[{i}] needs a numeric 'aspect_ratio' >= 1 "
                                   f"(got {r.get('aspect_ratio')!r})")
        for k, lo in REQUIRED.items():
            v = r.get(k)
            if not _number(v) or (v < lo if lo is not None else v <= 0):
                rng = f">= {lo}" if lo is not None else "> 0"
                raise CalibrationError(f"{source}: {k} at Gamma={r['gamma']} must be a number {rng} (got {v!r})")
        for k in OPTIONAL:
            if k in r and r[k] is not None and (not _number(r[k]) or r[k] < 0):
                raise CalibrationError(f"{source}: {k} at Gamma={r['gamma']} must be >= 0 (got {r[k]!r})")
        seen.append((r["aspect_ratio"], r["gamma"]))
    if len(set(seen)) != len(seen):
        raise CalibrationError(f"{source}: an (aspect ratio, Gamma) appears twice ({sorted(seen)})")
    return data


def migrate(data: dict) -> dict:
    """A table of any earlier version as the current one (1 -> 2 -> 3); others unchanged."""
    if data.get("schema_version") == 1:
        data = migrate_v1(data)
    if data.get("schema_version") == 2:
        data = migrate_v2(data)
    return data


def _renamed(mapping: dict, names: dict) -> dict:
    """``mapping`` with its keys (and their ``_err`` twins) renamed by ``names``."""
    out = {}
    for k, v in mapping.items():
        base, tail = (k[:-4], "_err") if k.endswith("_err") else (k, "")
        out[names[base] + tail if base in names else k] = v
    return out


def migrate_v2(data: dict) -> dict:
    """A version-2 table as version 3: the calibrated parameters under the model's names
    (V2_NAMES) in its rows (values, errors, SI values, the parameters at a bound), its fitted
    and fixed parameters and its fit settings; nothing else changes."""
    out = dict(data, schema_version=3)
    rename = lambda names: [V2_NAMES.get(k, k) for k in names]       # noqa: E731
    if isinstance(data.get("fitted"), list):
        out["fitted"] = rename(data["fitted"])
    if isinstance(data.get("fixed"), dict):
        out["fixed"] = _renamed(data["fixed"], V2_NAMES)
    if isinstance(data.get("settings"), dict):
        out["settings"] = _renamed(data["settings"], V2_NAMES)
        if isinstance(out["settings"].get("free"), list):
            out["settings"]["free"] = rename(out["settings"]["free"])
    for key in ("gammas", "excluded"):
        if not isinstance(data.get(key), list):
            continue
        rows = []
        for r in data[key]:
            if isinstance(r, dict):
                r = _renamed(r, V2_NAMES)
                if isinstance(r.get("si"), dict):
                    r["si"] = _renamed(r["si"], V2_SI_NAMES)
                if isinstance(r.get("at_bound"), list):
                    r["at_bound"] = rename(r["at_bound"])
            rows.append(r)
        out[key] = rows
    return out


def migrate_v1(data: dict) -> dict:
    """A version-1 table (one rod) as version 2: every row gets the aspect ratio of the rod
    recorded in its provenance (l / d to 2 decimals; 2 if none is recorded)."""
    rod = (data.get("provenance") or {}).get("sweep", {}).get("rod") or {}
    try:
        aspect = round(float(rod["length_m"]) / float(rod["diameter_m"]), 2)
    except (KeyError, TypeError, ValueError, ZeroDivisionError):
        aspect = 2.0
    out = dict(data, schema_version=2, aspect_ratios=[aspect])
    for key in ("gammas", "excluded"):
        if isinstance(data.get(key), list):
            out[key] = [dict(r, aspect_ratio=aspect) if isinstance(r, dict) else r for r in data[key]]
    return out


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
    return validate(data, str(path))


def write(path, data: dict, overwrite: bool = False) -> None:
    """Validate and write ``data`` atomically; refuses to replace a file unless ``overwrite``."""
    path = Path(path)
    refuse_existing(path, overwrite)
    validate(data, str(path))
    write_text(path, json.dumps(data, separators=(",", ":"), allow_nan=False) + "\n")


class DriveTable:
    """The calibrated rows of one file, by aspect ratio, each sorted by Gamma."""

    def __init__(self, data: dict, source: str = "calibration"):
        data = validate(data, source)
        self.data, self.source = data, source
        self.rows = sorted(data["gammas"], key=lambda r: (r["aspect_ratio"], r["gamma"]))
        self.aspect_ratios = np.array(sorted({r["aspect_ratio"] for r in self.rows}), float)
        self._by_aspect = {a: [r for r in self.rows if r["aspect_ratio"] == a] for a in self.aspect_ratios}
        self.gammas = np.array(sorted({r["gamma"] for r in self.rows}), float)

    def time_unit_s(self) -> float:
        """t0 in seconds of the rows (one rod diameter for all: the units of the first row
        that states them), for the paper's rod sqrt(4.76 mm / g) if none does."""
        for r in self.rows:
            if r.get("units", {}).get("time_s"):
                return float(r["units"]["time_s"])
        return PAPER_T0_S

    def _rows_of(self, aspect_ratio: float) -> list:
        return self._by_aspect[float(aspect_ratio)]

    def gamma_range(self, aspect_ratio: float) -> tuple:
        """(smallest, largest) calibrated Gamma of one calibrated aspect ratio."""
        g = [r["gamma"] for r in self._rows_of(aspect_ratio)]
        return float(g[0]), float(g[-1])

    @property
    def range(self) -> tuple:
        """(smallest, largest) Gamma calibrated at every aspect ratio."""
        ranges = [self.gamma_range(a) for a in self.aspect_ratios]
        return max(r[0] for r in ranges), min(r[1] for r in ranges)

    def row(self, gamma: float, aspect_ratio: float = 2.0) -> dict:
        """The row of a calibrated (aspect ratio, Gamma) (to 1e-9), or CalibrationError."""
        a = self._nearest_aspect(aspect_ratio, exact=True)
        rows = self._rows_of(a)
        hit = [r for r in rows if abs(r["gamma"] - gamma) < 1e-9]
        if not hit:
            listed = ", ".join(f"{r['gamma']:g}" for r in rows)
            raise CalibrationError(f"gamma={gamma:g} is not in {self.source} at aspect ratio {a:g} "
                                   f"(calibrated: {listed})")
        return hit[0]

    def _nearest_aspect(self, aspect_ratio, exact=False):
        k = int(np.argmin(np.abs(self.aspect_ratios - aspect_ratio)))
        if exact and abs(self.aspect_ratios[k] - aspect_ratio) > 1e-9:
            raise CalibrationError(f"aspect ratio {aspect_ratio:g} is not calibrated in {self.source} "
                                   f"(calibrated: {', '.join(f'{a:g}' for a in self.aspect_ratios)})")
        return float(self.aspect_ratios[k])

    def _at_aspect(self, aspect_ratio: float, gamma: float, names, extrapolate: bool) -> dict:
        """Values of ``names`` at ``gamma`` for one calibrated aspect ratio: linear in Gamma
        between neighbouring rows; outside its range CalibrationError unless ``extrapolate``
        (then linear from the two end rows)."""
        rows = self._rows_of(aspect_ratio)
        gammas = np.array([r["gamma"] for r in rows], float)
        lo, hi = float(gammas[0]), float(gammas[-1])
        outside = gamma < lo - 1e-9 or gamma > hi + 1e-9
        if outside and not extrapolate:
            raise CalibrationError(f"gamma={gamma:g} is outside the calibrated range [{lo:g}, {hi:g}] "
                                   f"of {self.source} at aspect ratio {aspect_ratio:g}; "
                                   f"pass --extrapolate to use it anyway")
        out = {}
        for k in names:
            if any(r.get(k) is None for r in rows):
                continue                       # a channel this table does not have
            y = np.array([float(r[k]) for r in rows])
            out[k] = _linear(gammas, y, gamma) if outside else float(np.interp(gamma, gammas, y))
        return out

    def at(self, gamma: float, aspect_ratio: float = 2.0, extrapolate: bool = False,
           noise: str = "all") -> dict:
        """ModelParams keyword arguments at (``gamma``, ``aspect_ratio``): drive_mean,
        drive_variance, friction, noise_time and, with ``noise="all"`` (the default, every
        calibrated channel), perpendicular_variance, friction_perpendicular, torque_variance,
        friction_rotational and heading_jump_rate where the table has them; ``noise="axial"`` gives the paper's
        model (axial drive only).  Each value is linear in Gamma between calibrated rows and
        then linear in the aspect ratio between the two calibrated aspect ratios around it.
        Outside the calibrated Gamma or aspect-ratio range CalibrationError unless
        ``extrapolate`` (then linear from the two end rows, clipped at 0 for F and the
        variances and at 1e-3 of the smallest value for the frictions and the noise time)."""
        if not _number(gamma) or not 0.0 <= gamma <= 10.0:
            raise CalibrationError(f"gamma must be a number in [0, 10] (got {gamma!r})")
        if not _number(aspect_ratio):
            raise CalibrationError(f"aspect_ratio must be a number (got {aspect_ratio!r})")
        if noise not in NOISE_CHOICES:
            raise CalibrationError(f"noise must be one of {', '.join(NOISE_CHOICES)} (got {noise!r})")
        names = list(REQUIRED) + (list(OPTIONAL) if noise == "all" else [])
        aspects = self.aspect_ratios
        if aspect_ratio < aspects[0] - 1e-9 or aspect_ratio > aspects[-1] + 1e-9:
            if not extrapolate:
                raise CalibrationError(
                    f"aspect ratio {aspect_ratio:g} is outside the calibrated aspect ratios "
                    f"[{aspects[0]:g}, {aspects[-1]:g}] of {self.source}; pass --extrapolate to use it anyway")
        exact = np.abs(aspects - aspect_ratio) < 1e-9
        if exact.any():                              # a calibrated aspect ratio: its own rows
            pair = [float(aspects[exact][0])]
        else:
            k = int(np.clip(np.searchsorted(aspects, aspect_ratio), 1, max(len(aspects) - 1, 1)))
            pair = [float(a) for a in aspects[max(k - 1, 0):k + 1]]
        values = [self._at_aspect(a, gamma, names, extrapolate) for a in pair]
        out = {}
        for name in names:
            if not all(name in v for v in values):
                continue
            y = np.array([v[name] for v in values])
            v = y[0] if len(pair) == 1 else _linear(np.array(pair), y, aspect_ratio)
            ys = [float(r[name]) for r in self.rows if r.get(name) is not None]
            floor = 0.0 if REQUIRED.get(name, 0.0) is not None and name not in FRICTIONS \
                else 1e-3 * min(ys)
            out[name] = float(max(v, floor))
        return out


def _linear(x: np.ndarray, y: np.ndarray, x0: float) -> float:
    """Linear through the two points of x (sorted) that bracket x0, or the two end points
    when x0 is outside (extrapolation)."""
    if len(x) == 1:
        return float(y[0])
    k = int(np.clip(np.searchsorted(x, x0), 1, len(x) - 1))
    x1, x2, y1, y2 = x[k - 1], x[k], y[k - 1], y[k]
    return float(y1 + (y2 - y1) * (x0 - x1) / (x2 - x1))


def load(path=None) -> DriveTable:
    """DriveTable of a file (None: the shipped default, reduced2d/default_calibration.json)."""
    p = DEFAULT_PATH if path is None else Path(path)
    return DriveTable(read(p), str(p))
