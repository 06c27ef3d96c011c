"""The JSON-able summary of all collective analyses of one trajectory."""
import json

import numpy as np
import pytest

from reduced2d.analysis import (NearestNeighbourOrder, VelocityCorrelation, WallAggregation,
                                collective_summary)
from reduced2d.analysis.summary import jsonable


def swimmers(frames, rng, n=300, radius=20.0):
    """Rods moving along their axes (toward the light end) with slowly diffusing headings."""
    r, phi = (radius - 2) * np.sqrt(rng.random(n)), rng.uniform(0, 2 * np.pi, n)
    theta = rng.uniform(-np.pi, np.pi, n) + np.cumsum(rng.normal(0, 0.05, (frames, n)), axis=0)
    step = 0.05 * np.stack([np.cos(theta), np.sin(theta)], axis=-1)
    return np.column_stack([r * np.cos(phi), r * np.sin(phi)]) + np.cumsum(step, axis=0), theta


def test_summary_is_strict_json_and_agrees_with_the_single_analyses():
    pos, theta = swimmers(30, np.random.default_rng(0))
    out = collective_summary(pos, theta, 20.0, 2.0, lag=5, frame_interval=0.1)
    text = json.dumps(out, allow_nan=False)
    assert set(json.loads(text)) == {"radial_density", "wall_aggregation", "number_fluctuations",
                                     "nearest_neighbour_order", "velocity_field", "velocity_correlation",
                                     "velocity_orientation_angle"}
    assert out["nearest_neighbour_order"]["Q"] == pytest.approx(NearestNeighbourOrder().compute(pos, theta).Q)
    assert out["wall_aggregation"]["ratio"] == pytest.approx(WallAggregation().compute(pos, theta, 20.0, 2.0).ratio)
    v = (pos[5:] - pos[:-5]) / 0.5
    c = VelocityCorrelation().compute(0.5 * (pos[5:] + pos[:-5]), v).C
    np.testing.assert_allclose(np.array(out["velocity_correlation"]["C"], dtype=float), c)
    assert out["velocity_field"]["tau"] == pytest.approx(0.5)
    assert out["velocity_orientation_angle"]["peak"] == pytest.approx(0.0, abs=1e-12)
    assert out["velocity_orientation_angle"]["mean_cos"] > 0.9
    assert out["number_fluctuations"]["reference_slopes"] == {"sqrt_n": 0.5, "toner_tu": 7 / 12}
    assert len(out["number_fluctuations"]["n"]) == 12


def test_short_trajectory_has_no_fluctuation_slope():
    pos, theta = swimmers(8, np.random.default_rng(1))
    assert collective_summary(pos, theta, 20.0, 2.0, lag=2)["number_fluctuations"] is None


def test_jsonable_turns_non_finite_numbers_into_none():
    assert jsonable({"a": np.array([1.0, np.nan]), "b": np.inf, "c": np.int64(3), "d": None}) == \
        {"a": [1.0, None], "b": None, "c": 3.0, "d": None}
