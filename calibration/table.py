"""Build a calibration table (the file read by reduced2d.drive_table) from a 3D sweep."""
from __future__ import annotations

import math
import time
import numpy as np

from rods_common.versions import versions as common_versions

from reduced2d import drive_table
from reduced2d.params import calibrated

from . import fit, targets
from .units import ReducedUnits

DEFAULT_TAUS_S = (0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0)
PDF_TAUS_S = (0.05, 0.5, 5.0)
JUMP_TAU_S = 0.1        # heading jumps are counted over intervals of 0.1 s
PDF_BINS = 24
# reduced name -> (SI name, dimension of calibration.units): the calibrated parameters' own
# (their declarations, reduced2d.params.parameter) and the derived quantities of a row
SI_NAMES = {**{k: f.metadata["si"] for k, f in calibrated().items()},
            "drift": ("drift_m_s", "velocity"), "diffusivity": ("diffusivity_m2_s", "diffusion"),
            "rotational_diffusion": ("rotational_diffusion_rad2_s", "rate")}
QUANTILES = (np.arange(40) + 0.5) / 40      # probabilities of the stored 3D quantiles


def units_of_sweep(config: dict) -> ReducedUnits:
    """Reduced units of the rod of a bouncing3d sweep: d = its diameter, m = its mass."""
    from bouncing3d.bullet import G_M_S2
    rod = config["base"]["rod"]
    return ReducedUnits(length_m=float(rod["diameter_m"]), mass_kg=float(rod["mass_kg"]), g_m_s2=G_M_S2)


def si_block(row: dict, units: ReducedUnits) -> dict:
    """SI values (and errors) of a row's reduced values."""
    out = {}
    for k, (name, dim) in SI_NAMES.items():
        if row.get(k) is None:
            continue
        out[name] = units.to_si(row[k], dim)
        if row.get(k + "_err") is not None:
            out[name + "_err"] = units.to_si(row[k + "_err"], dim)
    return out


def _pdf_taus(taus_s):
    """The fit's taus nearest (in log) to each of PDF_TAUS_S, without repeats."""
    t = np.asarray(taus_s, float)
    return sorted({float(t[np.argmin(np.abs(np.log(t / x)))]) for x in PDF_TAUS_S})


def _histograms(tracks, units, taus_s, bins=PDF_BINS) -> list:
    """3D axial displacement histograms at a few of the fit's tau, for the PDF figure."""
    out = []
    for tau_s in _pdf_taus(taus_s):
        lag = int(tracks.lags([units.to_reduced(tau_s, "time")])[0])
        x = targets.pooled_parallel(tracks, lag)
        lo, hi = np.percentile(x, [0.05, 99.95])
        dens, edges = np.histogram(x, bins, (lo, hi), density=True)
        out.append({"tau": lag * tracks.dt, "lo": float(edges[0]), "hi": float(edges[-1]),
                    "density": [float(f"{d:.4g}") for d in dens]})
    return out


def _quantiles(tracks, units, taus_s) -> list:
    """The 3D rod's quantiles (at QUANTILES) of every channel at a few of the fit's tau:
    what the closure test holds free 2D rods against.  [{"tau" (t0), "parallel",
    "perpendicular" (d), "heading" (rad)}, ...]"""
    out = []
    for tau_s in _pdf_taus(taus_s):
        lag = int(tracks.lags([units.to_reduced(tau_s, "time")])[0])
        row = {"tau": lag * tracks.dt}
        changes = targets.pooled_channels(tracks, lag)
        for ch in targets.CHANNELS:
            row[ch] = [float(f"{q:.5g}") for q in np.quantile(changes[ch], QUANTILES)]
        out.append(row)
    return out


def aspect_ratio_of(config: dict) -> float:
    """Nominal aspect ratio (l / d to 2 decimals) of the rod of a bouncing3d sweep."""
    rod = config["base"]["rod"]
    return round(float(rod["length_m"]) / float(rod["diameter_m"]), 2)


def _round(obj, digits=6):
    if isinstance(obj, float):
        return float(f"{obj:.{digits}g}") if math.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _round(v, digits) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_round(v, digits) for v in obj]
    return obj


def _versions():
    return common_versions("numpy", "scipy")


def _check_taus(taus_s, tracks, units):
    """ValueError in seconds, naming taus, unless every tau fits the tracks."""
    frame_s = units.to_si(tracks.dt, "time")
    longest_s = frame_s * (min(len(p) for p in tracks.positions) // 5)
    if min(taus_s) < frame_s * 0.5 or max(taus_s) > longest_s:
        raise ValueError(f"taus must lie in [{frame_s:.3g}, {longest_s:.4g}] s for these 3D "
                         f"tracks (a frame to a fifth of a run; got {list(taus_s)})")


def fit_sweep(config: dict, runs: dict, settings_s: dict, gammas=None, progress=None,
              provenance: dict | None = None) -> dict:
    """Calibration table of a sweep: ``config`` and ``runs`` as bouncing3d.io.read returns
    them; ``settings_s`` the FitSettings arguments with taus_s, perp_tau_max_s and
    turn_tau_min_s in seconds (the rest in reduced units); ``gammas`` the ones to fit
    (None: all). Returns the file's contents (validated by reduced2d.drive_table)."""
    units = units_of_sweep(config)
    kw = dict(settings_s)
    taus_s = tuple(kw.pop("taus_s", DEFAULT_TAUS_S))
    perp_s, turn_s = kw.pop("perp_tau_max_s", 5.0), kw.pop("turn_tau_min_s", 0.5)
    jump_s = kw.pop("jump_tau_s", JUMP_TAU_S)
    aspect = aspect_ratio_of(config)
    settings = fit.FitSettings(taus=tuple(units.to_reduced(np.array(taus_s), "time")),
                               perp_tau_max=units.to_reduced(perp_s, "time"),
                               turn_tau_min=units.to_reduced(turn_s, "time"),
                               jump_tau=units.to_reduced(jump_s, "time"),
                               aspect_ratio=aspect, **kw)
    available = sorted(runs)
    if gammas is None:
        gammas = available
    for g in gammas:
        if not any(abs(g - a) < 1e-9 for a in available):
            raise ValueError(f"gamma={g:g} is not in the sweep (it has {', '.join(f'{a:g}' for a in available)})")
    omega = 2 * math.pi * float(config["base"]["frequency_hz"])
    rows, excluded = [], []
    for g in gammas:
        key = min(available, key=lambda a: abs(a - g))
        tracks = targets.from_bouncing3d(runs[key], units)
        _check_taus(taus_s, tracks, units)
        plate_speed = units.to_reduced(g * units.g_m_s2 / omega, "velocity")
        row = {"gamma": float(g), **fit.fit_gamma(tracks, settings, plate_speed)}
        row.pop("statistics", None)
        if "excluded" in row:
            excluded.append({**row, "aspect_ratio": aspect})
        else:
            row["pdf_3d"] = _histograms(tracks, units, taus_s)
            row["quantiles_3d"] = _quantiles(tracks, units, taus_s)
            row["misfit"] = _round(row["misfit"], 4)
            row["si"] = si_block(row, units)
            row["units"] = units.to_dict()
            rows.append(row)
        if progress:
            progress(1)
    data = {"schema": drive_table.SCHEMA, "schema_version": drive_table.SCHEMA_VERSION,
            "units": {"system": "reduced", **units.to_dict()},
            "fitted": list(settings.free),
            "fixed": {k: getattr(settings, k) for k in ("friction", "noise_time")
                      if k not in settings.free},
            "distance": ("chi2 = sum over tau of ((mean_2D - mean_3D)/se)^2 + ((sd_2D - sd_3D)/se)^2 "
                         "of the axial displacement, se = bootstrap standard errors over seeds"),
            "taus_s": list(taus_s), "settings": {**settings.to_dict(), "taus_s": list(taus_s),
                                                 "perp_tau_max_s": perp_s, "turn_tau_min_s": turn_s,
                                                 "jump_tau_s": jump_s},
            "aspect_ratios": [aspect], "gammas": rows, "excluded": excluded,
            "provenance": {"created": time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                           "versions": _versions(), "sweep": _sweep_summary(config),
                           **(provenance or {})}}
    data = _round(data)
    drive_table.validate(data, "the new calibration")
    return data


def merge(tables: list) -> dict:
    """One file of several single-aspect-ratio tables (as :func:`fit_sweep` returns them):
    their rows together, the settings and units of the first (the reduced units of each
    row are in its own ``units``), the provenance of each under ``provenance.by_aspect_ratio``."""
    if not tables:
        raise ValueError("no calibration table to merge")
    aspects = [a for t in tables for a in t["aspect_ratios"]]
    if len(set(aspects)) != len(aspects):
        raise ValueError(f"an aspect ratio appears twice among the sweeps ({sorted(aspects)})")
    order = np.argsort(aspects)
    first = tables[int(np.argmin(np.abs(np.array(aspects) - 2.0)))]
    data = {k: v for k, v in first.items() if k not in ("gammas", "excluded", "aspect_ratios", "provenance")}
    data["aspect_ratios"] = [float(aspects[i]) for i in order]
    data["gammas"] = [r for i in order for r in tables[i]["gammas"]]
    data["excluded"] = [r for i in order for r in tables[i]["excluded"]]
    data["provenance"] = {"created": first["provenance"]["created"],
                          "versions": first["provenance"]["versions"],
                          "by_aspect_ratio": {f"{aspects[i]:g}": tables[i]["provenance"] for i in order}}
    drive_table.validate(data, "the merged calibration")
    return data


def _sweep_summary(config: dict) -> dict:
    base = config.get("base", {})
    return {"gammas": config.get("gammas"), "seeds": config.get("seeds"),
            "duration_s": base.get("duration_s"), "frame_rate_hz": base.get("frame_rate_hz"),
            "frequency_hz": base.get("frequency_hz"), "rod": base.get("rod"),
            "settings": base.get("settings"), "tie_break": base.get("tie_break"),
            "tilt_rad": base.get("tilt_rad")}
