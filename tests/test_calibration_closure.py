"""Closure: free 2D rods with the shipped calibration's parameters against the 3D rod they
were fitted to (displacements along and across the axis, heading), per aspect ratio and
Gamma.  The stated bound is W1 <= MAX_RELATIVE_W1 x the 3D spread; the points where the
2D model is known to miss (docs/calibration.md, "Closure") are asserted to miss, so the
test notices both a regression and an improvement."""
import json
from pathlib import Path

import numpy as np
import pytest
from scipy.special import ndtri

from calibration.closure import MAX_RELATIVE_W1, closure, spread
from calibration.table import QUANTILES
from reduced2d import drive_table

# The closure of the shipped calibration as measured (tests/data/closure_shipped.json, made
# by rods-calibrate closure --json): the points that miss the bound are known misses
# (docs/calibration.md, "Closure"); within MARGIN of the bound a point is not asserted
# either way (a last-digit change of the arithmetic could move it across)
MEASURED = json.loads((Path(__file__).parent / "data" / "closure_shipped.json").read_text())
KNOWN_MISSES = {(p["aspect_ratio"], p["gamma"], p["tau"], p["channel"]): p["relative"]
                for p in MEASURED["points"] if p["relative"] > MAX_RELATIVE_W1}
#: a known miss may not grow beyond this factor of its stored value
MISS_GROWTH = 1.1
MARGIN = 0.02

QUICK = [(2.0, 2.0), (2.0, 4.0)]


def _check(aspect, gamma, n_rods, duration):
    table = drive_table.DriveTable(drive_table.read())
    row = table.row(gamma, aspect)
    bad = []
    for c in closure(row, n_rods=n_rods, duration=duration):
        key = (aspect, gamma, round(c["tau"], 1), c["channel"])
        known = key in KNOWN_MISSES
        if known and c["relative"] > MISS_GROWTH * KNOWN_MISSES[key]:
            bad.append((key, round(c["relative"], 3), f"miss grew beyond {MISS_GROWTH} x {KNOWN_MISSES[key]:.3f}"))
        if abs(c["relative"] - MAX_RELATIVE_W1) < MARGIN:
            continue
        if (c["relative"] <= MAX_RELATIVE_W1) == known:
            bad.append((key, round(c["relative"], 3), "known miss now holds" if known else "misses"))
    assert not bad, bad


# the closure of docs/calibration.md: 200 free 2D rods x 1000 t0 per point (deterministic)
N_RODS, DURATION = 200, 1000.0


@pytest.mark.heavy
@pytest.mark.parametrize("aspect, gamma", QUICK)
def test_free_2d_rods_close_on_the_3d_rod(aspect, gamma):
    _check(aspect, gamma, N_RODS, DURATION)


@pytest.mark.slow
def test_free_2d_rods_close_on_the_3d_rod_at_every_calibrated_point():
    table = drive_table.DriveTable(drive_table.read())
    for r in table.rows:
        _check(r["aspect_ratio"], r["gamma"], N_RODS, DURATION)


@pytest.mark.heavy
def test_every_calibrated_point_closes_on_its_shortest_axial_tau_as_measured():
    """The cheap closure of every row (the axial channel at the shortest tau, 100 rods x 60 t0,
    about 15 s for the 40 rows) falls on the side of the bound the stored closure (200 rods x
    1000 t0) found, wherever that is farther than CHEAP_MARGIN from it (the cheap one's W1 is
    within about 0.03 of the stored one, 0.2 at the one point far above the bound)."""
    table = drive_table.DriveTable(drive_table.read())
    bad = []
    for r in table.rows:
        row = dict(r, quantiles_3d=r["quantiles_3d"][:1])
        c = next(x for x in closure(row, n_rods=100, duration=60.0) if x["channel"] == "parallel")
        key = (r["aspect_ratio"], r["gamma"], round(c["tau"], 1), "parallel")
        stored = STORED[key]
        if abs(stored - MAX_RELATIVE_W1) > CHEAP_MARGIN and (c["relative"] <= MAX_RELATIVE_W1) != (stored <= MAX_RELATIVE_W1):
            bad.append((key, round(c["relative"], 3), stored))
    assert not bad, bad


STORED = {(p["aspect_ratio"], p["gamma"], p["tau"], p["channel"]): p["relative"] for p in MEASURED["points"]}
CHEAP_MARGIN = 0.03


def test_the_measured_closure_is_of_the_shipped_calibration():
    from calibration.closure import fingerprint
    table = drive_table.DriveTable(drive_table.read())
    assert MEASURED["calibration_fingerprint"] == fingerprint(table.rows), \
        "the shipped calibration changed: remake tests/data/closure_shipped.json (rods-calibrate closure --json)"
    assert MEASURED["bound"] == MAX_RELATIVE_W1
    assert len(MEASURED["points"]) == 9 * len(table.rows)


def test_spread_of_gaussian_quantiles_is_the_standard_deviation():
    q = 0.3 + 2.5 * ndtri(QUANTILES)
    assert spread(q) == pytest.approx(2.5, rel=1e-12)


def test_a_wrong_drive_fails_the_closure():
    """The same row with F doubled: the axial displacement over 5 s is far off."""
    table = drive_table.DriveTable(drive_table.read())
    row = dict(table.row(2.0, 2.0))
    row["drive_mean"] *= 2
    res = {(round(c["tau"], 1), c["channel"]): c["relative"] for c in closure(row, n_rods=50, duration=600.0)}
    long_tau = max(t for t, _ in res)
    assert res[(long_tau, "parallel")] > 3 * MAX_RELATIVE_W1
    assert np.isfinite(list(res.values())).all()


@pytest.mark.heavy
def test_the_rolling_rod_needs_its_low_friction_across_the_axis():
    """A_r = 4, Gamma = 3 (a rod that rolls, docs/calibration.md): with its calibrated
    friction across the axis its displacement along the axis closes at 5 s; with the
    friction across equal to gamma (the rule before it was measured) the rod follows its
    turning axis and falls short, as the 3D rod does not (100 rods x 1000 t0: 0.04 and 0.43 of
    the spread against the bound 0.25; 200 rods: 0.08 and 0.51)."""
    table = drive_table.DriveTable(drive_table.read())
    row = dict(table.row(3.0, 4.0))
    assert row["sideways_rule"] == "rolling" and row["friction_perpendicular"] < 0.1 * row["friction"]
    isotropic = dict(row, friction_perpendicular=row["friction"])
    long_tau = max(q["tau"] for q in row["quantiles_3d"])

    def parallel_at_5s(r):
        return next(c["relative"] for c in closure(r, n_rods=100, duration=DURATION)
                    if c["channel"] == "parallel" and c["tau"] == long_tau)

    assert parallel_at_5s(row) < MAX_RELATIVE_W1 < parallel_at_5s(isotropic)
