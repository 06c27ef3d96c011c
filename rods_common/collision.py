"""A collision of two rods, from their tracks: the measure shared by the 3D rods
(``rods-bounce collide-summary``) and the 2D model (``rods-collective collide``), so both
report the same quantities under the same keys.

Lengths in rod diameters d, times in seconds, angles in degrees. A heading is the direction
of the rod's drive (toward its light end) in the plane. The approach angle of a collision is
the angle between rod a's heading and the reverse of rod b's at the first touch: 0 head on,
90 crossing at right angles, 180 both heading the same way.
"""
from __future__ import annotations

import numpy as np

from .wall import TILT_RAD, first_stay, mean_sem, survival

#: two rods touch when the gap between their shapes is at most this [d]
TOUCH_GAP_D = 0.05
#: they have separated when the gap exceeds this [d]
SEPARATION_GAP_D = 1.0
#: bins of the size of a heading change [deg]
CHANGE_EDGES_DEG = tuple(range(0, 181, 20))
#: bins of the approach angle [deg]
APPROACH_EDGES_DEG = (0, 30, 60, 90, 120, 150, 180)

#: The release of the collision experiment, one for its 3D and 2D twins: the two rods'
#: centres start SEPARATION_L rod lengths apart (in SEPARATION_L_RANGE, lower end excluded),
#: at rest, aimed at one meeting point at an approach angle in [0, MAX_ANGLE_DEG] (at 180 they
#: never meet), at most MAX_PAIRS pairs per angle.
SEPARATION_L = 2.0
SEPARATION_L_RANGE = (1.2, 4.0)
MAX_ANGLE_DEG = 150.0
MAX_PAIRS = 10000


def check_release(angles_deg=(), n_pairs: int = 1, separation_l: float = SEPARATION_L,
                  error=ValueError) -> None:
    """``error`` (a ValueError) naming the parameter unless both twins can release these pairs."""
    for a in angles_deg:
        if not 0.0 <= a <= MAX_ANGLE_DEG:
            raise error(f"angles must lie in [0, {MAX_ANGLE_DEG:g}] degrees (got {a:g})")
    if not 1 <= n_pairs <= MAX_PAIRS:
        raise error(f"pairs must be in [1, {MAX_PAIRS}] (got {n_pairs})")
    lo, hi = SEPARATION_L_RANGE
    if not (np.isfinite(separation_l) and lo < separation_l <= hi):
        raise error(f"separation_l must be in ({lo:g}, {hi:g}] rod lengths (got {separation_l:g})")


def wrap_deg(angle):
    """Angle(s) wrapped into (-180, 180] [deg]."""
    a = np.mod(np.asarray(angle, float) + 180.0, 360.0) - 180.0
    return np.where(a == -180.0, 180.0, a)


def encounter(t_s, gap_d, heading_a_deg, heading_b_deg, tilt_a_rad=None, tilt_b_rad=None) -> dict:
    """Two rods' first collision.

    t_s (F,) frame times; gap_d (F,) distance between their shapes (<= 0 in contact);
    heading_a_deg, heading_b_deg (F,) their headings (unwrapped or not); tilt_a_rad,
    tilt_b_rad (F,) their axes' elevations where the model has them (3D), else None.

    The collision runs from the first frame with gap <= TOUCH_GAP_D to the first later frame
    with gap > SEPARATION_GAP_D; a pair still together at the end is censored at the last
    frame (``separated`` False).  The heading change of each rod is its turn over the
    collision (wrapped into (-180, 180]), for separated pairs.
    """
    t, gap = np.asarray(t_s, float), np.asarray(gap_d, float)
    found = first_stay(gap <= TOUCH_GAP_D, gap > SEPARATION_GAP_D)
    if found is None:
        return {"touched": False}
    k0, k1, separated = found
    ha, hb = np.asarray(heading_a_deg, float), np.asarray(heading_b_deg, float)
    approach = abs(float(wrap_deg(ha[k0] - hb[k0] - 180.0)))
    stay = gap[k0:k1 + 1] <= TOUCH_GAP_D
    duration = float(t[k1] - t[k0])
    out = {"touched": True, "first_contact_s": float(t[k0]), "separated": bool(separated),
           "approach_angle_deg": approach, "encounter_time_s": duration,
           "touching_fraction": float(stay.mean()),
           "contact_time_s": float(stay[:-1].sum() * (t[1] - t[0])) if len(t) > 1 else 0.0,
           "heading_changes_deg": ([float(wrap_deg(h[k1] - h[k0])) for h in (ha, hb)]
                                   if separated else None)}
    if tilt_a_rad is None:
        out["tilt_fraction"] = None
    else:
        tilted = np.maximum(np.abs(np.asarray(tilt_a_rad)), np.abs(np.asarray(tilt_b_rad)))[k0:k1 + 1]
        out["tilt_fraction"] = float(np.mean(tilted > TILT_RAD))
    return out


def _changes(encounters):
    return np.array([c for e in encounters if e.get("heading_changes_deg") for c in e["heading_changes_deg"]],
                    float)


def summary(encounters) -> dict:
    """The keys shared by both commands, over the pairs of one case: n_pairs, n_touched,
    separated_fraction; encounter_time_s, contact_time_s, touching_fraction,
    approach_angle_deg, tilt_fraction with their standard errors (``_sem``) over the pairs
    that touched (censored collisions at their censored length; encounter_survival the
    Kaplan-Meier estimate that treats them as censored, rods_common.wall.survival); over both rods of the
    separated pairs, the size of the heading change (heading_change_abs_deg, its _sem), the
    sd of the signed change, and the counts of its size in CHANGE_EDGES_DEG bins."""
    touched = [e for e in encounters if e["touched"]]
    out = {"n_pairs": len(encounters), "n_touched": len(touched),
           "separated_fraction": float(np.mean([e["separated"] for e in touched])) if touched else None}
    for key in ("encounter_time_s", "contact_time_s", "touching_fraction", "approach_angle_deg",
                "tilt_fraction"):
        out[key], out[_sem_key(key)] = mean_sem(e[key] for e in touched)
    out["encounter_survival"] = survival([e["encounter_time_s"] for e in touched], [e["separated"] for e in touched])
    changes = _changes(touched)
    out["heading_change_abs_deg"], out["heading_change_abs_sem_deg"] = mean_sem(np.abs(changes))
    out["heading_change_sd_deg"] = float(changes.std(ddof=1)) if changes.size > 1 else None
    out["heading_change_counts"] = np.histogram(np.abs(changes), bins=CHANGE_EDGES_DEG)[0].tolist()
    out["heading_change_edges_deg"] = list(CHANGE_EDGES_DEG)
    return out


def _sem_key(key: str) -> str:
    """``encounter_time_s`` -> ``encounter_time_sem_s``; ``approach_angle_deg`` ->
    ``approach_angle_sem_deg``; ``touching_fraction`` -> ``touching_fraction_sem``."""
    for unit in ("_s", "_deg"):
        if key.endswith(unit):
            return key[: -len(unit)] + "_sem" + unit
    return key + "_sem"


def by_approach(encounters, edges=APPROACH_EDGES_DEG) -> list[dict]:
    """The heading change and contact time against the measured approach angle: one row per
    bin of ``edges`` [deg] with the pairs that touched in it (n_touched), the mean size of the
    heading change over both rods of its separated pairs (with _sem and the sd of the signed
    change) and the mean contact time (with _sem)."""
    touched = [e for e in encounters if e["touched"]]
    rows = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        mine = [e for e in touched
                if lo <= e["approach_angle_deg"] < hi or (hi == edges[-1] and e["approach_angle_deg"] == hi)]
        changes = _changes(mine)
        row = {"approach_from_deg": lo, "approach_to_deg": hi, "n_touched": len(mine)}
        row["heading_change_abs_deg"], row["heading_change_abs_sem_deg"] = mean_sem(np.abs(changes))
        row["heading_change_sd_deg"] = float(changes.std(ddof=1)) if changes.size > 1 else None
        row["contact_time_s"], row["contact_time_sem_s"] = mean_sem(e["contact_time_s"] for e in mine)
        rows.append(row)
    return rows
