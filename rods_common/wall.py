"""A rod's encounter with a flat wall, from its track: the measure shared by the 3D rod
(``rods-bounce wall-summary``) and the 2D model (``rods-collective wall``), so both report the
same quantities under the same keys.

Lengths in rod diameters d, times in seconds, angles in degrees. The heading angle is the angle
between the rod's heading (its drive direction, toward the light end) and the wall's normal
pointing into the wall: 0 facing the wall head on, 90 along it, 180 facing away.
"""
from __future__ import annotations

import math
import warnings

import numpy as np

#: a frame counts as touching when the rod's nearest point is within this of the wall [d]
TOUCH_GAP_D = 0.05
#: the axis counts as tilted above this elevation [rad]
TILT_RAD = 0.2
#: the wall-side end counts as climbing when its lowest point is this far above the plate [d]
CLIMB_D = 0.5
#: bins of the heading on leaving [deg]
ANGLE_EDGES_DEG = tuple(range(0, 181, 20))

#: The release of the wall experiment, one for its 3D and 2D twins: the rods' centres start
#: START_DISTANCE_L rod lengths from the wall (in DISTANCE_L_RANGE, lower end excluded), at
#: rest, heading at an angle of incidence in ANGLE_RANGE_DEG (upper end excluded), at most
#: MAX_RODS rods per angle.
START_DISTANCE_L = 1.5
DISTANCE_L_RANGE = (1.0, 10.0)
ANGLE_RANGE_DEG = (0.0, 90.0)
MAX_RODS = 10000


def check_release(angles_deg=(), n_rods: int = 1, distance_l: float = START_DISTANCE_L,
                  error=ValueError) -> None:
    """``error`` (a ValueError) naming the parameter unless both twins can release these rods."""
    lo, hi = ANGLE_RANGE_DEG
    for a in angles_deg:
        if not lo <= a < hi:
            raise error(f"angles must lie in [{lo:g}, {hi:g}) degrees (got {a:g})")
    if not 1 <= n_rods <= MAX_RODS:
        raise error(f"the rods per angle (seeds) must be in [1, {MAX_RODS}] (got {n_rods})")
    lo, hi = DISTANCE_L_RANGE
    if not (math.isfinite(distance_l) and lo < distance_l <= hi):
        raise error(f"distance_l must be in ({lo:g}, {hi:g}] rod lengths (got {distance_l:g})")


def first_stay(touching, left):
    """(k0, k1, ended) of the first stay in frames with the boolean series ``touching`` and
    ``left`` (F,): k0 the first touching frame, k1 the first later frame that has ``left``
    (ended True), or the last frame (ended False); None if no frame touches."""
    touched = np.nonzero(touching)[0]
    if touched.size == 0:
        return None
    k0 = int(touched[0])
    away = np.nonzero(left[k0:])[0]
    return (k0, k0 + int(away[0]), True) if away.size else (k0, len(touching) - 1, False)


def encounter(t_s, gap_d, centre_distance_d, heading_deg, escape_distance_d, tilt_rad=None,
              climb_d=None) -> dict:
    """One rod's first stay at the wall.

    t_s (F,) frame times; gap_d (F,) distance from the rod's nearest point to the wall (<= 0 in
    contact); centre_distance_d (F,) of its centre; heading_deg (F,) as in the module's text;
    escape_distance_d the centre distance at which the rod has left (one rod length);
    tilt_rad (F,) axis elevation and climb_d (F,) height of the wall-side end's lowest point
    above the plate, where the model has them (3D), else None.

    The stay runs from the first touching frame to the first later frame whose centre is
    farther than ``escape_distance_d``; a rod still there at the end is censored at the last
    frame (``escaped`` False).
    """
    t, gap, centre = (np.asarray(x, float) for x in (t_s, gap_d, centre_distance_d))
    stay = first_stay(gap <= TOUCH_GAP_D, centre > escape_distance_d)
    if stay is None:
        return {"touched": False}
    k0, k1, escaped = stay
    heading = np.asarray(heading_deg, float)
    out = {"touched": True, "first_contact_s": float(t[k0]), "escaped": bool(escaped),
           "residence_s": float(t[k1] - t[k0]), "incidence_deg": float(heading[k0]),
           "leaving_heading_deg": float(heading[k1]) if escaped else None,
           "touching_fraction": float(np.mean(gap[k0:k1 + 1] <= TOUCH_GAP_D))}
    for key, series, limit in (("tilt_fraction", tilt_rad, TILT_RAD), ("climb_fraction", climb_d, CLIMB_D)):
        out[key] = None if series is None else float(np.mean(np.abs(np.asarray(series)[k0:k1 + 1]) > limit))
    return out


def mean_sem(values):
    """(mean, standard error) of the values that are not None; None where too few."""
    x = np.asarray([v for v in values if v is not None], float)
    if x.size == 0:
        return None, None
    return float(x.mean()), (float(x.std(ddof=1) / math.sqrt(x.size)) if x.size > 1 else None)


def survival(durations, ended) -> dict:
    """Kaplan-Meier estimate of how long a stay lasts from ``durations`` (s) and whether each
    ``ended`` (False: cut short by the end of the run, right-censored): ``median_s`` (None while
    more than half are still there), ``median_ci_s`` (its 95 % interval, None ends where it is
    not bounded), ``restricted_mean_s`` (the mean stay up to the longest one observed: the area
    under the survival curve) and ``censored`` (how many)."""
    from scipy.stats import CensoredData, ecdf
    t = np.asarray(durations, float)
    done = np.asarray(ended, bool)
    out = {"n": int(t.size), "censored": int((~done).sum()), "median_s": None, "median_ci_s": [None, None],
           "restricted_mean_s": None}
    if t.size == 0:
        return out
    if not done.any():
        out["restricted_mean_s"] = float(t.max())
        return out
    sf = ecdf(CensoredData(uncensored=t[done], right=t[~done])).sf
    times, prob = sf.quantiles, sf.probabilities
    below = np.flatnonzero(prob <= 0.5)
    out["median_s"] = float(times[below[0]]) if below.size else None
    with warnings.catch_warnings():      # undefined where S = 0 or 1: those ends stay None
        warnings.simplefilter("ignore", RuntimeWarning)
        ci = sf.confidence_interval(0.95)
    for k, curve in enumerate((ci.low.probabilities, ci.high.probabilities)):
        hit = np.flatnonzero(curve <= 0.5)
        out["median_ci_s"][k] = float(times[hit[0]]) if hit.size else None
    steps = np.concatenate([[0.0], times, [t.max()]])
    levels = np.concatenate([[1.0], prob])
    out["restricted_mean_s"] = float(np.sum(levels * np.diff(np.minimum(steps, t.max()))))
    return out


def summary(encounters) -> dict:
    """The keys shared by both commands, over the rods of one (Gamma, aspect ratio, angle):
    residence_time_s and residence_time_sem_s (over the rods that touched, censored stays
    counted at their censored length: a lower bound when escape_fraction < 1),
    residence_survival (the Kaplan-Meier estimate that treats those stays as censored, see
    :func:`survival`),
    escape_fraction, the leaving heading (mean, sd and counts in ANGLE_EDGES_DEG bins),
    incidence, touching, tilt and climb fractions (None where the model has no tilt)."""
    touched = [e for e in encounters if e["touched"]]
    out = {"n_rods": len(encounters), "n_touched": len(touched)}
    out["residence_time_s"], out["residence_time_sem_s"] = mean_sem(e["residence_s"] for e in touched)
    out["residence_survival"] = survival([e["residence_s"] for e in touched], [e["escaped"] for e in touched])
    out["escape_fraction"] = float(np.mean([e["escaped"] for e in touched])) if touched else None
    leaving = np.array([e["leaving_heading_deg"] for e in touched if e["escaped"]], float)
    out["leaving_heading_mean_deg"] = float(leaving.mean()) if leaving.size else None
    out["leaving_heading_sd_deg"] = float(leaving.std(ddof=1)) if leaving.size > 1 else None
    out["leaving_heading_counts"] = np.histogram(leaving, bins=ANGLE_EDGES_DEG)[0].tolist()
    out["leaving_heading_edges_deg"] = list(ANGLE_EDGES_DEG)
    for key, sem_key in (("incidence_deg", "incidence_sem_deg"),
                         ("touching_fraction", "touching_fraction_sem"),
                         ("tilt_fraction", "tilt_fraction_sem"),
                         ("climb_fraction", "climb_fraction_sem")):
        out[key], out[sem_key] = mean_sem(e[key] for e in touched)
    return out
