"""The 3D rods' contacts against the calibrated 2D rods' (docs/contacts.md):
``rods-calibrate wall-compare WALL.h5`` runs the 2D experiment of every (Gamma, aspect ratio,
angle) of a ``rods-bounce wall`` file, with as many rods for as long, and lists both;
``rods-calibrate collide-compare COLLISION.h5`` does the same for the two-rod collisions of a
``rods-bounce collide`` file."""
from __future__ import annotations

import math

from .table import aspect_ratio_of, units_of_sweep

#: the quantities compared, each with its error's key (None: a fraction over the rods, whose
#: binomial error is used)
COMPARED = (("residence_time_s", "residence_time_sem_s"), ("escape_fraction", None),
            ("leaving_heading_mean_deg", None), ("touching_fraction", "touching_fraction_sem"))


def _error(row, key, err_key):
    if err_key is not None:
        return row.get(err_key)
    value, n = row.get(key), row.get("n_touched") or 0
    if value is None or n < 2:
        return None
    if key == "escape_fraction":
        return _binomial(value, n)
    sd = row.get("leaving_heading_sd_deg")
    escaped = round((row.get("escape_fraction") or 0.0) * n)
    return sd / math.sqrt(escaped) if sd is not None and escaped > 1 else None


#: the quantities of a collision compared, each with its error's key (None: a fraction over
#: the pairs, with its binomial error)
COMPARED_COLLISIONS = (("heading_change_abs_deg", "heading_change_abs_sem_deg"),
                       ("contact_time_s", "contact_time_sem_s"),
                       ("encounter_time_s", "encounter_time_sem_s"),
                       ("touching_fraction", "touching_fraction_sem"),
                       ("separated_fraction", None))


def _binomial(value, n):
    return None if value is None or n < 2 else math.sqrt(max(value * (1 - value), 1.0 / n) / n)


def _paired(row_3d: dict, row_2d: dict, keys, compared, error) -> dict:
    """``keys`` of the 3D row, then each of ``compared`` in 3D and 2D with errors
    (``error(row, key, err_key)``) and their difference in combined errors (``z``; None where
    an error is missing)."""
    out = {k: row_3d[k] for k in keys}
    for key, err_key in compared:
        a, b = row_3d.get(key), row_2d.get(key)
        ea, eb = error(row_3d, key, err_key), error(row_2d, key, err_key)
        z = None
        if None not in (a, b, ea, eb) and math.hypot(ea, eb) > 0:
            z = (b - a) / math.hypot(ea, eb)
        out[key] = {"3d": a, "3d_err": ea, "2d": b, "2d_err": eb, "z": z}
    return out


def compare_rows(row_3d: dict, row_2d: dict) -> dict:
    """One wall case: each compared quantity in 3D and 2D with errors and z, and the
    Kaplan-Meier estimates of the stay at the wall (censored stays as censored)."""
    out = _paired(row_3d, row_2d, ("gamma", "aspect_ratio", "angle_deg", "n_touched", "duration_s"),
                  COMPARED, _error)
    out["residence_survival"] = {"3d": row_3d.get("residence_survival"), "2d": row_2d.get("residence_survival")}
    out["tilt_fraction_3d"] = row_3d.get("tilt_fraction")
    out["climb_fraction_3d"] = row_3d.get("climb_fraction")
    return out


def _collision_error(row, key, err_key):
    return row.get(err_key) if err_key is not None else _binomial(row.get(key), row.get("n_touched") or 0)


def compare(path_3d: str, calibration=None, noise: str = "all", seed: int = 0,
            wall_friction: float | None = None) -> list[dict]:
    """Every case of a 3D wall file against the 2D model calibrated by ``calibration``, its
    wall's Coulomb coefficient ``wall_friction`` (None: the model's default)."""
    from bouncing3d import io
    from bouncing3d.experiments.wall import summarize_wall
    from reduced2d import drive_table
    from reduced2d.params import ModelParams
    from reduced2d.experiments.wall import wall_summary
    config, _ = io.read(path_3d)
    rows_3d = summarize_wall(path_3d)
    aspect = aspect_ratio_of(config)
    t0_s = units_of_sweep(config).time_s
    table = drive_table.load(calibration)
    distance_l = float(config["base"]["wall_distance_m"]) / float(config["base"]["rod"]["length_m"])
    out = []
    for gamma in sorted({r["gamma"] for r in rows_3d}):
        mine = [r for r in rows_3d if r["gamma"] == gamma]
        wall = {} if wall_friction is None else {"wall_friction_coefficient": wall_friction}
        model = ModelParams(aspect_ratio=aspect, **table.at(gamma, aspect, noise=noise), **wall)
        rows_2d = wall_summary(model, gamma, [r["angle_deg"] for r in mine], mine[0]["n_rods"],
                               mine[0]["duration_s"] / t0_s, t0_s, distance_l=distance_l, seed=seed)
        out += [compare_rows(a, b) for a, b in zip(mine, rows_2d)]
    return out


def compare_collisions(path_3d: str, calibration=None, noise: str = "all", seed: int = 0,
                       contact: dict | None = None) -> dict:
    """Every case of a 3D collision file against pairs of 2D rods calibrated by
    ``calibration`` (as many pairs, as long, sampled at the 3D frame rate), their rod-rod
    contact law changed by ``contact`` (ModelParams fields, e.g. restitution,
    friction_coefficient, replacing the model's defaults and the calibration's values): ``cases`` (per Gamma and released
    angle) and ``by_approach`` (per Gamma and measured approach angle), each quantity in 3D
    and 2D with errors and z."""
    from bouncing3d import io
    from bouncing3d.experiments.collision import summarize_collisions
    from reduced2d import drive_table
    from reduced2d.experiments.collision import collide_summary
    from reduced2d.params import ModelParams
    config, _ = io.read(path_3d)
    found = summarize_collisions(path_3d)
    aspect = aspect_ratio_of(config)
    t0_s = units_of_sweep(config).time_s
    table = drive_table.load(calibration)
    frame_t0 = 1.0 / float(config["base"]["frame_rate_hz"]) / t0_s
    out = {"cases": [], "by_approach": []}
    for gamma in sorted({r["gamma"] for r in found["cases"]}):
        mine = [r for r in found["cases"] if r["gamma"] == gamma]
        model = ModelParams(aspect_ratio=aspect, **{**table.at(gamma, aspect, noise=noise), **(contact or {})})
        two_d = collide_summary(model, gamma, [r["angle_deg"] for r in mine], mine[0]["n_pairs"],
                                mine[0]["duration_s"] / t0_s, t0_s, separation_l=float(config["separation_l"]),
                                seed=seed, sample_interval=frame_t0)
        keys = ("gamma", "aspect_ratio", "angle_deg", "n_touched", "duration_s")
        out["cases"] += [{**_paired(a, b, keys, COMPARED_COLLISIONS, _collision_error),
                          "encounter_survival": {"3d": a.get("encounter_survival"), "2d": b.get("encounter_survival")},
                          **{k: {"3d": a[k], "2d": b[k]} for k in
                             ("approach_angle_deg", "heading_change_sd_deg", "heading_change_counts")},
                          "heading_change_edges_deg": a["heading_change_edges_deg"],
                          "n_touched_2d": b["n_touched"],
                          "tilt_fraction_3d": a["tilt_fraction"]}
                         for a, b in zip(mine, two_d["cases"])]
        bins_3d = next(b["bins"] for b in found["by_approach"] if b["gamma"] == gamma)
        out["by_approach"].append({"gamma": gamma, "aspect_ratio": aspect, "bins": [
            {**_paired(a, b, ("approach_from_deg", "approach_to_deg"), COMPARED_COLLISIONS[:2], _collision_error),
             "n_touched": {"3d": a["n_touched"], "2d": b["n_touched"]}}
            for a, b in zip(bins_3d, two_d["by_approach"][0]["bins"])]})
    return out
